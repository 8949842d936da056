"""ROBOT-KIN: the lossless task ↔ joint transformer of one robot (any Pinocchio model)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from smart.errors import ConstantsError
from smart.geometry.kinematics import RobotModel
from smart.kernels import robot_kin as kernel
from smart.kernels.layout import at, fill, floats, part
from smart.kernels.robot_kin import PARAMS, STATE
from smart.module import Module
from smart.port import PortSpec, PortState, Reference, Role, Space
from smart.robot import Robot
from smart.waves import task_impedance


@dataclass(frozen=True)
class RobotKinConstants:
    """Task impedance ``B_t``/``B_r``, joint impedance (one per joint), IK damping."""

    B_joint: tuple[float, ...]
    B_t: float = 200.0
    B_r: float = 10.0
    ik_damping: float = 1e-3
    bumpless_time_s: float = 0.05

    def __post_init__(self) -> None:
        if min(self.B_joint, default=0.0) <= 0 or self.B_t <= 0 or self.B_r <= 0:
            raise ConstantsError("ROBOT-KIN: impedances must be positive")


def joint_impedance(
    model: RobotModel, q: np.ndarray, B_t: float, B_r: float, floor: float = 1.0
) -> tuple[float, ...]:
    """``diag(Jᵀ B J)`` at ``q``: joint impedances matched to the task impedance there."""
    J = model.jacobian(q)
    B = task_impedance(B_t, B_r)
    return tuple(float(x) for x in np.maximum(np.einsum("ij,i,ij->j", J, B, J), floor))


def task_state(model: RobotModel, js: PortState) -> PortState:
    """The task port's steady state that goes with the joint port's ``js`` (as ROBOT-KIN sees
    it): the tool pose, ``J q̇`` and the task force whose ``−Jᵀ f`` is the joint force."""
    X, J = model.fk_jacobian(js.x)
    f_task = -np.linalg.lstsq(J.T, js.f, rcond=None)[0]
    return PortState(X, J @ js.v, f_task)


class RobotKin(Module):
    """``v_task = J(q) q̇``, ``τ = −Jᵀ f`` (forces on the module), as an orthogonal scattering.

    Port ``task`` (UP, tool point, base-frame axes) and ``joint`` (DOWN).
    What the arm cannot do (a singular direction, the missing axes of a
    4-axis robot) is reflected back, never amplified.  Forward, one
    damped-least-squares step from the measured joints gives ``q_ref``
    (`smart.kernels.robot_kin`).  Each tick, before the network's compiled
    modules run, Pinocchio computes the robot's kinematics at the measured joints
    (`RobotModel.update_kinematics`); the update reads them where Pinocchio keeps them
    (`sources`) and finds the tool pose and Jacobian there.
    """

    KIND = "ROBOT-KIN"
    KERNEL = kernel

    def __init__(self, name: str, robot: Robot, constants: RobotKinConstants) -> None:
        super().__init__(name)
        self.robot = robot
        self.model = robot.model
        n = self.model.dof
        if len(constants.B_joint) != n:
            raise ConstantsError(
                f"ROBOT-KIN {name}: robot {robot.name} has {n} joints, "
                f"got {len(constants.B_joint)} joint impedances"
            )
        self.task = self._declare(
            PortSpec("task", 6, Role.UP, Space.TASK, "tool point, base axes"),
            task_impedance(constants.B_t, constants.B_r),
        )
        self.joint = self._declare(
            PortSpec("joint", n, Role.DOWN, Space.JOINT, "joint velocities/torques"),
            np.array(constants.B_joint),
        )
        self._n = n
        self.P = np.zeros(floats(PARAMS.total, n))
        self.S = np.zeros(floats(STATE.total, n))
        self.rebound()
        self.set_constants(constants)

    def set_constants(self, constants: RobotKinConstants) -> None:
        self.constants = constants
        self.task.set_impedance(task_impedance(constants.B_t, constants.B_r))
        self.joint.set_impedance(np.array(constants.B_joint))
        fill(
            self.P,
            PARAMS,
            self._n,
            w_task=self.task.W,
            w_joint=self.joint.W,
            lam2=constants.ik_damping**2,
            q_min=self.model.q_min,
            q_max=self.model.q_max,
            bumpless_s=constants.bumpless_time_s,
            tool=self.model.tool_placement,
        )

    # -- what the kernel works from ------------------------------------------------
    def rebound(self) -> None:
        n = self._n
        self._q = part(self.S, STATE.q, n)
        self._H = part(self.S, STATE.H, n).reshape(3, 4)  # the tool pose: [R | p]
        self._J = part(self.S, STATE.J, n).reshape(6, n)

    def measurements(self) -> list:
        """Pinocchio's kinematics at the joints the robot measured (shared with the robot's
        other modules)."""
        return [self.model.kinematics_updater(self.robot.io.q)]

    def sources(self) -> list[tuple[np.ndarray, int]]:
        """The joints the robot measured, and Pinocchio's kinematics there."""
        n = self._n
        Jw, R_i, p_i = self.model.kinematics_sources()
        return [
            (self.robot.io.q, at(STATE.q, n)),
            (Jw, at(STATE.Jw, n)),
            (R_i, at(STATE.R_i, n)),
            (p_i, at(STATE.p_i, n)),
        ]

    def prepare(self) -> None:
        """The kinematics at the joints measured now (for an update run alone)."""
        self.model.update_kinematics(self.robot.io.q)

    def _measured(self) -> bool:
        """An update has run (and found the tool pose): it keeps the task wave it read."""
        return self.S[at(STATE.has_prev, self._n)] != 0.0

    @property
    def X(self) -> pin.SE3 | None:
        """The tool pose (base frame) the last update worked from."""
        return pin.SE3(self._H[:, :3], self._H[:, 3]) if self._measured() else None

    @property
    def J(self) -> np.ndarray:
        return self._J

    def tracking(self) -> tuple[float, float] | None:
        """How far the tool is from where the chain commands it (m, rad), as last measured."""
        slot = self.task.fwd
        if not self._measured() or slot.buf[slot.off] == 0.0:
            return None
        gap = part(self.S, STATE.gap, self._n)  # the update found it, on its way to the joint reference
        return float(gap[0]), float(gap[1])

    def measure(self, known: Mapping[str, PortState]) -> dict[str, PortState]:
        js = known["joint"]
        return {"joint": js, "task": task_state(self.model, js)}

    def init(self, states: Mapping[str, PortState]) -> None:
        super().init(states)
        js = states["joint"]
        self.joint.fwd.value = Reference(np.array(js.x), np.array(js.v))

    def update(self, t_s: float, dt_s: float) -> None:
        self.prepare()
        self._run(kernel.update, t_s, dt_s)

    def rewired(self) -> None:
        """A new command side: hand the incoming wave over within ``bumpless_time_s``."""
        self.S[at(STATE.handover, self._n)] = 1.0  # arm it
