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
from itertools import product

import numpy as np
import pinocchio as pin

from smart.errors import ConstantsError
from smart.events import EventKind
from smart.module import Module
from smart.modules.obstacle import Obstacle
from smart.port import PortSpec, PortState, Role, Space
from smart.waves import SQRT2, task_impedance

_SURFACE = np.array([p for p in product((-1.0, 0.0, 1.0), repeat=3) if any(p)])  # × half sizes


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
    """``up`` (UP, from the head) and ``down`` (DOWN, to the robots), world axes."""

    KIND = "KEEP-OUT"

    def __init__(self, name: str, constants: KeepOutConstants) -> None:
        super().__init__(name)
        B = task_impedance(constants.B_t, constants.B_r)
        self.up = self._declare(PortSpec("up", 6, Role.UP, Space.TASK, "from the head, world axes"), B)
        self.down = self._declare(PortSpec("down", 6, Role.DOWN, Space.TASK, "to the robots, world axes"), B)
        self.gap_m = np.inf
        self.blocking = False
        self.set_constants(constants)

    def set_constants(self, constants: KeepOutConstants) -> None:
        self.constants = constants
        B = task_impedance(constants.B_t, constants.B_r)
        self.up.set_impedance(B)
        self.down.set_impedance(B)

    def measure(self, known: Mapping[str, PortState]) -> dict[str, PortState]:
        st = known["down"]
        return {"down": st, "up": PortState(st.x, st.v, -st.f)}

    def init(self, states: Mapping[str, PortState]) -> None:
        super().init(states)
        self.down.fwd.value = self.up.fwd.value

    def _nearest(self, X_W_cmd: pin.SE3) -> tuple[float, np.ndarray]:
        """The part's gap to the obstacle and the obstacle's outward normal there."""
        c = self.constants
        X = X_W_cmd * c.X_cmd_part
        points = X.translation + (_SURFACE * np.array(c.part_half_m)) @ X.rotation.T
        o = c.obstacle
        local, off = o.offsets(points)
        d = np.linalg.norm(off, axis=1)
        k = int(np.argmin(d))
        if d[k] < 1e-9:  # touching or inside: push out along the axis of least penetration
            depth = np.array(o.half_m) - np.abs(local[k])
            axis = int(np.argmin(depth))
            n_local = np.zeros(3)
            n_local[axis] = 1.0 if local[k][axis] >= 0 else -1.0
            return 0.0, o.X_W.rotation @ n_local
        return float(d[k]), o.X_W.rotation @ (off[k] / d[k])

    def update(self, t_s: float, dt_s: float) -> None:
        up, down = self.up, self.down
        down.b[:] = up.a
        up.b[:] = down.a
        ref = up.fwd.value
        self.blocking = False
        if ref is not None:
            c = self.constants
            self.gap_m, n = self._nearest(ref.x)
            v_n = float(n @ (up.W_inv[:3] * (up.a[:3] + up.b[:3]))) / SQRT2
            rho = min(1.0, max(0.0, (self.gap_m - c.clearance_m) / c.watch_m))
            if v_n < 0.0 and rho < 1.0:
                a_up, a_down = float(n @ up.a[:3]), float(n @ down.a[:3])
                up.b[:3] += n * (rho * a_down - (1.0 - rho) * a_up - a_down)
                down.b[:3] += n * (rho * a_up - (1.0 - rho) * a_down - a_up)
                self.blocking = rho == 0.0
            down.fwd.value = ref
        msg = f"a held part kept {self.gap_m:.3f} m off {self.constants.obstacle.name}"
        self._flag("keep_out", self.blocking, EventKind.CONTACT, t_s, msg, self.gap_m)
