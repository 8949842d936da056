"""The SMART modules, one per file."""

from smart.modules.clearance import Clearance, ClearanceConstants
from smart.modules.dual_kin import DualKin, DualKinConstants
from smart.modules.frame_change import FrameChange, FrameChangeConstants
from smart.modules.hold import Hold, HoldConstants
from smart.modules.kbi import Kbi, KbiConstants
from smart.modules.keep_out import KeepOut, KeepOutConstants
from smart.modules.obstacle import Obstacle
from smart.modules.path import Path, PathConstants
from smart.modules.raw_delay import RawDelay, RawDelayConstants
from smart.modules.robot_joints import RobotJoints, RobotJointsConstants
from smart.modules.robot_kin import RobotKin, RobotKinConstants, joint_impedance
from smart.modules.runway import Runway, RunwayConstants
from smart.modules.teleop import OperatedHead, Teleop, TeleopConstants
from smart.modules.wall import Wall, WallConstants

__all__ = [
    "Clearance",
    "ClearanceConstants",
    "DualKin",
    "DualKinConstants",
    "FrameChange",
    "FrameChangeConstants",
    "Hold",
    "HoldConstants",
    "Kbi",
    "KbiConstants",
    "KeepOut",
    "KeepOutConstants",
    "Obstacle",
    "OperatedHead",
    "Path",
    "PathConstants",
    "RawDelay",
    "RawDelayConstants",
    "RobotJoints",
    "RobotJointsConstants",
    "RobotKin",
    "RobotKinConstants",
    "Runway",
    "RunwayConstants",
    "Teleop",
    "TeleopConstants",
    "Wall",
    "WallConstants",
    "joint_impedance",
]
