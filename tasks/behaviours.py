"""A state's behaviours as network heads on the robots' persistent tails.

Each robot keeps one ROBOT-KIN and one ROBOT-JOINTS for the whole run (they
keep their state across every switch); a state adds the heads that drive them:
a PATH and KBI per robot that moves or holds, or one PATH, KBI and N−1
DUAL-KINs per coordinated object.  A robot the state does not mention holds.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import pinocchio as pin

from smart.chains import (
    Chain,
    autonomous,
    coordinated,
    group_yield_rate_per_s,
    junction_absorption,
    measured_grasps,
)
from smart.links import LinkSpec
from smart.module import Module
from smart.modules import (
    KeepOut,
    KeepOutConstants,
    Obstacle,
    OperatedHead,
    TeleopConstants,
)
from smart.robot_side import ALONE_YIELD_PER_S, Tails
from smart.trajectory import Timing
from smart.workcell import Cell
from tasklang import program as prog

HOLD_S = 0.5  # a hold eases to a stop over this long
TELEOP = TeleopConstants()  # how operator input moves a tool or a held object
# Three or more robots holding one part follow the operator's changes of speed less quickly
# than a pair (full speed within 1 s): the more holders, the more a change of speed squeezes.
TELEOP_GROUP = dataclasses.replace(TELEOP, accel_m_per_s2=0.1, turn_accel_rad_per_s2=0.3)


@dataclass
class Heads:
    """What one state added: its modules (to remove on leaving) and who answers for what."""

    modules: list[Module] = field(default_factory=list)
    links: list = field(default_factory=list)
    robots_of: dict[str, tuple[str, ...]] = field(default_factory=dict)  # module name → robots
    targets: dict[str, pin.SE3] = field(default_factory=dict)  # where each moving robot's tool goes
    teleops: dict[str, OperatedHead] = field(default_factory=dict)  # robot or object → its TELEOP head

    def add(self, chain: Chain, tails: set[str], robots: tuple[str, ...]) -> None:
        for m in chain.modules:
            if m.name not in tails:
                self.modules.append(m)
                self.robots_of[m.name] = robots
        self.links.extend(link for link in chain.links if link.down.split(".")[0] not in tails)


def _kept_off_obstacles(chain: Chain, name: str, cell: Cell, size_m) -> Chain:
    """The group's chain with a KEEP-OUT per fixed obstacle between its KBI and its DUAL-KINs:
    the held part is stopped short of the table like a robot's links are."""
    upstream = f"{name}_kbi.down"
    (first,) = [link for link in chain.links if link.down == upstream]
    links = [link for link in chain.links if link is not first]
    modules = list(chain.modules)
    for o in cell.spec.obstacles:
        keep = KeepOut(
            f"{name}_keep_{o.name}", KeepOutConstants(Obstacle.of_box(o), tuple(s / 2 for s in size_m))
        )
        modules.append(keep)
        links.append(LinkSpec(upstream, f"{keep.name}.up", first.delay_fwd, first.delay_back))
        upstream = f"{keep.name}.down"
    links.append(LinkSpec(upstream, first.up))
    return Chain(modules, links)


def working_together(state: prog.State, cell: Cell) -> set[frozenset[str]]:
    """Pairs of robots a clearance must not keep apart in ``state``: one group, one object."""
    near: dict[str, set[str]] = {}  # object → robots holding it, gripping it or going to it
    for r, g in cell.grasps.items():
        near.setdefault(g.obj.name, set()).add(r)
    for b in state.behaviours:
        if isinstance(b, prog.Coordinated):
            near.setdefault(b.obj, set()).update(b.robots)
        elif isinstance(b, prog.Grip):
            near.setdefault(b.obj, set()).add(b.robot)
        elif isinstance(b, prog.Move) and b.target.obj is not None:
            near.setdefault(b.target.obj, set()).add(b.robot)
    return {frozenset((a, b)) for rs in near.values() for a in rs for b in rs if a < b}


def tool_target(target: prog.ToolTarget, cell: Cell) -> pin.SE3:
    """Where a tool target is now (a grasp point follows its object)."""
    if target.X_W is not None:
        return target.X_W
    X = cell.object(target.obj).pose_W() * cell.object(target.obj).spec.grasps[target.grip]
    return pin.SE3(X.rotation, X.translation + [0.0, 0.0, target.above_m])


def heads_for(
    state: prog.State,
    program: prog.Program,
    cell: Cell,
    tails: Tails,
    k: int,
    robots: tuple[str, ...] | None = None,
) -> Heads:
    """The heads of ``state`` for ``robots`` (default: all; ``k`` makes names unique to this entry)."""
    heads = Heads()
    busy: set[str] = set()
    for b in state.behaviours:
        if isinstance(b, prog.Coordinated):
            b = _led(b, cell)
            arms = [tails.arms[r] for r in b.robots]
            declared = [program.objects[b.obj].grips[g] for g in b.grips]
            grasps = measured_grasps(arms, declared)
            if b.teleop or b.X_W is None:  # hold the object where it is (or let the operator move it)
                i = _trusted(cell, b.robots)
                target, duration = tails.tool_W(b.robots[i]) * declared[i].inverse(), HOLD_S
            else:
                target, duration = b.X_W, b.duration_s
            rate = group_yield_rate_per_s(len(b.robots), delayed=tails.delayed)
            for r in b.robots:
                tails.yield_rate(r, rate)
            chain = coordinated(
                f"{b.obj}{k}",
                arms,
                grasps,
                target_W=target,
                duration_s=duration,
                timing=_stop(tails, b.robots) if b.X_W is None and not b.teleop else Timing.MIN_JERK,
                tails=[tails.pairs[r] for r in b.robots],
                teleop=(TELEOP_GROUP if len(b.robots) > 2 else TELEOP) if b.teleop else None,
                internal_absorption=junction_absorption(len(b.robots), delayed=tails.delayed),
            )
            if program.clearance_m is not None:
                chain = _kept_off_obstacles(chain, f"{b.obj}{k}", cell, program.objects[b.obj].size_m)
            heads.add(chain, tails.names, b.robots)
            busy.update(b.robots)
            if b.teleop:
                heads.teleops[b.obj] = chain.modules[0]
        elif isinstance(b, prog.Move):
            target = tool_target(b.target, cell)
            heads.add(_own(tails, b.robot, target, b.duration_s, k), tails.names, (b.robot,))
            heads.targets[b.robot] = target
            busy.add(b.robot)
        elif isinstance(b, prog.Teleop):
            chain = _own(tails, b.robot, tails.tool_W(b.robot), HOLD_S, k, teleop=TELEOP)
            heads.add(chain, tails.names, (b.robot,))
            heads.teleops[b.robot] = chain.modules[0]
            busy.add(b.robot)
    idle = [r for r in (program.robots if robots is None else robots) if r not in busy]
    letting_go = {b.robot for b in state.behaviours if isinstance(b, prog.Release)}
    for obj, group in _sharing(cell, [r for r in idle if r not in letting_go]).items():
        # robots that hold one object and are told to hold hold it together, not each on its own
        grips = tuple(cell.grasps[r].grasp for r in group)
        hold = prog.State("hold", (prog.Coordinated(group, obj, grips, None, 0.0, "where it is"),), (), None)
        heads = _merge(heads, heads_for(hold, program, cell, tails, k, group))
        busy.update(group)
    for r in idle:
        if r not in busy:  # hold, grip, release, or not mentioned: stay put
            tails.yield_rate(r, ALONE_YIELD_PER_S)
            heads.add(
                _own(tails, r, tails.tool_W(r), HOLD_S, k, timing=_stop(tails, (r,))), tails.names, (r,)
            )
    return heads


def _led(b: prog.Coordinated, cell: Cell) -> prog.Coordinated:
    """The group with its robots of fewer than six joints first: one that cannot turn the part
    every way leads the DUAL-KINs in series, the others conform to it (a 4-axis gantry last in
    the series swayed with the PUMAs at the end of a carry: 48 N on a 25 kg pipe; first, 21 N)."""
    dof = [cell.robot(r).model.dof for r in b.robots]
    order = sorted(range(len(b.robots)), key=lambda i: dof[i] >= 6)
    if order == list(range(len(b.robots))):
        return b
    return dataclasses.replace(
        b, robots=tuple(b.robots[i] for i in order), grips=tuple(b.grips[i] for i in order)
    )


def _stop(tails: Tails, robots: tuple[str, ...]) -> Timing:
    """A hold brings the motion under way to rest, unless one of its robots cannot follow:
    then it holds at once, where it is."""
    return Timing.MIN_JERK if tails.unable.intersection(robots) else Timing.STOP


def _trusted(cell: Cell, robots: tuple[str, ...]) -> int:
    """The first of ``robots`` whose joint measurement can be trusted (no encoder fault):
    where it holds the object is where the object is."""
    return next((i for i, r in enumerate(robots) if cell.robot(r).measuring), 0)


def _sharing(cell: Cell, robots: list[str]) -> dict[str, tuple[str, ...]]:
    """Objects that two or more of ``robots`` hold now, with their holders."""
    by_object: dict[str, list[str]] = {}
    for r in robots:
        if r in cell.grasps:
            by_object.setdefault(cell.grasps[r].obj.name, []).append(r)
    return {o: tuple(rs) for o, rs in by_object.items() if len(rs) > 1}


def _merge(a: Heads, b: Heads) -> Heads:
    return Heads(
        a.modules + b.modules,
        a.links + b.links,
        {**a.robots_of, **b.robots_of},
        {**a.targets, **b.targets},
        {**a.teleops, **b.teleops},
    )


def _own(
    tails: Tails,
    robot: str,
    target: pin.SE3,
    duration_s: float,
    k: int,
    teleop=None,
    timing: Timing = Timing.MIN_JERK,
) -> Chain:
    arm = tails.arms[robot]
    return autonomous(
        arm,
        target_W=target,
        duration_s=duration_s,
        timing=timing,
        tail=tails.pairs[robot],
        name=f"{robot}{k}",
        teleop=teleop,
    )
