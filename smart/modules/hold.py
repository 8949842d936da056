"""HOLD: keeps a chain where it was when the module was inserted."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from smart.module import Module
from smart.port import PortSpec, PortState, Reference, Role, Space


@dataclass(frozen=True)
class HoldConstants:
    """``B`` the port impedance (6 values in task space, one per joint in joint space)."""

    B: tuple[float, ...]
    space: Space = Space.TASK


class Hold(Module):
    """A zero-velocity flow source (``b = −a``) passing the held pose forward.

    Starts at the measured pose; ``pose`` may be set to hold elsewhere.
    """

    KIND = "HOLD"

    def __init__(self, name: str, constants: HoldConstants) -> None:
        super().__init__(name)
        self.out = self._declare(
            PortSpec("out", len(constants.B), Role.DOWN, constants.space, "held pose"),
            np.array(constants.B),
        )
        self.pose = None
        self.set_constants(constants)

    def set_constants(self, constants: HoldConstants) -> None:
        self.constants = constants
        self.out.set_impedance(np.array(constants.B))

    def init(self, states: Mapping[str, PortState]) -> None:
        st = states["out"]
        self.pose = st.x
        self._zero = np.zeros(self.out.dim)
        self.out.fwd.value = Reference(st.x, self._zero)
        self.out.b[:] = -self.out.a

    def update(self, t_s: float, dt_s: float) -> None:
        self.out.b[:] = -self.out.a
        ref = self.out.fwd.value
        if ref is None or ref.x is not self.pose:
            self.out.fwd.value = Reference(self.pose, self._zero)
