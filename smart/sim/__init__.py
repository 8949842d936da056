"""The simulated work cell: pybullet robots driven by the SMART network."""

from typing import TYPE_CHECKING

from smart.lazy import lazy_names

if TYPE_CHECKING:
    from smart.cells import (
        CELLS,
        BoxSpec,
        CellSpec,
        RobotPlacement,
        Runway,
        cell_named,
        sandia,
        with_model,
    )
    from smart.sim.grasp import Grasp, GripSpec
    from smart.sim.objects import SimObject
    from smart.sim.servo import ServoGains
    from smart.sim.sim_robot import SimRobot
    from smart.sim.world import Mode, World

_WHERE = {
    "BoxSpec": "smart.cells",
    "CELLS": "smart.cells",
    "CellSpec": "smart.cells",
    "Grasp": "smart.sim.grasp",
    "GripSpec": "smart.sim.grasp",
    "Mode": "smart.sim.world",
    "RobotPlacement": "smart.cells",
    "Runway": "smart.cells",
    "ServoGains": "smart.sim.servo",
    "SimObject": "smart.sim.objects",
    "SimRobot": "smart.sim.sim_robot",
    "World": "smart.sim.world",
    "cell_named": "smart.cells",
    "sandia": "smart.cells",
    "with_model": "smart.cells",
}
__getattr__, __dir__ = lazy_names(__name__, _WHERE)
__all__ = [
    "CELLS",
    "BoxSpec",
    "CellSpec",
    "Grasp",
    "GripSpec",
    "Mode",
    "RobotPlacement",
    "Runway",
    "ServoGains",
    "SimObject",
    "SimRobot",
    "World",
    "cell_named",
    "sandia",
    "with_model",
]
