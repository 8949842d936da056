"""The task sequence controller: a checked program on `transitions` state machines, stepped
once per tick, rebuilding the SMART network on every state entry.

The top level is one machine; a parallel state runs one more per region, side by
side, each on its own robots.  Shared resources are taken on entering a state
that uses them and given back on leaving it: a state whose resource is taken
is not entered until it is free (its robots hold meanwhile).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from smart.events import Event, EventKind
from smart.modules import OperatedHead, Path, Teleop
from smart.modules.path import PAUSE_RAMP_S
from smart.network import Network
from smart.operator import OperatorSample
from smart.workcell import Cell
from tasklang import program as prog
from tasks.behaviours import Heads, heads_for, working_together
from tasks.scope import SAFE_HOLD, Scope
from tasks.situation import evidence, holds

if TYPE_CHECKING:
    from smart.remote import RemoteOperator

__all__ = ["SAFE_HOLD", "TaskController", "Visit"]

_WAIT = prog.State("waiting", (), (), None)  # a region waiting for a resource: its robots hold
ZERO_AXES = np.zeros(6)


@dataclass(frozen=True)
class Visit:
    """One stay in a state: when it began and ended (simulated s) and what ended it."""

    state: str
    entered_s: float
    left_s: float | None = None
    reason: str = ""


class TaskController:
    """Each tick: `observe` the events, then `step` fires, in every running scope, the first
    transition of its current state that holds."""

    def __init__(
        self, program: prog.Program, cell: Cell, network: Network, operator: RemoteOperator | None = None
    ) -> None:
        self.program = program
        self.cell = cell
        self.network = network
        self.operator = operator  # a station elsewhere operates the TELEOP heads (None: here)
        self.tails = cell.robot_side(program.robots, program.clearance_m)
        self.visits: list[Visit] = []
        self.log: list[str] = []
        self._entries = 0
        self._operator: list[str] = []
        self.taken: dict[str, str] = {}  # resource → scope key
        failure = next((n for n, s in program.states.items() if s.final == "failure"), None)
        self.failure = failure
        self.top = Scope("", program.states, program.initial, program.robots, failure)
        self.regions: list[Scope] = []
        self._open: dict[str, int] = {}  # scope key → index of its open visit
        self.halted = False  # the network failed and every robot was stopped
        self.paused = False  # the operator paused: motions stopped, clocks frozen
        self._abort_at: float | None = None  # when an abort's easing to a stop is over
        self._enter_top(first=True)

    # -- state names ----------------------------------------------------------------
    @property
    def scopes(self) -> tuple[Scope, ...]:
        """The sequences running now: the top level, then the regions of its state."""
        return (self.top, *self.regions)

    @property
    def state(self) -> str:
        return self.top.state

    @property
    def finished(self) -> bool:
        s = self.program.states.get(self.top.state)
        return s is None or s.final is not None

    @property
    def outcome(self) -> str:
        s = self.program.states.get(self.top.state)
        return "failure" if s is None else (s.final or "running")

    # -- entering states ----------------------------------------------------------------
    def _visit(self, scope: Scope, name: str) -> None:
        t = self.cell.t_s
        if scope.key in self._open:
            i = self._open.pop(scope.key)
            v = self.visits[i]
            self.visits[i] = Visit(v.state, v.entered_s, t, scope.reason)
        self._open[scope.key] = len(self.visits)
        self.visits.append(Visit(name, t))
        self.log.append(f"[{t:8.3f} s] enter {name}")
        state = scope.states.get(name)
        for tr in state.transitions if state is not None else ():
            if tr.prompt is not None:
                self.log.append(
                    f"[{t:8.3f} s] {name}: waiting for the operator to confirm: {tr.prompt} "
                    "(event 'confirm': key c in the GUI, --event confirm@T, or the input file)"
                )

    def _heads(self, scope: Scope, state: prog.State) -> Heads:
        self._entries += 1
        heads = heads_for(state, self.program, self.cell, self.tails, self._entries, scope.robots)
        if self.operator is not None:
            self._operated_from_station(heads)
        return heads

    def _operated_from_station(self, heads: Heads) -> None:
        """Each TELEOP head cut where it meets its chain, its module run at the station."""
        assert self.operator is not None
        t = self.cell.t_s
        for subject, teleop in list(heads.teleops.items()):
            assert isinstance(teleop, Teleop)
            end = self.operator.head(teleop, t, subject, self.cell.dt_s)
            if end is None:
                self.log.append(f"[{t:8.3f} s] {subject}: no operator station connected: held where it is")
                continue
            heads.modules[heads.modules.index(teleop)] = end
            heads.teleops[subject] = end
            self.log.append(f"[{t:8.3f} s] {subject}: operated from station {self.operator.station}")

    def _enter_top(self, first: bool = False) -> None:
        """The top level entered a state: new heads everywhere, regions started afresh."""
        old = [m.name for s in self.scopes for m in s.heads.modules]
        self._leave_regions()
        state = self.top.current
        self._start_scopes(state)
        heads = [(self.top, self._heads(self.top, state))]
        heads += [(region, self._region_heads(region)) for region in self.regions]
        self._swap_heads(old, heads, first)
        self._work_together()
        self._open_grippers(self.top)
        for region in self.regions:
            if region.pending is None:  # one waiting opens its grippers when it enters
                self._open_grippers(region)

    def _leave_regions(self) -> None:
        """The regions of the state left give back what they took and their visits end; so does
        the top level's state."""
        for region in self.regions:
            self._release_all(region)
            if region.key in self._open:
                region.reason = f"left with {self.top.state}"
                self._close(region)
        self._release_all(self.top)

    def _start_scopes(self, state: prog.State) -> None:
        """The top level's robots are those no region of ``state`` has; each region a scope of
        its own at its initial state; the top level's visit and situation start."""
        region_robots = {r for reg in state.regions for r in reg.robots}
        self.top.robots = tuple(r for r in self.program.robots if r not in region_robots)
        self.regions = [Scope(reg.name, reg.states, reg.initial, reg.robots, None) for reg in state.regions]
        self._visit(self.top, self.top.state)
        self.top.start_situation(self.cell.t_s, tuple(reg.name for reg in state.regions))
        self._take(self.top, state)

    def _region_heads(self, region: Scope) -> Heads:
        """A region's heads at its state if it can take that state's resources, else holding
        while it waits for them (``pending``)."""
        entered = self._can_take(region, region.current)
        region.pending = None if entered else region.state
        heads = self._heads(region, region.current if entered else _WAIT)
        if entered:
            self._take(region, region.current)
            self._visit(region, region.state)
        region.start_situation(self.cell.t_s)
        return heads

    def _swap_heads(self, old: list[str], heads: list[tuple[Scope, Heads]], first: bool) -> None:
        """One network edit: the old heads out, the new in (and the robots' tails, the first
        time: they stay for the whole run)."""
        with self.network.edit() as e:
            if first:
                e.add(*self.tails.modules())
                e.links.extend(self.tails.links())
            e.remove(*old)
            for scope, h in heads:
                e.add(*h.modules)
                e.links.extend(h.links)
                scope.heads = h

    def _enter_region(self, region: Scope) -> None:
        """A region entered a state: only its own robots' heads change."""
        state = region.current
        self._take(region, state)
        self._visit(region, region.state)
        region.start_situation(self.cell.t_s)
        heads = self._heads(region, state)
        with self.network.edit() as e:
            e.remove(*[m.name for m in region.heads.modules])
            e.add(*heads.modules)
            e.links.extend(heads.links)
        region.heads = heads
        self._work_together()
        self._open_grippers(region)
        if state.final is not None:
            self.top.situation.happened["finished"].add(region.key)

    def _work_together(self) -> None:
        """Robots that share an object in the running states are not kept apart."""
        self.tails.set_exempt(set().union(*(working_together(s.current, self.cell) for s in self.scopes)))

    def _open_grippers(self, scope: Scope) -> None:
        """The state's releases happen on entry; its grips close later, once still (`Scope`)."""
        for b in scope.current.behaviours:
            if isinstance(b, prog.Release):
                self.cell.release(b.robot)

    def _close(self, scope: Scope) -> None:
        i = self._open.pop(scope.key)
        v = self.visits[i]
        self.visits[i] = Visit(v.state, v.entered_s, self.cell.t_s, scope.reason)

    # -- resources ------------------------------------------------------------------------
    def _can_take(self, scope: Scope, state: prog.State) -> bool:
        return all(self.taken.get(r, scope.key) == scope.key for r in state.uses)

    def _take(self, scope: Scope, state: prog.State) -> None:
        for r in state.uses:
            self.taken[r] = scope.key

    def _release_all(self, scope: Scope) -> None:
        for r in [r for r, k in self.taken.items() if k == scope.key]:
            del self.taken[r]

    # -- every tick -------------------------------------------------------------------------
    def inject(self, name: str) -> None:
        """An operator event, seen by the current states' conditions from the next tick on.

        Three are commands: ``pause`` eases every motion to a stop and freezes the
        states' clocks, ``resume`` goes on, ``abort`` ends the task in its failure
        state (or a safe hold)."""
        t = self.cell.t_s
        if name == "pause" and not self.paused:
            self.paused = True
            self.log.append(
                f"[{t:8.3f} s] paused by the operator: every motion eases to a stop (send 'resume')"
            )
            self._pause_paths(True)
        elif name == "resume" and self.paused:
            self.paused = False
            self.log.append(f"[{t:8.3f} s] resumed by the operator")
            self._pause_paths(False)
        elif name == "abort" and not self.finished and self._abort_at is None:
            self.log.append(f"[{t:8.3f} s] abort from the operator: every motion eases to a stop")
            self._pause_paths(True)
            self._abort_at = t + PAUSE_RAMP_S
        else:
            self._operator.append(name)

    def operate(self, sample: OperatorSample) -> None:
        """This tick's operator input: its events, and its motion to every TELEOP head."""
        for name in sample.events:
            self.inject(name)
        if self.paused:
            axes = ZERO_AXES
        elif sample.axes is None:
            return  # no motion input: the heads' dead-man rule decides
        else:
            axes = np.asarray(sample.axes, dtype=float)
        for _, teleop in self.teleops():
            teleop.set_input(axes, self.cell.t_s)

    def teleops(self) -> list[tuple[str, OperatedHead]]:
        """The operated heads of the running states: (robot or object, TELEOP module)."""
        return [item for s in self.scopes for item in s.heads.teleops.items()]

    def _pause_paths(self, paused: bool) -> None:
        for s in self.scopes:
            for m in s.heads.modules:
                if isinstance(m, Path):
                    m.pause(paused)

    def observe(self, events: list[Event]) -> None:
        scopes = self.scopes
        robots_of: dict[str, tuple[str, ...]] = {}
        for s in scopes:
            robots_of.update(s.heads.robots_of)
        for ev in events:
            if ev.kind is EventKind.FAULT:
                self._disable(ev)
            robots = robots_of.get(ev.source) or self._robot_of(ev.source)
            for s in scopes:
                mine = tuple(r for r in robots if r in s.robots)
                if mine or (s is self.top and ev.kind in (EventKind.FAULT, EventKind.SLIP)):
                    s.record(ev, mine or robots)
            if ev.kind in (
                EventKind.FAULT,
                EventKind.SLIP,
                EventKind.GRASPED,
                EventKind.RELEASED,
                EventKind.CLEARANCE,
            ):
                self.log.append(str(ev))
        for s in scopes:
            if self._operator:
                s.situation.operator.update(self._operator)
            if s.arriving:
                s.arrivals(self.cell.t_s, self.tails.tool_W, self._held_off)
            if s.grips and s.pending is None:
                s.close_grippers(self.cell)
        self._operator.clear()

    def _disable(self, ev: Event) -> None:
        """A robot that braked, or whose tail failed, cannot follow a motion: the heads that
        drive it stop at once, so the robots sharing its part do not push against it."""
        braked = ev.source in self.cell.robots and self.cell.robot(ev.source).braked
        robot = ev.source if braked else self.tails.robot_of_tail(ev.source)
        if robot is None or robot in self.tails.unable:
            return
        self.tails.unable.add(robot)
        self.log.append(f"[{self.cell.t_s:8.3f} s] {robot} cannot follow a motion: what drives it stops")
        for s in self.scopes:
            for m in s.heads.modules:
                if isinstance(m, Path) and robot in s.heads.robots_of.get(m.name, ()):
                    m.halt()

    def _held_off(self, robot: str) -> bool:
        return self.tails.held_off(robot)

    def _robot_of(self, source: str) -> tuple[str, ...]:
        for r in self.program.robots:
            if source == r or source.startswith(r + "_"):
                return (r,)
        return ()

    def step(self) -> str | None:
        """Fire what holds: regions first (a region's state change), then the top level.
        Paused, only a fault or an abort moves the task on; the states' clocks stand still."""
        if self._abort_at is not None and self.cell.t_s >= self._abort_at:
            self._abort_at = None
            return self._to_failure("aborted by the operator")
        if self.paused:
            for s in self.scopes:
                s.situation.entered_s += self.cell.dt_s
            return self._step_top(faults_only=True)
        for region in self.regions:
            self._step_region(region)
        return self._step_top()

    def _to_failure(self, why: str) -> str:
        top = self.top
        top.reason = why
        self.log.append(f"[{self.cell.t_s:8.3f} s] {why}; to {self.failure or 'a safe hold'}")
        self.paused = False
        top.fault_unhandled()
        self._enter_top()
        return why

    @property
    def waiting_for(self) -> str | None:
        """The confirmation the running states wait for, if any."""
        for s in self.scopes:
            for t in s.current.transitions:
                if t.prompt is not None:
                    return t.prompt
        return None

    def _step_region(self, region: Scope) -> None:
        if region.pending is not None:  # waiting for a resource
            if self._can_take(region, region.current):
                region.pending = None
                self._enter_region(region)
            return
        fired = self._first(region)
        if fired is not None:
            trigger, t = fired
            target = region.states[t.target]
            if not self._can_take(region, target):
                return  # the resource is busy: stay, and try again next tick
            region.reason = t.text
            if region.handles(region.situation.faults):
                self.top.situation.faults.clear()  # the region dealt with it
            self._release_all(region)
            self.log.append(self._fired(region, t))
            getattr(region, trigger)()
            self._enter_region(region)

    def _step_top(self, faults_only: bool = False) -> str | None:
        top = self.top
        s = top.situation
        if s.faults and not self.finished and not self._fault_handled():
            first = s.faults[0]
            return self._to_failure(f"unhandled {first.kind.value}: {first.message}")
        if faults_only:
            return None
        fired = self._first(top)
        if fired is None:
            return None
        trigger, t = fired
        target = self.program.states.get(t.target)
        if target is not None and not self._can_take(top, target):
            return None
        top.reason = t.text
        self.log.append(self._fired(top, t))
        getattr(top, trigger)()
        self._enter_top()
        return t.text

    def _fault_handled(self) -> bool:
        if self.top.handles(self.top.situation.faults):
            return True
        return any(r.handles(r.situation.faults) for r in self.regions)

    def _fired(self, scope: Scope, t: prog.Transition) -> str:
        """The log line of a transition: which one, and the values that made it fire."""
        s = scope.situation
        elapsed = self.cell.t_s - s.entered_s
        if t.after_s is not None and elapsed >= t.after_s:
            why = [f"{elapsed:.3f} s in {scope.state}"]
        else:
            why = evidence(t.condition, s, self._sensor) if t.condition is not None else []
        because = f" ({'; '.join(why)})" if why else ""
        return f"[{self.cell.t_s:8.3f} s] {scope.state}: {t.text}{because}"

    def _first(self, scope: Scope) -> tuple[str, prog.Transition] | None:
        s = scope.situation
        elapsed = self.cell.t_s - s.entered_s
        for trigger, t in scope.checks.get(scope.state, ()):
            if (t.after_s is not None and elapsed >= t.after_s) or (
                t.condition is not None and holds(t.condition, s, self._sensor)
            ):
                return trigger, t
        return None

    def _sensor(self, sensor: str, subject: str) -> float:
        if sensor == "internal_force":
            return self.cell.internal_force_N(subject)
        g = self.cell.grasps.get(subject)
        return float(np.linalg.norm(g.wrench_on_object_W()[:3])) if g else 0.0

    def open_visit_keys(self) -> dict[str, int]:
        """Scope key ("" for the top level, else the region) → index of its stay under way."""
        return dict(self._open)

    def close_visit(self) -> None:
        for scope in (*self.regions, self.top):
            if scope.key in self._open:
                scope.reason = "end of run"
                self._close(scope)
