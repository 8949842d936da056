"""What every checking pass reports to and reads values with: the diagnostics collected so far
and how a quantity, a vector or a pose is read (`Checker`)."""

from __future__ import annotations

import difflib
from collections.abc import Iterable
from pathlib import Path

import numpy as np
import pinocchio as pin

from smart.cells import CELLS, CellSpec, cell_file, cell_named
from smart.errors import CellFileError
from smart.geometry.frames import DOWN, rotz
from smart.units import Kind, si
from tasklang import ast
from tasklang import program as prog
from tasklang.context import Context
from tasklang.errors import Diagnostic


def did_you_mean(name: str, choices: Iterable[str]) -> str:
    choices = sorted(set(choices))
    close = difflib.get_close_matches(name, choices, n=1, cutoff=0.6)
    if close:
        return f"; did you mean '{close[0]}'?"
    return f"; valid choices: {', '.join(choices)}" if choices else ""


class Checker:
    """Collects diagnostics while resolving; `check()` raises them all at once."""

    def __init__(self, tree: ast.TaskFile) -> None:
        self.tree = tree
        self.errors: list[Diagnostic] = []

    # -- reporting ---------------------------------------------------------------
    def error(self, pos: ast.Pos | None, message: str) -> None:
        pos = pos or ast.Pos(1, 1)
        src = self.tree.line(pos.line, pos.file)
        self.errors.append(
            Diagnostic(
                pos.file or self.tree.path, pos.line, pos.column, message, src, pos.end_line, pos.end_column
            )
        )

    def quantity(self, q: ast.Quantity | None, kind: Kind, default: str | None = None) -> float:
        if q is None:
            return 0.0
        value = si(q.value, q.unit, kind, default)
        if isinstance(value, str):
            self.error(q.pos, value)
            return 0.0
        if not np.isfinite(value) or abs(value) > 1e6:
            self.error(q.pos, f"{q.value:g} is out of range for {kind.value}")
            return 0.0
        return float(value)

    def vector(self, v: ast.Vector) -> np.ndarray:
        out = []
        for c in (v.x, v.y, v.z):
            if c.unit is not None and v.unit is not None:
                self.error(c.pos, "give the unit once, after the ')', or on each number, not both")
            out.append(self.quantity(c, Kind.LENGTH, default=v.unit or "m"))
        return np.array(out)

    def positive(self, q: ast.Quantity, kind: Kind) -> float:
        value = self.quantity(q, kind)
        if value <= 0 and not any(e.line == q.pos.line and e.column == q.pos.column for e in self.errors):
            self.error(q.pos, f"{kind.value} must be greater than zero")
        return value

    # -- declarations ------------------------------------------------------------
    def cell(self) -> CellSpec:
        """The cell the file names (default: sandia); a cell file that is wrong gives its own
        located errors and a cell with no robots."""
        name = self.tree.cell or "sandia"
        if self.tree.cell_file:
            return self._cell_file(name)
        if name not in CELLS:
            self.error(self.tree.cell_pos, f"unknown cell '{name}'" + did_you_mean(name, CELLS))
            name = "sandia"
        return cell_named(name)

    def _cell_file(self, name: str) -> CellSpec:
        pos = self.tree.cell_pos
        path = Path(pos.file if pos and pos.file else self.tree.path).parent / name
        if not path.is_file():
            self.error(pos, f"no cell file '{name}' (looked in {path.parent.resolve()})")
            return CellSpec(path.stem, ())
        try:
            return cell_file(path)
        except CellFileError as err:
            self.errors.append(Diagnostic(err.path, err.line, err.column, err.message, err.source_line()))
            return CellSpec(path.stem, ())

    def objects(self) -> dict[str, prog.ObjectSpec]:
        out: dict[str, prog.ObjectSpec] = {}
        for o in self.tree.objects:
            if o.name in out:
                self.error(o.pos, f"object '{o.name}' is declared twice")
                continue
            missing = [w for w, v in (("box", o.size), ("mass", o.mass), ("at", o.at)) if v is None]
            if missing:
                self.error(o.pos, f"object '{o.name}' needs {', '.join(missing)}")
                continue
            unit = o.size[-1].unit  # "box 1.2 x 0.1 x 0.1 m": the last unit is for all three
            size = tuple(
                self.positive(ast.Quantity(q.value, q.unit or unit, q.pos), Kind.LENGTH) for q in o.size
            )
            mass = self.positive(o.mass, Kind.MASS)
            yaw = self.quantity(o.yaw, Kind.ANGLE) if o.yaw else 0.0
            X_W = pin.SE3(rotz(yaw), self.vector(o.at))
            grips: dict[str, pin.SE3] = {}
            for g in o.grips:
                if g.name in grips:
                    self.error(g.pos, f"object '{o.name}' has two grips named '{g.name}'")
                R = np.eye(3) if g.facing == "up" else DOWN
                if g.yaw is not None:
                    R = R @ rotz(self.quantity(g.yaw, Kind.ANGLE))
                grips[g.name] = pin.SE3(R, self.vector(g.at))
            if not grips:
                self.error(o.pos, f"object '{o.name}' has no grip points: add 'grip NAME at (x, y, z)'")
            out[o.name] = prog.ObjectSpec(o.name, size, mass, X_W, grips)
        return out

    def poses(self, objects: dict[str, prog.ObjectSpec]) -> dict[str, ast.Pose]:
        out: dict[str, ast.Pose] = {}
        for p in self.tree.poses:
            if p.name in out or p.name in objects:
                self.error(p.pos, f"the name '{p.name}' is already used")
                continue
            out[p.name] = p.pose
        return out

    # -- poses -----------------------------------------------------------------
    def tool_target(self, pose: ast.Pose, ctx: Context, depth: int = 0) -> prog.ToolTarget | None:
        if isinstance(pose, ast.WorldPose):
            yaw = self.quantity(pose.yaw, Kind.ANGLE) if pose.yaw else 0.0
            R = rotz(yaw) @ (np.eye(3) if pose.facing == "up" else DOWN)
            p = self.vector(pose.at)
            return prog.ToolTarget(f"({p[0]:g}, {p[1]:g}, {p[2]:g})", X_W=pin.SE3(R, p))
        above = self.quantity(pose.above, Kind.LENGTH) if pose.above else 0.0
        if pose.part is not None:
            obj = ctx.objects.get(pose.name)
            if obj is None:
                self.error(pose.pos, f"unknown object '{pose.name}'" + did_you_mean(pose.name, ctx.objects))
                return None
            if pose.part not in obj.grips:
                self.error(
                    pose.pos,
                    f"object '{obj.name}' has no grip '{pose.part}'" + did_you_mean(pose.part, obj.grips),
                )
                return None
            return prog.ToolTarget(f"{obj.name}.{pose.part}", obj=obj.name, grip=pose.part, above_m=above)
        named = ctx.poses.get(pose.name)
        if named is None or depth > 8:
            choices = list(ctx.poses) + [f"{o}.<grip>" for o in ctx.objects]
            self.error(pose.pos, f"unknown pose '{pose.name}'" + did_you_mean(pose.name, choices))
            return None
        base = self.tool_target(named, ctx, depth + 1)
        if base is None:
            return None
        if base.X_W is not None:
            X = pin.SE3(base.X_W.rotation, base.X_W.translation + [0.0, 0.0, above])
            return prog.ToolTarget(pose.name, X_W=X)
        return prog.ToolTarget(pose.name, obj=base.obj, grip=base.grip, above_m=base.above_m + above)

    def object_pose(self, pose: ast.Pose, ctx: Context) -> pin.SE3 | None:
        """Where a carried object's frame goes: a position and a yaw (no facing)."""
        if isinstance(pose, ast.RelativePose) and pose.part is None and pose.name in ctx.poses:
            named = ctx.poses[pose.name]
            if isinstance(named, ast.WorldPose):
                above = self.quantity(pose.above, Kind.LENGTH) if pose.above else 0.0
                return self._object_world(named, above)
        if isinstance(pose, ast.WorldPose):
            return self._object_world(pose, 0.0)
        if pose.part is None and pose.name not in ctx.poses:
            self.error(pose.pos, f"unknown pose '{pose.name}'" + did_you_mean(pose.name, ctx.poses))
            return None
        self.error(
            pose.pos, "an object is carried to a world pose: '(x, y, z) [yaw A deg]' or a pose naming one"
        )
        return None

    def _object_world(self, pose: ast.WorldPose, above: float) -> pin.SE3:
        if pose.facing is not None:
            self.error(pose.pos, "'facing' is for tools; a carried object's pose takes a position and a yaw")
        yaw = self.quantity(pose.yaw, Kind.ANGLE) if pose.yaw else 0.0
        return pin.SE3(rotz(yaw), self.vector(pose.at) + [0.0, 0.0, above])
