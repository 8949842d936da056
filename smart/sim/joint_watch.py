"""A robot's joint watchdog: an encoder that stops counting, a drive that cannot keep up."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class WatchLimits:
    """When a joint is faulty.

    An encoder is frozen when its reading has not changed by a single bit for
    ``frozen_ticks`` while the joint is asked to move faster than
    ``moving_rad_s``: a simulated joint reads exactly, so one tick (an encoder with
    counts needs as many ticks as one count takes at that speed).  A drive stalls when
    its torque has been at its limit for ``stall_ticks`` while its joint did not speed up
    the way it pushes (a drive braking a heavy carriage hard is at its limit too, but it
    slows the carriage each tick).  A stalled joint's brake engages once the joint is still
    (slower than ``still_rad_s``: a brake catching a joint that moves with its group
    strikes the part they hold), at once if it speeds up (it would never be still), at most
    ``brake_within_ticks`` after the stall is found.
    """

    frozen_ticks: int = 1
    moving_rad_s: float = 1e-3
    stall_ticks: int = 10
    still_rad_s: float = 0.01
    brake_within_ticks: int = 50


class JointWatch:
    """Counts, per joint, the ticks a fault condition has held; says when one is a fault."""

    def __init__(self, robot: str, joints: list[str], limits: WatchLimits = WatchLimits()) -> None:
        self.robot = robot
        self.joints = joints
        self.limits = limits
        n = len(joints)
        self._prev = np.zeros(n + 1)  # last readings, and whether there were any
        self._still = np.zeros(n)
        self._watched = np.ones(n)  # 0 for a joint its brake holds
        from smart.kernels.jit import Bound
        from smart.kernels.servo import encoders  # here, not at the top: `smart check` never loads numba

        self._encoders = Bound(encoders)

    def encoders(self, q: np.ndarray, qd_cmd: np.ndarray) -> tuple[int, str]:
        """The joint whose encoder has frozen and a message, else ``(-1, '')``
        (`smart.kernels.servo.encoders`)."""
        j = self._encoders.call(q, *self.arrays, qd_cmd, *self.encoder_limits)
        return (j, self.frozen(j, q, qd_cmd)) if j >= 0 else (-1, "")

    @property
    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The encoders' watch state: last readings (and whether there were any), ticks
        unchanged, and which joints are watched."""
        return self._prev, self._still, self._watched

    def unwatch(self, j: int) -> None:
        """Joint ``j``'s brake holds it: an unchanged reading is no fault."""
        self._watched[j] = 0.0

    @property
    def encoder_limits(self) -> tuple[float, int]:
        return self.limits.moving_rad_s, self.limits.frozen_ticks

    def frozen(self, j: int, q: np.ndarray, qd_cmd: np.ndarray) -> str:
        """The message for joint ``j``'s frozen encoder."""
        ticks = f"{self.limits.frozen_ticks} tick" + ("s" if self.limits.frozen_ticks > 1 else "")
        return (
            f"{self.robot}: encoder of joint {self.joints[j]} frozen at {q[j]:.4f} for {ticks} "
            f"while asked to move at {qd_cmd[j]:.4f}/s"
        )

    def stalled(self, j: int, tau: np.ndarray) -> str:
        """The message for joint ``j``'s stalled drive (the servo's compiled torque law counts:
        `smart.kernels.servo`)."""
        return (
            f"{self.robot}: joint {self.joints[j]} stalled: its drive has been at its torque "
            f"limit ({abs(tau[j]):.1f}) for {self.limits.stall_ticks} ticks"
        )
