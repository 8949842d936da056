"""Robot parameter tables: the one source from which URDF, Pinocchio and pybullet models come."""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum

import numpy as np


class JointType(Enum):
    REVOLUTE = "revolute"
    PRISMATIC = "prismatic"


@dataclass(frozen=True)
class JointSpec:
    """One actuated joint and the link it moves.

    ``xyz``/``rpy`` place the joint frame in the previous link's frame (URDF
    ``origin``); the joint moves along or about ``axis`` of its own frame.
    Limits are in rad or m, speeds in rad/s or m/s, effort in N·m or N.
    ``mass_kg`` is the moved link's mass; its centre of mass sits halfway to
    the next joint (an estimate: see the table's notes).
    """

    name: str
    type: JointType
    xyz: tuple[float, float, float]
    rpy: tuple[float, float, float]
    lower: float
    upper: float
    velocity: float
    effort: float
    mass_kg: float
    axis: tuple[float, float, float] = (0.0, 0.0, 1.0)
    radius_m: float = 0.06


@dataclass(frozen=True)
class RobotSpec:
    """A whole robot: base link, joints in chain order, and the tool frame."""

    name: str
    joints: tuple[JointSpec, ...]
    tool_xyz: tuple[float, float, float]
    tool_rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)
    base_mass_kg: float = 100.0
    payload_kg: float = 0.0
    home: tuple[float, ...] = ()
    notes: str = ""
    tool_frame: str = field(default="tool0")
    ik_damping: float = 1e-3  # ROBOT-KIN's damped least squares (see `RobotModel.ik_damping`)

    @property
    def dof(self) -> int:
        return len(self.joints)

    def home_q(self) -> np.ndarray:
        return np.array(self.home if self.home else [0.0] * self.dof, dtype=float)


def modified_dh(
    alpha: float, a: float, d: float
) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """Joint origin for Craig's modified DH row ``(α_{i−1}, a_{i−1}, d_i)`` (rad, m)."""
    return (a, -d * np.sin(alpha), d * np.cos(alpha)), (alpha, 0.0, 0.0)


def standard_dh(
    alpha: float, a: float, d: float
) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """Origin of the *next* joint for a standard DH row ``(d_i, a_i, α_i)`` (rad, m)."""
    return (a, 0.0, d), (alpha, 0.0, 0.0)
