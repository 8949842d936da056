"""A work cell as data: robots on their bases, fixed obstacles, shared runways.

Every base pose is in one world frame (z up, floor at z = 0); each robot's
chain works in its own base frame, and the network's frame changes join them.
"""

from __future__ import annotations

from dataclasses import dataclass
from math import pi

import numpy as np
import pinocchio as pin

from smart.errors import UnknownNameError
from smart.kinematics import rotz
from smart.robots import CATALOG
from smart.sim.objects import BoxSpec


@dataclass(frozen=True)
class RobotPlacement:
    """One robot of a cell: a catalog model on a base pose, starting at ``q0`` (default: home)."""

    name: str
    model: str
    X_W_B: pin.SE3
    q0: tuple[float, ...] | None = None
    optional: bool = False

    def __post_init__(self) -> None:
        if self.model not in CATALOG:
            raise UnknownNameError("robot model", self.model, CATALOG)


@dataclass(frozen=True)
class Runway:
    """Two gantries on one rail: joint ``axis`` of each runs along it; ``a`` stays below ``b``."""

    a: str
    b: str
    axis: int = 0
    clearance_m: float = 1.5


@dataclass(frozen=True)
class CellSpec:
    name: str
    robots: tuple[RobotPlacement, ...]
    obstacles: tuple[BoxSpec, ...] = ()
    runways: tuple[Runway, ...] = ()
    notes: str = ""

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
        return CellSpec(self.name, tuple(chosen), self.obstacles, runways, self.notes)


RUNWAY_ORIGIN = pin.SE3(np.eye(3), np.array([-2.0, -1.81, 3.5]))


def sandia() -> CellSpec:
    """The seed paper's laboratory: two PaR gantries on one runway, two PUMA 760s, a table.

    The PUMAs face each other across the table (2.6 m apart); the runway (8 m,
    along world x) is 3.5 m up, so either gantry reaches the table from above.
    The PUMA 560 stands at the table's side; it is optional.  The PUMA 760s
    start ready above the table's ends (tools 1.25 m up, pointing down), clear
    of anything placed on it.
    """
    X_W_table = pin.SE3(np.eye(3), np.array([1.3, 0.19, 0.4]))
    table = BoxSpec("table", (0.6, 0.6, 0.8), 0.0, X_W_table, rgba=(0.5, 0.5, 0.55, 1.0))
    ready = (0.0, -1.1157, -0.1084, 0.0, 1.2241, 0.0)  # tool 0.85 m out, 1.25 m up, pointing down
    robots = (
        RobotPlacement("puma_a", "puma760", pin.SE3.Identity(), ready),
        RobotPlacement("puma_b", "puma760", pin.SE3(rotz(pi), np.array([2.6, 0.38, 0.0])), ready),
        RobotPlacement("par_a", "par6", RUNWAY_ORIGIN, (3.3, 2.0, 0.9, 0.0, 0.0, 0.0)),
        RobotPlacement("par_b", "par6", RUNWAY_ORIGIN, (7.0, 2.0, 0.5, 0.0, 0.0, 0.0)),
        RobotPlacement(
            "puma_560",
            "puma560",
            pin.SE3(rotz(pi / 2), np.array([1.3, -1.1, 0.0])),
            optional=True,
        ),
    )
    return CellSpec(
        "sandia",
        robots,
        obstacles=(table,),
        runways=(Runway("par_a", "par_b", 0, 1.5),),
        notes="bases and runway placement estimated from the paper's description",
    )


CELLS = {"sandia": sandia}


def cell_named(name: str) -> CellSpec:
    if name not in CELLS:
        raise UnknownNameError("cell", name, CELLS)
    return CELLS[name]()


def with_model(cell: CellSpec, robot: str, model: str, q0: tuple[float, ...] | None = None) -> CellSpec:
    """The cell with one robot swapped for another catalog model on the same base (e.g. a
    PaR with its wrist removed: ``with_model(cell, "par_a", "par4")``)."""
    old = cell.robot(robot)
    new = RobotPlacement(robot, model, old.X_W_B, q0, old.optional)
    robots = tuple(new if r.name == robot else r for r in cell.robots)
    return CellSpec(cell.name, robots, cell.obstacles, cell.runways, cell.notes)


def with_q0(cell: CellSpec, q0: dict[str, np.ndarray]) -> CellSpec:
    """The cell with some robots' start joints replaced."""
    robots = tuple(
        RobotPlacement(r.name, r.model, r.X_W_B, tuple(float(x) for x in q0[r.name]), r.optional)
        if r.name in q0
        else r
        for r in cell.robots
    )
    return CellSpec(cell.name, robots, cell.obstacles, cell.runways, cell.notes)


__all__ = ["CELLS", "CellSpec", "RobotPlacement", "Runway", "cell_named", "sandia", "with_model", "with_q0"]
