"""The robot interface the network drives, and an ideal kinematic robot for tests.

A simulator or a real controller plugs in by implementing `Robot`: the network
only reads `measure()` and sends `command()`.
"""

from __future__ import annotations

from math import isfinite
from typing import NamedTuple, Protocol, runtime_checkable

import numpy as np

from smart.fastmath import clip
from smart.kinematics import RobotModel


class JointState(NamedTuple):
    """Measured joint positions (rad or m) and velocities (rad/s or m/s)."""

    q: np.ndarray
    qd: np.ndarray


class JointCommand(NamedTuple):
    """What ROBOT-JOINTS asks of a robot each tick.

    ``qd`` is the velocity to realise; ``q_ref`` the position it should not
    drift from; ``tau_ff`` a feedforward torque (e.g. a share of a held
    payload's weight), zero when there is none.
    """

    qd: np.ndarray
    q_ref: np.ndarray
    tau_ff: np.ndarray | None = None


@runtime_checkable
class Robot(Protocol):
    name: str
    model: RobotModel

    def measure(self) -> JointState: ...

    def command(self, cmd: JointCommand) -> None: ...


class IdealRobot:
    """Integrates the commanded velocity exactly, stopping hard at joint limits."""

    def __init__(self, name: str, model: RobotModel, q0: np.ndarray | None = None) -> None:
        self.name = name
        self.model = model
        q = np.zeros(model.dof) if q0 is None else np.array(q0, dtype=float)
        if q.shape != (model.dof,):
            raise ValueError(f"robot {name}: q0 needs {model.dof} values, got {q.shape}")
        self.q = clip(q, model.q_min, model.q_max)
        self.qd = np.zeros(model.dof)
        self._cmd = np.zeros(model.dof)
        self._state = JointState(self.q.copy(), self.qd.copy())

    def measure(self) -> JointState:
        return self._state

    def command(self, cmd: JointCommand) -> None:
        if not isfinite(cmd.qd.sum()):
            raise ValueError(f"robot {self.name}: non-finite velocity command {cmd.qd}")
        self._cmd = cmd.qd

    def step(self, dt_s: float) -> None:
        q_new = self._cmd * dt_s
        q_new += self.q
        np.minimum(np.maximum(q_new, self.model.q_min, out=q_new), self.model.q_max, out=q_new)
        qd = q_new - self.q
        qd /= dt_s
        self.q, self.qd = q_new, qd
        self._state = JointState(q_new, qd)
