"""RUNWAY: keeps two gantries on one rail apart, through their joints' limits."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from smart.errors import ConstantsError
from smart.events import EventKind
from smart.module import Module
from smart.modules.robot_joints import RobotJoints


@dataclass(frozen=True)
class RunwayConstants:
    """Joint ``axis`` of each gantry runs along the rail; carriages stay ``clearance_m`` apart."""

    clearance_m: float = 1.5
    axis: int = 0
    event_margin_m: float = 5e-3

    def __post_init__(self) -> None:
        if self.clearance_m <= 0:
            raise ConstantsError(f"RUNWAY: clearance must be > 0 m, got {self.clearance_m}")


class Runway(Module):
    """Each tick, narrows the rail axis of ``lower`` below and of ``upper`` above the other
    carriage, less the clearance.  It has no ports: the two ROBOT-JOINTS do the
    reflecting, with their soft limit and passive clamp, so a gantry driven at
    the other slows and stops short of it and what pushed is reflected up its chain.
    """

    KIND = "RUNWAY"

    def __init__(
        self,
        name: str,
        lower: RobotJoints,
        upper: RobotJoints,
        X_W_lower: pin.SE3,
        X_W_upper: pin.SE3,
        constants: RunwayConstants,
    ) -> None:
        super().__init__(name)
        self.lower, self.upper = lower, upper
        axis = constants.axis
        d_l, d_u = X_W_lower.rotation[:, axis], X_W_upper.rotation[:, axis]
        if not np.allclose(d_l, d_u, atol=1e-9):
            raise ConstantsError(
                f"RUNWAY {name}: {lower.robot.name} and {upper.robot.name} do not run along one rail "
                f"(axis directions {np.round(d_l, 3)} and {np.round(d_u, 3)})"
            )
        self._off_l = float(d_l @ X_W_lower.translation)
        self._off_u = float(d_l @ X_W_upper.translation)
        self.gap_m = np.inf
        self._held: tuple[float, float] | None = None
        self.set_constants(constants)

    def set_constants(self, constants: RunwayConstants) -> None:
        self.constants = constants

    def update(self, t_s: float, dt_s: float) -> None:
        c = self.constants
        q_l = float(self.lower.robot.measure().q[c.axis])
        q_u = float(self.upper.robot.measure().q[c.axis])
        x_l, x_u = self._off_l + q_l, self._off_u + q_u
        self.gap_m = x_u - x_l
        # Each carriage may come up to the clearance.  Once inside it (momentum), both are held
        # where they were when it was crossed, so neither is pushed by the other's overshoot.
        if self._held is None and self.gap_m < c.clearance_m:
            self._held = (q_l, q_u)
        elif self._held is not None and self.gap_m > c.clearance_m + c.event_margin_m:
            self._held = None
        hi_l = x_u - c.clearance_m - self._off_l
        lo_u = x_l + c.clearance_m - self._off_u
        if self._held is not None:
            hi_l, lo_u = max(hi_l, self._held[0]), min(lo_u, self._held[1])
        self.lower.restrict(c.axis, -np.inf, hi_l)
        self.upper.restrict(c.axis, lo_u, np.inf)
        near = self.gap_m < c.clearance_m + c.event_margin_m
        msg = f"{self.lower.robot.name} and {self.upper.robot.name} held {self.gap_m:.3f} m apart"
        self._flag("clearance", near, EventKind.CLEARANCE, t_s, msg, self.gap_m)
