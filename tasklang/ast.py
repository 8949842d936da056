"""The syntax tree of a ``.task`` file: frozen dataclasses, each with its source position."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, fields, is_dataclass, replace


@dataclass(frozen=True)
class Pos:
    """Where a construct starts (1-based) and, where known, where it ends (the column after it)."""

    line: int
    column: int
    file: str = ""  # the included file it is in ("" for the main file)
    end_line: int = 0  # 0: only the start is known
    end_column: int = 0


@dataclass(frozen=True)
class Quantity:
    value: float
    unit: str | None
    pos: Pos


@dataclass(frozen=True)
class Vector:
    x: Quantity
    y: Quantity
    z: Quantity
    unit: str | None
    pos: Pos


@dataclass(frozen=True)
class WorldPose:
    """A position in the world, the tool's facing (``down`` unless ``up``) and a yaw."""

    at: Vector
    facing: str | None
    yaw: Quantity | None
    pos: Pos


@dataclass(frozen=True)
class RelativePose:
    """``obj.grip`` (a grasp point) or ``pose`` (a named pose), optionally ``above`` it."""

    name: str
    part: str | None
    above: Quantity | None
    pos: Pos


Pose = WorldPose | RelativePose


@dataclass(frozen=True)
class GripPoint:
    name: str
    at: Vector
    facing: str | None
    pos: Pos
    yaw: Quantity | None = None  # the tool turned about the direction it approaches from


@dataclass(frozen=True)
class ObjectDecl:
    name: str
    size: tuple[Quantity, Quantity, Quantity] | None
    mass: Quantity | None
    at: Vector | None
    yaw: Quantity | None
    grips: tuple[GripPoint, ...]
    pos: Pos


@dataclass(frozen=True)
class PoseDecl:
    name: str
    pose: Pose
    pos: Pos


# -- behaviours ---------------------------------------------------------------
@dataclass(frozen=True)
class Hold:
    actor: str  # a robot or "all"
    pos: Pos


@dataclass(frozen=True)
class Move:
    actor: str
    target: Pose
    duration: Quantity
    pos: Pos


@dataclass(frozen=True)
class Grip:
    robot: str
    obj: str
    grip: str
    pos: Pos


@dataclass(frozen=True)
class Release:
    robot: str
    pos: Pos


@dataclass(frozen=True)
class Coordinate:
    robots: tuple[str, ...]
    obj: str
    pos: Pos


@dataclass(frozen=True)
class Carry:
    obj: str
    target: Pose
    duration: Quantity
    pos: Pos


@dataclass(frozen=True)
class Teleop:
    subject: str  # a robot (its tool) or an object a group coordinates
    pos: Pos


Behaviour = Hold | Move | Grip | Release | Coordinate | Carry | Teleop


# -- conditions -----------------------------------------------------------------
@dataclass(frozen=True)
class Happened:
    """``[who] event``: who is a robot, ``all``, ``any`` or None (everything in the state)."""

    who: str | None
    event: str
    pos: Pos


@dataclass(frozen=True)
class OperatorEvent:
    name: str
    pos: Pos


@dataclass(frozen=True)
class Sensor:
    sensor: str
    subject: str
    compare: str
    threshold: Quantity
    pos: Pos


@dataclass(frozen=True)
class Either:
    left: Condition
    right: Condition
    pos: Pos


@dataclass(frozen=True)
class Both:
    left: Condition
    right: Condition
    pos: Pos


Condition = Happened | OperatorEvent | Sensor | Either | Both


@dataclass(frozen=True)
class When:
    condition: Condition
    target: str
    pos: Pos
    target_pos: Pos


@dataclass(frozen=True)
class Confirm:
    """A transition that waits for the operator's confirmation (the event ``confirm``)."""

    prompt: str
    target: str
    pos: Pos
    target_pos: Pos


@dataclass(frozen=True)
class After:
    delay: Quantity
    target: str
    pos: Pos
    target_pos: Pos


Transition = When | After | Confirm


@dataclass(frozen=True)
class StateDecl:
    name: str
    initial: bool
    final: str | None  # None, "success" or "failure"
    behaviours: tuple[Behaviour, ...]
    transitions: tuple[Transition, ...]
    pos: Pos
    uses: tuple[str, ...] = ()
    regions: tuple[RegionDecl, ...] = ()  # a parallel state's regions


@dataclass(frozen=True)
class RegionDecl:
    name: str
    states: tuple[StateDecl, ...]
    pos: Pos


@dataclass(frozen=True)
class TaskFile:
    path: str
    source: str
    name: str | None
    title: str | None
    cell: str | None  # a built-in cell's name, or a cell file's path (``cell_file``)
    cell_pos: Pos | None
    resources: tuple[tuple[str, Pos], ...]
    objects: tuple[ObjectDecl, ...]
    poses: tuple[PoseDecl, ...]
    states: tuple[StateDecl, ...]
    lines: tuple[str, ...] = ()
    input: tuple[str, Pos] | None = None  # use input "file"
    clearance: Quantity | None = None  # clearance D: keep robots and obstacles apart
    included: dict[str, tuple[str, ...]] = field(default_factory=dict)  # path → its lines
    cell_file: bool = False  # use cell "FILE.toml"

    def line(self, n: int, file: str = "") -> str:
        lines = self.included.get(file, ()) if file else self.lines
        return lines[n - 1] if 0 < n <= len(lines) else ""


def map_positions(node, f: Callable[[Pos], Pos | None]):
    """A copy of a syntax-tree node (or a tuple of them) with every position ``p`` in it
    replaced by ``f(p)``."""
    if isinstance(node, Pos):
        return f(node)
    if isinstance(node, tuple):
        return tuple(map_positions(n, f) for n in node)
    if is_dataclass(node) and not isinstance(node, type):
        return replace(node, **{x.name: map_positions(getattr(node, x.name), f) for x in fields(node)})
    return node
