"""Can each robot reach where the task sends it?  Inverse kinematics on the real models."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from smart.cells import CellSpec
from smart.kinematics import RobotModel, solve_ik
from smart.robots import RobotDescription
from tasklang import ast
from tasklang import program as prog
from tasklang.context import Checker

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

    def _solve(self, robot: str, X_W_tool: pin.SE3, seed: np.ndarray) -> tuple[np.ndarray, float]:
        key = (robot, *np.round(X_W_tool.homogeneous[:3].ravel(), 6), *np.round(seed, 6))
        if key not in self._solved:
            X_B = self.cell.robot(robot).X_W_B.inverse() * X_W_tool
            self._solved[key] = solve_ik(self.model(robot), X_B, seed, iterations=300)
        return self._solved[key]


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


def check_reach(c: Checker, reach: Reach, tree: ast.TaskFile, objects, states) -> None:
    """Every pose a state's behaviours send a robot to, reachable from its start joints."""
    carried = {
        b.obj for s in states.values() for b in s.behaviours if isinstance(b, prog.Coordinated) and b.X_W
    }
    decls = {d.name: d for d in tree.states}

    def need(robot: str, X: pin.SE3, what: str, pos: ast.Pos) -> None:
        miss = reach.miss_m(robot, X)
        if miss > TOLERANCE_M:
            p = X.translation
            c.error(
                pos,
                f"{robot} cannot reach {what} at ({p[0]:.3f}, {p[1]:.3f}, {p[2]:.3f}) m: "
                f"{miss * 1e3:.1f} mm short (joint limits or reach)",
            )

    for name, state in states.items():
        for b, pos in zip(state.behaviours, _positions(decls[name], state), strict=True):
            if isinstance(b, prog.Move):
                X = tool_pose_W(b.target, objects, carried)
                if X is not None:
                    need(b.robot, X, f"'{b.target.label}'", pos)
            elif isinstance(b, prog.Grip) and b.obj not in carried:
                o = objects[b.obj]
                need(b.robot, o.X_W * o.grips[b.grip], f"{b.obj}.{b.grip}", pos)
            elif isinstance(b, prog.Coordinated) and b.X_W is not None:
                o = objects[b.obj]
                for r, g in zip(b.robots, b.grips, strict=True):
                    if g:
                        need(r, b.X_W * o.grips[g], f"its grip {b.obj}.{g} with {b.obj} at {b.label}", pos)


def tool_pose_W(t: prog.ToolTarget, objects, carried=frozenset()) -> pin.SE3 | None:
    """Where a tool target puts the tool before the run (None for a grasp point of a part in
    ``carried``: where it will be is known only at run time)."""
    if t.X_W is not None:
        return t.X_W
    if t.obj in carried:
        return None
    o = objects[t.obj]
    X = o.X_W * o.grips[t.grip]
    return pin.SE3(X.rotation, X.translation + [0.0, 0.0, t.above_m])


def _positions(decl: ast.StateDecl, state: prog.State) -> list[ast.Pos]:
    from tasklang.graph import behaviour_pos

    return [behaviour_pos(decl, b) for b in state.behaviours]
