"""What hovering over a name shows: a robot, a pose, an object or grip, a state, a quantity."""

from __future__ import annotations

from math import degrees

import numpy as np
import pinocchio as pin

from smart.gravity import G_MPS2
from smart.units import SCALE
from tasklang.lsp.document import Analysis
from tasklang.symbols import Occurrence, Outline, SymbolKind


def hover_text(a: Analysis, o: Occurrence) -> str | None:
    """Markdown about the name ``o`` (None: nothing to say)."""
    if o.kind is SymbolKind.QUANTITY:
        return _quantity(o.name)
    if a.tree is None:
        return None
    if o.kind is SymbolKind.ROBOT:
        return _robot(a, o.name)
    if o.kind is SymbolKind.POSE:
        return _pose(a, o.name)
    if o.kind is SymbolKind.OBJECT:
        return _object(a, o.name)
    if o.kind is SymbolKind.GRIP:
        return _grip(a, o.key)
    if o.kind is SymbolKind.STATE:
        return _state(a, o)
    if o.kind is SymbolKind.RESOURCE:
        users = sorted({s.name for s in _states_around(a, a.symbols.references(o, with_definition=False))})
        return f"**resource** `{o.name}`: held by {', '.join(users) or 'no state'}"
    if o.kind is SymbolKind.REGION:
        return f"**region** `{o.name}`"
    return None


def _xyz(p) -> str:
    return f"({p[0]:.3f}, {p[1]:.3f}, {p[2]:.3f}) m"


def _robot(a: Analysis, name: str) -> str | None:
    _, ctx = a.resolved
    if name not in ctx.robots:
        return None
    place = ctx.cell.robot(name)
    model = a.reaches.of(ctx.cell).model(name)
    yaw = degrees(pin.rpy.matrixToRpy(place.X_W_B.rotation)[2])
    joints = ", ".join(model.joint_names)
    return (
        f"**robot** `{name}`: {place.model}, {model.dof} joints ({joints}), "
        f"payload {place.robot.payload_kg:g} kg\n\n"
        f"base at {_xyz(place.X_W_B.translation)}, yaw {yaw:.0f}°, in cell {ctx.cell.name}"
    )


def _pose(a: Analysis, name: str) -> str | None:
    X = a.pose_W(name)
    if X is None:
        return None
    rpy = np.degrees(pin.rpy.matrixToRpy(X.rotation))
    facing = "down" if X.rotation[2, 2] < 0 else "up"
    robots = a.reaching(X)
    return (
        f"**pose** `{name}`: tool at {_xyz(X.translation)} facing {facing}, "
        f"roll/pitch/yaw ({rpy[0]:.0f}, {rpy[1]:.0f}, {rpy[2]:.0f})°\n\n"
        f"reached by {', '.join(robots) if robots else 'no robot of the cell'}"
    )


def _object(a: Analysis, name: str) -> str | None:
    _, ctx = a.resolved
    o = ctx.objects.get(name)
    if o is None:
        return None
    size = " x ".join(f"{s:g}" for s in o.size_m)
    return (
        f"**object** `{name}`: box {size} m, {o.mass_kg:g} kg (weight {o.mass_kg * G_MPS2:.0f} N), "
        f"at {_xyz(o.X_W.translation)}\n\ngrips: {', '.join(o.grips) or 'none'}"
    )


def _grip(a: Analysis, key: str) -> str | None:
    obj, _, grip = key.partition(".")
    _, ctx = a.resolved
    o = ctx.objects.get(obj)
    if o is None or grip not in o.grips:
        return None
    X = o.grips[grip]
    facing = "down" if X.rotation[2, 2] < 0 else "up"
    robots = a.reaching(o.X_W * X)
    return (
        f"**grip** `{key}`: at {_xyz(X.translation)} on {obj}, facing {facing}; in the world "
        f"{_xyz((o.X_W * X).translation)}\n\nreached by {', '.join(robots) if robots else 'no robot'}"
    )


def _state(a: Analysis, o: Occurrence) -> str | None:
    d = a.symbols.definition(o)
    decl = next(
        (s for s in _all_outlines(a.symbols.outline) if d is not None and s.name_span == d.span), None
    )
    if decl is None:
        return None
    lines = a.text.splitlines()[decl.span.line - 1 : decl.span.end_line]
    into = sorted({s.name for s in _states_around(a, a.symbols.references(o, with_definition=False))})
    body = "\n".join(lines[:12]) + ("\n..." if len(lines) > 12 else "")
    came = ", ".join(into) or "no other state"
    return f"**state** `{o.name}`: entered from {came}\n\n```task\n{body}\n```"


def _quantity(text: str) -> str | None:
    number, _, unit = text.partition(" ")
    for kind, units in SCALE.items():
        if unit in units:
            si = float(number) * units[unit]
            base = next(u for u, k in units.items() if k == 1.0)
            return f"{kind.value}: {number} {unit} = {si:g} {base}"
    return None if unit else f"{number} (no unit)"


def _all_outlines(outline: list[Outline] | tuple[Outline, ...]):
    for x in outline:
        yield x
        yield from _all_outlines(x.children)


def _states_around(a: Analysis, uses: list[Occurrence]) -> list[Outline]:
    """The innermost state around each of ``uses``."""
    states = [s for s in _all_outlines(a.symbols.outline) if s.kind is SymbolKind.STATE]
    out = []
    for u in uses:
        around = [s for s in states if s.span.contains(u.span.line, u.span.column)]
        if around:
            out.append(min(around, key=lambda s: (s.span.end_line - s.span.line, s.span.end_column)))
    return out
