"""Syntax tree → checked `Program`: names, units, poses, behaviours, conditions.

Every problem found is reported, each located, before anything moves.  The passes are
`tasklang.states` (each state), `tasklang.graph` (the state graph), `tasklang.reach` (inverse
kinematics) and `tasklang.limits` (speeds, payloads, runways); they report to a
`tasklang.checker.Checker` and read names from a `tasklang.context.Context`.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

from smart.errors import SmartError
from smart.units import Kind
from tasklang import ast
from tasklang import program as prog
from tasklang.checker import Checker
from tasklang.context import Context
from tasklang.errors import Diagnostic, TaskCheckError
from tasklang.graph import check_graph
from tasklang.limits import check_limits
from tasklang.reach import ReachCache
from tasklang.states import compile_state


def check(tree: ast.TaskFile, *, reaches: ReachCache | None = None) -> prog.Program:
    """Resolve and check a parsed file; `TaskCheckError` lists every problem found.  ``reaches``
    keeps what inverse kinematics found from one check to the next (an editor's)."""
    c = Checker(tree)
    cell = c.cell()
    if not cell.robots:  # the cell file's own errors: the task's names cannot be checked
        raise TaskCheckError(c.errors)
    reach = (reaches or ReachCache()).of(cell)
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
        state = compile_state(c, ctx, decl)
        if decl.regions:
            state = dataclasses.replace(state, regions=check_regions(c, ctx, decl, set(names)))
        states[decl.name] = state
    initial = check_graph(c, tree, states)
    robots = tuple(r for r in ctx.robots if any(_uses(s, r) for s in _all_states(states)))
    if not tree.states:
        c.error(ast.Pos(1, 1), "the file has no states: a task needs 'initial state NAME { ... }'")
    if not c.errors:  # what a robot can reach and do, once every name resolves
        check_limits(c, reach, tree, objects, states, initial)
    if c.errors:
        raise TaskCheckError(sorted(c.errors, key=lambda d: (d.file != tree.path, d.file, d.line, d.column)))
    try:
        used = cell.with_robots(list(robots))
    except SmartError as err:  # pragma: no cover - names were checked above
        raise TaskCheckError([Diagnostic(tree.path, 1, 1, str(err))]) from err
    return prog.Program(
        name=tree.name or "task",
        title=tree.title or "",
        path=tree.path,
        cell=used,
        robots=robots,
        objects=objects,
        states=states,
        initial=initial,
        resources=tuple(resources),
        input_path=_input_path(tree),
        clearance_m=clearance,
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


class _RegionTree:
    """A region seen as a small task file (its states), for the graph and reach checks."""

    def __init__(self, tree: ast.TaskFile, region: ast.RegionDecl) -> None:
        self.path, self.states, self.line, self.region = tree.path, region.states, tree.line, region


def check_regions(c: Checker, ctx: Context, decl: ast.StateDecl, top: set[str]) -> tuple[prog.Region, ...]:
    """Each region: its own states, one initial, a final, and robots no other region uses."""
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
