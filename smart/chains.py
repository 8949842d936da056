"""Builders for the standard networks: one robot on its own, and N robots holding one object."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from smart.links import LinkSpec
from smart.module import Module
from smart.modules import (
    DualKin,
    DualKinConstants,
    FrameChange,
    FrameChangeConstants,
    Kbi,
    KbiConstants,
    Path,
    PathConstants,
    RobotJoints,
    RobotJointsConstants,
    RobotKin,
    RobotKinConstants,
    Teleop,
    TeleopConstants,
    joint_impedance,
)
from smart.robot import Robot
from smart.trajectory import OffsetTrajectory, PoseTrajectory, Timing
from smart.waves import task_impedance


@dataclass(frozen=True)
class Arm:
    """A robot placed in the world: ``X_W_B`` is its base pose."""

    robot: Robot
    X_W_B: pin.SE3 = field(default_factory=pin.SE3.Identity)

    @property
    def name(self) -> str:
        return self.robot.name


@dataclass(frozen=True)
class Impedances:
    """Task impedances shared by every task port of a chain (N·s/m, N·m·s/rad)."""

    B_t: float = 200.0
    B_r: float = 10.0


@dataclass
class Chain:
    """Modules and links of a sub-network, ready for `NetworkEdit` (``add`` and ``connect``)."""

    modules: list[Module]
    links: list[LinkSpec]

    def __add__(self, other: Chain) -> Chain:
        return Chain(self.modules + other.modules, self.links + other.links)

    def add_to(self, edit) -> None:
        edit.add(*self.modules)
        edit.links.extend(self.links)


DELAYED_GROUP_YIELD_PER_S = 30.0  # behind a delayed link, every group's holders yield this fast
DELAYED_JUNCTION_ABSORPTION = 0.3  # and each DUAL-KIN absorbs this share of the internal wave


def group_yield_rate_per_s(n_robots: int, *, delayed: bool = False) -> float:
    """How fast each robot of a group holding one object yields to the squeeze (s⁻¹).

    30 s⁻¹ for two robots, 5 s⁻¹ for three or more when the group's links have no delay (the
    local figures are measured with these); behind a delayed link (a served cell, paced) 30 s⁻¹
    for any group: the squeeze is then relieved beside the robots, not a round trip away.
    """
    if delayed:
        return DELAYED_GROUP_YIELD_PER_S
    return 30.0 if n_robots <= 2 else 5.0


def junction_absorption(n_robots: int, *, delayed: bool) -> float:
    """The share of the internal wave each DUAL-KIN absorbs (`smart.scattering.rigid_junction`):
    none when the robots' links have no delay (the paper's lossless junction: the internal
    wave's quick echo is what holds the grasps together), `DELAYED_JUNCTION_ABSORPTION` for a
    group of three or more behind a delayed link, where that echo would run a round trip late,
    back and forth.  A pair keeps the lossless junction: with it absorbing, a served pair left
    alone by a task that died was still drifting (0.002–0.007 rad/s) when the cell gave up on
    the task."""
    return DELAYED_JUNCTION_ABSORPTION if delayed and n_robots > 2 else 0.0


def arm_tail(
    arm: Arm, Z: Impedances = Impedances(), *, admittance_rate_per_s: float = 0.0
) -> tuple[RobotKin, RobotJoints]:
    """ROBOT-KIN and ROBOT-JOINTS of one robot, joint impedances matched at its present pose.

    ``admittance_rate_per_s > 0`` lets a robot that senses its wrist load yield to it.
    """
    q = arm.robot.measure().q
    Bj = joint_impedance(arm.robot.model, q, Z.B_t, Z.B_r)
    damping = arm.robot.model.ik_damping
    kin = RobotKin(f"{arm.name}_kin", arm.robot, RobotKinConstants(Bj, Z.B_t, Z.B_r, ik_damping=damping))
    jc = RobotJointsConstants(Bj, admittance_rate_per_s=admittance_rate_per_s)
    joints = RobotJoints(f"{arm.name}_joints", arm.robot, jc)
    return kin, joints


def _head(
    name: str, Z: Impedances, kbi: KbiConstants | None, teleop: TeleopConstants | None, **path_args
) -> tuple[Path | Teleop, Kbi]:
    """The head of a chain: PATH (or TELEOP) then a KBI whose damper matches the port impedance."""
    if teleop is not None:
        head: Path | Teleop = Teleop(f"{name}_teleop", dataclasses.replace(teleop, B_t=Z.B_t, B_r=Z.B_r))
    else:
        head = Path(f"{name}_path", PathConstants(tuple(task_impedance(Z.B_t, Z.B_r))), **path_args)
    k = Kbi(f"{name}_kbi", kbi or KbiConstants(B_t=Z.B_t, B_r=Z.B_r, damping_t=Z.B_t, damping_r=Z.B_r))
    return head, k


def autonomous(
    arm: Arm,
    *,
    target_W: pin.SE3 | None = None,
    trajectory: PoseTrajectory | OffsetTrajectory | None = None,
    start_s: float = 0.0,
    duration_s: float = 3.0,
    timing: Timing = Timing.MIN_JERK,
    Z: Impedances = Impedances(),
    kbi: KbiConstants | None = None,
    tail: tuple[RobotKin, RobotJoints] | None = None,
    name: str | None = None,
    teleop: TeleopConstants | None = None,
) -> Chain:
    """PATH → KBI → FRAME → ROBOT-KIN → ROBOT-JOINTS: one tool moved in world coordinates
    (with ``teleop``, a TELEOP head instead of the PATH: the operator moves it).

    The head's modules are named after ``name`` (default: the robot's name).
    """
    n = name or arm.name
    path, k = _head(
        n,
        Z,
        kbi,
        teleop,
        target=target_W,
        duration_s=duration_s,
        trajectory=trajectory,
        start_s=start_s,
        timing=timing,
    )
    frame = FrameChange(f"{n}_frame", FrameChangeConstants(arm.X_W_B, Z.B_t, Z.B_r))
    kin, joints = tail or arm_tail(arm, Z)
    modules: list[Module] = [path, k, frame, kin, joints]
    links = [
        LinkSpec(f"{path.name}.out", f"{n}_kbi.up"),
        LinkSpec(f"{n}_kbi.down", f"{n}_frame.world"),
        LinkSpec(f"{n}_frame.base", kin.name + ".task"),
        LinkSpec(kin.name + ".joint", joints.name + ".joint"),
    ]
    return Chain(modules, links)


def measured_grasps(arms: list[Arm], grasps: list[pin.SE3]) -> list[pin.SE3]:
    """The grasps as the robots really hold the object: the first as declared, the others
    from the measured tool poses relative to it.

    A rigid grasp is wherever the tools are when it closes; taking it from the
    measurement means a small calibration error between robots does not turn
    into a squeeze the moment the group forms.
    """
    tools = [a.X_W_B * a.robot.model.fk(a.robot.measure().q) for a in arms]
    X_W_obj = tools[0] * grasps[0].inverse()
    return [grasps[0]] + [X_W_obj.actInv(X) for X in tools[1:]]


def coordinated(
    name: str,
    arms: list[Arm],
    grasps: list[pin.SE3],
    *,
    target_W: pin.SE3 | None = None,
    trajectory: PoseTrajectory | OffsetTrajectory | None = None,
    start_s: float = 0.0,
    duration_s: float = 3.0,
    timing: Timing = Timing.MIN_JERK,
    command_point: pin.SE3 | None = None,
    Z: Impedances = Impedances(),
    kbi: KbiConstants | None = None,
    tails: list[tuple[RobotKin, RobotJoints]] | None = None,
    command_delay_ticks: int = 0,
    teleop: TeleopConstants | None = None,
    internal_absorption: float = 0.0,
) -> Chain:
    """PATH → KBI → N−1 DUAL-KINs in series → each robot's KIN → JOINTS.

    ``grasps[i]`` is robot i's tool frame in the object frame; the command
    point (default: the object frame's origin) is what the path moves.
    ``command_delay_ticks`` delays both directions of the KBI → junction link.
    ``internal_absorption``: each DUAL-KIN's (`DualKinConstants`; `junction_absorption`).
    """
    if len(arms) < 2 or len(arms) != len(grasps):
        raise ValueError(f"{name}: need ≥ 2 arms and one grasp each, got {len(arms)} and {len(grasps)}")
    g_p = command_point or pin.SE3.Identity()
    path, k = _head(
        name,
        Z,
        kbi,
        teleop,
        target=target_W,
        duration_s=duration_s,
        trajectory=trajectory,
        start_s=start_s,
        timing=timing,
    )
    modules: list[Module] = [path, k]
    d = command_delay_ticks
    links = [LinkSpec(f"{path.name}.out", f"{name}_kbi.up")]
    tails = tails or [arm_tail(a, Z) for a in arms]
    upstream, g_up = f"{name}_kbi.down", g_p
    n_junctions = len(arms) - 1
    for i in range(n_junctions):
        last = i == n_junctions - 1
        if last:
            g_t, X_W_t = grasps[i + 1], arms[i + 1].X_W_B
        else:
            rest = np.array([g.translation for g in grasps[i + 1 :]])
            g_t, X_W_t = pin.SE3(np.eye(3), rest.mean(axis=0)), pin.SE3.Identity()
        dk = DualKin(
            f"{name}_dual{i + 1}",
            DualKinConstants(
                g_n=grasps[i],
                g_t=g_t,
                g_p=g_up,
                X_W_n=arms[i].X_W_B,
                X_W_t=X_W_t,
                B_t=Z.B_t,
                B_r=Z.B_r,
                internal_absorption=internal_absorption,
            ),
        )
        modules.append(dk)
        delay = d if i == 0 else 0
        links.append(LinkSpec(upstream, f"{dk.name}.p", delay, delay))
        links.append(LinkSpec(f"{dk.name}.n", tails[i][0].name + ".task"))
        if last:
            links.append(LinkSpec(f"{dk.name}.t", tails[i + 1][0].name + ".task"))
        upstream, g_up = f"{dk.name}.t", g_t
    for kin, joints in tails:
        modules += [kin, joints]
        links.append(LinkSpec(kin.name + ".joint", joints.name + ".joint"))
    return Chain(modules, links)


def _tail_names(tails: list[tuple[RobotKin, RobotJoints]]) -> set[str]:
    return {m.name for pair in tails for m in pair}


def join(edit, name: str, arms: list[Arm], grasps: list[pin.SE3], tails, **head_args) -> Chain:
    """In an open `NetworkEdit`: replace each arm's own head by one coordinated group.

    The robots' ROBOT-KIN and ROBOT-JOINTS stay (they keep their state); the
    new head and junctions are primed from the motion under way.
    """
    for arm in arms:
        edit.remove(f"{arm.name}_path", f"{arm.name}_kbi", f"{arm.name}_frame")
    group = coordinated(name, arms, grasps, tails=tails, **head_args)
    kept = _tail_names(tails)
    edit.add(*[m for m in group.modules if m.name not in kept])
    edit.links.extend(link for link in group.links if link.down.split(".")[0] not in kept)
    return group


def split(edit, name: str, arms: list[Arm], tails, trajectories: list, **head_args) -> list[Chain]:
    """In an open `NetworkEdit`: dissolve group ``name`` into one autonomous chain per arm."""
    edit.remove(f"{name}_path", f"{name}_kbi", *[f"{name}_dual{i + 1}" for i in range(len(arms) - 1)])
    kept = _tail_names(tails)
    chains = []
    for arm, traj, tail in zip(arms, trajectories, tails, strict=True):
        chain = autonomous(arm, trajectory=traj, tail=tail, **head_args)
        edit.add(*[m for m in chain.modules if m.name not in kept])
        edit.links.extend(link for link in chain.links if link.down.split(".")[0] not in kept)
        chains.append(chain)
    return chains
