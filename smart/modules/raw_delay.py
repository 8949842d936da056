"""RAW-DELAY: a delayed channel in power variables, the baseline that waves replace."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from smart.module import Module
from smart.port import PortSpec, PortState, Role, Space
from smart.waves import SQRT2, task_impedance


@dataclass(frozen=True)
class RawDelayConstants:
    delay_ticks: int
    B_t: float = 200.0
    B_r: float = 10.0


class RawDelay(Module):
    """Sends the ``up`` port's velocity forward and the ``down`` port's force back,
    each ``delay_ticks`` late: a stiff velocity servo with delayed force feedback.

    Not passive (that is the point): it exists to compare against a delayed
    wave link, which carries the same information and stays stable.
    """

    KIND = "RAW-DELAY"
    PASSIVE = False

    def __init__(self, name: str, constants: RawDelayConstants) -> None:
        super().__init__(name)
        B = task_impedance(constants.B_t, constants.B_r)
        self.up = self._declare(PortSpec("up", 6, Role.UP, Space.TASK, "velocity in, force out"), B)
        self.down = self._declare(PortSpec("down", 6, Role.DOWN, Space.TASK, "velocity out"), B)
        self.set_constants(constants)

    def set_constants(self, constants: RawDelayConstants) -> None:
        if constants.delay_ticks < 1:
            raise ValueError("RAW-DELAY needs a delay of at least one tick")
        self.constants = constants
        d = constants.delay_ticks
        self._v = np.zeros((d, 6))
        self._f = np.zeros((d, 6))
        self._refs: list = [None] * d
        self._head = 0

    def measure(self, known: Mapping[str, PortState]) -> dict[str, PortState]:
        down = known["down"]
        return {"down": down, "up": PortState(down.x, down.v, -down.f)}

    def init(self, states: Mapping[str, PortState]) -> None:
        super().init(states)
        self._v[:] = states["up"].v
        self._f[:] = states["down"].f
        self._refs = [self.up.fwd.value] * self.constants.delay_ticks

    def update(self, t_s: float, dt_s: float) -> None:
        up, down = self.up, self.down
        h = self._head
        v_del, f_del, ref_del = self._v[h].copy(), self._f[h].copy(), self._refs[h]
        up.b[:] = up.a + SQRT2 * up.W_inv * f_del  # force on this port: −f_down, late
        down.b[:] = SQRT2 * down.W * v_del - down.a  # impose the late velocity
        if ref_del is not None:
            down.fwd.value = ref_del
        self._v[h] = up.velocity()
        self._f[h] = down.force()
        self._refs[h] = up.fwd.value
        self._head = (h + 1) % self.constants.delay_ticks
