"""What the task side sees of a served cell each tick, as one JSON-able dict: the time, each
robot's joints, brakes, encoders and tracking, each object's placement and velocity, each
grasp and the wrench it applies, each held object's internal force, and the tick's events.

Floats travel as JSON numbers, which Python writes and reads back to the last bit."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from smart.events import Event, EventKind


def robot_row(q: np.ndarray, qd: np.ndarray, braked: str, measuring: bool, tracking) -> dict:
    return {"q": q.tolist(), "qd": qd.tolist(), "braked": braked, "measuring": measuring, "track": tracking}


def object_now(o) -> list[float]:
    """Where a `smart.sim.objects.SimObject` is and how it moves, as a row."""
    p, R = o.placement_W()
    v, w = o.velocity_W()
    return [*p.tolist(), *R.ravel().tolist(), *v, *w]


def read_object_row(row: list[float]) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    a = np.asarray(row, dtype=float)
    return a[:3], a[3:12].reshape(3, 3), a[12:15], a[15:18]


def event_row(ev: Event) -> list:
    return [ev.kind.value, ev.source, ev.t_s, ev.message, ev.value]


def read_event(row: list) -> Event:
    return Event(EventKind(row[0]), row[1], float(row[2]), row[3], float(row[4]))


def cell_state(cell, side, events: list[Event], forces: Mapping[str, float]) -> dict:
    """The cell's state after a step (``cell`` a `smart.sim.World`, ``side`` its tails, None
    before the task has said which robots it uses)."""
    robots = {}
    for name, (kin, _joints) in (side.pairs if side is not None else {}).items():
        r = cell.robot(name)
        robots[name] = robot_row(r.io.q, r.io.qd, r.braked, r.measuring, kin.tracking())
    objects = {name: object_now(o) for name, o in cell.objects.items() if o.spec.mass_kg > 0}
    grasps = {r: [g.obj.name, g.grasp, g.wrench_on_object_W().tolist()] for r, g in cell.grasps.items()}
    return {
        "tick": cell.tick,
        "t": cell.t_s,
        "robots": robots,
        "objects": objects,
        "grasps": grasps,
        "rev": cell.grasp_revision,
        "forces": dict(forces),
        "events": [event_row(e) for e in events],
    }
