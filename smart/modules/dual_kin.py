"""DUAL-KIN: the three-port rigid junction that lets two robots hold one object."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from smart.errors import ConstantsError
from smart.geometry.frames import skew
from smart.kernels import dual_kin as kernel
from smart.kernels.dual_kin import PARAMS, STATE
from smart.kernels.layout import fill, floats, pose_floats
from smart.module import Module
from smart.port import PortSpec, PortState, Reference, Role, Space
from smart.scattering import rigid_junction
from smart.waves import task_impedance

_PORTS = ("p", "n", "t")


@dataclass(frozen=True)
class DualKinConstants:
    """Filter constants: the object's points of interest and the robots' frames.

    Offsets are poses in the object frame: ``g_p`` the commanded point (the
    centre of rotation, ``x_pp``), ``g_n`` and ``g_t`` the grasp (tool) frames.
    ``X_W_n`` / ``X_W_t`` are the frames the ``n``/``t`` ports speak in: a
    robot's base pose in the world, or identity for a chained DUAL-KIN.
    ``internal_absorption``: the share of the incoming internal wave (the part no rigid
    motion carries: a squeeze) the junction absorbs instead of reflecting (0: the paper's
    lossless junction; `smart.scattering.rigid_junction`).
    """

    g_n: pin.SE3
    g_t: pin.SE3
    g_p: pin.SE3 = field(default_factory=pin.SE3.Identity)
    X_W_n: pin.SE3 = field(default_factory=pin.SE3.Identity)
    X_W_t: pin.SE3 = field(default_factory=pin.SE3.Identity)
    B_t: float = 200.0
    B_r: float = 10.0
    internal_absorption: float = 0.0

    def __post_init__(self) -> None:
        if not 0.0 <= self.internal_absorption <= 1.0:
            raise ConstantsError(
                f"DUAL-KIN: internal_absorption must be in [0, 1], got {self.internal_absorption}"
            )
        pts = np.array([self.g_p.translation, self.g_n.translation, self.g_t.translation])
        if np.linalg.matrix_rank(pts[1:] - pts[0], tol=1e-9) == 0:
            raise ConstantsError("DUAL-KIN: the three points coincide; give distinct grasp points")
        if self.B_t <= 0 or self.B_r <= 0:
            raise ConstantsError(f"DUAL-KIN: impedances must be positive, got {self.B_t}, {self.B_r}")


class DualKin(Module):
    """Ports ``p`` (command, world frame), ``n`` and ``t`` (grasp points, each in its own frame).

    One update is the paper's five steps: frame changes of the robots' waves
    into the junction, the three-port operator about the centroid, and frame
    changes back.  The junction is constant in the object frame, so each tick
    costs three rotations and one 18×18 product.  Positions go forward: the
    object pose from ``p`` gives each grasp pose in its port's frame.
    """

    KIND = "DUAL-KIN"
    KERNEL = kernel

    def __init__(self, name: str, constants: DualKinConstants) -> None:
        super().__init__(name)
        B = task_impedance(constants.B_t, constants.B_r)
        self.p = self._declare(PortSpec("p", 6, Role.UP, Space.TASK, "object command point"), B)
        self.n = self._declare(PortSpec("n", 6, Role.DOWN, Space.TASK, "grasp n (next)"), B)
        self.t = self._declare(PortSpec("t", 6, Role.DOWN, Space.TASK, "grasp t (top)"), B)
        self.P = np.zeros(floats(PARAMS.total))
        self.S = np.zeros(floats(STATE.total))
        self.R_W_obj = np.eye(3)
        self.set_constants(constants)

    def set_constants(self, constants: DualKinConstants) -> None:
        c = constants
        self.constants = c
        B = task_impedance(c.B_t, c.B_r)
        for port in (self.p, self.n, self.t):
            port.set_impedance(B)
        self.g = {"p": c.g_p, "n": c.g_n, "t": c.g_t}
        self.X_W = {"p": pin.SE3.Identity(), "n": c.X_W_n, "t": c.X_W_t}
        self.S_obj = rigid_junction(
            np.array([c.g_p.translation, c.g_n.translation, c.g_t.translation]),
            c.B_t,
            c.B_r,
            internal_absorption=c.internal_absorption,
        )
        self._g_p_inv = c.g_p.inverse()
        frames = np.stack([np.eye(3), c.X_W_n.rotation, c.X_W_t.rotation]).reshape(27)
        fill(
            self.P,
            PARAMS,
            junction=self.S_obj.reshape(-1),
            frames=frames,
            g_p_inv=pose_floats(self._g_p_inv),
            g_n=pose_floats(c.g_n),
            g_t=pose_floats(c.g_t),
            X_n_inv=pose_floats(c.X_W_n.inverse()),
            X_t_inv=pose_floats(c.X_W_t.inverse()),
        )

    @property
    def R_W_obj(self) -> np.ndarray:
        """The object's orientation in the world (the junction's axes)."""
        return self.S.reshape(3, 3)

    @R_W_obj.setter
    def R_W_obj(self, R: np.ndarray) -> None:
        self.S[:] = np.asarray(R).reshape(9)

    # -- geometry ------------------------------------------------------------
    def object_pose(self, X_W_p: pin.SE3) -> pin.SE3:
        return X_W_p * self._g_p_inv

    def grasp_pose_world(self, port: str, X_W_obj: pin.SE3) -> pin.SE3:
        return X_W_obj * self.g[port]

    # -- steady state ----------------------------------------------------------
    def measure(self, known: Mapping[str, PortState]) -> dict[str, PortState]:
        states = dict(known)
        worlds = []
        f_p = np.zeros(6)
        for port in ("n", "t"):
            st = known[port]
            if st.x is None:  # a port that cannot say where it is (e.g. a WALL)
                continue
            Xw = self.X_W[port] * st.x
            R = self.X_W[port].rotation
            worlds.append(
                (
                    port,
                    Xw,
                    np.concatenate([R @ st.v[:3], R @ st.v[3:]]),
                    np.concatenate([R @ st.f[:3], R @ st.f[3:]]),
                )
            )
        objs = [Xw * self.g[port].inverse() for port, Xw, _, _ in worlds]
        R0 = objs[0].rotation
        w = np.mean([pin.log3(o.rotation @ R0.T) for o in objs], axis=0)
        X_obj = pin.SE3(pin.exp3(w) @ R0, np.mean([o.translation for o in objs], axis=0))
        X_p = X_obj * self.g["p"]
        xp = X_p.translation
        rows, vels = [], []
        for _port, Xw, v, f in worlds:
            r = Xw.translation - xp
            J = np.eye(6)
            J[:3, 3:] = -skew(r)
            rows.append(J)
            vels.append(v)
            f_p -= J.T @ f
        v_p = np.linalg.lstsq(np.vstack(rows), np.concatenate(vels), rcond=None)[0]
        states["p"] = PortState(X_p, v_p, f_p)
        return states

    def init(self, states: Mapping[str, PortState]) -> None:
        self.R_W_obj = self.object_pose(states["p"].x).rotation
        super().init(states)
        given = self.p.fwd.value
        if given is None:  # go forward from where the commanded point is
            self.p.fwd.value = Reference(states["p"].x, states["p"].v)
        self._run(kernel.forward)
        if given is None:
            self.p.fwd.value = None

    # -- one tick ----------------------------------------------------------------
    def update(self, t_s: float, dt_s: float) -> None:
        self._run(kernel.update, t_s, dt_s)
