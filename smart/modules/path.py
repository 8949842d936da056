"""PATH: the head of a chain, a flow source that follows a trajectory."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from smart.events import Event, EventKind
from smart.kernels import path as kernel
from smart.kernels.layout import fill, floats
from smart.kernels.path import PARAMS, STATE
from smart.kernels.trajectory import TASK_SIZE
from smart.module import Module
from smart.port import PortSpec, PortState, Reference, Role, Space
from smart.trajectory import (
    JointTrajectory,
    OffsetTrajectory,
    PoseTrajectory,
    StopTrajectory,
    Timing,
)

PAUSE_RAMP_S = 0.3  # a pause (or resume) eases the path's speed over this long
STOP_S = 0.25  # Timing.STOP brings a motion under way to rest over this long
RATE, RATE_TARGET, START, DONE = STATE.rate.at, STATE.rate_target.at, STATE.start_s.at, STATE.done.at
MOVING = (0.01, 0.02)  # m/s, rad/s: slower than this, a stop is a plain hold at the target


@dataclass(frozen=True)
class PathConstants:
    """``B`` is the port impedance (6 values in task space, one per joint otherwise)."""

    B: tuple[float, ...]


class Path(Module):
    """Imposes the trajectory's twist on its port and passes the pose forward.

    Give either ``trajectory`` (with ``start_s``, absolute timing) or a
    ``target`` and ``duration_s``: the path then starts where the port is
    when the module is inserted.  Space follows the target: an SE3 target is a
    task-space path, a joint vector a joint-space path.  With ``Timing.STOP`` a
    task-space path brings the motion under way at insertion to rest in STOP_S
    instead (interrupted mid-motion, a hold does not stop dead); at rest, it holds
    at the target.
    """

    KIND = "PATH"
    KERNEL = kernel
    PASSIVE = False

    def __init__(
        self,
        name: str,
        constants: PathConstants,
        *,
        trajectory: PoseTrajectory | OffsetTrajectory | JointTrajectory | StopTrajectory | None = None,
        start_s: float = 0.0,
        target: pin.SE3 | np.ndarray | None = None,
        duration_s: float | None = None,
        timing: Timing = Timing.MIN_JERK,
    ) -> None:
        super().__init__(name)
        if (trajectory is None) == (target is None):
            raise ValueError(f"PATH {name}: give a trajectory or a target, not both or neither")
        if target is not None and not (duration_s and duration_s > 0):
            raise ValueError(f"PATH {name}: a target needs a positive duration_s")
        self.trajectory = trajectory
        self.target = target
        self.duration_s = duration_s
        self.timing = timing
        joint = isinstance(trajectory, JointTrajectory) or isinstance(target, np.ndarray)
        space = Space.JOINT if joint else Space.TASK
        n = len(constants.B)
        self.out = self._declare(
            PortSpec("out", n, Role.DOWN, space, "commanded motion"), np.array(constants.B)
        )
        self._head = floats(PARAMS.total, n)  # the trajectory's floats come after
        self.P = np.zeros(self._head + (4 + 2 * n if joint else TASK_SIZE))
        self.S = np.zeros(floats(STATE.total))
        fill(self.S, STATE, rate=1.0, rate_target=1.0, lost_s=0.0, start_s=start_s, done=0.0)
        self.set_constants(constants)

    def set_constants(self, constants: PathConstants) -> None:
        self.constants = constants
        self.out.set_impedance(np.array(constants.B))
        fill(self.P[: self._head], PARAMS, self.out.dim, ramp_s=PAUSE_RAMP_S, w=self.out.W)

    @property
    def start_s(self) -> float:
        return float(self.S[START])

    @property
    def rate(self) -> float:
        """How fast the trajectory's time runs (eases to 0 on a pause)."""
        return float(self.S[RATE])

    def pause(self, paused: bool) -> None:
        """Ease the motion to a stop (or back to speed) over PAUSE_RAMP_S, along the same path."""
        self.S[RATE_TARGET] = 0.0 if paused else 1.0

    def halt(self) -> None:
        """Stop commanding motion at once, where the path is now (a robot it drives failed)."""
        self.S[RATE] = self.S[RATE_TARGET] = 0.0

    @property
    def done(self) -> bool:
        return bool(self.S[DONE])

    def measure(self, known: Mapping[str, PortState]) -> dict[str, PortState]:
        return dict(known)

    def init(self, states: Mapping[str, PortState]) -> None:
        st = states["out"]
        if self.target is not None:
            self.S[START] = self.now_s
            task = self.out.spec.space is Space.TASK
            timing = Timing.MIN_JERK if self.timing is Timing.STOP else self.timing  # at rest: hold
            if task and self.timing is Timing.STOP and _moving(st.v):
                self.trajectory = StopTrajectory(st.x, np.array(st.v), STOP_S)
            elif task:
                self.trajectory = PoseTrajectory(st.x, self.target, self.duration_s, timing)
            else:
                self.trajectory = JointTrajectory(np.array(st.x), self.target, self.duration_s, timing)
        T = self.trajectory.floats
        self.P[self._head : self._head + len(T)] = T
        x, v = self.trajectory.sample(self.now_s - self.start_s)
        self.out.fwd.value = Reference(x, v)
        self.out.emit_state(PortState(x, v, st.f))

    def update(self, t_s: float, dt_s: float) -> None:
        self.now_s = t_s
        self._run(kernel.update, t_s, dt_s)

    def kernel_event(self, key: int, v1: float, v2: float, t_s: float) -> None:
        self._events.append(Event(EventKind.MOTION_DONE, self.name, t_s, "trajectory finished", v1))


def _moving(v: np.ndarray) -> bool:
    return bool(np.linalg.norm(v[:3]) > MOVING[0] or np.linalg.norm(v[3:]) > MOVING[1])
