"""Can each robot reach where the task sends it?  Inverse kinematics on the real models."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from smart.kinematics import RobotModel, solve_ik
from smart.robots import CATALOG
from smart.sim.cell import CellSpec
from tasklang import ast
from tasklang import program as prog
from tasklang.checker import Checker

TOLERANCE_M = 1e-4


class Reach:
    """IK from each robot's start joints, cached by robot and pose."""

    def __init__(self, cell: CellSpec) -> None:
        self.cell = cell
        self._models: dict[str, RobotModel] = {}
        self._cache: dict[tuple, float] = {}
        self._joints: dict[tuple, np.ndarray | None] = {}

    def model(self, robot: str) -> RobotModel:
        if robot not in self._models:
            self._models[robot] = RobotModel.from_spec(CATALOG[self.cell.robot(robot).model]())
        return self._models[robot]

    def joints(self, robot: str, X_W_tool: pin.SE3, seed: np.ndarray) -> np.ndarray | None:
        """Joints that put the tool at ``X_W_tool``, found from ``seed`` (None if out of reach)."""
        key = (robot, *np.round(X_W_tool.homogeneous[:3].ravel(), 6), *np.round(seed, 6))
        if key not in self._joints:
            X_B = self.cell.robot(robot).X_W_B.inverse() * X_W_tool
            q, residual = solve_ik(self.model(robot), X_B, seed, iterations=300)
            self._joints[key] = q if residual <= TOLERANCE_M else None
        return self._joints[key]

    def miss_m(self, robot: str, X_W_tool: pin.SE3) -> float:
        """How far (m, position and rotation combined) the tool stays from ``X_W_tool``."""
        place = self.cell.robot(robot)
        key = (robot, *np.round(X_W_tool.homogeneous[:3].ravel(), 6))
        if key not in self._cache:
            m = self.model(robot)
            q0 = np.array(place.q0) if place.q0 is not None else CATALOG[place.model]().home_q()
            _, residual = solve_ik(m, place.X_W_B.inverse() * X_W_tool, q0, iterations=300)
            self._cache[key] = residual
        return self._cache[key]


def check_reach(c: Checker, tree: ast.TaskFile, cell: CellSpec, objects, states, initial: str) -> None:
    reach = Reach(cell)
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
                X = _tool_pose(b.target, objects, carried)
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


def _tool_pose(t: prog.ToolTarget, objects, carried) -> pin.SE3 | None:
    if t.X_W is not None:
        return t.X_W
    if t.obj in carried:
        return None  # where it will be is known only at run time
    o = objects[t.obj]
    X = o.X_W * o.grips[t.grip]
    return pin.SE3(X.rotation, X.translation + [0.0, 0.0, t.above_m])


def _positions(decl: ast.StateDecl, state: prog.State) -> list[ast.Pos]:
    from tasklang.graph import _pos

    return [_pos(decl, b) for b in state.behaviours]
