"""A held object's arrays for its compiled squeeze each tick (`smart.kernels.bullet`'s
``held_squeeze``), bundled into one argument (`smart.kernels.bundle`)."""

from __future__ import annotations

from smart.kernels.bundle import Bundle, BundleType, declare
from smart.kernels.jit import kernel


class HeldIOType(BundleType):
    pass


class HeldIO(Bundle):
    """Room for the address of the object's state, its position and rotation; the holders'
    grasps (object frame); the gather rows of their wrist readings (`smart.kernels.gather`),
    the readings (flat, and as k×6), where the holders are, the squeeze on each, their base
    axes, their loads from it (base axes), their rows in the robots' loads, those loads, the
    largest internal force; the object's body (an int, `smart.kernels.cell`)."""

    FIELDS = (
        "where",
        "p",
        "R",
        "offsets",
        "G",
        "flat",
        "wrenches",
        "points",
        "parts",
        "R_BW",
        "excess",
        "rows",
        "loads",
        "peak",
        "ids",
    )


@kernel
def _make(*arrays):
    return HeldIO(*arrays)


declare(HeldIO, HeldIOType, _make)
