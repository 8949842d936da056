"""Does the task ask a robot for more than it has?  Joint speeds, payloads, and the runway.

Each check is a lower bound of what the run needs, so a task it rejects cannot
run as written: a minimum-jerk move's joints peak at PEAK times their mean
speed; a part's weight is shared as the payload feedforward shares it; gantries
on one runway keep their clearance at every pose the task sends them to.
Where a robot may come from several poses (several ways into a state), every
one is tried, up to MAX_STARTS; a pose known only at run time is skipped.
"""

from __future__ import annotations

from math import degrees

import numpy as np
import pinocchio as pin

from smart.cells import CellSpec
from smart.geometry.grasp_matrix import payload_shares
from smart.gravity import G_MPS2
from tasklang import ast
from tasklang import program as prog
from tasklang.checker import Checker
from tasklang.graph import behaviour_pos, holdings_on_entry, region_holdings
from tasklang.places import Poses, declared, places_on_entry, target_W
from tasklang.reach import Reach, need_reach

PEAK = 1.875  # peak / mean speed of a minimum-jerk profile
G = G_MPS2


def check_limits(c: Checker, reach: Reach, tree: ast.TaskFile, objects, states, initial: str) -> None:
    """Reach, speeds, payloads and runways of every state, the states of parallel regions
    included, from where the robots and parts may be on entering each."""
    limits = _Limits(c, reach.cell, objects, reach)
    start = {r.name: (limits.start_tool(r.name),) for r in reach.cell.robots}
    start.update(declared(objects))
    _check_states(limits, {d.name: d for d in tree.states}, states, initial, start, frozenset())


def _check_states(limits: _Limits, decls, states, initial: str, start: Poses, held_at_start) -> None:
    """The states of one diagram (the top level's, or a region's) from where the robots and
    objects may be, and what they hold, on entering its initial state."""
    objects = limits.objects
    held = holdings_on_entry(states, initial, held_at_start)
    where = places_on_entry(states, initial, start, objects, held)
    for name, state in states.items():
        if name not in where:
            continue
        entry = where[name]
        for b in state.behaviours:
            pos = behaviour_pos(decls[name], b)
            limits.reaches(b, entry, pos)
            if isinstance(b, prog.Move):
                limits.speed(b.robot, entry.get(b.robot, ()), target_W(b.target, objects, entry), b, pos)
            if isinstance(b, prog.Move | prog.Teleop):
                limits.alone(b.robot, held.get(name, frozenset()), pos)
            if isinstance(b, prog.Coordinated):
                limits.shares(b, pos)
                limits.carry(b, entry.get(b.obj, ()), pos)
        limits.runways(state, entry, decls[name], objects)
        for region, rdecl in zip(state.regions, decls[name].regions, strict=True):
            inside = {k: v for k, v in entry.items() if k in region.robots or k in objects}
            at_start = region_holdings(held.get(name, frozenset()), region)
            _check_states(
                limits, {d.name: d for d in rdecl.states}, region.states, region.initial, inside, at_start
            )


class _Limits:
    def __init__(self, c: Checker, cell: CellSpec, objects, reach: Reach) -> None:
        self.c, self.cell, self.objects, self.reach = c, cell, objects, reach

    def start_tool(self, robot: str) -> pin.SE3:
        r = self.reach
        return self.cell.robot(robot).X_W_B * r.model(robot).fk(r.start_joints(robot))

    # -- reach ---------------------------------------------------------------------
    def reaches(self, b: prog.Behaviour, entry: Poses, pos: ast.Pos) -> None:
        """Where the behaviour sends a robot's tool, reachable from its start joints."""
        c, reach = self.c, self.reach
        if isinstance(b, prog.Move):
            X = target_W(b.target, self.objects, entry)
            if X is not None:
                need_reach(c, reach, b.robot, X, f"'{b.target.label}'", pos)
        elif isinstance(b, prog.Grip) and len(entry.get(b.obj, ())) == 1:
            X = entry[b.obj][0] * self.objects[b.obj].grips[b.grip]
            need_reach(c, reach, b.robot, X, f"{b.obj}.{b.grip}", pos)
        elif isinstance(b, prog.Coordinated) and b.X_W is not None:
            o = self.objects[b.obj]
            for r, g in zip(b.robots, b.grips, strict=True):
                if g:
                    what = f"its grip {b.obj}.{g} with {b.obj} at {b.label}"
                    need_reach(c, reach, r, b.X_W * o.grips[g], what, pos)

    # -- speeds -------------------------------------------------------------------
    def speed(self, robot: str, starts, X_to: pin.SE3 | None, b: prog.Move, pos: ast.Pos) -> None:
        if X_to is not None:
            self._joint_speeds(robot, starts, X_to, b.duration_s, f"move to '{b.target.label}'", pos)

    def carry(self, b: prog.Coordinated, starts, pos: ast.Pos) -> None:
        if b.X_W is None or b.teleop:
            return
        o = self.objects[b.obj]
        for r, g in zip(b.robots, b.grips, strict=True):
            if g:
                tool_starts = tuple(X * o.grips[g] for X in starts)
                what = f"carry {b.obj} to {b.label} (its grip {b.obj}.{g})"
                self._joint_speeds(r, tool_starts, b.X_W * o.grips[g], b.duration_s, what, pos)

    def _joint_speeds(self, robot: str, starts, X_to: pin.SE3, T: float, what: str, pos: ast.Pos) -> None:
        model = self.reach.model(robot)
        worst: tuple[float, int] | None = None
        for X_from in starts:
            q_from = self.reach.joints(robot, X_from, self.reach.start_joints(robot))
            q_to = self.reach.joints(robot, X_to, q_from) if q_from is not None else None
            if q_to is None:
                continue
            need = PEAK * np.abs(q_to - q_from) / T
            ratio = need / model.qd_max
            j = int(np.argmax(ratio))
            if ratio[j] > 1.0 + 1e-9 and (worst is None or need[j] > worst[0]):
                worst = (float(need[j]), j)
        if worst is None:
            return
        need, j = worst
        name, limit, rail = model.joint_names[j], float(model.qd_max[j]), bool(model.prismatic[j])
        self.c.error(
            pos,
            f"{robot} cannot {what} in {T:g} s: joint {name} would need {_speed(rail, need)} "
            f"at its peak, beyond its limit of {_speed(rail, limit)}; "
            f"give it at least {T * need / limit:.2f} s",
        )

    # -- payloads -------------------------------------------------------------------
    def alone(self, robot: str, held, pos: ast.Pos) -> None:
        mine = [h for h in held if h[0] == robot]
        if not mine:
            return
        obj = mine[0][1]
        if any(h[1] == obj and h[0] != robot for h in held):
            return  # others hold it too: see the group's shares
        mass, payload = self.objects[obj].mass_kg, self.reach.robot(robot).payload_kg
        if mass > payload:
            self.c.error(
                pos, f"{robot} cannot carry '{obj}' ({mass:g} kg) alone: its payload is {payload:g} kg"
            )

    def shares(self, b: prog.Coordinated, pos: ast.Pos) -> None:
        o = self.objects[b.obj]
        if not all(b.grips):
            return
        points = np.array([(o.X_W * o.grips[g]).translation for g in b.grips])
        shares = payload_shares(points, o.X_W.translation, o.mass_kg)
        for r, share in zip(b.robots, shares, strict=True):
            kg, payload = float(share[2]) / G, self.reach.robot(r).payload_kg
            if kg > payload + 1e-6:
                self.c.error(
                    pos,
                    f"{r}'s share of '{b.obj}' is {kg:.1f} kg of its {o.mass_kg:g} kg, "
                    f"beyond its payload of {payload:g} kg",
                )

    # -- the runway -------------------------------------------------------------------
    def runways(self, state: prog.State, entry: Poses, decl: ast.StateDecl, objects) -> None:
        moves = {b.robot: b for b in state.behaviours if isinstance(b, prog.Move)}
        for w in self.cell.runways:
            if w.a not in moves and w.b not in moves:
                continue  # where they were on entry was checked where they went there
            places: dict[str, list[tuple[float | None, pin.SE3]]] = {}
            for r in (w.a, w.b):
                b = moves.get(r)
                X_to = target_W(b.target, objects, entry) if b is not None else None
                poses = (X_to,) if X_to is not None else entry.get(r, ())
                places[r] = [(self._rail(r, w.axis, X), X) for X in poses]
            for x_a, _ in places[w.a]:
                for x_b, _ in places[w.b]:
                    if x_a is None or x_b is None or x_b - x_a >= w.clearance_m - 1e-6:
                        continue
                    mover = w.a if w.a in moves else w.b
                    where = moves.get(mover)
                    pos = behaviour_pos(decl, where) if where is not None else decl.pos
                    self.c.error(
                        pos,
                        f"{w.a} at {x_a:.2f} m and {w.b} at {x_b:.2f} m along their runway are "
                        f"{x_b - x_a:.2f} m apart: gantries on one runway stay {w.clearance_m:g} m "
                        f"apart, {w.a} below {w.b}",
                    )
                    return

    def _rail(self, robot: str, axis: int, X_W: pin.SE3) -> float | None:
        q = self.reach.joints(robot, X_W, self.reach.start_joints(robot))
        if q is None:
            return None
        X_B = self.cell.robot(robot).X_W_B
        return float(X_B.rotation[:, axis] @ X_B.translation + q[axis])


def _speed(rail: bool, v: float) -> str:
    return f"{v:.2f} m/s" if rail else f"{degrees(v):.0f}°/s"
