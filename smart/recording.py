"""A Rerun recording of a run, off the control path: per-tick signals buffered in numpy and
sent in columns, events and state changes as they happen; timelines ``sim_time`` and ``tick``
only (no wall clock), so the same run gives the same file contents."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import rerun as rr

from smart import recording_scene as scene
from smart.errors import SmartError

ANIMATE_EVERY = 10  # recorded ticks per frame of the 3D cell
EYE_OFFSET_M = np.array([2.6, -2.6, 1.4])  # where the 3D view looks from, relative to what it looks at
SLOW_EVERY = 5  # recorded ticks per sample of the diagnostic signals (errors, waves, energies)


class RecordingError(SmartError):
    """The recording file cannot be written."""


def viewer_unavailable() -> str | None:
    """Why no Rerun viewer can be opened here (None: one can)."""
    import os
    import shutil
    import sys

    if shutil.which("rerun") is None and not (Path(sys.executable).parent / "rerun").exists():
        return "the 'rerun' viewer is not installed (pip install rerun-sdk)"
    if sys.platform.startswith("linux") and not (
        os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
    ):
        return "no display (DISPLAY and WAYLAND_DISPLAY are unset)"
    return None


def _blueprint(look_at_W: np.ndarray | None):
    """The cell, states and events on the left; signals and the network graph on the right."""
    import rerun.blueprint as rrb

    eye = None
    if look_at_W is not None:
        target = np.asarray(look_at_W, dtype=float)
        eye = rrb.EyeControls3D(position=target + EYE_OFFSET_M, look_target=target, eye_up=[0.0, 0.0, 1.0])
    plot = rrb.TimeSeriesView
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(
                rrb.Spatial3DView(origin="/", name="cell", eye_controls=eye),
                rrb.StateTimelineView(origin="/task", name="states"),
                rrb.TextLogView(origin="/events", name="events"),
                row_shares=[3, 1, 2],
            ),
            rrb.Vertical(
                rrb.Tabs(
                    plot(origin="/forces/internal", name="internal force (N)"),
                    plot(origin="/forces/grasps", name="grasp wrenches (N, N·m)"),
                ),
                rrb.Tabs(
                    plot(origin="/errors", name="tool errors (mm, deg)"),
                    plot(origin="/joints", name="joints (rad, m)"),
                ),
                rrb.Tabs(
                    plot(origin="/operator", name="operator (N, N·m; m/s, rad/s)"),
                    plot(origin="/clearance", name="clearance gaps (m)"),
                    plot(origin="/waves", name="reflected wave (√W)"),
                    plot(origin="/energy", name="link energy (J)"),
                ),
                rrb.GraphView(origin="/network", name="network"),
            ),
            column_shares=[3, 2],
        ),
        rrb.TimePanel(timeline="sim_time"),
    )


def _us(times_s: np.ndarray) -> np.ndarray:
    """Simulated times to whole microseconds: exact in the file, however the seconds were summed."""
    return np.round(times_s * 1e6).astype("timedelta64[us]")


class _Series:
    """One entity's rows of the batch under way, written in place, and the batch's indexes of
    the ticks they belong to."""

    __slots__ = ("at", "n", "rows")

    def __init__(self, width: int, capacity: int) -> None:
        self.rows = np.empty((capacity, width))
        self.at = np.empty(capacity, dtype=np.intp)
        self.n = 0

    def grow(self) -> None:
        """Room for as many rows again (more rows than a batch has ticks: not in a run)."""
        self.rows = np.concatenate([self.rows, np.empty_like(self.rows)])
        self.at = np.concatenate([self.at, np.empty_like(self.at)])


class Recorder:
    """Call `signal` (and `joints`, `pose`) for each entity every tick, then `end_tick`;
    `close` flushes everything.

    Signals are copied into per-entity buffers as they come and sent every ``flush_ticks``
    ticks (one `send_columns` per entity), so a run costs one small copy per signal a tick;
    ``every`` keeps one tick in ``every`` for bulky signals.
    An entity may come and go (a link that exists in some states): it is sent at the ticks
    it was given.
    """

    def __init__(
        self,
        path: str | Path | None,
        *,
        recording_id: str = "run",
        flush_ticks: int = 1000,
        every: int = 1,
        spawn: bool = False,
        look_at_W: np.ndarray | None = None,
    ):
        self.path = Path(path) if path is not None else None
        # No start-time property (wall clock): the same run gives the same file contents.
        self.rec = rr.RecordingStream("smart-tasks", recording_id=recording_id, send_properties=False)
        self.rec.set_log_time_enabled(False)
        self._open_sinks(spawn, _blueprint(look_at_W))
        self.rec.send_recording_name(recording_id)
        self.flush_ticks, self.every = flush_ticks, max(1, every)
        self._series: dict[str, _Series] = {}
        self._times: list[float] = []
        self._ticks: list[int] = []
        self._closed = False
        self._robots: dict[str, list] = {}  # robot → its URDF joints, in the model's order
        self._grips: dict[str, dict[str, pin.SE3]] = {}
        self._entity: dict[str, str] = {}  # a robot's or object's animated entity, named once

    def _open_sinks(self, spawn: bool, blueprint) -> None:
        sinks = []
        if self.path is not None:
            try:
                self.path.parent.mkdir(parents=True, exist_ok=True)
                self.path.touch()
            except OSError as err:
                raise RecordingError(f"cannot write {self.path}: {err.strerror}") from err
            sinks.append(rr.FileSink(str(self.path)))
        if spawn:
            if (why := viewer_unavailable()) is not None:
                raise RecordingError(f"cannot open a Rerun viewer: {why}")
            rr.spawn(connect=False, hide_welcome_screen=True)
            sinks.append(rr.GrpcSink())
        if not sinks:
            raise RecordingError("a recording needs a file, a viewer, or both")
        self.rec.set_sinks(*sinks, default_blueprint=blueprint)

    # -- the cell -------------------------------------------------------------------
    def robot(self, name: str, urdf: str, X_W_B: pin.SE3, joint_names: list[str]) -> None:
        """A robot of the cell in 3D, from its URDF, on its base; animated by `joints`."""
        self._robots[name] = scene.log_robot(self.rec, name, urdf, X_W_B, joint_names)
        self._entity[name] = f"joints/{name}/q"

    def box(self, name, size_m, rgba, X_W: pin.SE3, grips: dict[str, pin.SE3], fixed: bool = False) -> None:
        """An object of the cell: a ``fixed`` obstacle at ``X_W``, or a part placed by `pose`."""
        scene.log_box(self.rec, name, size_m, rgba, X_W, grips, fixed)
        self._grips[name] = grips
        self._entity[name] = f"/tf/objects/{name}"

    def joints(self, robot: str, q) -> None:
        """This tick's joint values of a robot added with `robot` (plotted and animated)."""
        self.signal(self._entity[robot], q)

    def pose(self, obj: str, row: np.ndarray) -> None:
        """This tick's pose of an object added with `box` (animated with the robots): its centre
        and its rotation as a quaternion ``[x, y, z, qx, qy, qz, qw]``."""
        self.signal(self._entity[obj], row)

    def holders(self, t_s: float, tick: int, obj: str, held_by: dict[str, str]) -> None:
        """Who holds which grasp point of ``obj`` from now on."""
        self._at(t_s, tick)
        scene.log_grips(self.rec, obj, self._grips[obj], held_by)

    def plan(self, t_s: float, tick: int, key: str, points_W: np.ndarray | None) -> None:
        """The path ``key`` follows from now on (None: no path)."""
        self._at(t_s, tick)
        scene.log_plan(self.rec, key, points_W)

    # -- signals --------------------------------------------------------------------
    def signal(self, entity: str, values: float | np.ndarray) -> None:
        """This tick's value(s) of ``entity`` (copied), the same number of values every time;
        a tick that `keeps` nothing records nothing."""
        s = self._series.get(entity)
        if s is None:
            s = self._series[entity] = _Series(np.size(values), self.flush_ticks)
        n = s.n
        if n == len(s.at):
            s.grow()
        s.rows[n] = values
        s.at[n] = len(self._ticks)
        s.n = n + 1

    def keeps(self, tick: int, slow: bool = False) -> bool:
        """Whether this tick's signals are kept (one tick in ``every``, or in ``every·SLOW_EVERY``
        for the ``slow`` ones): skip computing them if not."""
        return tick % (self.every * SLOW_EVERY if slow else self.every) == 0

    def names(self, entity: str, names: list[str]) -> None:
        """Name the series of a multi-valued signal (its plot's legend)."""
        self.rec.log(entity, rr.SeriesLines(names=names), static=True)

    def end_tick(self, t_s: float, tick: int) -> None:
        if tick % self.every == 0:
            self._times.append(t_s)
            self._ticks.append(tick)
        if len(self._ticks) >= self.flush_ticks:
            self.flush()

    def flush(self) -> None:
        if not self._ticks:
            return
        times, ticks = _us(np.array(self._times)), np.array(self._ticks)
        for entity, s in self._series.items():
            if not s.n:
                continue
            at, values = s.at[: s.n], s.rows[: s.n]
            if entity.startswith("/tf/objects/"):
                self._send_poses(entity, times[at], ticks[at], values)
                continue
            index = [rr.TimeColumn("sim_time", duration=times[at]), rr.TimeColumn("tick", sequence=ticks[at])]
            self.rec.send_columns(entity, indexes=index, columns=rr.Scalars.columns(scalars=values))
            robot = entity.split("/")[1] if entity.startswith("joints/") and entity.endswith("/q") else None
            if robot in self._robots:
                self._send_joints(robot, times[at], ticks[at], values)
        for s in self._series.values():
            s.n = 0
        self._times, self._ticks = [], []

    def _frames(self, times: np.ndarray, ticks: np.ndarray) -> tuple[np.ndarray, list]:
        """The 3D cell moves at 1/ANIMATE_EVERY of the plots' rate, on ticks that are multiples."""
        keep = np.flatnonzero(ticks % (ANIMATE_EVERY * self.every) == 0)
        return keep, [
            rr.TimeColumn("sim_time", duration=times[keep]),
            rr.TimeColumn("tick", sequence=ticks[keep]),
        ]

    def _send_joints(self, robot: str, times, ticks, values) -> None:
        keep, frames = self._frames(times, ticks)
        if not len(keep):
            return
        for i, joint in enumerate(self._robots[robot]):
            columns = joint.compute_transform_columns(values[keep, i].tolist(), clamp=False)
            self.rec.send_columns(f"/tf/{robot}/{joint.name}", indexes=frames, columns=columns)

    def _send_poses(self, entity: str, times, ticks, values) -> None:
        keep, frames = self._frames(times, ticks)
        if len(keep):
            columns = scene.pose_columns(entity.rsplit("/", 1)[1], values[keep])
            self.rec.send_columns(entity, indexes=frames, columns=columns)

    # -- what happens ---------------------------------------------------------------
    def _at(self, t_s: float, tick: int) -> None:
        self.rec.set_time("sim_time", duration=_us(np.array([t_s]))[0])
        self.rec.set_time("tick", sequence=tick)

    def event(self, t_s: float, tick: int, text: str, warning: bool = False) -> None:
        self._at(t_s, tick)
        level = rr.TextLogLevel.WARN if warning else rr.TextLogLevel.INFO
        self.rec.log("events", rr.TextLog(text, level=level))

    def lane(self, lane: str, states: list[str], colors: list[int]) -> None:
        """A state timeline lane and how its states look (logged once, static)."""
        self.rec.log(
            f"task/{lane}",
            rr.StateConfiguration(values=states, colors=np.array(colors, dtype=np.uint32)),
            static=True,
        )

    def state(self, t_s: float, tick: int, lane: str, state: str) -> None:
        self._at(t_s, tick)
        self.rec.log(f"task/{lane}", rr.StateChange(state=state))

    def graph(
        self, t_s: float, tick: int, nodes: list[tuple[str, str]], edges: list[tuple[str, str]]
    ) -> None:
        """The network's modules (id, label) and links, as they are from this tick on."""
        self._at(t_s, tick)
        self.rec.log(
            "network",
            rr.GraphNodes(node_ids=[n for n, _ in nodes], labels=[label for _, label in nodes]),
            rr.GraphEdges(edges=edges, graph_type="directed"),
        )

    def close(self) -> None:
        """Send what is buffered and finish the file (safe to call twice, and after a crash)."""
        if self._closed:
            return
        self._closed = True
        self.flush()
        self.rec.flush()
        self.rec.disconnect()
