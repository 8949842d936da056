"""KEEP-OUT: a held part's chain is slowed and stopped short of a fixed obstacle.

A two-port on the link that moves a held part (between a chain's KBI and its
DUAL-KINs): the waves pass through, except that while the part (a box carried
by the forwarded pose) closes on the obstacle, the components along the
obstacle's normal are scattered by ``S = ρ·S_pass + (1 − ρ)·S_wall``, ``ρ``
falling from 1 at ``watch_m`` above the clearance to 0 at it.  Passing through
and a rigid wall are both orthogonal, so ``‖S‖ ≤ 1`` for every ``ρ``: passive
whatever the gap does, and the part eases to a stop instead of hitting a wall.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from smart.errors import ConstantsError
from smart.events import Event, EventKind
from smart.kernels import keep_out as kernel
from smart.kernels.keep_out import PARAMS, STATE, SURFACE
from smart.kernels.layout import fill, floats, pose_floats
from smart.module import Module
from smart.modules.obstacle import Obstacle
from smart.port import PortSpec, PortState, Role, Space
from smart.waves import task_impedance


@dataclass(frozen=True)
class KeepOutConstants:
    """The part: its half sizes and its pose in the frame the chain moves; the obstacle."""

    obstacle: Obstacle
    part_half_m: tuple[float, float, float]
    X_cmd_part: pin.SE3 = pin.SE3.Identity()  # noqa: RUF009 - SE3 is immutable here
    clearance_m: float = 0.005
    watch_m: float = 0.05  # the slowing starts this far above the clearance
    B_t: float = 200.0
    B_r: float = 10.0

    def __post_init__(self) -> None:
        if self.clearance_m < 0 or self.watch_m <= 0 or min(self.part_half_m) <= 0:
            raise ConstantsError("KEEP-OUT: clearance must be ≥ 0 and the part's half sizes > 0")


class KeepOut(Module):
    """``up`` (UP, from the head) and ``down`` (DOWN, to the robots), world axes
    (`smart.kernels.keep_out`)."""

    KIND = "KEEP-OUT"
    KERNEL = kernel

    def __init__(self, name: str, constants: KeepOutConstants) -> None:
        super().__init__(name)
        B = task_impedance(constants.B_t, constants.B_r)
        self.up = self._declare(PortSpec("up", 6, Role.UP, Space.TASK, "from the head, world axes"), B)
        self.down = self._declare(PortSpec("down", 6, Role.DOWN, Space.TASK, "to the robots, world axes"), B)
        self.P = np.zeros(floats(PARAMS.total))
        self.S = np.zeros(floats(STATE.total))
        fill(self.S, STATE, gap=np.inf, blocking=0.0)
        self.set_constants(constants)

    def set_constants(self, constants: KeepOutConstants) -> None:
        self.constants = c = constants
        B = task_impedance(c.B_t, c.B_r)
        self.up.set_impedance(B)
        self.down.set_impedance(B)
        o = c.obstacle
        fill(
            self.P,
            PARAMS,
            part=pose_floats(c.X_cmd_part),
            corners=(SURFACE * np.array(c.part_half_m)).reshape(-1),
            obstacle=pose_floats(o.X_W),
            half=o.half_m,
            clearance=c.clearance_m,
            watch=c.watch_m,
            w=self.up.W,
        )

    @property
    def gap_m(self) -> float:
        """The held part's gap to the obstacle, at the last update."""
        return float(self.S[STATE.gap.at])

    @property
    def blocking(self) -> bool:
        return bool(self.S[STATE.blocking.at])

    def measure(self, known: Mapping[str, PortState]) -> dict[str, PortState]:
        st = known["down"]
        return {"down": st, "up": PortState(st.x, st.v, -st.f)}

    def init(self, states: Mapping[str, PortState]) -> None:
        super().init(states)
        self.down.fwd.value = self.up.fwd.value

    def update(self, t_s: float, dt_s: float) -> None:
        self._run(kernel.update, t_s, dt_s)

    def kernel_event(self, key: int, v1: float, v2: float, t_s: float) -> None:
        msg = f"a held part kept {v1:.3f} m off {self.constants.obstacle.name}"
        self._events.append(Event(EventKind.CONTACT, self.name, t_s, msg, v1))
