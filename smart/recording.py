"""A Rerun recording of a run, off the control path: per-tick signals buffered in numpy and
sent in columns, events and state changes as they happen; timelines ``sim_time`` and ``tick``
only (no wall clock), so the same run gives the same file contents."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import rerun as rr

from smart.errors import SmartError

ANIMATE_EVERY = 10  # recorded ticks per frame of the 3D cell


class RecordingError(SmartError):
    """The recording file cannot be written."""


def _blueprint():
    """States and events on the left; forces, joints and the network graph on the right."""
    import rerun.blueprint as rrb

    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(
                rrb.Spatial3DView(origin="/", name="cell"),
                rrb.StateTimelineView(origin="/task", name="states"),
                rrb.TextLogView(origin="/events", name="events"),
                row_shares=[3, 1, 2],
            ),
            rrb.Vertical(
                rrb.TimeSeriesView(origin="/forces", name="internal force (N)"),
                rrb.TimeSeriesView(origin="/joints", name="joints (rad, m)"),
                rrb.GraphView(origin="/network", name="network"),
            ),
        ),
        rrb.TimePanel(timeline="sim_time"),
    )


class Recorder:
    """Call `signal` for each entity every tick, then `end_tick`; `close` flushes everything.

    Signals are sent every ``flush_ticks`` ticks (one `send_columns` per entity), so a run
    costs a few array appends a tick; ``every`` keeps one tick in ``every`` for bulky signals.
    """

    def __init__(
        self, path: str | Path, *, recording_id: str = "run", flush_ticks: int = 250, every: int = 1
    ):
        self.path = Path(path)
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
        except OSError as err:
            raise RecordingError(f"cannot write {path}: {err.strerror}") from err
        self.rec = rr.RecordingStream("smart-tasks", recording_id=recording_id)
        self.rec.set_log_time_enabled(False)
        self.rec.save(str(self.path), default_blueprint=_blueprint())
        self.flush_ticks, self.every = flush_ticks, max(1, every)
        self._values: dict[str, list[np.ndarray]] = {}
        self._times: list[float] = []
        self._ticks: list[int] = []
        self._pending: dict[str, np.ndarray] = {}
        self._closed = False
        self._robots: dict[str, list] = {}  # robot → its URDF joints, in the model's order

    def robot(self, name: str, urdf: str, X_W_B, joint_names: list[str]) -> None:
        """A robot of the cell in 3D, from its URDF, on its base; animated by `joints`."""
        import tempfile

        import rerun.urdf as ru

        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / f"{name}.urdf"
            path.write_text(urdf)
            tree = ru.UrdfTree.from_file_path(
                path,
                entity_path_prefix=f"cell_{name}",  # one path part: the URDF loader escapes "/"
                frame_prefix=f"{name}/",
                static_transform_entity_path=f"/tf_static/{name}",
            )
            tree.log_urdf_to_recording(self.rec)
        root = tree.root_link().name
        base = rr.Transform3D(
            translation=X_W_B.translation,
            mat3x3=X_W_B.rotation,
            parent_frame="world",
            child_frame=f"{name}/{root}",
        )
        self.rec.log(f"/tf_static/{name}_base", base, static=True)
        joints = {j.name: j for j in tree.joints()}
        self._robots[name] = [joints[n] for n in joint_names]

    def joints(self, robot: str, q) -> None:
        """This tick's joint values of a robot added with `robot` (plotted and animated)."""
        self.signal(f"joints/{robot}/q", q)

    def signal(self, entity: str, values) -> None:
        self._pending[entity] = np.atleast_1d(np.asarray(values, dtype=float))

    def end_tick(self, t_s: float, tick: int) -> None:
        if tick % self.every == 0:
            for entity, v in self._pending.items():
                self._values.setdefault(entity, []).append(v)
            self._times.append(t_s)
            self._ticks.append(tick)
        self._pending = {}
        if len(self._ticks) >= self.flush_ticks:
            self.flush()

    def flush(self) -> None:
        if not self._ticks:
            return
        n = len(self._ticks)
        times = [rr.TimeColumn("sim_time", duration=self._times), rr.TimeColumn("tick", sequence=self._ticks)]
        for entity, rows in self._values.items():
            if len(rows) != n:
                continue
            values = np.stack(rows)
            self.rec.send_columns(entity, indexes=times, columns=rr.Scalars.columns(scalars=values))
            robot = entity.split("/")[1] if entity.startswith("joints/") else None
            if robot in self._robots:  # the 3D cell moves at 1/ANIMATE_EVERY of the plots' rate
                keep = slice(None, None, ANIMATE_EVERY)
                frames = [
                    rr.TimeColumn("sim_time", duration=self._times[keep]),
                    rr.TimeColumn("tick", sequence=self._ticks[keep]),
                ]
                for i, joint in enumerate(self._robots[robot]):
                    columns = joint.compute_transform_columns(values[keep, i].tolist(), clamp=False)
                    self.rec.send_columns(f"/tf/{robot}/{joint.name}", indexes=frames, columns=columns)
        self._values, self._times, self._ticks = {}, [], []

    def _at(self, t_s: float, tick: int) -> None:
        self.rec.set_time("sim_time", duration=t_s)
        self.rec.set_time("tick", sequence=tick)

    def event(self, t_s: float, tick: int, text: str, warning: bool = False) -> None:
        self._at(t_s, tick)
        level = rr.TextLogLevel.WARN if warning else rr.TextLogLevel.INFO
        self.rec.log("events", rr.TextLog(text, level=level))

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
