"""Geometry apart from the waves: frames and rotations (`frames`), a robot's kinematics through
Pinocchio (`kinematics`), the pose nearest a target over a robot's joint space (`nearest`), and
the grasp matrix of contacts on one body (`grasp_matrix`).  Names are imported on first use."""

from typing import TYPE_CHECKING

from smart.lazy import lazy_names

if TYPE_CHECKING:
    from smart.geometry.frames import DOWN, rotz, skew
    from smart.geometry.grasp_matrix import internal_force_N, internal_wrench, load_shares, payload_shares
    from smart.geometry.kinematics import RobotModel, pose_error, solve_ik
    from smart.geometry.nearest import Nearest, nearest

_WHERE = {
    **dict.fromkeys(("DOWN", "rotz", "skew"), "smart.geometry.frames"),
    **dict.fromkeys(
        ("internal_force_N", "internal_wrench", "load_shares", "payload_shares"),
        "smart.geometry.grasp_matrix",
    ),
    **dict.fromkeys(("RobotModel", "pose_error", "solve_ik"), "smart.geometry.kinematics"),
    **dict.fromkeys(("Nearest", "nearest"), "smart.geometry.nearest"),
}
__getattr__, __dir__ = lazy_names(__name__, _WHERE)
__all__ = [
    "DOWN",
    "Nearest",
    "RobotModel",
    "internal_force_N",
    "internal_wrench",
    "load_shares",
    "nearest",
    "payload_shares",
    "pose_error",
    "rotz",
    "skew",
    "solve_ik",
]
