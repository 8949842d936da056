"""Syntax tree → checked `Program`: names, units, poses, behaviours, conditions.

Every problem found is reported, each located, before anything moves; the
state-graph and reachability checks are in `tasklang.graph` and `tasklang.reach`.
"""

from __future__ import annotations

import dataclasses
import difflib
from collections.abc import Iterable
from pathlib import Path

import numpy as np
import pinocchio as pin

from smart.errors import SmartError
from smart.kinematics import DOWN, rotz
from smart.sim.cell import CELLS, CellSpec, cell_named
from tasklang import ast
from tasklang import program as prog
from tasklang.errors import Diagnostic, TaskCheckError
from tasklang.units import Kind, si

EVENTS_WITH_ACTORS = {"done", "grasped", "released", "slip", "limit", "fault"}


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
        line, col, file = (pos.line, pos.column, pos.file) if pos else (1, 1, "")
        src = self.tree.line(line, file)
        self.errors.append(Diagnostic(file or self.tree.path, line, col, message, src))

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
        name = self.tree.cell or "sandia"
        if name not in CELLS:
            self.error(self.tree.cell_pos, f"unknown cell '{name}'" + did_you_mean(name, CELLS))
            name = "sandia"
        return cell_named(name)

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


class Context:
    """What a state's behaviours and conditions are checked against."""

    def __init__(
        self, cell: CellSpec, robots: list[str], objects, poses, states: list[str], resources: list[str]
    ) -> None:
        self.cell = cell
        self.robots = robots
        self.objects = objects
        self.poses = poses
        self.states = states
        self.resources = resources
        self.regions: list[str] = []  # of the parallel state being compiled


def check(tree: ast.TaskFile) -> prog.Program:
    """Resolve and check a parsed file; `TaskCheckError` lists every problem found."""
    from tasklang.graph import check_graph
    from tasklang.limits import check_limits
    from tasklang.reach import check_reach
    from tasklang.states import compile_state

    c = Checker(tree)
    cell = c.cell()
    objects = c.objects()
    poses = c.poses(objects)
    names = [s.name for s in tree.states]
    resources = []
    for name, pos in tree.resources:
        if name in resources:
            c.error(pos, f"resource '{name}' is declared twice")
        resources.append(name)
    ctx = Context(cell, [r.name for r in cell.robots], objects, poses, names, resources)
    clearance = c.positive(tree.clearance, Kind.LENGTH) if tree.clearance is not None else None
    states: dict[str, prog.State] = {}
    for decl in tree.states:
        if decl.name in states:
            c.error(decl.pos, f"state '{decl.name}' is declared twice")
            continue
        ctx.regions = [r.name for r in decl.regions]
        state = compile_state(c, ctx, decl)
        ctx.regions = []
        if decl.regions:
            state = dataclasses.replace(state, regions=check_regions(c, ctx, decl, set(names)))
        states[decl.name] = state
    initial = check_graph(c, tree, states)
    robots = tuple(r for r in ctx.robots if any(_uses(s, r) for s in _all_states(states)))
    if not tree.states:
        c.error(ast.Pos(1, 1), "the file has no states: a task needs 'initial state NAME { ... }'")
    if not c.errors:  # what a robot can reach and do, once every name resolves (poses it cannot
        # reach are skipped by the limit checks, so both passes report what they find)
        check_reach(c, tree, cell, objects, states, initial)
        for s in states.values():
            for region, decl in zip(s.regions, _region_decls(tree, s.name), strict=True):
                check_reach(c, decl, cell, objects, region.states, region.initial)
        check_limits(c, tree, cell, objects, states, initial)
    if c.errors:
        raise TaskCheckError(sorted(c.errors, key=lambda d: (d.file != tree.path, d.file, d.line, d.column)))
    try:
        used = cell.with_robots(list(robots))
    except SmartError as err:  # pragma: no cover - names were checked above
        raise TaskCheckError([Diagnostic(tree.path, 1, 1, str(err))]) from err
    return prog.Program(
        tree.name or "task",
        tree.title or "",
        tree.path,
        used,
        robots,
        objects,
        states,
        initial,
        tuple(resources),
        _input_path(tree),
        clearance,
    )


def _input_path(tree: ast.TaskFile) -> str | None:
    """The recorded operator input the file names, found and readable (else a located error)."""
    from smart.operator import OperatorInputError, RecordedInput

    if tree.input is None:
        return None
    name, pos = tree.input
    base = Path(tree.path).parent if tree.path != "<task>" else Path.cwd()
    path = base / name
    c = Checker(tree)
    if not path.is_file():
        c.error(pos, f"no operator input file '{name}' in {base}")
    else:
        try:
            RecordedInput.load(path)
        except OperatorInputError as err:
            c.error(pos, f"the operator input '{name}' has an error: {str(err).splitlines()[0]}")
    if c.errors:
        raise TaskCheckError(c.errors)
    return str(path)


def _all_states(states: dict[str, prog.State]):
    for s in states.values():
        yield s
        for region in s.regions:
            yield from region.states.values()


def _region_decls(tree: ast.TaskFile, name: str):
    decl = next(d for d in tree.states if d.name == name)
    return [_RegionTree(tree, r) for r in decl.regions]


class _RegionTree:
    """A region seen as a small task file (its states), for the graph and reach checks."""

    def __init__(self, tree: ast.TaskFile, region: ast.RegionDecl) -> None:
        self.path, self.states, self.line, self.region = tree.path, region.states, tree.line, region


def check_regions(c: Checker, ctx: Context, decl: ast.StateDecl, top: set[str]) -> tuple[prog.Region, ...]:
    """Each region: its own states, one initial, a final, and robots no other region uses."""
    from tasklang.graph import check_graph
    from tasklang.states import compile_state

    regions, owner = [], {}
    for r in decl.regions:
        names = [s.name for s in r.states]
        sub = Context(ctx.cell, ctx.robots, ctx.objects, ctx.poses, names, ctx.resources)
        states: dict[str, prog.State] = {}
        for s in r.states:
            if s.name in states or s.name in top:
                c.error(s.pos, f"state '{s.name}' is declared twice")
            elif s.regions:
                c.error(s.pos, "a region cannot hold another parallel state")
            else:
                states[s.name] = compile_state(c, sub, s)
        if not r.states:
            c.error(r.pos, f"region '{r.name}' has no states")
            continue
        initial = check_graph(c, _RegionTree(c.tree, r), states, holdings=False)
        robots = tuple(x for x in ctx.robots if any(_uses(s, x) for s in states.values()))
        for x in robots:
            if x in owner:
                c.error(
                    r.pos,
                    f"{x} is used by regions '{owner[x]}' and '{r.name}' of '{decl.name}': a robot "
                    "follows one region at a time",
                )
            owner[x] = r.name
        regions.append(prog.Region(r.name, states, initial, robots))
    for b in decl.behaviours:
        robot = getattr(b, "robot", None) or getattr(b, "actor", None)
        if robot in owner:
            c.error(b.pos, f"{robot} belongs to region '{owner[robot]}' of '{decl.name}'")
    return tuple(regions)


def _uses(state: prog.State, robot: str) -> bool:
    for b in state.behaviours:
        if isinstance(b, prog.Coordinated):
            if robot in b.robots:
                return True
        elif b.robot == robot:
            return True
    return False
