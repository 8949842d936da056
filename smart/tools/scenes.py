"""Demo scenes: ideal PUMA 760s placed around a beam, standing at their grasps."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from smart.chains import Arm
from smart.errors import RobotModelError
from smart.geometry.frames import DOWN, rotz
from smart.geometry.kinematics import RobotModel, solve_ik
from smart.robot import IdealRobot
from smart.robots import puma760

_MODEL: RobotModel | None = None


def puma_model() -> RobotModel:
    global _MODEL
    if _MODEL is None:
        _MODEL = RobotModel.from_spec(puma760())
    return _MODEL


@dataclass
class Scene:
    arms: list[Arm]
    robots: list[IdealRobot]
    X_W_obj: pin.SE3
    grasps: list[pin.SE3]

    def step_robots(self, dt_s: float) -> None:
        for r in self.robots:
            r.step(dt_s)

    def tool_world(self, i: int) -> pin.SE3:
        arm = self.arms[i]
        return arm.X_W_B * arm.robot.model.fk(arm.robot.q)


def arm_at(name: str, X_W_B: pin.SE3, X_W_tool: pin.SE3, seed: np.ndarray | None = None) -> Arm:
    model = RobotModel.from_spec(puma760())  # its own: a model keeps its last kinematics
    q0 = puma760().home_q() if seed is None else seed
    q, residual = solve_ik(model, X_W_B.inverse() * X_W_tool, q0, iterations=500)
    if residual > 1e-9:
        raise RobotModelError(f"{name}: grasp not reachable (IK residual {residual:.2e})")
    return Arm(IdealRobot(name, model, q), X_W_B)


def beam_scene(n_arms: int = 2, half_length: float = 0.45) -> Scene:
    """Two (or three) PUMA 760s around a beam whose centre is 0.85 m above the floor."""
    X_W_obj = pin.SE3(np.eye(3), np.array([1.3, 0.19, 0.85]))
    bases = [
        pin.SE3(np.eye(3), np.zeros(3)),
        pin.SE3(rotz(np.pi), np.array([2.6, 0.38, 0.0])),
        pin.SE3(rotz(-np.pi / 2), np.array([1.3 + 0.19, 0.19 + 0.95, 0.0])),
    ][:n_arms]
    offsets = [
        np.array([-half_length, 0, 0]),
        np.array([half_length, 0, 0]),
        np.array([0.0, 0.1, 0.0]),
    ][:n_arms]
    grasps = [pin.SE3(DOWN, off) for off in offsets]
    arms = [arm_at(f"puma_{'abc'[i]}", bases[i], X_W_obj * grasps[i]) for i in range(n_arms)]
    return Scene(arms, [a.robot for a in arms], X_W_obj, grasps)
