"""ROBOT-KIN: the lossless task ↔ joint transformer of one robot (any Pinocchio model)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.linalg import _umath_linalg as _ul  # the solver without per-call checks

from smart.errors import ConstantsError
from smart.handover import Handover
from smart.kinematics import RobotModel, pose_error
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


class RobotKin(Module):
    """``v_task = J(q) q̇``, ``τ = −Jᵀ f`` (forces on the module), as an orthogonal scattering.

    Port ``task`` (UP, tool point, base-frame axes) and ``joint`` (DOWN).
    What the arm cannot do (a singular direction, the missing axes of a
    4-axis robot) is reflected back, never amplified.  Forward, one
    damped-least-squares step from the measured joints gives ``q_ref``.
    """

    KIND = "ROBOT-KIN"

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
        self._rhs = np.zeros((6, 2))
        self.J = np.zeros((6, n))
        self.X: pin.SE3 | None = None  # the tool pose (base frame) at the last update
        self._handover = Handover()
        self._a1_prev: np.ndarray | None = None
        self.set_constants(constants)

    def set_constants(self, constants: RobotKinConstants) -> None:
        self.constants = constants
        self.task.set_impedance(task_impedance(constants.B_t, constants.B_r))
        self.joint.set_impedance(np.array(constants.B_joint))
        self._Wt = self.task.W[:, None]
        self._Wj_inv = self.joint.W_inv[None, :]
        self._lam2 = constants.ik_damping**2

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
        q = self.robot.measure().q
        X, J = self.model.fk_jacobian(q)
        self.X, self.J = X, J
        Jn = self._Wt * J * self._Wj_inv
        JnT = Jn.T
        M = JnT @ Jn
        M.flat[:: self._n + 1] += 1.0
        a1, a2 = self._blended(self.task.a, dt_s), self.joint.a
        # b₂ = (I + J̃ᵀJ̃)⁻¹(2J̃ᵀa₁ − (J̃ᵀJ̃ − I)a₂) = 2y − a₂ with y = (I + J̃ᵀJ̃)⁻¹(J̃ᵀa₁ + a₂)
        y2 = 2.0 * _ul.solve1(M, JnT @ a1 + a2)
        np.subtract(y2, a2, out=self.joint.b)
        np.subtract(Jn @ y2, a1, out=self.task.b)
        ref = self.task.fwd.value
        if ref is not None:
            rhs = self._rhs
            rhs[:, 0] = pose_error(ref.x, X)
            rhs[:, 1] = ref.v
            step = self._dls(J, rhs)
            q_ref = q + step[:, 0]
            over = (q_ref > self.model.q_max) | (q_ref < self.model.q_min)
            if over.any():
                step = self._dls_clamped(J, rhs, q, q_ref, over)
                q_ref = q + step[:, 0]
            self.joint.fwd.value = Reference(q_ref, step[:, 1])

    def rewired(self) -> None:
        """A new command side: hand the incoming wave over within ``bumpless_time_s``."""
        self._handover.arm()

    def _blended(self, a1: np.ndarray, dt_s: float) -> np.ndarray:
        """The task wave, plus the jump seen at a rewiring, fading out (a bounded store)."""
        a1 = self._handover.apply(a1, self._a1_prev, dt_s, self.constants.bumpless_time_s)
        self._a1_prev = a1.copy()
        return a1

    def _dls(self, J: np.ndarray, rhs: np.ndarray) -> np.ndarray:
        JJt = J @ J.T
        JJt.flat[::7] += self._lam2
        return J.T @ _ul.solve(JJt, rhs)

    def _dls_clamped(
        self, J: np.ndarray, rhs: np.ndarray, q: np.ndarray, q_ref: np.ndarray, over: np.ndarray
    ) -> np.ndarray:
        """The step with the joints that would pass a limit held at it: the best pose the
        robot can reach, so drift correction never pulls the free joints astray."""
        m = self.model
        limit = np.where(q_ref > m.q_max, m.q_max, m.q_min)
        fixed = np.zeros_like(rhs)
        fixed[:, 0] = np.where(over, limit - q, 0.0)
        Jf = np.where(over[None, :], 0.0, J)
        step = fixed + self._dls(Jf, rhs - J @ fixed)
        step[over, 1] = 0.0
        return step
