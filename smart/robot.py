"""The robot interface the network drives, and an ideal kinematic robot for tests.

A simulator or a real controller plugs in by implementing `Robot`: its joint
signals live in a `JointIO` (measured joints and speeds, commanded speeds, goal
and feedforward torque), which the network's compiled tick reads and writes in
place; ``measure()`` and ``command()`` are the same signals for everyone else.
"""

from __future__ import annotations

from math import isfinite
from typing import ClassVar, NamedTuple, Protocol, runtime_checkable

import numpy as np

from smart.fastmath import clip
from smart.geometry.kinematics import RobotModel
from smart.perturbation import Perturbation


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


class JointIO:
    """A robot's joint signals, as arrays written in place: ``q``, ``qd`` (measured, the robot
    writes them after each step) and ``qd_cmd``, ``q_ref``, ``tau_ff`` (commanded, read by the
    robot's servo).

    The robot's ROBOT-JOINTS module binds them (`bind`) to its own state in the network's
    arrays, so that its compiled update reads the measurement and leaves the command where the
    robot finds them, with no copies between; until then they are the robot's own.
    ``revision`` counts the bindings: whoever keeps the arrays knows when to look again;
    ``bindings`` counts every one's (for whoever keeps many robots' arrays).
    """

    __slots__ = ("q", "q_ref", "qd", "qd_cmd", "revision", "tau_ff")
    bindings: ClassVar[int] = 0

    def __init__(self, q0: np.ndarray) -> None:
        n = len(q0)
        self.q, self.qd = np.array(q0, dtype=float), np.zeros(n)
        self.qd_cmd, self.q_ref, self.tau_ff = np.zeros(n), np.array(q0, dtype=float), np.zeros(n)
        self.revision = 0

    def bind(self, q, qd, qd_cmd, q_ref, tau_ff) -> None:
        """Use these arrays from now on (each ``n`` floats), with the values held now."""
        for new, old in ((q, self.q), (qd, self.qd), (qd_cmd, self.qd_cmd), (q_ref, self.q_ref)):
            new[:] = old
        tau_ff[:] = self.tau_ff
        self.q, self.qd, self.qd_cmd, self.q_ref, self.tau_ff = q, qd, qd_cmd, q_ref, tau_ff
        self.revision += 1
        JointIO.bindings += 1

    def hold(self) -> None:
        """Command a hold where the joints are (no speed, no feedforward)."""
        self.qd_cmd[:] = 0.0
        self.q_ref[:] = self.q
        self.tau_ff[:] = 0.0

    def set(self, cmd: JointCommand) -> None:
        self.qd_cmd[:] = cmd.qd
        self.q_ref[:] = cmd.q_ref
        self.tau_ff[:] = 0.0 if cmd.tau_ff is None else cmd.tau_ff


@runtime_checkable
class Robot(Protocol):
    """``measure()`` gives views of ``io``'s measurement (valid until the robot's next step);
    ``command()`` sets ``io``'s command (a non-finite one is refused: the robot holds)."""

    name: str
    model: RobotModel
    io: JointIO

    def measure(self) -> JointState: ...

    def command(self, cmd: JointCommand) -> None: ...


class IdealRobot:
    """Integrates the commanded velocity exactly, stopping hard at joint limits; its start
    joints perturbed as ``SMART_PERTURB`` asks (`smart.perturbation`)."""

    def __init__(self, name: str, model: RobotModel, q0: np.ndarray | None = None) -> None:
        self.name = name
        self.model = model
        q = np.zeros(model.dof) if q0 is None else np.array(q0, dtype=float)
        if q.shape != (model.dof,):
            raise ValueError(f"robot {name}: q0 needs {model.dof} values, got {q.shape}")
        q = Perturbation.from_env().start_joints(name, q)
        self.io = JointIO(clip(q, model.q_min, model.q_max))
        from smart.kernels.ideal_robot import integrate
        from smart.kernels.jit import entry

        io = self.io
        self._limits = (model.q_min, model.q_max)
        self._integrate = entry(integrate, io.q, io.qd, io.qd_cmd, *self._limits, 1e-3)

    @property
    def q(self) -> np.ndarray:
        return self.io.q

    @q.setter
    def q(self, q: np.ndarray) -> None:
        """Place the robot at ``q`` (setting up a test)."""
        self.io.q[:] = q

    @property
    def qd(self) -> np.ndarray:
        return self.io.qd

    def measure(self) -> JointState:
        return JointState(self.io.q, self.io.qd)

    def command(self, cmd: JointCommand) -> None:
        if not isfinite(cmd.qd.sum()):
            raise ValueError(f"robot {self.name}: non-finite velocity command {cmd.qd}")
        self.io.set(cmd)

    def step(self, dt_s: float) -> None:
        io = self.io
        if not self._integrate(io.q, io.qd, io.qd_cmd, *self._limits, dt_s):
            raise ValueError(f"robot {self.name}: non-finite velocity command {io.qd_cmd}")
