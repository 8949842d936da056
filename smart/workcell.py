"""The seam between the task controller and a work cell: what the controller asks of a cell
(robots, the objects and their poses, grasp and release, internal forces, a step, the time,
events), as protocols.  The pybullet world (`smart.sim.World`) is one implementation; a
remote cell or a hardware cell is another, behind the same names."""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Protocol

import numpy as np
import pinocchio as pin

from smart.cells import BoxSpec, CellSpec
from smart.events import Event, EventKind
from smart.perturbation import Perturbation
from smart.robot import Robot

if TYPE_CHECKING:
    from smart.robot_side import Tails


class CellRobot(Robot, Protocol):
    """A robot of the cell: the network's `Robot`, on its base, and whether its brakes are on
    (the reason; '' while it servos)."""

    X_W_B: pin.SE3
    braked: str
    measuring: bool  # False once an encoder is found faulty


class CellObject(Protocol):
    """A box of the cell (a part or an obstacle) and where it is."""

    name: str
    spec: BoxSpec

    def pose_W(self) -> pin.SE3: ...

    def point_velocity_W(self, p_W: np.ndarray) -> tuple[np.ndarray, np.ndarray]: ...


class CellGrasp(Protocol):
    """A robot's hold on an object at one of its grasp points, and the wrench it applies."""

    robot: CellRobot
    obj: CellObject
    grasp: str

    def wrench_on_object_W(self) -> np.ndarray:
        """``[f; m]`` on the object at the grasp, world axes: the wrist's last plausible reading,
        one array updated in place after each step."""
        ...


class Cell(Protocol):
    """A work cell stepped at ``dt_s``; ``events`` collects what happened (grasped, released,
    slips, faults) until `drain_events`."""

    spec: CellSpec  # what the cell is made of: its robots, obstacles and runways
    dt_s: float
    t_s: float
    tick: int
    robots: Mapping[str, CellRobot]
    objects: Mapping[str, CellObject]
    grasps: Mapping[str, CellGrasp]
    grasp_revision: int
    events: list[Event]

    def robot(self, name: str) -> CellRobot: ...

    def object(self, name: str) -> CellObject: ...

    def add_object(self, spec: BoxSpec) -> CellObject: ...

    def grasp(self, robot: str, obj: str, grasp: str) -> CellGrasp: ...

    def release(self, robot: str, why: EventKind = EventKind.RELEASED, reason: str = "") -> None: ...

    def internal_force_N(self, obj: str) -> float: ...

    def internal_force_source(self, obj: str) -> np.ndarray:
        """One float: ``internal_force_N(obj)`` after each step, in place, until the next grasp or
        release (``grasp_revision`` changes)."""
        ...

    def step(self) -> None: ...

    def drain_events(self) -> list[Event]: ...

    def key_events(self) -> Mapping[int, int]:
        """The keys held and just pressed in the cell's window (pybullet's codes and states;
        none where it has no window)."""
        ...

    def robot_side(self, robots: tuple[str, ...], clearance_m: float | None) -> Tails:
        """The tails of ``robots`` (`smart.robot_side`): modules of the caller's network here,
        stand-ins for modules that run beside the drives in a served cell."""
        ...

    def close(self) -> None: ...


def open_cell(spec: CellSpec, *, gui: bool = False, perturbation: Perturbation | None = None) -> Cell:
    """The cell ``spec`` describes, simulated (pybullet; ``gui``: in a window), moved by
    ``perturbation`` (by default the one ``SMART_PERTURB`` asks for: `smart.perturbation`)."""
    from smart.sim.world import Mode, World

    return World(spec, mode=Mode.GUI if gui else Mode.DIRECT, perturbation=perturbation)


__all__ = ["Cell", "CellGrasp", "CellObject", "CellRobot", "open_cell"]
