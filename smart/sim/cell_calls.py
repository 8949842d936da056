"""The cell's robots, welds and held parts driven and read in one compiled call a phase
(`smart.kernels.cell`) while every one is nominal; else the world takes them one by one.

Both ways run the same kernels on the same arrays in the same order, so a run is the
same to the bit whichever is taken.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from smart.robot import JointIO
from smart.sim.grasp import Grasp
from smart.sim.sim_robot import SimRobot

if TYPE_CHECKING:
    from smart.sim.world import World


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
        self._key: tuple[int, int, int, int] | None = None
        self._driven = -1  # the tick whose drives went through one call, every one nominal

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

    def servo(self, dt_s: float) -> bool:
        """Every robot's drive in one call (False: not nominal, nothing done: one by one)."""
        self._current()
        if self._arrays is None:
            return False
        for r in self.robots:
            if not r.before_drive():
                return False
        api, w = self._world.api, self._world
        if self._drive_all.call(api.table, api.handle, self._arrays, dt_s):
            self._driven = w.tick
            return True
        stale = self._stale  # not a change of state: the drive done again
        codes = self.codes.tolist()
        self._driven = w.tick if all(code in (-1, stale) for code in codes[: len(self.robots)]) else -1
        for r, code in zip(self.robots, codes, strict=False):
            if code != -1:
                r.after_drive(code, dt_s)
        return True

    def sense(self) -> bool | None:
        """Every robot's joints, every weld's wrist reading and every held part's squeeze in one
        call, if this tick's drives went through one, all nominal, and nothing changed since
        (None: not taken, nothing done); True when everything read was nominal, False when the
        caller is to act on ``codes``."""
        w = self._world
        # Who holds what is all that may change between a tick's drives and its readings.
        if self._driven != w.tick or not self._sensing or self._key[3] != w.grasp_revision:
            return None
        api = w.api
        return bool(self._sense_all.call(api.table, api.handle, self._arrays))


def _like(kind: str):
    """A bundle of ``kind`` on empty arrays, for a list of none (`smart.kernels.cell.bundles`)."""
    from smart.kernels.cell import empty_weld
    from smart.kernels.held_io import empty_held

    return empty_weld() if kind == "weld" else empty_held()
