"""One state's behaviours and transitions: names, units, conflicts, conditions."""

from __future__ import annotations

from smart.units import Kind
from tasklang import ast
from tasklang import program as prog
from tasklang.checker import Checker, did_you_mean
from tasklang.context import Context

_COMPARES = {">", "<", ">=", "<="}


def compile_state(c: Checker, ctx: Context, decl: ast.StateDecl) -> prog.State:
    behaviours = _behaviours(c, ctx, decl)
    transitions = tuple(_transition(c, ctx, decl, t, behaviours) for t in decl.transitions)
    if decl.final is not None and decl.transitions:
        c.error(
            decl.transitions[0].pos, f"final state '{decl.name}' cannot have transitions: the task ends there"
        )
    for r in decl.uses:
        if r not in ctx.resources:
            c.error(
                decl.pos,
                f"state '{decl.name}' uses '{r}', which is not declared" + did_you_mean(r, ctx.resources),
            )
    return prog.State(decl.name, behaviours, transitions, decl.final, decl.pos.line, decl.uses)


def _robot(c: Checker, ctx: Context, name: str, pos: ast.Pos) -> bool:
    if name in ctx.robots:
        return True
    c.error(pos, f"unknown robot '{name}' in cell {ctx.cell.name}" + did_you_mean(name, ctx.robots))
    return False


def _behaviours(c: Checker, ctx: Context, decl: ast.StateDecl) -> tuple[prog.Behaviour, ...]:
    out: list[prog.Behaviour] = []
    used: dict[str, ast.Pos] = {}
    groups: dict[str, ast.Coordinate] = {}
    carries: list[ast.Carry] = []
    operated: dict[str, ast.Teleop] = {}

    def claim(robot: str, pos: ast.Pos) -> None:
        if robot in used:
            first = used[robot]
            c.error(pos, f"{robot} already has a behaviour in state '{decl.name}' (line {first.line})")
        used[robot] = pos

    for b in decl.behaviours:
        if isinstance(b, ast.Hold):
            if b.actor != "all" and _robot(c, ctx, b.actor, b.pos):
                claim(b.actor, b.pos)
                out.append(prog.Hold(b.actor))
        elif isinstance(b, ast.Move):
            if b.actor == "all":
                c.error(
                    b.pos, "'all move' is not a behaviour: move each robot, or coordinate them on an object"
                )
                continue
            duration = c.positive(b.duration, Kind.DURATION)
            target = c.tool_target(b.target, ctx)
            if _robot(c, ctx, b.actor, b.pos) and target is not None:
                claim(b.actor, b.pos)
                out.append(prog.Move(b.actor, target, duration))
        elif isinstance(b, ast.Grip):
            obj = ctx.objects.get(b.obj)
            if obj is None:
                c.error(b.pos, f"unknown object '{b.obj}'" + did_you_mean(b.obj, ctx.objects))
            elif b.grip not in obj.grips:
                c.error(b.pos, f"object '{b.obj}' has no grip '{b.grip}'" + did_you_mean(b.grip, obj.grips))
            if _robot(c, ctx, b.robot, b.pos) and obj is not None and b.grip in obj.grips:
                claim(b.robot, b.pos)
                out.append(prog.Grip(b.robot, b.obj, b.grip))
        elif isinstance(b, ast.Release):
            if _robot(c, ctx, b.robot, b.pos):
                claim(b.robot, b.pos)
                out.append(prog.Release(b.robot))
        elif isinstance(b, ast.Coordinate):
            if b.obj not in ctx.objects:
                c.error(b.pos, f"unknown object '{b.obj}'" + did_you_mean(b.obj, ctx.objects))
            elif b.obj in groups:
                c.error(
                    b.pos, f"'{b.obj}' is already coordinated in this state (line {groups[b.obj].pos.line})"
                )
            else:
                groups[b.obj] = b
            for r in b.robots:
                if _robot(c, ctx, r, b.pos):
                    claim(r, b.pos)
        elif isinstance(b, ast.Carry):
            carries.append(b)
        elif isinstance(b, ast.Teleop):
            if b.subject in ctx.robots:
                claim(b.subject, b.pos)
                out.append(prog.Teleop(b.subject))
            elif b.subject in ctx.objects:
                operated[b.subject] = b
            else:
                choices = [*ctx.robots, *ctx.objects]
                c.error(
                    b.pos,
                    f"teleop needs a robot or an object, not '{b.subject}'"
                    + did_you_mean(b.subject, choices),
                )
    carried: dict[str, ast.Carry] = {}
    for b in carries:
        if b.obj not in groups:
            c.error(b.pos, f"carry {b.obj} needs 'coordinate ROBOT, ROBOT holding {b.obj}' in the same state")
        elif b.obj in carried:
            c.error(b.pos, f"'{b.obj}' is carried twice in this state")
        else:
            carried[b.obj] = b
    for obj, b in operated.items():
        if obj not in groups:
            c.error(b.pos, f"teleop {obj} needs 'coordinate ROBOT, ROBOT holding {obj}' in the same state")
        elif obj in carried:
            c.error(b.pos, f"'{obj}' is both carried and teleoperated in this state: choose one")
    for obj, g in groups.items():
        if obj in operated:
            out.append(prog.Coordinated(g.robots, obj, (), None, 0.0, "the operator", teleop=True))
            continue
        carry = carried.get(obj)
        X = c.object_pose(carry.target, ctx) if carry else None
        duration = c.positive(carry.duration, Kind.DURATION) if carry else 0.0
        label = _label(carry.target) if carry else "where it is"
        out.append(prog.Coordinated(g.robots, obj, (), X, duration, label))
    return tuple(out)


def _label(pose: ast.Pose) -> str:
    if isinstance(pose, ast.RelativePose):
        return pose.name + (f".{pose.part}" if pose.part else "")
    return "a world pose"


def _transition(
    c: Checker, ctx: Context, decl: ast.StateDecl, t: ast.Transition, behaviours: tuple[prog.Behaviour, ...]
) -> prog.Transition:
    if t.target not in ctx.states:
        c.error(t.target_pos, f"unknown state '{t.target}'" + did_you_mean(t.target, ctx.states))
    text = _span(c.tree.line(t.pos.line, t.pos.file), t) if t.pos.line == t.target_pos.line else t.target
    if isinstance(t, ast.Confirm):
        prompt = t.prompt or f"go on to {t.target}?"
        return prog.Transition(t.target, text, prog.OperatorEvent("confirm"), line=t.pos.line, prompt=prompt)
    if isinstance(t, ast.After):
        return prog.Transition(t.target, text, after_s=c.positive(t.delay, Kind.DURATION), line=t.pos.line)
    return prog.Transition(
        t.target, text, condition=_condition(c, ctx, decl, t.condition, behaviours), line=t.pos.line
    )


def _span(line: str, t: ast.Transition) -> str:
    """The transition as written: from 'when'/'after' to the end of its target's name."""
    return line[t.pos.column - 1 : t.target_pos.column - 1 + len(t.target)]


def _condition(c: Checker, ctx: Context, decl, cond: ast.Condition, behaviours) -> prog.Condition:
    if isinstance(cond, ast.Either):
        return prog.Either(
            _condition(c, ctx, decl, cond.left, behaviours), _condition(c, ctx, decl, cond.right, behaviours)
        )
    if isinstance(cond, ast.Both):
        return prog.Both(
            _condition(c, ctx, decl, cond.left, behaviours), _condition(c, ctx, decl, cond.right, behaviours)
        )
    if isinstance(cond, ast.OperatorEvent):
        return prog.OperatorEvent(cond.name)
    if isinstance(cond, ast.Sensor):
        if cond.sensor == "internal_force" and cond.subject not in ctx.objects:
            c.error(
                cond.pos,
                f"internal_force needs an object, not '{cond.subject}'"
                + did_you_mean(cond.subject, ctx.objects),
            )
        if cond.sensor == "wrench" and cond.subject not in ctx.robots:
            c.error(
                cond.pos,
                f"wrench needs a robot, not '{cond.subject}'" + did_you_mean(cond.subject, ctx.robots),
            )
        return prog.Sensor(cond.sensor, cond.subject, cond.compare, c.quantity(cond.threshold, Kind.FORCE))
    who, robot = prog.Who.STATE, None
    if cond.event == "finished":
        regions = [r.name for r in decl.regions]  # the state's own: 'finished' is about them
        if not regions:
            c.error(cond.pos, f"'finished' is about the regions of a parallel state; '{decl.name}' has none")
        elif cond.who not in (None, "all", "any"):
            if cond.who not in regions:
                c.error(cond.pos, f"unknown region '{cond.who}'" + did_you_mean(cond.who, regions))
            return prog.Happened("finished", prog.Who.REGION, cond.who)
        return prog.Happened("finished", prog.Who.ANY if cond.who == "any" else prog.Who.ALL)
    if cond.who == "all":
        who = prog.Who.ALL
    elif cond.who == "any":
        who = prog.Who.ANY
    elif cond.who is not None:
        who, robot = prog.Who.ROBOT, cond.who
        _robot(c, ctx, cond.who, cond.pos)
    if cond.event in ("grasped", "released"):
        kind = prog.Grip if cond.event == "grasped" else prog.Release
        actors = [b.robot for b in behaviours if isinstance(b, kind)]
        verb = "grips" if cond.event == "grasped" else "releases"
        if not actors:
            c.error(cond.pos, f"state '{decl.name}' {verb} nothing: '{cond.event}' can never happen here")
        elif robot is not None and robot not in actors:
            c.error(cond.pos, f"{robot} {verb} nothing in state '{decl.name}'")
    if cond.event == "done" and robot is not None:
        movers = [b.robot for b in behaviours if isinstance(b, prog.Move)]
        movers += [r for b in behaviours if isinstance(b, prog.Coordinated) for r in b.robots]
        if robot not in movers:
            c.error(
                cond.pos, f"{robot} does not move in state '{decl.name}': '{robot} done' can never happen"
            )
    return prog.Happened(cond.event, who, robot)
