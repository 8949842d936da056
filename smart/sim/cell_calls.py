"""The cell's robots, welds and held parts driven, stepped and read in one compiled call a
tick, or one a phase (`smart.kernels.cell`), while every one is nominal; else the world
takes them one by one.

Both ways run the same kernels on the same arrays in the same order, so a run is the
same to the bit whichever is taken.
"""

from __future__ import annotations

from enum import Enum
from typing import TYPE_CHECKING

import numpy as np

from smart.robot import JointIO
from smart.sim.grasp import Grasp
from smart.sim.sim_robot import SimRobot

if TYPE_CHECKING:
    from smart.sim.world import World


class Ticked(Enum):
    """What `CellCalls.tick` did, and so what is left to do."""

    NOT_TAKEN = "not taken"  # nothing done: drive, step and read a phase at a time
    DRIVEN = "driven"  # a drive was not nominal (acted on): step and read
    READ = "read"  # stepped and read: act on the readings' codes
    ALL = "all"  # stepped and read, everything nominal


class Sensed(Enum):
    """What `CellCalls.sense` did, and so what is left to do."""

    NOT_TAKEN = "not taken"  # nothing read: read a robot and a weld at a time
    READ = "read"  # read: act on the readings' codes
    ALL = "all"  # read, everything nominal


class CellCalls:
    """The bundles of a world's robots, welds and held parts (`smart.kernels.cell.CellArrays`),
    made again whenever a robot's arrays or who holds what changed."""

    def __init__(self, world: World, enabled: bool = True) -> None:
        from smart.kernels import bullet, cell
        from smart.kernels.jit import Bound

        self._stale = bullet.STALE_KINEMATICS
        self._world = world
        self._enabled = enabled
        self._kernels = cell
        self._drive_all, self._sense_all = Bound(cell.drive_all), Bound(cell.sense_all)
        self._tick_all = Bound(cell.tick_all)
        self._key: tuple[int, int, int, int] | None = None
        self.driven = -1  # the tick whose drives went through one call, every one nominal

    def _current(self) -> bool:
        """The bundles made again if anything they hold changed; whether they were."""
        key = (JointIO.bindings, SimRobot.shares_rebundled, Grasp.faults_injected, self._world.grasp_revision)
        if key == self._key:
            return False
        self._make()
        self._key = key
        return True

    def _make(self) -> None:
        w, k = self._world, self._kernels
        self.robots = list(w.robots.values())
        self.grasps = list(w.grasps.values())
        self.held = [w.held(name) for name in w.squeezed]
        self._arrays = None
        usable = self._enabled and w.api is not None and self.robots
        if not usable or not all(r.compiled_io for r in self.robots):
            return  # pybullet's Python module: one by one
        robots = k.bundles([r.arrays() for r in self.robots], None)
        welds = k.bundles([g.arrays for g in self.grasps], _like("weld"))
        held = k.bundles([h.arrays for h in self.held], _like("held"))
        self.codes = np.zeros(len(self.robots) + len(self.grasps), dtype=np.int64)
        self._arrays = k.CellArrays(robots, welds, held, self.codes)
        # Every wrist read in the sensing call, unless a fault is injected in one's readings.
        self._sensing = all(g.sensor_fault is None for g in self.grasps)
        if self._sensing:
            for g in self.grasps:
                g.read_by_cell()

    def tick(self, dt_s: float) -> Ticked:
        """Every robot's drive, pybullet's step and every reading in one call (`smart.kernels.
        cell.tick_all`), and what is left for the caller to do (`Ticked`); drives that were
        not nominal are acted on here."""
        if not self._ready() or not self._sensing:
            return Ticked.NOT_TAKEN
        api, w = self._world.api, self._world
        code = self._tick_all.call(api.table, api.handle, self._arrays, dt_s)
        self.driven = w.tick
        if code == self._kernels.DRIVEN:
            self._drove(dt_s)
            return Ticked.DRIVEN
        return Ticked.ALL if code == self._kernels.TICKED else Ticked.READ

    def servo(self, dt_s: float) -> bool:
        """Every robot's drive in one call (False: not nominal, nothing done: one by one)."""
        if not self._ready():
            return False
        api, w = self._world.api, self._world
        if self._drive_all.call(api.table, api.handle, self._arrays, dt_s):
            self.driven = w.tick
        else:
            self._drove(dt_s)
        return True

    def _ready(self) -> bool:
        """The bundles current, and every robot nominal (`SimRobot.before_drive`: its gravity
        torque found on the way)."""
        self._current()
        return self._arrays is not None and all(r.before_drive() for r in self.robots)

    def _drove(self, dt_s: float) -> None:
        """What each drive of the one call returned that was not nominal, acted on as the robot
        would on its own; the readings may follow in one call if that was all done again."""
        stale = self._stale  # not a change of state: the drive done again
        codes = self.codes.tolist()
        done_again = all(code in (-1, stale) for code in codes[: len(self.robots)])
        self.driven = self._world.tick if done_again else -1
        for r, code in zip(self.robots, codes, strict=False):
            if code != -1:
                r.after_drive(code, dt_s)

    def sense(self) -> Sensed:
        """Every robot's joints, every weld's wrist reading and every held part's squeeze in one
        call, if this tick's drives went through one, all nominal, and nothing changed since:
        whether it was taken, and whether everything read was nominal (else the caller is to
        act on ``codes``)."""
        w = self._world
        # Who holds what is all that may change between a tick's drives and its readings.
        if self.driven != w.tick or not self._sensing or self._key[3] != w.grasp_revision:
            return Sensed.NOT_TAKEN
        api = w.api
        return Sensed.ALL if self._sense_all.call(api.table, api.handle, self._arrays) else Sensed.READ


def _like(kind: str):
    """A bundle of ``kind`` on empty arrays, for a list of none (`smart.kernels.cell.bundles`)."""
    from smart.kernels.cell import empty_weld
    from smart.kernels.held_io import empty_held

    return empty_weld() if kind == "weld" else empty_held()
