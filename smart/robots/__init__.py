"""Robot parameter tables and their URDF."""

from smart.robots.catalog import CATALOG, par_gantry, puma560, puma760
from smart.robots.description import RobotDescription
from smart.robots.spec import JointSpec, JointType, RobotSpec, modified_dh, standard_dh
from smart.robots.urdf import to_urdf

__all__ = [
    "CATALOG",
    "JointSpec",
    "JointType",
    "RobotDescription",
    "RobotSpec",
    "modified_dh",
    "par_gantry",
    "puma560",
    "puma760",
    "standard_dh",
    "to_urdf",
]
