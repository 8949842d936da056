"""Point-to-point trajectories in SE(3) and joint space, with minimum-jerk or trapezoidal timing.

Each is a value that describes itself as floats (`floats`); sampling runs the compiled
`smart.kernels.trajectory.sample`, the one implementation PATH's update uses too.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum
from functools import cached_property

import numpy as np
import pinocchio as pin

from smart.kernels.layout import pose_floats, read_pose
from smart.kernels.trajectory import (
    JOINT,
    MIN_JERK,
    OFFSET,
    POSE,
    SAMPLE_SCRATCH,
    STOP,
    TRAPEZOIDAL,
)
from smart.kernels.trajectory import sample as sample_floats


class Timing(Enum):
    MIN_JERK = "min_jerk"
    TRAPEZOIDAL = "trapezoidal"  # constant acceleration for the first and last quarter
    STOP = "stop"  # from the motion under way to rest (`StopTrajectory`); the target is ignored


_TIMING = {Timing.MIN_JERK: MIN_JERK, Timing.TRAPEZOIDAL: TRAPEZOIDAL, Timing.STOP: MIN_JERK}


HALF_TURN_TIE_RAD = 1e-6  # a turn this near half a turn goes the way `turn` chooses, not rounding's
# A half turn goes about the axis on this direction's side: off every axis and diagonal, so that
# no half turn a cell is built with sits on the edge; about the vertical, clockwise from above.
_HALF_TURN_SIDE = np.array([-1.0, -np.sqrt(2.0), -np.pi]) / np.sqrt(3.0 + np.pi**2)


def turn(R: np.ndarray) -> np.ndarray:
    """The rotation vector ``w`` (``exp([w]×) = R``) of the way to turn by ``R``: the shorter way,
    except for a half turn (within `HALF_TURN_TIE_RAD`), whose two ways are equally short and
    which rounding would choose between (a PUMA facing another across a part turned its wrist
    either way from a 1e-9 rad nudge): then the way about an axis on `_HALF_TURN_SIDE`'s side."""
    w = np.asarray(pin.log3(R), dtype=float)
    angle = float(np.linalg.norm(w))
    if angle < np.pi - HALF_TURN_TIE_RAD:
        return w
    axis = w / angle
    if axis @ _HALF_TURN_SIDE > 0.0:
        return w
    return -(2.0 * np.pi - angle) * axis


def _task_sample(T: np.ndarray, t_s: float) -> tuple[pin.SE3, np.ndarray]:
    out = np.empty(18)
    sample_floats(T, float(t_s), out, np.empty(SAMPLE_SCRATCH))
    return read_pose(out, 0), out[12:18]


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
    def floats(self) -> np.ndarray:
        p0, R0 = self.X0.translation, self.X0.rotation
        dp, w = self.X1.translation - p0, turn(self.X1.rotation @ R0.T)
        return np.array([POSE, self.duration_s, _TIMING[self.timing], *pose_floats(self.X0), *dp, *w])

    def sample(self, t_s: float) -> tuple[pin.SE3, np.ndarray]:
        """Pose and twist ``[v; ω]`` (world axes) at ``t_s`` after the start."""
        return _task_sample(self.floats, t_s)


@dataclass(frozen=True)
class StopTrajectory:
    """From pose ``X0`` moving at twist ``V0`` (world axes) to rest in ``duration_s``: the twist
    keeps its direction and falls off on a minimum-jerk profile, so the stop is as smooth as
    a move, and ends ``V0 · duration_s / 2`` ahead."""

    X0: pin.SE3
    V0: np.ndarray
    duration_s: float

    @cached_property
    def floats(self) -> np.ndarray:
        V0 = np.asarray(self.V0, dtype=float)
        return np.array([STOP, self.duration_s, MIN_JERK, *pose_floats(self.X0), *V0])

    def sample(self, t_s: float) -> tuple[pin.SE3, np.ndarray]:
        return _task_sample(self.floats, t_s)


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

    @cached_property
    def floats(self) -> np.ndarray:
        n = len(self.q0)
        return np.array([JOINT, self.duration_s, _TIMING[self.timing], n, *self.q0, *self.q1], dtype=float)

    def sample(self, t_s: float) -> tuple[np.ndarray, np.ndarray]:
        n = len(self.q0)
        out = np.empty(2 * n)
        sample_floats(self.floats, float(t_s), out, np.empty(SAMPLE_SCRATCH))
        return out[:n], out[n:]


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

    @cached_property
    def floats(self) -> np.ndarray:
        T = self.base.floats.copy()
        T[0] = OFFSET
        return np.concatenate([T, pose_floats(self.offset)])

    def sample(self, t_s: float) -> tuple[pin.SE3, np.ndarray]:
        return _task_sample(self.floats, t_s)
