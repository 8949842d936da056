"""A cell served on its own (`CellServer`, `smart serve`) and a task run against it from another
process or machine (`RemoteCell`, `smart run --remote`): the robots' side of the network runs
beside the drives, the task's side where the task runs, and only wave links cross between."""

from smart.remote.client import RemoteCell, RemoteTails
from smart.remote.connect import Remote, connect_cell
from smart.remote.cut import Coupling, delayed_at_robots, robot_links
from smart.remote.errors import RemoteError
from smart.remote.lateness import Lateness
from smart.remote.operator import OperatorEnd, RemoteOperator
from smart.remote.server import CellServer, ServeOptions
from smart.remote.station import OperatorStation, StationReport

__all__ = [
    "CellServer",
    "Coupling",
    "Lateness",
    "OperatorEnd",
    "OperatorStation",
    "Remote",
    "RemoteCell",
    "RemoteError",
    "RemoteOperator",
    "RemoteTails",
    "ServeOptions",
    "StationReport",
    "connect_cell",
    "delayed_at_robots",
    "robot_links",
]
