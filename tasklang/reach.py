"""Can each robot reach where the task sends it?  Inverse kinematics on the real models."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from smart.cells import CellSpec
from smart.geometry.kinematics import RobotModel, solve_ik
from smart.geometry.nearest import nearest
from smart.robots import RobotDescription
from tasklang import ast
from tasklang.checker import Checker

TOLERANCE_M = 1e-4


class Reach:
    """Each robot's model and start joints, and IK from given joints, cached by robot, pose, seed."""

    def __init__(self, cell: CellSpec) -> None:
        self.cell = cell
        self._models: dict[str, RobotModel] = {}
        self._solved: dict[tuple, tuple[np.ndarray, float]] = {}

    def robot(self, robot: str) -> RobotDescription:
        return self.cell.robot(robot).robot

    def model(self, robot: str) -> RobotModel:
        if robot not in self._models:
            r = self.robot(robot)
            self._models[robot] = RobotModel(r.urdf, r.tool_frame, robot)
        return self._models[robot]

    def start_joints(self, robot: str) -> np.ndarray:
        return self.cell.robot(robot).start_q()

    def joints(self, robot: str, X_W_tool: pin.SE3, seed: np.ndarray) -> np.ndarray | None:
        """Joints that put the tool at ``X_W_tool``, found from ``seed`` (None if out of reach)."""
        q, residual = self._solve(robot, X_W_tool, seed)
        return q if residual <= TOLERANCE_M else None

    def miss_m(self, robot: str, X_W_tool: pin.SE3) -> float:
        """How far (m, position and rotation combined) the tool stays from ``X_W_tool``, from
        the robot's start joints."""
        return self._solve(robot, X_W_tool, self.start_joints(robot))[1]

    def shortfall(self, robot: str, X_W_tool: pin.SE3) -> str:
        """Why the tool cannot be put at ``X_W_tool``, from the nearest it gets over its whole
        joint space (`smart.geometry.nearest`): how far the point is beyond its reach, or how far it
        stays, and stays turned, facing that way, with the joints at their limits there; or
        that it is reached only from elsewhere than its start."""
        m, X_B = self.model(robot), self.cell.robot(robot).X_W_B.inverse() * X_W_tool
        start = self.start_joints(robot)
        pose = nearest(m, X_B, start)
        if pose.distance_m <= TOLERANCE_M:
            stuck = self._solve(robot, X_W_tool, start)[0]  # where the descent from its start stops
            return f"it reaches there only from joints far from where it starts{_limits(m, stuck)}"
        point = nearest(m, X_B, start, position_only=True)
        if point.distance_m > TOLERANCE_M:
            return f"the point is {point.position_m * 1e3:.1f} mm beyond its reach"
        return (
            f"it reaches the point, but not facing that way: the nearest it gets is "
            f"{pose.position_m * 1e3:.1f} mm from it, turned {np.degrees(pose.angle_rad):.1f}°"
            f"{_limits(m, pose.q)}"
        )

    def _solve(self, robot: str, X_W_tool: pin.SE3, seed: np.ndarray) -> tuple[np.ndarray, float]:
        key = (robot, *np.round(X_W_tool.homogeneous[:3].ravel(), 6), *np.round(seed, 6))
        if key not in self._solved:
            X_B = self.cell.robot(robot).X_W_B.inverse() * X_W_tool
            self._solved[key] = solve_ik(self.model(robot), X_B, seed, iterations=300)
        return self._solved[key]


def _limits(m: RobotModel, q: np.ndarray) -> str:
    """The joints at a limit in ``q``, with it ('' if none)."""
    at = []
    for j, name in enumerate(m.joint_names):
        for bound in (m.q_min[j], m.q_max[j]):
            if abs(q[j] - bound) < 1e-6:
                at.append(
                    f"{name} at {bound:.3f} m" if m.prismatic[j] else f"{name} at {np.degrees(bound):.0f}°"
                )
    return f" (at their limits: {', '.join(at)})" if at else ""


class ReachCache:
    """One `Reach` per cell, kept while the cell stays the same: an editor checking the file
    again after a change elsewhere solves nothing twice."""

    def __init__(self) -> None:
        self._reach: dict[tuple[str, str], Reach] = {}

    def of(self, cell: CellSpec) -> Reach:
        key = (cell.name, cell.source)
        kept = self._reach.get(key)
        if kept is None or kept.cell != cell:
            kept = self._reach[key] = Reach(cell)
        return kept


def need_reach(c: Checker, reach: Reach, robot: str, X: pin.SE3, what: str, pos: ast.Pos) -> None:
    """An error at ``pos`` unless ``robot`` can put its tool at ``X`` from its start joints,
    saying how far it falls short."""
    if reach.miss_m(robot, X) > TOLERANCE_M:
        p = X.translation
        where = f"({p[0]:.3f}, {p[1]:.3f}, {p[2]:.3f}) m"
        c.error(pos, f"{robot} cannot reach {what} at {where}: {reach.shortfall(robot, X)}")
