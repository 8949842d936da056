"""The module catalogue behind `smart modules`: each kind with example ports and constants."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pinocchio as pin

from smart.geometry.frames import DOWN
from smart.module import Module
from smart.modules import (
    Clearance,
    ClearanceConstants,
    DualKin,
    DualKinConstants,
    FrameChange,
    FrameChangeConstants,
    Hold,
    HoldConstants,
    Kbi,
    KeepOut,
    KeepOutConstants,
    Obstacle,
    Path,
    PathConstants,
    RawDelay,
    RawDelayConstants,
    RobotJoints,
    RobotJointsConstants,
    RobotKin,
    RobotKinConstants,
    Runway,
    RunwayConstants,
    Teleop,
    TeleopConstants,
    Wall,
    WallConstants,
    joint_impedance,
)
from smart.waves import task_impedance


def _examples() -> list[Module]:
    from smart.geometry.kinematics import RobotModel
    from smart.robot import IdealRobot
    from smart.robots import puma760

    spec = puma760()
    robot = IdealRobot("puma760", RobotModel.from_spec(spec), spec.home_q())
    Bj = joint_impedance(robot.model, robot.q, 200.0, 10.0)
    B6 = tuple(task_impedance(200.0, 10.0))
    grasp = pin.SE3(DOWN, np.array([0.45, 0.0, 0.0]))
    joints = RobotJoints("robot_joints", robot, RobotJointsConstants(Bj))
    gantry = RobotJoints("gantry_joints", robot, RobotJointsConstants(Bj))
    table = Obstacle("table", pin.SE3(np.eye(3), np.array([1.3, 0.19, 0.4])), (0.3, 0.3, 0.4))
    makers: list[Callable[[], Module]] = [
        lambda: Path("path", PathConstants(B6), target=pin.SE3.Identity(), duration_s=1.0),
        lambda: Hold("hold", HoldConstants(B6)),
        lambda: Kbi("kbi"),
        lambda: FrameChange("frame", FrameChangeConstants(pin.SE3.Identity())),
        lambda: DualKin("dual_kin", DualKinConstants(g_n=grasp, g_t=grasp.inverse())),
        lambda: RobotKin("robot_kin", robot, RobotKinConstants(Bj)),
        lambda: joints,
        lambda: Runway("runway", joints, gantry, pin.SE3.Identity(), pin.SE3.Identity(), RunwayConstants()),
        lambda: Wall("wall", WallConstants(point_m=(0, 0, 0), normal=(0, 0, 1))),
        lambda: RawDelay("raw_delay", RawDelayConstants(100)),
        lambda: Teleop("teleop", TeleopConstants()),
        lambda: Clearance("clearance", [(joints, pin.SE3.Identity())], [], ClearanceConstants()),
        lambda: KeepOut("keep_out", KeepOutConstants(table, (0.6, 0.05, 0.05))),
    ]
    return [make() for make in makers]


def _fmt(value: object) -> str:
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, tuple):
        return "(" + ", ".join(_fmt(v) for v in value) + ")"
    if isinstance(value, pin.SE3):
        return "SE3(xyz=" + _fmt(tuple(float(x) for x in value.translation)) + ")"
    return str(getattr(value, "value", value))


def describe_modules() -> str:
    """Every module kind: what it is, its ports (direction, space, size, impedance), constants."""
    lines = []
    for m in _examples():
        doc = (type(m).__doc__ or "").strip().split("\n\n")[0].replace("\n", " ")
        passive = "passive" if m.PASSIVE else "active (a source)"
        lines.append(f"{m.KIND}  [{type(m).__name__}, {passive}]")
        lines.append(f"  {' '.join(doc.split())}")
        for p in m.ports.values():
            B = "[" + ", ".join(f"{b:g}" for b in p.B) + "]"
            lines.append(
                f"  port {p.name:6s} {p.spec.role.value:4s} {p.spec.space.value:5s} dim {p.dim}  "
                f"B = {B}  {p.spec.doc}"
            )
        consts = ", ".join(f"{k}={_fmt(v)}" for k, v in m.constants_dict().items())
        lines.append(f"  constants: {consts}")
        lines.append("")
    lines.append("Impedances shown are defaults; joint impedances are diag(Jᵀ B J) of a PUMA 760 at home.")
    return "\n".join(lines)
