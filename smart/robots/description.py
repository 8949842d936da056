"""A robot as the cell's engines load it, whichever way it came: a catalog table or a URDF file."""

from __future__ import annotations

from dataclasses import dataclass

from smart.robots.spec import RobotSpec
from smart.robots.urdf import to_urdf


@dataclass(frozen=True)
class RobotDescription:
    """One URDF text that pybullet, Pinocchio and the recording all load (the chain from the
    base to ``tool_frame``; joints off it locked), what the robot may carry, where it starts.

    ``model`` names where it came from: a catalog model (``puma760``) or the URDF file as
    the cell file names it (``kuka_iiwa/model.urdf``).  ``home`` is in the URDF's units
    (rad, m), one value per joint of the chain; ``ik_damping`` is how its inverse kinematics
    is damped (`RobotModel.ik_damping`).
    """

    model: str
    urdf: str
    tool_frame: str
    payload_kg: float
    home: tuple[float, ...]
    notes: str = ""
    ik_damping: float = 1e-3

    @classmethod
    def from_spec(cls, spec: RobotSpec) -> RobotDescription:
        home = tuple(spec.home_q())
        return cls(
            spec.name, to_urdf(spec), spec.tool_frame, spec.payload_kg, home, spec.notes, spec.ik_damping
        )


__all__ = ["RobotDescription"]
