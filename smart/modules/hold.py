"""HOLD: keeps a chain where it was when the module was inserted."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from smart.kernels import hold as kernel
from smart.kernels.hold import PARAMS
from smart.kernels.layout import floats
from smart.module import Module
from smart.port import PortSpec, PortState, Reference, Role, Slot, Space, slot_size


@dataclass(frozen=True)
class HoldConstants:
    """``B`` the port impedance (6 values in task space, one per joint in joint space)."""

    B: tuple[float, ...]
    space: Space = Space.TASK


class Hold(Module):
    """A zero-velocity flow source (``b = −a``) passing the held pose forward
    (`smart.kernels.hold`).

    Starts at the measured pose; ``pose`` may be set to hold elsewhere.
    """

    KIND = "HOLD"
    KERNEL = kernel

    def __init__(self, name: str, constants: HoldConstants) -> None:
        super().__init__(name)
        self.out = self._declare(
            PortSpec("out", len(constants.B), Role.DOWN, constants.space, "held pose"),
            np.array(constants.B),
        )
        n = slot_size(constants.space, len(constants.B))
        head = floats(PARAMS.total)
        self.P = np.zeros(head + n)
        self.P[PARAMS.floats.at] = n
        self._held = Slot(constants.space, len(constants.B), self.P, head)  # the reference it holds
        self.set_constants(constants)

    def set_constants(self, constants: HoldConstants) -> None:
        self.constants = constants
        self.out.set_impedance(np.array(constants.B))

    @property
    def pose(self):
        ref = self._held.value
        return None if ref is None else ref.x

    @pose.setter
    def pose(self, x) -> None:
        self._held.value = Reference(x, np.zeros(self.out.dim))

    def init(self, states: Mapping[str, PortState]) -> None:
        self.pose = states["out"].x
        self.out.fwd.value = self._held.value
        self.out.b[:] = -self.out.a

    def update(self, t_s: float, dt_s: float) -> None:
        self._run(kernel.update, t_s, dt_s)
