"""ROBOT-KIN: the lossless task ↔ joint transformer of one robot (any Pinocchio model)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from smart.errors import ConstantsError
from smart.kernels import Kernel
from smart.kinematics import RobotModel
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


def p_layout(n: int) -> tuple[int, ...]:
    """Where `smart.kernels.robot_kin` finds each constant, for a robot of ``n`` joints: √B of
    the task port (6) and of the joint port (n), the IK damping squared, the joint limits (n,
    n), the hand-over time, the tool frame on its joint (`RobotModel.tool_placement`, 12 + n);
    then the size.  Compiled there too."""
    return 0, 6, 6 + n, 7 + n, 7 + 2 * n, 7 + 3 * n, 8 + 3 * n, 20 + 4 * n


def s_layout(n: int) -> tuple[int, ...]:
    """Where it keeps its state: the joints measured (n), the tool pose as the rows of [R | p]
    (12) and the Jacobian (6n) there, the last task wave (6) and whether there is one, the
    hand-over (armed, fading, offset 6), then what the tick gathers from Pinocchio
    (`RobotModel.kinematics_sources`: the world-frame Jacobian 6n, the tool joint's rotation 9
    and position 3), how far the tool was from its forward pose (m, rad); then the size."""
    j = 7 * n + 12
    k = j + 15
    return 0, n, n + 12, j, j + 6, j + 7, k, k + 6 * n, k + 6 * n + 9, k + 6 * n + 12, k + 6 * n + 14


_W_TASK, _W_JOINT, _LAM2, _Q_MIN, _Q_MAX, _BUMPLESS, _TOOL, _P_SIZE = range(8)  # p_layout's fields
_Q, _H, _J, _PREV, _HAS_PREV, _HANDOVER, _JW, _RI, _PI, _GAP, _S_SIZE = range(11)  # s_layout's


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
    KERNEL = Kernel.ROBOT_KIN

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
        self._p, self._s = p_layout(n), s_layout(n)
        self.P = np.zeros(self._p[_P_SIZE])
        self.S = np.zeros(self._s[_S_SIZE])
        self.rebound()
        self.set_constants(constants)

    def set_constants(self, constants: RobotKinConstants) -> None:
        self.constants = constants
        self.task.set_impedance(task_impedance(constants.B_t, constants.B_r))
        self.joint.set_impedance(np.array(constants.B_joint))
        o = self._p
        self.P[o[_W_TASK] : o[_LAM2]] = np.concatenate([self.task.W, self.joint.W])
        self.P[o[_LAM2]] = constants.ik_damping**2
        self.P[o[_Q_MIN] : o[_BUMPLESS]] = np.concatenate([self.model.q_min, self.model.q_max])
        self.P[o[_BUMPLESS]] = constants.bumpless_time_s
        self.P[o[_TOOL] : o[_P_SIZE]] = self.model.tool_placement

    # -- what the kernel works from ------------------------------------------------
    def rebound(self) -> None:
        n, o = self._n, self._s
        self._q = self.S[o[_Q] : o[_Q] + n]
        self._H = self.S[o[_H] : o[_H] + 12].reshape(3, 4)  # the tool pose: [R | p]
        self._J = self.S[o[_J] : o[_J] + 6 * n].reshape(6, n)

    def measurements(self) -> list:
        """Pinocchio's kinematics at the joints the robot measured (shared with the robot's
        other modules)."""
        return [self.model.kinematics_updater(self.robot.io.q)]

    def sources(self) -> list[tuple[np.ndarray, int]]:
        """The joints the robot measured, and Pinocchio's kinematics there."""
        o = self._s
        Jw, R_i, p_i = self.model.kinematics_sources()
        return [(self.robot.io.q, o[_Q]), (Jw, o[_JW]), (R_i, o[_RI]), (p_i, o[_PI])]

    def prepare(self) -> None:
        """The kinematics at the joints measured now (for an update run alone)."""
        self.model.update_kinematics(self.robot.io.q)

    def _measured(self) -> bool:
        """An update has run (and found the tool pose): it keeps the task wave it read."""
        return self.S[self._s[_HAS_PREV]] != 0.0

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
        at = self._s[_GAP]  # the update found it, on its way to the joint reference
        return float(self.S[at]), float(self.S[at + 1])

    def measure(self, known: Mapping[str, PortState]) -> dict[str, PortState]:
        js = known["joint"]
        X, J = self.model.fk_jacobian(js.x)
        f_task = -np.linalg.lstsq(J.T, js.f, rcond=None)[0]
        return {"joint": js, "task": PortState(X, J @ js.v, f_task)}

    def init(self, states: Mapping[str, PortState]) -> None:
        super().init(states)
        js = states["joint"]
        self.joint.fwd.value = Reference(np.array(js.x), np.array(js.v))

    def update(self, t_s: float, dt_s: float) -> None:
        from smart.kernels.robot_kin import update

        self.prepare()
        self._run(update, t_s, dt_s)

    def rewired(self) -> None:
        """A new command side: hand the incoming wave over within ``bumpless_time_s``."""
        self.S[self._s[_HANDOVER]] = 1.0  # arm it
