"""Events raised by modules during a tick, for the task controller to act on."""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum


class EventKind(Enum):
    """What happened."""

    JOINT_LIMIT = "joint_limit"  # a joint reached a position limit and reflects
    VELOCITY_LIMIT = "velocity_limit"  # a joint command was clipped at its speed limit
    FORCE_SATURATED = "force_saturated"  # a KBI spring reached its force limit
    MOTION_DONE = "motion_done"  # a PATH finished its trajectory
    CONTACT = "contact"  # a WALL was touched
    FAULT = "fault"  # a module could not compute a valid output
    GRASPED = "grasped"  # a gripper closed on its grasp point
    RELEASED = "released"  # a gripper let go
    SLIP = "slip"  # a grasp was overstressed and let go
    CLEARANCE = "clearance"  # two robots were held apart at their clearance
    DEADMAN = "deadman"  # a TELEOP had no operator input for its dead-man time and holds


@dataclass(frozen=True)
class Event:
    """One event: what, where (module name), when, and the value involved."""

    kind: EventKind
    source: str
    t_s: float
    message: str
    value: float = 0.0

    def __str__(self) -> str:
        return f"[{self.t_s:8.3f} s] {self.kind.value} at {self.source}: {self.message}"
