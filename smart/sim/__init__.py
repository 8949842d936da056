"""The simulated work cell: pybullet robots driven by the SMART network."""

from smart.sim.cell import CELLS, CellSpec, RobotPlacement, Runway, cell_named, sandia, with_model, with_q0
from smart.sim.grasp import Grasp, GripSpec
from smart.sim.objects import BoxSpec, SimObject
from smart.sim.servo import ServoGains
from smart.sim.sim_robot import SimRobot
from smart.sim.world import Mode, World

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
    "with_q0",
]
