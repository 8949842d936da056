"""The compiled form of a checked ``.task`` file: what the task controller runs.

Every number is in SI units, every pose an SE3 in the world frame, every name
resolved.  Targets that depend on where an object is (a grasp point) are
resolved when their state is entered.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

import pinocchio as pin

from smart.cells import CellSpec


@dataclass(frozen=True)
class ObjectSpec:
    name: str
    size_m: tuple[float, float, float]
    mass_kg: float
    X_W: pin.SE3
    grips: dict[str, pin.SE3]


@dataclass(frozen=True)
class ToolTarget:
    """A fixed world pose, or an object's grasp point wherever the object is; raised ``above_m``."""

    label: str
    X_W: pin.SE3 | None = None
    obj: str | None = None
    grip: str | None = None
    above_m: float = 0.0


@dataclass(frozen=True)
class Hold:
    robot: str


@dataclass(frozen=True)
class Move:
    robot: str
    target: ToolTarget
    duration_s: float


@dataclass(frozen=True)
class Grip:
    robot: str
    obj: str
    grip: str


@dataclass(frozen=True)
class Release:
    robot: str


@dataclass(frozen=True)
class Coordinated:
    """Robots holding one object through DUAL-KIN; it moves to ``X_W`` (or stays, if None)."""

    robots: tuple[str, ...]
    obj: str
    grips: tuple[str, ...]
    X_W: pin.SE3 | None
    duration_s: float
    label: str
    teleop: bool = False  # the operator moves the object instead of a path


@dataclass(frozen=True)
class Teleop:
    """The operator moves a robot's tool."""

    robot: str


Behaviour = Hold | Move | Grip | Release | Coordinated | Teleop


class Who(Enum):
    STATE = "state"  # every behaviour of the state (``done``)
    ALL = "all"
    ANY = "any"
    ROBOT = "robot"
    REGION = "region"  # ``REGION finished``, in a parallel state


@dataclass(frozen=True)
class Happened:
    event: str  # done, grasped, released, slip, limit, fault, finished
    who: Who
    robot: str | None = None  # the robot, or the region for ``finished``


@dataclass(frozen=True)
class OperatorEvent:
    name: str


@dataclass(frozen=True)
class Sensor:
    sensor: str  # internal_force (of an object) or wrench (at a robot's wrist)
    subject: str
    compare: str
    threshold: float  # N


@dataclass(frozen=True)
class Either:
    left: Condition
    right: Condition


@dataclass(frozen=True)
class Both:
    left: Condition
    right: Condition


Condition = Happened | OperatorEvent | Sensor | Either | Both


@dataclass(frozen=True)
class Transition:
    target: str
    text: str  # as written, for logs
    condition: Condition | None = None
    after_s: float | None = None
    line: int = 0
    prompt: str | None = None  # a confirmation asked of the operator (fires on the event 'confirm')


@dataclass(frozen=True)
class State:
    name: str
    behaviours: tuple[Behaviour, ...]
    transitions: tuple[Transition, ...]
    final: str | None  # "success", "failure" or None
    line: int = 0
    uses: tuple[str, ...] = ()  # resources held while in this state
    regions: tuple[Region, ...] = ()  # a parallel state's regions, run at the same time

    @property
    def robots_moving(self) -> tuple[str, ...]:
        out: list[str] = []
        for b in self.behaviours:
            if isinstance(b, Move):
                out.append(b.robot)
            elif isinstance(b, Coordinated) and b.X_W is not None:
                out.extend(b.robots)
        return tuple(out)


@dataclass(frozen=True)
class Region:
    """States run side by side with the other regions of a parallel state, on its own robots."""

    name: str
    states: dict[str, State]
    initial: str
    robots: tuple[str, ...]


@dataclass(frozen=True)
class Program:
    name: str
    title: str
    path: str
    cell: CellSpec
    robots: tuple[str, ...]
    objects: dict[str, ObjectSpec]
    states: dict[str, State]
    initial: str
    resources: tuple[str, ...] = ()
    input_path: str | None = None  # the recorded operator input the file names (use input)
    clearance_m: float | None = None  # robots kept this far apart, and off the cell's obstacles

    def state(self, name: str) -> State:
        return self.states[name]
