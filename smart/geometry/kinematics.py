"""Robot kinematics through Pinocchio: tool pose, Jacobian, gravity, one IK step."""

from __future__ import annotations

from collections.abc import Callable
from functools import partial

import numpy as np
import pinocchio as pin

from smart.errors import RobotModelError
from smart.robots.spec import RobotSpec
from smart.robots.urdf import to_urdf

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


class RobotModel:
    """A kinematic chain from URDF: any robot Pinocchio reads.

    Twists are ``[v; ω]``: the velocity of the tool point and the angular
    velocity, both in base-frame axes (Pinocchio's LOCAL_WORLD_ALIGNED).
    """

    def __init__(
        self, urdf: str, tool_frame: str = "tool0", name: str = "", ik_damping: float = 1e-3
    ) -> None:
        try:
            self.model = pin.buildModelFromXML(urdf)
        except Exception as err:  # Pinocchio raises plain RuntimeError/ValueError
            raise RobotModelError(f"cannot read URDF for '{name or '?'}': {err}") from err
        if not self.model.existFrame(tool_frame):
            frames = [f.name for f in self.model.frames]
            raise RobotModelError(f"robot '{name}': no frame '{tool_frame}'; frames are: {', '.join(frames)}")
        if self.model.nq != self.model.nv:
            raise RobotModelError(f"robot '{name}': only revolute/prismatic chains are supported")
        self.name = name or self.model.name
        self.ik_damping = ik_damping  # ROBOT-KIN's damped least squares: more where it meets a singularity
        self.urdf = urdf
        self.data = self.model.createData()
        self.tool_id = self.model.getFrameId(tool_frame)
        self.dof = self.model.nq
        self.q_min = self.model.lowerPositionLimit.copy()
        self.q_max = self.model.upperPositionLimit.copy()
        self.qd_max = self.model.velocityLimit.copy()
        self.effort = self.model.effortLimit.copy()
        self.joint_names = list(self.model.names[1:])
        self.prismatic = np.array([j.shortname().startswith("JointModelP") for j in self.model.joints[1:]])
        self._fk_key = b""
        self._dynamics_data: pin.Data | None = None  # `tool_dynamics`', made when first asked
        self._lower = np.tril_indices(self.dof, -1)
        self._fk: tuple[np.ndarray, np.ndarray] = (np.zeros((3, 4)), np.zeros((6, self.dof)))  # H, J
        tool = self.data.oMf[self.tool_id]  # Pinocchio's own memory: views it updates in place
        self._tool_R, self._tool_p = tool.rotation, tool.translation
        self._tick_kinematics()

    @classmethod
    def from_spec(cls, spec: RobotSpec) -> RobotModel:
        return cls(to_urdf(spec), spec.tool_frame, spec.name, spec.ik_damping)

    def fk(self, q: np.ndarray) -> pin.SE3:
        """Tool pose in the base frame."""
        pin.framesForwardKinematics(self.model, self.data, q)
        return pin.SE3(self.data.oMf[self.tool_id])

    def pose_jacobian(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Tool pose as the rows of ``[R | p]`` (3×4) and its 6×n Jacobian (base axes), from one
        kinematics pass.

        The last result is kept (IK and checks ask again at the same joints).  Treat both as
        read-only, and as valid until the next call at other joints.  The tick's kinematics
        are `update_kinematics`'."""
        key = q.tobytes()
        if key != self._fk_key:
            # Pinocchio places the tool frame on the way to its Jacobian (data.oMf).
            J = pin.computeFrameJacobian(self.model, self.data, q, self.tool_id, _LWA)
            H = np.empty((3, 4))
            H[:, :3], H[:, 3] = self._tool_R, self._tool_p
            self._fk_key, self._fk = key, (H, J)
        return self._fk

    def _tick_kinematics(self) -> None:
        """The tick's kinematics: a Pinocchio ``Data`` of their own (the calls above leave it
        alone), which `update_kinematics` brings to the measured joints and compiled code reads
        where Pinocchio keeps it (`kinematics_sources`); and the tool frame on its joint."""
        self.tick_data = self.model.createData()
        frame = self.model.frames[self.tool_id]
        self.tool_joint = frame.parentJoint
        support = np.zeros(self.dof)
        for j in self.model.supports[self.tool_joint][1:]:  # the joints that move the tool
            support[self.model.joints[j].idx_v] = 1.0
        X = frame.placement
        # `smart.kernels.kmath.tool_kinematics`'s constants: rotation row by row, position, support
        self.tool_placement = np.concatenate([X.rotation.reshape(9), X.translation, support])
        self._tick_key = b""
        self.kinematics_q = np.full(self.dof, np.nan)  # the joints they are at (NaN: none yet)
        self._updater: partial | None = None

    def update_kinematics(self, q: np.ndarray) -> None:
        """Pinocchio's joint placements and world-frame Jacobian at ``q``, in ``tick_data``
        (nothing to do if they are there already)."""
        key = q.tobytes()
        if key != self._tick_key:
            pin.computeJointJacobians(self.model, self.tick_data, q)
            self._tick_key = key
            self.kinematics_q[:] = q

    def kinematics_updater(self, q: np.ndarray) -> Callable[[], None]:
        """``update_kinematics`` at the joints ``q`` holds, as one call: the same object for the
        same array, so that the modules of one robot update its kinematics once a tick."""
        if self._updater is None or self._updater.args[0] is not q:
            self._updater = partial(self.update_kinematics, q)
        return self._updater

    def kinematics_sources(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Where Pinocchio keeps the tick's kinematics: the world-frame Jacobian (6×n), the tool
        joint's rotation and position in the base frame (views, column-major as Eigen's)."""
        X = self.tick_data.oMi[self.tool_joint]
        return self.tick_data.J, X.rotation, X.translation

    def fk_jacobian(self, q: np.ndarray) -> tuple[pin.SE3, np.ndarray]:
        """Tool pose and its 6×n Jacobian (base axes), from one kinematics pass (`pose_jacobian`)."""
        H, J = self.pose_jacobian(q)
        return pin.SE3(H[:, :3], H[:, 3]), J

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        return self.pose_jacobian(q)[1]

    def gravity(self, q: np.ndarray) -> np.ndarray:
        return pin.computeGeneralizedGravity(self.model, self.data, q).copy()

    def tool_dynamics(
        self, q: np.ndarray, qd: np.ndarray, *, full: bool = True
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """At ``q``, ``q̇`` (base axes, at the tool point): the joint-space mass matrix, the bias
        torques (gravity, Coriolis and centrifugal), the tool Jacobian, its drift (the tool's
        classical acceleration at zero joint acceleration) and the tool point; Pinocchio's, in
        a ``Data`` of their own (``full=False``: the mass matrix's upper triangle only, as
        Pinocchio fills it, in that ``Data``)."""
        if self._dynamics_data is None:
            self._dynamics_data = self.model.createData()
        m, d = self.model, self._dynamics_data
        M = pin.crba(m, d, q)
        if full:
            M = M.copy()
            M[self._lower] = M.T[self._lower]  # Pinocchio fills the upper triangle
        h = pin.nonLinearEffects(m, d, q, qd).copy()
        J = pin.computeFrameJacobian(m, d, q, self.tool_id, _LWA).copy()
        pin.forwardKinematics(m, d, q, qd, np.zeros(self.dof))
        X = pin.updateFramePlacement(m, d, self.tool_id)
        drift = pin.getFrameClassicalAcceleration(m, d, self.tool_id, _LWA).vector.copy()
        return M, h, J, drift, X.translation.copy()

    def within_limits(self, q: np.ndarray, margin: float = 0.0) -> bool:
        return bool(np.all(q >= self.q_min + margin) and np.all(q <= self.q_max - margin))


def joint_for_tool(model: RobotModel, q: np.ndarray, j: int, X_target: pin.SE3, steps: int = 3) -> float:
    """The value of joint ``j`` that, the others at ``q``, puts the tool nearest ``X_target``
    (base frame): Newton steps on the one joint, from ``q[j]``."""
    q = np.array(q, dtype=float)
    for _ in range(steps):
        X, J = model.fk_jacobian(q)
        column = J[:, j]
        q[j] += float(column @ pose_error(X_target, X)) / float(column @ column)
    return float(q[j])


def pose_error(X_target: pin.SE3, X: pin.SE3) -> np.ndarray:
    """``[p_t − p; log(R_t Rᵀ)]``: the twist (base axes) that carries ``X`` onto ``X_target`` in 1 s."""
    e = np.empty(6)
    e[:3] = X_target.translation - X.translation
    e[3:] = pin.log3(X_target.rotation @ X.rotation.T)
    return e


def dls_step(J: np.ndarray, err: np.ndarray, damping: float) -> np.ndarray:
    """Damped-least-squares joint step toward ``err`` (well defined at singularities)."""
    JJt = J @ J.T
    JJt[np.diag_indices_from(JJt)] += damping**2
    return J.T @ np.linalg.solve(JJt, err)


FLOOR_M = 1e-7  # below this error, a step that does not halve it ends the search (rounding, not reach)


def solve_ik(
    model: RobotModel,
    X_target: pin.SE3,
    q0: np.ndarray,
    *,
    iterations: int = 200,
    tol: float = 1e-9,
    damping: float = 1e-3,
    position_only: bool = False,
) -> tuple[np.ndarray, float]:
    """Full IK by repeated DLS steps within joint limits; returns ``(q, residual)``.
    ``position_only``: the tool point alone, whichever way the tool turns."""
    q = np.clip(np.array(q0, dtype=float), model.q_min, model.q_max)
    rows = 3 if position_only else 6
    err = np.full(rows, np.inf)
    before = np.inf
    for _ in range(iterations):
        X, J = model.fk_jacobian(q)
        err = pose_error(X_target, X)[:rows]
        J = J[:rows]
        now = float(err @ err)
        if now < tol**2 or (now < FLOOR_M**2 and now > 0.25 * before):  # there, or as near as floats get
            break
        before = now
        q = np.clip(q + dls_step(J, err, damping), model.q_min, model.q_max)
    return q, float(np.linalg.norm(err))
