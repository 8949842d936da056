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
    its torque has been at its limit for ``stall_ticks`` while its velocity error did
    not shrink (a drive braking a heavy carriage hard is saturated too, but it gains on
    its command each tick).
    """

    frozen_ticks: int = 1
    moving_rad_s: float = 1e-3
    stall_ticks: int = 30


class JointWatch:
    """Counts, per joint, the ticks a fault condition has held; says when one is a fault."""

    def __init__(self, robot: str, joints: list[str], limits: WatchLimits = WatchLimits()) -> None:
        self.robot = robot
        self.joints = joints
        self.limits = limits
        n = len(joints)
        self._prev = np.zeros(n + 1)  # last readings, and whether there were any
        self._still = np.zeros(n)
        from smart.kernels.jit import Bound
        from smart.kernels.servo import encoders  # here, not at the top: `smart check` never loads numba

        self._encoders = Bound(encoders)

    def encoders(self, q: np.ndarray, qd_cmd: np.ndarray) -> tuple[int, str]:
        """The joint whose encoder has frozen and a message, else ``(-1, '')``
        (`smart.kernels.servo.encoders`)."""
        lim = self.limits
        args = (q, self._prev, self._still, qd_cmd, lim.moving_rad_s, lim.frozen_ticks)
        j = self._encoders.call(*args)
        if j < 0:
            return -1, ""
        ticks = f"{lim.frozen_ticks} tick" + ("s" if lim.frozen_ticks > 1 else "")
        return j, (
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
