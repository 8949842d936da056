"""The network's per-tick mathematics, compiled: one kernel per module kind, and the plan that
runs them in schedule order over the network's flat arrays.

Importing this package does not import numba (``smart check`` never pays for it): the
kernels live in its submodules, which the network loads when it first lays out a compiled
module.  `Kernel` numbers the kinds; a module class names its kernel with it.
"""

from enum import IntEnum


class Kernel(IntEnum):
    """The compiled update of a module kind (``PYTHON``: the module's own ``update``)."""

    PYTHON = 0
    FRAME = 1
    HOLD = 2
    PATH = 3
    KBI = 4
    DUAL_KIN = 5
    ROBOT_KIN = 6
    ROBOT_JOINTS = 7
    TELEOP = 8
    KEEP_OUT = 9
    WALL = 10


__all__ = ["Kernel"]
