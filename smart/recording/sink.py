"""The Rerun side of a recording: the streams, the blueprint and every call into Rerun.

It runs in the recording's own process (`smart.recording.process`), fed by the
`smart.recording.Recorder` of the run, so that Rerun's encoding and its threads
never share a core with the control loop.  Poses arrive as 4×4 matrices.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import rerun as rr

from smart.recording import scene
from smart.recording.cadence import ANIMATE_EVERY

EYE_OFFSET_M = np.array([2.6, -2.6, 1.4])  # where the 3D view looks from, relative to what it looks at
POSE_ENTITY = "/tf/objects/"  # the animated entities of objects: rows of [x, y, z, qx, qy, qz, qw]
_Rows = tuple[str, np.ndarray, np.ndarray]  # an entity, the batch's ticks it has rows at, the rows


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


def _pose(H: np.ndarray) -> pin.SE3:
    return pin.SE3(np.asarray(H, dtype=float))


class RerunSink:
    """One recording stream writing to a file, a viewer, or both.

    Timelines ``sim_time`` (whole microseconds) and ``tick`` only, no wall clock
    and no start-time property: the same run gives the same file contents.
    """

    def __init__(
        self,
        path: str | None,
        recording_id: str,
        every: int,
        spawn: bool,
        look_at_W: np.ndarray | None,
    ) -> None:
        self.every = every
        self.rec = rr.RecordingStream("smart-tasks", recording_id=recording_id, send_properties=False)
        self.rec.set_log_time_enabled(False)
        sinks = []
        if path is not None:
            sinks.append(rr.FileSink(str(Path(path))))
        if spawn:
            rr.spawn(connect=False, hide_welcome_screen=True)
            sinks.append(rr.GrpcSink())
        self.rec.set_sinks(*sinks, default_blueprint=_blueprint(look_at_W))
        self.rec.send_recording_name(recording_id)
        self._robots: dict[str, list] = {}  # robot → its URDF joints, in the model's order
        self._grips: dict[str, dict[str, pin.SE3]] = {}

    # -- the cell -------------------------------------------------------------------
    def robot(self, name: str, urdf: str, H_W_B: np.ndarray, joint_names: list[str], entity: str) -> None:
        self._robots[entity] = scene.log_robot(self.rec, name, urdf, _pose(H_W_B), joint_names)

    def box(self, name, size_m, rgba, H_W: np.ndarray, grips: dict[str, np.ndarray], fixed: bool) -> None:
        self._grips[name] = {g: _pose(H) for g, H in grips.items()}
        scene.log_box(self.rec, name, size_m, rgba, _pose(H_W), self._grips[name], fixed)

    def holders(self, time_us: int, tick: int, obj: str, held_by: dict[str, str]) -> None:
        self._at(time_us, tick)
        scene.log_grips(self.rec, obj, self._grips[obj], held_by)

    def plan(self, time_us: int, tick: int, key: str, points_W: np.ndarray | None) -> None:
        self._at(time_us, tick)
        scene.log_plan(self.rec, key, points_W)

    # -- signals --------------------------------------------------------------------
    def names(self, entity: str, names: list[str]) -> None:
        self.rec.log(entity, rr.SeriesLines(names=names), static=True)

    def batch(self, times_us: np.ndarray, ticks: np.ndarray, series: list[_Rows]) -> None:
        """Each entity's rows, at the batch's ticks ``at`` (indexes into ``times_us``, ``ticks``)."""
        times = times_us.astype("timedelta64[us]")
        for entity, at, values in series:
            if entity.startswith(POSE_ENTITY):
                self._send_poses(entity, times[at], ticks[at], values)
                continue
            index = [rr.TimeColumn("sim_time", duration=times[at]), rr.TimeColumn("tick", sequence=ticks[at])]
            self.rec.send_columns(entity, indexes=index, columns=rr.Scalars.columns(scalars=values))
            if entity in self._robots:
                self._send_joints(entity, times[at], ticks[at], values)

    def _frames(self, times: np.ndarray, ticks: np.ndarray) -> tuple[np.ndarray, list]:
        """The 3D cell moves at 1/ANIMATE_EVERY of the plots' rate, on ticks that are multiples."""
        keep = np.flatnonzero(ticks % (ANIMATE_EVERY * self.every) == 0)
        return keep, [
            rr.TimeColumn("sim_time", duration=times[keep]),
            rr.TimeColumn("tick", sequence=ticks[keep]),
        ]

    def _send_joints(self, entity: str, times, ticks, values) -> None:
        keep, frames = self._frames(times, ticks)
        if not len(keep):
            return
        robot = entity.split("/")[1]
        for i, joint in enumerate(self._robots[entity]):
            columns = joint.compute_transform_columns(values[keep, i].tolist(), clamp=False)
            self.rec.send_columns(f"/tf/{robot}/{joint.name}", indexes=frames, columns=columns)

    def _send_poses(self, entity: str, times, ticks, values) -> None:
        keep, frames = self._frames(times, ticks)
        if len(keep):
            columns = scene.pose_columns(entity.rsplit("/", 1)[1], values[keep])
            self.rec.send_columns(entity, indexes=frames, columns=columns)

    # -- what happens ---------------------------------------------------------------
    def _at(self, time_us: int, tick: int) -> None:
        self.rec.set_time("sim_time", duration=np.timedelta64(time_us, "us"))
        self.rec.set_time("tick", sequence=tick)

    def event(self, time_us: int, tick: int, text: str, warning: bool) -> None:
        self._at(time_us, tick)
        level = rr.TextLogLevel.WARN if warning else rr.TextLogLevel.INFO
        self.rec.log("events", rr.TextLog(text, level=level))

    def lane(self, lane: str, states: list[str], colors: list[int]) -> None:
        self.rec.log(
            f"task/{lane}",
            rr.StateConfiguration(values=states, colors=np.array(colors, dtype=np.uint32)),
            static=True,
        )

    def state(self, time_us: int, tick: int, lane: str, state: str) -> None:
        self._at(time_us, tick)
        self.rec.log(f"task/{lane}", rr.StateChange(state=state))

    def graph(self, time_us: int, tick: int, nodes: list[tuple[str, str]], edges: list[tuple[str, str]]):
        self._at(time_us, tick)
        self.rec.log(
            "network",
            rr.GraphNodes(node_ids=[n for n, _ in nodes], labels=[label for _, label in nodes]),
            rr.GraphEdges(edges=edges, graph_type="directed"),
        )

    def close(self) -> None:
        """The file finished: everything logged flushed, the sinks closed, and Rerun shut down,
        which waits for the file's writer (a flush waits for what this thread logged to reach
        the sinks, not for the writer to write it; the process ends without Rerun's own
        shutdown at exit)."""
        self.rec.flush()
        self.rec.disconnect()
        rr.rerun_shutdown()
