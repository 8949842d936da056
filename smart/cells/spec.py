"""A work cell as data: robots on their bases, fixed obstacles, shared runways.

Every base pose is in one world frame (z up, floor at z = 0); each robot's
chain works in its own base frame, and the network's frame changes join them.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import pinocchio as pin

from smart.cells.box import BoxSpec
from smart.errors import UnknownNameError
from smart.robots import CATALOG, RobotDescription


@dataclass(frozen=True)
class RobotPlacement:
    """One robot of a cell: a robot (catalog table or URDF) on a base pose, starting at ``q0``
    (default: its home); ``servo_ratio`` overrides how stiff its servo is sized (`ServoGains`)."""

    name: str
    robot: RobotDescription
    X_W_B: pin.SE3
    q0: tuple[float, ...] | None = None
    optional: bool = False
    servo_ratio: float | None = None

    @property
    def model(self) -> str:
        return self.robot.model

    def start_q(self) -> np.ndarray:
        return np.array(self.q0 if self.q0 is not None else self.robot.home, dtype=float)


def catalog_robot(model: str) -> RobotDescription:
    """A catalog model (``puma760``, ``par4``, ...) as a robot description."""
    if model not in CATALOG:
        raise UnknownNameError("robot model", model, CATALOG)
    return RobotDescription.from_spec(CATALOG[model]())


@dataclass(frozen=True)
class Runway:
    """Two gantries on one rail: joint ``axis`` of each runs along it; ``a`` stays below ``b``."""

    a: str
    b: str
    axis: int = 0
    clearance_m: float = 1.5


@dataclass(frozen=True)
class CellSpec:
    """A cell: its robots, obstacles and runways; ``source`` is the file it was read from."""

    name: str
    robots: tuple[RobotPlacement, ...]
    obstacles: tuple[BoxSpec, ...] = ()
    runways: tuple[Runway, ...] = ()
    notes: str = ""
    source: str = ""

    def robot(self, name: str) -> RobotPlacement:
        for r in self.robots:
            if r.name == name:
                return r
        raise UnknownNameError("robot", name, [r.name for r in self.robots])

    def with_robots(self, names: list[str] | None) -> CellSpec:
        """The cell with only the named robots (default: all that are not optional)."""
        chosen = [r for r in self.robots if (not r.optional if names is None else r.name in names)]
        for n in names or []:
            self.robot(n)
        kept = {r.name for r in chosen}
        runways = tuple(w for w in self.runways if w.a in kept and w.b in kept)
        return replace(self, robots=tuple(chosen), runways=runways)


def with_model(cell: CellSpec, robot: str, model: str, q0: tuple[float, ...] | None = None) -> CellSpec:
    """The cell with one robot swapped for another catalog model on the same base (e.g. a
    PaR with its wrist removed: ``with_model(cell, "par_a", "par4")``)."""
    old = cell.robot(robot)
    new = replace(old, robot=catalog_robot(model), q0=q0, servo_ratio=None)
    return replace(cell, robots=tuple(new if r.name == robot else r for r in cell.robots))


__all__ = ["CellSpec", "RobotPlacement", "Runway", "catalog_robot", "with_model"]
