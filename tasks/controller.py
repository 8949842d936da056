"""The task sequence controller: a checked program on a `transitions` state machine,
stepped once per tick, rebuilding the SMART network on every state entry."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from transitions import Machine

from smart.errors import GraspError
from smart.events import Event, EventKind
from smart.network import Network
from smart.sim.world import World
from tasklang import program as prog
from tasks.behaviours import Heads, Tails, heads_for
from tasks.situation import Situation, holds, mentions

ARRIVED_M, ARRIVED_DEG, ARRIVAL_WAIT_S = 2e-3, 0.5, 1.0
STILL, STILL_WAIT_S = 2e-3, 1.0  # rad/s or m/s
SAFE_HOLD = "_safe_hold"  # entered on a fault no state handles, when the task declares no failure state


@dataclass(frozen=True)
class Visit:
    """One stay in a state: when it began and ended (simulated s) and what ended it."""

    state: str
    entered_s: float
    left_s: float | None = None
    reason: str = ""


class TaskController:
    """Owns the state machine.  Each tick: `observe` the events, then `step` checks the current
    state's transitions in order and fires the first that holds."""

    def __init__(self, program: prog.Program, world: World, network: Network) -> None:
        self.program = program
        self.world = world
        self.network = network
        self.tails = Tails(world, program.robots)
        self.visits: list[Visit] = []
        self.log: list[str] = []
        self._entries = 0
        self._heads = Heads()
        self._operator: list[str] = []
        names = [*program.states, SAFE_HOLD]
        self.machine = Machine(
            model=self,
            states=names,
            initial=program.initial,
            auto_transitions=False,
            after_state_change="_entered",
        )
        self._checks: dict[str, list[tuple[str, prog.Transition]]] = {}
        for name, state in program.states.items():
            checks = []
            for i, t in enumerate(state.transitions):
                trigger = f"go_{name}_{i}"
                self.machine.add_transition(trigger, name, t.target)
                checks.append((trigger, t))
            self._checks[name] = checks
        self.failure = next((n for n, s in program.states.items() if s.final == "failure"), None)
        self.machine.add_transition("fault_unhandled", "*", self.failure or SAFE_HOLD)
        self._handles_faults = {
            name: any(mentions(t.condition, {"fault", "slip"}) for t in s.transitions)
            for name, s in program.states.items()
        }
        self._enter(program.initial, first=True)

    # -- state entry --------------------------------------------------------------
    def _entered(self) -> None:
        self._enter(self.state)

    def _enter(self, name: str, first: bool = False) -> None:
        t = self.world.t_s
        if self.visits and self.visits[-1].left_s is None:
            self.visits[-1] = Visit(self.visits[-1].state, self.visits[-1].entered_s, t, self._reason)
        self.visits.append(Visit(name, t))
        self._entries += 1
        state = self.program.states.get(name) or prog.State(name, (), (), "failure")
        grippers = tuple(b.robot for b in state.behaviours if isinstance(b, prog.Grip))
        releasers = tuple(b.robot for b in state.behaviours if isinstance(b, prog.Release))
        self.situation = Situation(t, state.robots_moving, grippers, releasers, self.program.robots)
        self._arriving: dict[str, float] = {}
        heads = heads_for(state, self.program, self.world, self.tails, self._entries)
        with self.network.edit() as e:
            if first:  # the robots' tails stay for the whole run
                e.add(*self.tails.modules())
                e.links.extend(self.tails.links())
            e.remove(*[m.name for m in self._heads.modules])
            e.add(*heads.modules)
            e.links.extend(heads.links)
        self._heads = heads
        self.log.append(f"[{t:8.3f} s] enter {name}")
        for b in state.behaviours:
            if isinstance(b, prog.Release):
                self.world.release(b.robot)
        self._grips = [(b, t) for b in state.behaviours if isinstance(b, prog.Grip)]

    def _close_grippers(self) -> None:
        """The state's grippers close together, once all their robots are still (every joint
        slower than STILL) or after STILL_WAIT_S: welding a part to a tool that still moves,
        or to one robot before the others, squeezes it."""
        t = self.world.t_s
        since = self._grips[0][1]
        still = all(
            float(np.abs(self.world.robot(b.robot).measure().qd).max()) < STILL for b, _ in self._grips
        )
        if not (still or t - since >= STILL_WAIT_S):
            return
        for b, _ in self._grips:
            try:
                self.world.grasp(b.robot, b.obj, b.grip)
            except GraspError as err:
                self.world.events.append(Event(EventKind.FAULT, b.robot, t, str(err)))
        self._grips = []

    # -- every tick -----------------------------------------------------------------
    @property
    def finished(self) -> bool:
        s = self.program.states.get(self.state)
        return s is None or s.final is not None

    @property
    def outcome(self) -> str:
        s = self.program.states.get(self.state)
        return "failure" if s is None else (s.final or "running")

    def inject(self, name: str) -> None:
        """An operator event, seen by the current state's conditions from the next tick on."""
        self._operator.append(name)

    def observe(self, events: list[Event]) -> None:
        robots_of = self._heads.robots_of
        for ev in events:
            robots = robots_of.get(ev.source) or self._robot_of(ev.source)
            if ev.kind is EventKind.MOTION_DONE:
                self._arriving.update({r: ev.t_s for r in robots if r in self._heads.targets})
                robots = tuple(r for r in robots if r not in self._heads.targets)
            self.situation.record(ev, robots)
            if ev.kind in (EventKind.FAULT, EventKind.SLIP, EventKind.GRASPED, EventKind.RELEASED):
                self.log.append(str(ev))
        if self._arriving:
            self._arrivals()
        if self._grips:
            self._close_grippers()
        if self._operator:
            self.situation.operator.update(self._operator)
            self._operator.clear()

    def _arrivals(self) -> None:
        """A moving robot is done when its path has ended and its tool has arrived (within
        ARRIVED_M and ARRIVED_DEG of the target), or ARRIVAL_WAIT_S after its path ended."""
        t = self.world.t_s
        for r, t_end in list(self._arriving.items()):
            X = self.tails.tool_W(r).actInv(self._heads.targets[r])
            arrived = (
                np.linalg.norm(X.translation) < ARRIVED_M
                and np.degrees(np.linalg.norm(pin.log3(X.rotation))) < ARRIVED_DEG
            )
            if arrived or t - t_end >= ARRIVAL_WAIT_S:
                self.situation.happened["done"].add(r)
                del self._arriving[r]

    def _robot_of(self, source: str) -> tuple[str, ...]:
        for r in self.program.robots:
            if source == r or source.startswith(r + "_"):
                return (r,)
        return ()

    def step(self) -> str | None:
        """Fire the first transition of the current state that holds; return its text."""
        name = self.state
        s = self.situation
        if s.faults and not self._handles_faults.get(name, False) and not self.finished:
            first = s.faults[0]
            self._reason = f"unhandled {first.kind.value}: {first.message}"
            self.log.append(f"[{self.world.t_s:8.3f} s] {self._reason}; to {self.failure or 'a safe hold'}")
            self.fault_unhandled()
            return self._reason
        elapsed = self.world.t_s - s.entered_s
        for trigger, t in self._checks.get(name, ()):
            if (t.after_s is not None and elapsed >= t.after_s) or (
                t.condition is not None and holds(t.condition, s, self._sensor)
            ):
                self._reason = t.text
                self.log.append(f"[{self.world.t_s:8.3f} s] {name}: {t.text}")
                getattr(self, trigger)()
                return t.text
        return None

    def _sensor(self, sensor: str, subject: str) -> float:
        if sensor == "internal_force":
            return self.world.internal_force_N(subject)
        g = self.world.grasps.get(subject)
        return float(np.linalg.norm(g.wrench_on_object_W()[:3])) if g else 0.0

    def close_visit(self) -> None:
        if self.visits and self.visits[-1].left_s is None:
            v = self.visits[-1]
            self.visits[-1] = Visit(v.state, v.entered_s, self.world.t_s, "end of run")

    _reason = ""
