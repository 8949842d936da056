"""SMART: a modular robot-control network whose modules talk through wave variables.

Any network of passive modules stays stable whatever the delays, sampling or
swaps; DUAL-KIN joins two robots (or, in series, more) to one held object.
"""

from smart.chains import Arm, Chain, Impedances, arm_tail, autonomous, coordinated
from smart.errors import (
    ConstantsError,
    PortConnectionError,
    RobotModelError,
    SmartError,
    TopologyError,
    UnknownNameError,
)
from smart.events import Event, EventKind
from smart.kinematics import RobotModel, pose_error, solve_ik
from smart.link import LinkSpec
from smart.module import Module
from smart.network import Network, NetworkEdit
from smart.port import Port, PortSpec, PortState, Reference, Role, Space
from smart.robot import IdealRobot, JointCommand, JointState, Robot
from smart.trajectory import JointTrajectory, OffsetTrajectory, PoseTrajectory, Timing

__all__ = [
    "Arm",
    "Chain",
    "ConstantsError",
    "Event",
    "EventKind",
    "IdealRobot",
    "Impedances",
    "JointCommand",
    "JointState",
    "JointTrajectory",
    "LinkSpec",
    "Module",
    "Network",
    "NetworkEdit",
    "OffsetTrajectory",
    "Port",
    "PortConnectionError",
    "PortSpec",
    "PortState",
    "PoseTrajectory",
    "Reference",
    "Robot",
    "RobotModel",
    "RobotModelError",
    "Role",
    "SmartError",
    "Space",
    "Timing",
    "TopologyError",
    "UnknownNameError",
    "arm_tail",
    "autonomous",
    "coordinated",
    "pose_error",
    "solve_ik",
]
