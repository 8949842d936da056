"""An object held by one robot or several: the squeeze on it, each holder's load from that
squeeze, and each holder's share of its weight, from the holders' wrist sensors."""

from __future__ import annotations

from math import degrees

import numpy as np

from smart.errors import SimError
from smart.gravity import G_MPS2
from smart.sim.bullet_capi import BulletAPI
from smart.sim.grasp import Grasp
from smart.sim.objects import SimObject

G = G_MPS2  # m/s², as pybullet's gravity is set


class HeldObject:
    """Who holds ``obj`` and where (object frame), kept until the next grasp or release.

    The squeeze's load on each holder is written to its row (``rows``) of ``loads``, the
    holders' ``excess_load`` arrays (`smart.sim.sim_robot.SimRobot`).

    The arithmetic is compiled (`smart.kernels.grasp`): the squeeze from the holders' wrist
    readings and tool positions, gathered where they are kept (the robots read their tools
    with their joints); the object's pose, for the payload shares, is read through pybullet's
    C API when the world has one (`smart.kernels.bullet`), else its module.
    """

    def __init__(
        self, obj: SimObject, grasps: list[Grasp], api: BulletAPI | None, loads: np.ndarray, rows: list[int]
    ) -> None:
        from smart.kernels import bullet, grasp  # here, not at the top: `smart check` never loads numba
        from smart.kernels.jit import Bound

        k = len(grasps)
        self.obj, self.grasps, self._api = obj, grasps, api
        self._kernels = grasp
        self.offsets_obj = np.array([g.X_obj_tool.translation for g in grasps]).reshape(-1, 3)
        self.parts_W = np.zeros((k, 6))  # the squeezing part of each holder's wrench
        self.by_robot = {g.robot.name: self.parts_W[i] for i, g in enumerate(grasps)}
        self._R_BW = np.array([g.robot.X_W_B.rotation.T for g in grasps]).reshape(-1, 3, 3)
        self._excess_B = np.zeros((k, 6))  # each holder's load from the squeeze, base axes
        self._loads, self._rows = loads, np.array(rows, dtype=np.int64)
        self.peak = np.zeros(1)  # the largest internal force (N), found each step
        self._readings = np.zeros(9 * k)  # the wrist readings (k×6), then the tools (k×3)
        self._wrenches, self._points = (
            self._readings[: 6 * k].reshape(k, 6),
            self._readings[6 * k :].reshape(k, 3),
        )
        self._weight = np.array([0.0, 0.0, obj.spec.mass_kg * G, 0.0, 0.0, 0.0])
        self._shares_W, self._shares_B = np.zeros((k, 6)), np.zeros((k, 6))
        # Each holder's rows of them, the same arrays every time: a robot given the same share
        # arrays keeps its bundle.
        self._share_rows = [(self._shares_W[i], self._shares_B[i]) for i in range(k)]
        self._share_points = np.empty((k, 3))  # scratch: where the holders are
        self._shares_given = False
        self._tick = -1  # the tick the squeeze was last found in
        self._all_sensed = False  # every holder's wrist read at least once
        self.arrays = self._bundle()  # what `smart.kernels.cell` takes too
        self._squeeze, self._shares = Bound(grasp.squeeze_held), Bound(grasp.shares_into)
        if api is not None:
            where = np.zeros(1, dtype=np.int64)
            self._c_pose = (api.table, api.handle, obj.body, where, np.zeros(3), np.eye(3))
            self._held_shares, self._read_pose = Bound(bullet.held_shares), Bound(bullet.read_pose)
            self._c_gaps = (*self._c_pose, *self._gap_arrays())
            self._held_gaps = Bound(bullet.held_gaps)

    def _bundle(self):
        """The arrays of the compiled squeeze (`smart.kernels.held_io.HeldIO`): the holders'
        wrist readings gathered where their guards keep them, their tools where they read them."""
        from smart.kernels.held_io import HeldIO
        from smart.kernels.layout import gather_rows

        k = len(self.grasps)
        wrenches = [(g.wrench_on_object_W(), 6 * i) for i, g in enumerate(self.grasps)]
        tools = [(g.robot.tool_W, 6 * k + 3 * i) for i, g in enumerate(self.grasps)]
        G = gather_rows(wrenches + tools)
        arrays = (self._wrenches, self._points, self.parts_W, self._R_BW, self._excess_B)
        return HeldIO(G, self._readings, *arrays, self._rows, self._loads, self.peak)

    def _gap_arrays(self) -> tuple:
        """What the compiled slip check takes after the part's pose (`smart.kernels.bullet.
        held_gaps`): each holder's tool pose and raw wrist reading gathered, each tool in the
        part's frame, room, the results."""
        from smart.kernels.bullet import WELD_GAP_SCRATCH
        from smart.kernels.layout import gather_rows

        k = len(self.grasps)
        sources, p_ot, R_ot = [], np.zeros((k, 3)), np.zeros((k, 3, 3))
        for i, g in enumerate(self.grasps):
            p_ot[i], R_ot[i], raw = g.gap_arrays
            sources += [(g.robot.tool_W, 18 * i), (g.robot.tool_R, 18 * i + 3), (raw, 18 * i + 12)]
        self._gaps = np.zeros((k, 3))
        return gather_rows(sources), np.zeros(18 * k), p_ot, R_ot, np.zeros(WELD_GAP_SCRATCH), self._gaps

    def weld_stretches(self) -> list[tuple[float, float, float]]:
        """Each holder's weld stretch (m, degrees) and pull (`Grasp.slipped` judges them), the
        part's pose read once for all."""
        if self._api is not None and all(g.sensor_fault is None for g in self.grasps):
            if not self._held_gaps.call(*self._c_gaps):
                raise self.unanswered()
            return [(m, degrees(rad), pull) for m, rad, pull in self._gaps.tolist()]
        placement = self.placement_W()
        return [(*g.stretch(placement), g.pull()) for g in self.grasps]

    def placement_W(self) -> tuple[np.ndarray, np.ndarray]:
        """Where the object is now: its centre and rotation, as pybullet has them (through its C
        API when there is one: the same bits)."""
        if self._api is None:
            return self.obj.placement_W()
        if not self._read_pose.call(*self._c_pose):
            raise self.unanswered()
        return self._c_pose[4], self._c_pose[5]

    def forget_api(self) -> None:
        self._api = None

    def unanswered(self) -> SimError:
        return SimError(f"object '{self.obj.name}': pybullet did not answer with its pose")

    def internal_W(self, tick: int) -> dict[str, np.ndarray]:
        """Per holder, the part of its wrench on the object that only squeezes (world axes, at
        its grasp): found once a tick from every holder's wrist sensor, with each holder's load
        from it (base axes, moments left out, into ``loads``); zero with a single holder, or
        for a weld that closed this tick (no reading yet)."""
        if tick != self._tick and len(self.grasps) > 1:  # one holder: nothing squeezes
            self._find_squeeze()
            self._tick = tick
        return self.by_robot

    def internal_force_N(self, tick: int) -> float:
        """The largest internal force at any of its grasps (`internal_W`)."""
        self.internal_W(tick)
        return float(self.peak[0])  # zero with one holder: nothing squeezes

    def found(self, tick: int) -> None:
        """The squeeze of ``tick`` was found by the cell's call over every held part
        (`smart.kernels.cell.sense_all`), every holder's wrist read first."""
        self._tick, self._all_sensed = tick, True

    def _find_squeeze(self) -> None:
        if not self._all_sensed:  # a holder that gripped this tick has no reading yet
            read = [i for i, g in enumerate(self.grasps) if g.sensed]
            self._all_sensed = len(read) == len(self.grasps)
            if not self._all_sensed:
                self._find_squeeze_among(read)
                return
        self._squeeze.call(self.arrays)

    def _find_squeeze_among(self, read: list[int]) -> None:
        """The squeeze among the holders ``read`` (their wrists read), none on the others."""
        self.parts_W[:], self._excess_B[:], self.peak[0] = 0.0, 0.0, 0.0
        self._loads[self._rows, :6] = 0.0
        if len(read) < 2:
            return
        points = np.array([self.grasps[i].robot.tool_W for i in read])
        wrenches = np.array([self.grasps[i].wrench_on_object_W() for i in read])
        parts, excess = np.empty((len(read), 6)), np.empty((len(read), 6))
        R_BW, rows = self._R_BW[read], self._rows[read]
        self._kernels.squeeze_excess(points, wrenches, parts, R_BW, excess, rows, self._loads, self.peak)
        self.parts_W[read], self._excess_B[read] = parts, excess

    def share_payload(self) -> None:
        """Each holder's feedforward share of the object's weight (minimum-norm split), given
        to its robot once (found again in place after)."""
        args = (
            self.offsets_obj,
            self._weight,
            self._share_points,
            self._shares_W,
            self._R_BW,
            self._shares_B,
        )
        if self._api is not None:
            if not self._held_shares.call(*self._c_pose, *args):
                raise self.unanswered()
        else:
            self._shares.call(*self.obj.placement_W(), *args)
        if not self._shares_given:
            for g, (w_W, w_B) in zip(self.grasps, self._share_rows, strict=True):
                g.robot.take_share(w_W, w_B)
            self._shares_given = True
