"""The baseline of `smart bench`: the lift's carry in a plain hand-written pybullet + Pinocchio loop.

What one would write without the framework: every tick, for each robot, read the
joints from pybullet, Pinocchio's pose and Jacobian, a resolved-rate step toward
the object's path at its grasp, gravity plus the payload share plus a velocity
servo in torque, send it, then step pybullet.  No network, no waves, no events,
no guards: the least a loop doing this motion costs.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from smart.geometry.grasp_matrix import payload_shares
from smart.sim.lift import Lift
from smart.sim.quiet_pybullet import pb

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
GAIN_PER_S = 20.0  # pose error to twist
DAMPING = 1e-2  # of the least squares


class PlainLoop:
    """Drives a built `Lift` (its world, beam and grasps) along the lift's path."""

    def __init__(self, lift: Lift) -> None:
        self.lift = lift
        w = lift.world
        self.client = w.client
        self.path = lift.path()
        self.robots = []
        obj = lift.spec
        points = np.array([(obj.X_W * obj.grasps[g]).translation for g in lift.plan.grasps])
        shares = payload_shares(points, obj.X_W.translation, obj.mass_kg)
        for name, g, h in zip(lift.plan.robots, lift.plan.grasps, shares, strict=True):
            r = w.robot(name)
            R = r.X_W_B.rotation.T
            self.robots.append(
                (r.body, r.joint_ids, r.model, r.X_W_B.inverse(), obj.grasps[g], np.array(r.gains.K_d), R, h)
            )
        self.t_s = 0.0

    def tick(self) -> None:
        c = self.client
        X_obj, V = self.path.sample(self.t_s)
        for body, joints, m, X_BW, grasp, K_d, R_BW, h in self.robots:
            states = pb.getJointStates(body, joints, physicsClientId=c)
            q = np.array([s[0] for s in states])
            qd = np.array([s[1] for s in states])
            J = pin.computeFrameJacobian(m.model, m.data, q, m.tool_id, _LWA)
            pin.updateFramePlacement(m.model, m.data, m.tool_id)
            X = m.data.oMf[m.tool_id]
            X_goal = X_BW * X_obj * grasp
            r = (X_obj * grasp).translation - X_obj.translation
            v = np.concatenate([R_BW @ (V[:3] + np.cross(V[3:], r)), R_BW @ V[3:]])
            err = np.concatenate(
                [X_goal.translation - X.translation, pin.log3(X_goal.rotation @ X.rotation.T)]
            )
            twist = v + GAIN_PER_S * err
            JJt = J @ J.T + DAMPING**2 * np.eye(6)
            qd_cmd = J.T @ np.linalg.solve(JJt, twist)
            tau = pin.computeGeneralizedGravity(m.model, m.data, q) + K_d * (qd_cmd - qd)
            tau += J.T @ np.concatenate([R_BW @ h[:3], R_BW @ h[3:]])
            tau = np.clip(tau, -m.effort, m.effort)
            pb.setJointMotorControlArray(
                body, joints, pb.TORQUE_CONTROL, forces=tau.tolist(), physicsClientId=c
            )
        pb.stepSimulation(physicsClientId=c)
        self.t_s += self.lift.world.dt_s

    def tracking_mm(self) -> float:
        """How far the beam is from its path now (mm): the loop really does the motion."""
        X_ref, _ = self.path.sample(self.t_s)
        return (
            float(np.linalg.norm(self.lift.world.object("beam").pose_W().translation - X_ref.translation))
            * 1e3
        )
