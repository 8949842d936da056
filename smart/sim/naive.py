"""The baseline without the network: each robot follows its own precomputed IK path.

Same servo, same drift law and soft limits as ROBOT-JOINTS; no DUAL-KIN and
no force information.  In nominal motion it is as gentle as the network; it
shows its weakness when a robot cannot follow (a joint limit) or when the
robots disagree about where the object is (a calibration error).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from smart.fastmath import clip
from smart.geometry.kinematics import solve_ik
from smart.robot import JointCommand
from smart.sim.sim_robot import SimRobot
from smart.trajectory import PoseTrajectory


class NaivePaths:
    """Joint paths for each robot from the object's path, its grasp and its (believed) base."""

    def __init__(
        self,
        robots: list[SimRobot],
        grasps: list[pin.SE3],
        bases: list[pin.SE3],
        path: PoseTrajectory,
        dt_s: float,
        *,
        drift_gain_per_s: float = 20.0,
        drift_max: float = 0.3,
        limit_gain_per_s: float = 20.0,
    ) -> None:
        self.robots = robots
        self.dt_s = dt_s
        self._gain, self._max, self._limit_gain = drift_gain_per_s, drift_max, limit_gain_per_s
        ticks = round(path.duration_s / dt_s) + 1
        self.q_paths = [
            self._ik_path(r, g, X_W_B, path, ticks) for r, g, X_W_B in zip(robots, grasps, bases, strict=True)
        ]
        self.qd_paths = [np.gradient(qp, dt_s, axis=0) for qp in self.q_paths]
        self.tick = 0

    def _ik_path(self, robot: SimRobot, grasp: pin.SE3, X_W_B: pin.SE3, path: PoseTrajectory, ticks: int):
        q = robot.measure().q.copy()
        X_B_W = X_W_B.inverse()
        out = np.empty((ticks, robot.model.dof))
        for k in range(ticks):
            X_obj, _ = path.sample(k * self.dt_s)
            q, _ = solve_ik(robot.model, X_B_W * X_obj * grasp, q, iterations=20)
            out[k] = q
        return out

    def step(self) -> None:
        """Command every robot for this tick (then step the world)."""
        k = min(self.tick, len(self.q_paths[0]) - 1)
        moving = self.tick < len(self.q_paths[0])
        for r, qp, qdp in zip(self.robots, self.q_paths, self.qd_paths, strict=True):
            m, q = r.model, r.measure().q
            q_ref = qp[k]
            qd = (qdp[k] if moving else 0.0) + clip(self._gain * (q_ref - q), -self._max, self._max)
            lo = np.maximum(-m.qd_max, self._limit_gain * (m.q_min - q))
            hi = np.minimum(m.qd_max, self._limit_gain * (m.q_max - q))
            r.command(JointCommand(clip(qd, lo, hi), q_ref))
        self.tick += 1
