"""SMART: a modular robot-control network whose modules talk through wave variables.

Any network of passive modules stays stable whatever the delays, sampling or
swaps; DUAL-KIN joins two robots (or, in series, more) to one held object.
"""

from typing import TYPE_CHECKING

from smart.lazy import lazy_names

if TYPE_CHECKING:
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
    from smart.geometry.kinematics import RobotModel, pose_error, solve_ik
    from smart.links import LinkSpec
    from smart.module import Module
    from smart.network import Network, NetworkEdit
    from smart.port import Port, PortSpec, PortState, Reference, Role, Space
    from smart.robot import IdealRobot, JointCommand, JointState, Robot
    from smart.trajectory import JointTrajectory, OffsetTrajectory, PoseTrajectory, Timing

_WHERE = {
    "Arm": "smart.chains",
    "Chain": "smart.chains",
    "ConstantsError": "smart.errors",
    "Event": "smart.events",
    "EventKind": "smart.events",
    "IdealRobot": "smart.robot",
    "Impedances": "smart.chains",
    "JointCommand": "smart.robot",
    "JointState": "smart.robot",
    "JointTrajectory": "smart.trajectory",
    "LinkSpec": "smart.links",
    "Module": "smart.module",
    "Network": "smart.network",
    "NetworkEdit": "smart.network",
    "OffsetTrajectory": "smart.trajectory",
    "Port": "smart.port",
    "PortConnectionError": "smart.errors",
    "PortSpec": "smart.port",
    "PortState": "smart.port",
    "PoseTrajectory": "smart.trajectory",
    "Reference": "smart.port",
    "Robot": "smart.robot",
    "RobotModel": "smart.geometry.kinematics",
    "RobotModelError": "smart.errors",
    "Role": "smart.port",
    "SmartError": "smart.errors",
    "Space": "smart.port",
    "Timing": "smart.trajectory",
    "TopologyError": "smart.errors",
    "UnknownNameError": "smart.errors",
    "arm_tail": "smart.chains",
    "autonomous": "smart.chains",
    "coordinated": "smart.chains",
    "pose_error": "smart.geometry.kinematics",
    "solve_ik": "smart.geometry.kinematics",
}
__getattr__, __dir__ = lazy_names(__name__, _WHERE)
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
