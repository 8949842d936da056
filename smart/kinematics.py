"""Robot kinematics through Pinocchio: tool pose, Jacobian, gravity, one IK step."""

from __future__ import annotations

from functools import cache

import numpy as np
import pinocchio as pin

from smart.errors import RobotModelError
from smart.robots.spec import RobotSpec
from smart.robots.urdf import to_urdf

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED

DOWN = np.diag([1.0, -1.0, -1.0])  # a tool whose z axis points at the floor


@cache
def kmath_kernels():
    """`smart.kernels.kmath`, loaded at first use: `smart check`, which uses this module, never
    loads numba."""
    from smart.kernels import kmath

    return kmath


def _placing(q, R, p, J, out):
    """`smart.kernels.kmath.place` for these arrays (bundled) and the machine code it runs for
    them, called without numba's dispatch on types (0.8 µs of its 1.3 µs a call)."""
    from smart.kernels.jit import entry

    for a in (q, out):
        if a.dtype != np.float64 or not a.flags.c_contiguous:
            raise RobotModelError("measure_into: joints and output are contiguous float64 arrays")
    k = kmath_kernels()
    m = k.ToolMeasure(q, R, p, out)
    return m, entry(k.place, m, J)


def rotz(angle: float) -> np.ndarray:
    """The rotation by ``angle`` (rad) about the vertical."""
    return pin.exp3(np.array([0.0, 0.0, angle]))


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
        self._fk: tuple[np.ndarray, np.ndarray] = (np.zeros((3, 4)), np.zeros((6, self.dof)))  # H, J
        self._fk_out: np.ndarray | None = None  # the array `_fk` views
        self._place = None  # `measure_into`'s arrays bundled and its kernel, for the last ones given
        self._placed_q: np.ndarray | None = None
        tool = self.data.oMf[self.tool_id]  # Pinocchio's own memory: views it updates in place
        self._tool_R, self._tool_p = tool.rotation, tool.translation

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

        The last result is kept: ROBOT-KIN, ROBOT-JOINTS and the servo all ask at the same
        joints every tick.  Treat both as read-only, and as valid until the next call at other
        joints."""
        key = q.tobytes()
        if key != self._fk_key:
            # Pinocchio places the tool frame on the way to its Jacobian (data.oMf).
            J = pin.computeFrameJacobian(self.model, self.data, q, self.tool_id, _LWA)
            H = np.empty((3, 4))
            H[:, :3], H[:, 3] = self._tool_R, self._tool_p
            self._fk_key, self._fk, self._fk_out = key, (H, J), None
        return self._fk

    def measure_into(self, q: np.ndarray, out: np.ndarray) -> None:
        """``[q | [R | p] row by row | J row by row]`` at ``q`` into ``out`` (``7n + 12`` floats, as
        ROBOT-KIN keeps them), from one kinematics pass; kept as the last result too.  Laid out
        by a compiled kernel (`smart check`, which calls `pose_jacobian`, never loads numba); ``q``
        and ``out`` are contiguous float64 arrays, as ROBOT-KIN keeps them."""
        key = q.tobytes()
        n = self.dof
        if key == self._fk_key:
            H, J = self._fk
            out[:n], out[n : n + 12], out[n + 12 :] = q, H.reshape(12), J.reshape(6 * n)
            return
        # Pinocchio places the tool frame on the way to its Jacobian (data.oMf).
        J = pin.computeFrameJacobian(self.model, self.data, q, self.tool_id, _LWA)
        if out is not self._fk_out or q is not self._placed_q:  # made once for a ROBOT-KIN's arrays
            self._place, self._placed_q = _placing(q, self._tool_R, self._tool_p, J, out), q
            self._fk_out, self._fk = out, (out[n : n + 12].reshape(3, 4), out[n + 12 :].reshape(6, n))
        self._place[1](self._place[0], J)
        self._fk_key = key

    def fk_jacobian(self, q: np.ndarray) -> tuple[pin.SE3, np.ndarray]:
        """Tool pose and its 6×n Jacobian (base axes), from one kinematics pass (`pose_jacobian`)."""
        H, J = self.pose_jacobian(q)
        return pin.SE3(H[:, :3], H[:, 3]), J

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        return self.pose_jacobian(q)[1]

    def gravity(self, q: np.ndarray) -> np.ndarray:
        return pin.computeGeneralizedGravity(self.model, self.data, q).copy()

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
