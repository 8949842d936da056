"""The names a state's behaviours and conditions are checked against (`Context`)."""

from __future__ import annotations

from smart.cells import CellSpec


class Context:
    """What a state's behaviours and conditions are checked against."""

    def __init__(
        self, cell: CellSpec, robots: list[str], objects, poses, states: list[str], resources: list[str]
    ) -> None:
        self.cell = cell
        self.robots = robots
        self.objects = objects
        self.poses = poses
        self.states = dict.fromkeys(states)  # in order, for suggestions; looked up by name
        self.resources = resources
