"""One sequence of states being run: the task's top level, or one region of a parallel state.

A scope owns a `transitions` machine over its states, the robots it drives,
the network heads of its current state, and what has happened since that
state was entered.  The controller steps every scope once a tick.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from transitions import Machine

from smart.errors import GraspError
from smart.events import Event, EventKind
from tasklang import program as prog
from tasks.behaviours import Heads
from tasks.situation import EVENT_WORD, Situation, mentions

ARRIVED_M, ARRIVED_DEG, ARRIVAL_WAIT_S = 2e-3, 0.5, 1.0
STILL_M_S, STILL_RAD_S, STILL_WAIT_S = 2e-4, 2e-3, 1.0  # a tool still where it grips, or waited
SAFE_HOLD = "_safe_hold"  # entered on a fault no state handles, when the task declares no failure state


class Scope:
    """States, a machine over them, and the live parts of the current state."""

    def __init__(
        self,
        key: str,
        states: dict[str, prog.State],
        initial: str,
        robots: tuple[str, ...],
        failure: str | None,
    ) -> None:
        self.key = key  # "" for the top level, else the region's name
        self.states = states
        self.robots = robots
        self.heads = Heads()
        self.situation = Situation(0.0, (), (), (), robots)
        self.arriving: dict[str, float] = {}
        self.grips: list[tuple[prog.Grip, float]] = []
        self.pending: str | None = None  # a state waiting for its resources
        self.reason = ""
        self.machine = Machine(
            model=self, states=[*states, SAFE_HOLD], initial=initial, auto_transitions=False, send_event=False
        )
        self.checks: dict[str, list[tuple[str, prog.Transition]]] = {}
        for name, state in states.items():
            self.checks[name] = []
            for i, t in enumerate(state.transitions):
                trigger = f"go_{name}_{i}"
                self.machine.add_transition(trigger, name, t.target)
                self.checks[name].append((trigger, t))
        self.machine.add_transition("fault_unhandled", "*", failure or SAFE_HOLD)
        self.handles_faults: dict[str, set[str]] = {
            name: {w for w in ("fault", "slip") if any(mentions(t.condition, {w}) for t in s.transitions)}
            for name, s in states.items()
        }

    def handles(self, faults: list[Event]) -> bool:
        """Whether the current state has a transition for every kind of fault in ``faults``."""
        words = self.handles_faults.get(self.state, set())
        return bool(faults) and all(EVENT_WORD[f.kind] in words for f in faults)

    @property
    def current(self) -> prog.State:
        return self.states.get(self.state) or prog.State(self.state, (), (), "failure")

    def start_situation(self, t_s: float, regions: tuple[str, ...] = ()) -> None:
        s = self.current
        grippers = tuple(b.robot for b in s.behaviours if isinstance(b, prog.Grip))
        releasers = tuple(b.robot for b in s.behaviours if isinstance(b, prog.Release))
        self.situation = Situation(t_s, s.robots_moving, grippers, releasers, self.robots, regions=regions)
        self.arriving = {}
        self.grips = [(b, t_s) for b in s.behaviours if isinstance(b, prog.Grip)]

    def record(self, ev: Event, robots: tuple[str, ...]) -> None:
        if ev.kind is EventKind.MOTION_DONE:
            self.arriving.update({r: ev.t_s for r in robots if r in self.heads.targets})
            robots = tuple(r for r in robots if r not in self.heads.targets)
        self.situation.record(ev, robots)

    def arrivals(self, t_s: float, tool_W, held_off=lambda robot: False) -> None:
        """A moving robot is done when its path has ended and its tool has arrived (within
        ARRIVED_M and ARRIVED_DEG of the target), or ARRIVAL_WAIT_S after its path ended —
        unless it is being held off another robot or an obstacle: then only on arriving."""
        for r, t_end in list(self.arriving.items()):
            if held_off(r):
                self.arriving[r] = t_s  # the wait starts again once it is let go on
                continue
            X = tool_W(r).actInv(self.heads.targets[r])
            arrived = (
                np.linalg.norm(X.translation) < ARRIVED_M
                and np.degrees(np.linalg.norm(pin.log3(X.rotation))) < ARRIVED_DEG
            )
            if arrived or t_s - t_end >= ARRIVAL_WAIT_S:
                self.situation.happened["done"].add(r)
                del self.arriving[r]

    def close_grippers(self, cell) -> None:
        """The state's grippers close together, once every tool is still where it grips (slower
        than STILL_M_S and STILL_RAD_S relative to its grasp point), or after STILL_WAIT_S: a
        part welded to a tool that still moves, or to one robot before the others, is struck
        (a gantry's carriage at 2 mm/s struck the beam others held with 56 N)."""
        t = cell.t_s
        since = self.grips[0][1]
        still = all(_still_at(cell, b.robot, b.obj) for b, _ in self.grips)
        if not (still or t - since >= STILL_WAIT_S):
            return
        for b, _ in self.grips:
            try:
                cell.grasp(b.robot, b.obj, b.grip)
            except GraspError as err:
                cell.events.append(Event(EventKind.FAULT, b.robot, t, str(err)))
        self.grips = []


def _still_at(cell, robot: str, obj: str) -> bool:
    """Whether ``robot``'s tool moves with ``obj`` where it is (world axes, at the tool point)."""
    r = cell.robot(robot)
    st = r.measure()
    twist = r.model.jacobian(st.q) @ st.qd  # base axes
    R = r.X_W_B.rotation
    v_obj, w_obj = cell.object(obj).point_velocity_W((r.X_W_B * r.model.fk(st.q)).translation)
    return bool(
        np.linalg.norm(R @ twist[:3] - v_obj) < STILL_M_S
        and np.linalg.norm(R @ twist[3:] - w_obj) < STILL_RAD_S
    )
