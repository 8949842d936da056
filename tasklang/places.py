"""Where each robot's tool and each object may be on entering each state, as far as it is known
before the run: a forward may-analysis over the state diagram that the reach and limit checks
start from.  A part moves with the robot that holds it; one whose place is known only at run
time (teleoperated, or moved to a place that is itself known only then) drops out."""

from __future__ import annotations

import pinocchio as pin

from tasklang import program as prog
from tasklang.graph import Holdings, flow_forward

MAX_STARTS = 6  # places kept per robot or object; more, and it counts as unknown
Poses = dict[str, tuple[pin.SE3, ...]]  # robot (or object) → where it may be on entering a state


def declared(objects) -> Poses:
    """Each object where the file declares it: where it is before anything moves it."""
    return {name: (o.X_W,) for name, o in objects.items()}


def target_W(t: prog.ToolTarget, objects, entry: Poses) -> pin.SE3 | None:
    """A tool target's pose if it is known before the run: a pose, or a grasp point of a part
    whose one place on entering the state is known."""
    if t.X_W is not None:
        return t.X_W
    places = entry.get(t.obj, ())
    if len(places) != 1:
        return None
    X = places[0] * objects[t.obj].grips[t.grip]
    return pin.SE3(X.rotation, X.translation + [0.0, 0.0, t.above_m])


def places_on_entry(
    states: dict[str, prog.State], initial: str, start: Poses, objects, held: dict[str, Holdings]
) -> dict[str, Poses]:
    """Where each robot's tool and each object may be on entering each state (the union over
    every way in); ``held``: what each robot surely holds on entering each state."""

    def exit_of(state: prog.State, entry: Poses) -> Poses:
        return _exit(state, entry, objects, held.get(state.name, frozenset()))

    return flow_forward(states, initial, start, exit_of, _union)


def _exit(state: prog.State, entry: Poses, objects, held: Holdings) -> Poses:
    out = dict(entry)
    holding = {h[0]: (h[1], h[2]) for h in held}
    for b in state.behaviours:
        if isinstance(b, prog.Move):
            X = target_W(b.target, objects, entry)
            _moved(out, b.robot, X, holding, objects)
        elif isinstance(b, prog.Teleop):
            _moved(out, b.robot, None, holding, objects)
        elif isinstance(b, prog.Coordinated):
            o = objects[b.obj]
            if b.teleop:
                out.pop(b.obj, None)
                for r in b.robots:
                    out.pop(r, None)
            elif b.X_W is not None:
                out[b.obj] = (b.X_W,)
                for r, g in zip(b.robots, b.grips, strict=True):
                    out[r] = (b.X_W * o.grips[g],) if g else ()
    for region in state.regions:
        for r in region.robots:
            _moved(out, r, None, holding, objects)
    return {k: v for k, v in out.items() if v}


def _moved(out: Poses, robot: str, X_tool: pin.SE3 | None, holding, objects) -> None:
    """``robot``'s tool goes to ``X_tool`` (None: somewhere known only at run time), and what
    it holds with it."""
    if X_tool is None:
        out.pop(robot, None)
    else:
        out[robot] = (X_tool,)
    if robot in holding:
        obj, grip = holding[robot]
        if X_tool is None or not grip:
            out.pop(obj, None)
        else:
            out[obj] = (X_tool * objects[obj].grips[grip].inverse(),)


def _union(a: Poses, b: Poses) -> Poses:
    out: Poses = {}
    for k in a.keys() & b.keys():
        merged = list(a[k])
        for X in b[k]:
            if not any(X.isApprox(Y, 1e-9) for Y in merged):
                merged.append(X)
        if len(merged) <= MAX_STARTS:
            out[k] = tuple(merged)
    return out


__all__ = ["MAX_STARTS", "Poses", "declared", "places_on_entry", "target_W"]
