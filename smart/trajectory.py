"""Point-to-point trajectories in SE(3) and joint space, with minimum-jerk or trapezoidal timing."""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum
from functools import cached_property

import numpy as np
import pinocchio as pin

from smart.fastmath import cross


class Timing(Enum):
    MIN_JERK = "min_jerk"
    TRAPEZOIDAL = "trapezoidal"  # constant acceleration for the first and last quarter
    STOP = "stop"  # from the motion under way to rest (`StopTrajectory`); the target is ignored


def timing_profile(timing: Timing, tau: float) -> tuple[float, float]:
    """``(s, ds/dτ)`` for the normalized time ``τ ∈ [0, 1]`` (clamped outside)."""
    if tau <= 0.0:
        return 0.0, 0.0
    if tau >= 1.0:
        return 1.0, 0.0
    if timing is Timing.MIN_JERK:
        t2 = tau * tau
        return t2 * tau * (10.0 - 15.0 * tau + 6.0 * t2), 30.0 * t2 * (1.0 - tau) ** 2
    acc = 1.0 / (0.25 * 0.75)  # peak speed 4/3 reached at τ = 0.25
    if tau < 0.25:
        return 0.5 * acc * tau * tau, acc * tau
    if tau > 0.75:
        r = 1.0 - tau
        return 1.0 - 0.5 * acc * r * r, acc * r
    return 0.5 * acc * 0.0625 + acc * 0.25 * (tau - 0.25), acc * 0.25


@dataclass(frozen=True)
class PoseTrajectory:
    """From ``X0`` to ``X1`` in ``duration_s``: straight line, geodesic rotation (world axes)."""

    X0: pin.SE3
    X1: pin.SE3
    duration_s: float
    timing: Timing = Timing.MIN_JERK

    def __post_init__(self) -> None:
        if not self.duration_s > 0:
            raise ValueError(f"trajectory duration must be positive, got {self.duration_s} s")

    @cached_property
    def _geometry(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Start position and rotation, the straight move, the rotation vector (constant)."""
        p0, R0 = self.X0.translation, self.X0.rotation
        return p0, R0, self.X1.translation - p0, pin.log3(self.X1.rotation @ R0.T)

    def sample(self, t_s: float) -> tuple[pin.SE3, np.ndarray]:
        """Pose and twist ``[v; ω]`` (world axes) at ``t_s`` after the start."""
        s, ds = timing_profile(self.timing, t_s / self.duration_s)
        p0, R0, dp, w = self._geometry
        rate = ds / self.duration_s
        V = np.empty(6)
        V[:3] = rate * dp
        V[3:] = rate * w
        if s == 0.0:
            return pin.SE3(R0, p0), V
        return pin.SE3(pin.exp3(s * w) @ R0, p0 + s * dp), V


@dataclass(frozen=True)
class StopTrajectory:
    """From pose ``X0`` moving at twist ``V0`` (world axes) to rest in ``duration_s``: the twist
    keeps its direction and falls off on a minimum-jerk profile, so the stop is as smooth as
    a move, and ends ``V0 · duration_s / 2`` ahead."""

    X0: pin.SE3
    V0: np.ndarray
    duration_s: float

    def sample(self, t_s: float) -> tuple[pin.SE3, np.ndarray]:
        tau = min(max(t_s / self.duration_s, 0.0), 1.0)
        s, _ = timing_profile(Timing.MIN_JERK, tau)
        t2 = tau * tau
        g = self.duration_s * (tau - t2 * t2 * (2.5 - 3.0 * tau + t2))  # ∫ (1 − s) dt
        V = np.asarray(self.V0, dtype=float)
        X = pin.SE3(pin.exp3(g * V[3:]) @ self.X0.rotation, self.X0.translation + g * V[:3])
        return X, (1.0 - s) * V


@dataclass(frozen=True)
class JointTrajectory:
    """From ``q0`` to ``q1`` in ``duration_s``, every joint on the same timing."""

    q0: np.ndarray
    q1: np.ndarray
    duration_s: float
    timing: Timing = Timing.MIN_JERK

    def __post_init__(self) -> None:
        if not self.duration_s > 0:
            raise ValueError(f"trajectory duration must be positive, got {self.duration_s} s")
        if np.shape(self.q0) != np.shape(self.q1):
            raise ValueError(f"q0 and q1 differ in size: {np.shape(self.q0)} vs {np.shape(self.q1)}")

    def sample(self, t_s: float) -> tuple[np.ndarray, np.ndarray]:
        s, ds = timing_profile(self.timing, t_s / self.duration_s)
        dq = np.asarray(self.q1) - np.asarray(self.q0)
        return np.asarray(self.q0) + s * dq, (ds / self.duration_s) * dq


@dataclass(frozen=True)
class OffsetTrajectory:
    """A point rigidly attached to a moving frame: ``X(t) = X_base(t) · offset``.

    Gives each robot's tool path when an object's path is planned.
    """

    base: PoseTrajectory
    offset: pin.SE3

    @property
    def duration_s(self) -> float:
        return self.base.duration_s

    def sample(self, t_s: float) -> tuple[pin.SE3, np.ndarray]:
        Xb, V = self.base.sample(t_s)
        X = Xb * self.offset
        v = V[:3] + cross(V[3:], X.translation - Xb.translation)
        return X, np.concatenate([v, V[3:]])
