"""Checks on the state diagram: one initial state, reachability, ways out, who holds what."""

from __future__ import annotations

import dataclasses
import operator
from collections.abc import Callable
from typing import TypeVar

from tasklang import ast
from tasklang import program as prog
from tasklang.checker import Checker

Holdings = frozenset[tuple[str, str, str]]  # (robot, object, grip)
T = TypeVar("T")


def check_graph(c: Checker, tree: ast.TaskFile, states: dict[str, prog.State], holdings: bool = True) -> str:
    """Report diagram errors; with ``holdings``, check who holds what and fill each coordinated
    group's grips (a region's are checked from its parallel state).  Returns the initial state."""
    decls = {d.name: d for d in tree.states}
    initial = [d for d in tree.states if d.initial]
    if tree.states and not initial:
        first = tree.states[0]
        c.error(first.pos, f"no initial state: mark where the task starts, e.g. 'initial state {first.name}'")
    for extra in initial[1:]:
        c.error(extra.pos, f"a second initial state '{extra.name}' (the first is '{initial[0].name}')")
    if tree.states and not any(d.final for d in tree.states):
        c.error(tree.states[-1].pos, "no final state: end the task with 'final state NAME { all hold }'")
    start = initial[0].name if initial else (tree.states[0].name if tree.states else "")
    for name, s in states.items():
        if s.final is None and not s.transitions:
            c.error(
                decls[name].pos,
                f"state '{name}' has no way out: add 'when ... -> STATE' or 'after T s -> STATE'",
            )
    seen = _reachable(start, states)
    for name in states:
        if name not in seen:
            c.error(decls[name].pos, f"state '{name}' cannot be reached from the initial state '{start}'")
    if holdings and start in states:
        _holdings(c, decls, states, start)
    return start


def _reachable(start: str, states: dict[str, prog.State]) -> set[str]:
    seen, todo = set(), [start]
    while todo:
        s = todo.pop()
        if s in seen or s not in states:
            continue
        seen.add(s)
        todo.extend(t.target for t in states[s].transitions)
    return seen


def _exit(state: prog.State, entry: Holdings) -> Holdings:
    """What is surely held on leaving ``state``; a parallel state's regions are taken as
    finished (a timeout out of it should not go on to use what a region gripped)."""
    held = set(entry)
    for b in state.behaviours:
        if isinstance(b, prog.Release):
            held = {h for h in held if h[0] != b.robot}
        elif isinstance(b, prog.Grip):
            held.add((b.robot, b.obj, b.grip))
    for region in state.regions:
        inside = holdings_on_entry(region.states, region.initial, region_holdings(frozenset(held), region))
        finals = [_exit(s, inside[n]) for n, s in region.states.items() if s.final and n in inside]
        held = {h for h in held if h[0] not in region.robots} | set(
            frozenset.intersection(*finals) if finals else ()
        )
    return frozenset(held)


def region_holdings(held: Holdings, region: prog.Region) -> Holdings:
    """What the robots of ``region`` hold, of ``held``."""
    return frozenset(h for h in held if h[0] in region.robots)


def flow_forward(
    states: dict[str, prog.State],
    start: str,
    at_start: T,
    exit_of: Callable[[prog.State, T], T],
    meet: Callable[[T, T], T],
) -> dict[str, T]:
    """A forward dataflow over the state diagram: what holds on entering each state, from
    ``at_start`` at ``start``, each state's ``exit_of`` its entry, ``meet`` over every way in."""
    entry: dict[str, T] = {start: at_start}
    todo = [start]
    while todo:  # a worklist: only states whose entry changed are looked at again
        name = todo.pop()
        out = exit_of(states[name], entry[name])
        for t in states[name].transitions:
            if t.target not in states:
                continue
            new = out if t.target not in entry else meet(entry[t.target], out)
            if entry.get(t.target) != new:
                entry[t.target] = new
                todo.append(t.target)
    return entry


def holdings_on_entry(states: dict[str, prog.State], start: str, at_start: Holdings) -> dict[str, Holdings]:
    """What each robot surely holds on entering each state (the meet over every way in)."""
    return flow_forward(states, start, at_start, _exit, operator.and_)


def _holdings(
    c: Checker, decls, states: dict[str, prog.State], start: str, at_start: Holdings = frozenset()
) -> None:
    """Check each state's grips, releases and groups against what is held on entering it, and
    fill each group's grips; the same, inside each parallel state, for its regions."""
    entry = holdings_on_entry(states, start, at_start)
    for name, state in states.items():
        held = entry.get(name)
        if held is None:
            continue
        filled = tuple(_checked(c, decls[name], name, b, held) for b in state.behaviours)
        regions = []
        for region, rdecl in zip(state.regions, decls[name].regions, strict=True):
            inner = dict(region.states)
            _holdings(
                c, {d.name: d for d in rdecl.states}, inner, region.initial, region_holdings(held, region)
            )
            regions.append(dataclasses.replace(region, states=inner))
        states[name] = dataclasses.replace(state, behaviours=filled, regions=tuple(regions))


def _checked(c: Checker, decl: ast.StateDecl, name: str, b: prog.Behaviour, held: Holdings) -> prog.Behaviour:
    if isinstance(b, prog.Grip) and any(h[0] == b.robot for h in held):
        obj = next(h[1] for h in held if h[0] == b.robot)
        c.error(behaviour_pos(decl, b), f"{b.robot} already holds '{obj}' here: release it first")
    if isinstance(b, prog.Release) and not any(h[0] == b.robot for h in held):
        c.error(behaviour_pos(decl, b), f"{b.robot} holds nothing to release in state '{name}'")
    if not isinstance(b, prog.Coordinated):
        return b
    grips = []
    for r in b.robots:
        mine = [h for h in held if h[0] == r and h[1] == b.obj]
        if not mine:
            c.error(
                behaviour_pos(decl, b),
                f"{r} does not hold '{b.obj}' on entering state '{name}': "
                "grip it in every state that leads here",
            )
        grips.append(mine[0][2] if mine else "")
    return dataclasses.replace(b, grips=tuple(grips))


def behaviour_pos(decl: ast.StateDecl, b: prog.Behaviour) -> ast.Pos:
    """The source position of the behaviour ``b`` compiled from ``decl``."""
    robot = getattr(b, "robot", None) or (b.robots[0] if isinstance(b, prog.Coordinated) else None)
    for a in decl.behaviours:
        actor = getattr(a, "robot", None) or getattr(a, "actor", None)
        if isinstance(a, ast.Coordinate) and isinstance(b, prog.Coordinated) and a.obj == b.obj:
            return a.pos
        if actor == robot and not isinstance(a, ast.Coordinate):
            return a.pos
    return decl.pos
