"""Every run can be recorded for Rerun; the file says what the run did, even when interrupted."""

import subprocess
import sys
from pathlib import Path

import pytest
from rerun.chunk import RrdReader
from task_sources import PARALLEL

import tasklang
from tasks.runner import RunOptions, run

RERUN = str(Path(sys.executable).parent / "rerun")


def _read(path: Path) -> dict[str, list[dict]]:
    """Entity path → its chunks, each as columns (name → values)."""
    out: dict[str, list[dict]] = {}
    for chunk in RrdReader(str(path)).store().stream().to_chunks():
        out.setdefault(chunk.entity_path, []).append(chunk.to_record_batch().to_pydict())
    return out


def _rows(chunks: list[dict]) -> int:
    return sum(len(c["tick"]) for c in chunks)


def _states(chunks: list[dict]) -> list[tuple[int, str]]:
    rows = [(t, s[0]) for c in chunks for t, s in zip(c["tick"], c["StateChange:state"], strict=True)]
    return sorted(rows)


def test_the_recording_holds_states_events_network_and_signals(tmp_path):
    path = tmp_path / "run.rrd"
    program = tasklang.check(tasklang.parse(PARALLEL, "bin.task"))
    s = run(program, RunOptions(rerun=str(path)))
    assert s.outcome == "success"
    entities = _read(path)
    for entity in ("/task/state", "/task/a", "/task/b", "/events", "/network", "/joints/puma_a/q"):
        assert entity in entities, sorted(entities)
    # The state timelines hold exactly the transitions the run made, at their ticks.
    expected = {lane: [] for lane in ("state", "a", "b")}
    for v in s.visits:
        lane = "state" if v.state in program.states else v.state[0]
        expected[lane].append((round(v.entered_s / 1e-3), v.state))
    for lane, rows in expected.items():
        assert _states(entities[f"/task/{lane}"]) == rows
    assert _rows(entities["/joints/puma_a/q"]) == round(s.sim_s / 1e-3) + 1
    changes = {round(v.entered_s / 1e-3) for v in s.visits}
    assert sorted(c["tick"][0] for c in entities["/network"]) == sorted(changes), "a graph at each change"
    assert all("log_time" not in c for chunks in entities.values() for c in chunks), "no wall-clock timeline"
    # The cell in 3D: each robot's URDF, its joints animated (one frame every ANIMATE_EVERY ticks).
    assert any(e.startswith("/cell_puma_a/") for e in entities) and any(
        e.startswith("/cell_puma_b/") for e in entities
    )
    frames = _rows(entities["/tf/puma_a/j1"])
    assert frames == pytest.approx(s.sim_s / 1e-3 / 10, abs=30)
    assert subprocess.run([RERUN, "rrd", "verify", str(path)], capture_output=True).returncode == 0


def test_an_interrupted_run_leaves_a_valid_recording(tmp_path):
    path = tmp_path / "stopped.rrd"
    program = tasklang.check(tasklang.parse(PARALLEL, "bin.task"))

    def interrupt(state, t_s, wall_s):
        if t_s >= 0.5:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run(program, RunOptions(rerun=str(path)), progress=interrupt)
    r = subprocess.run([RERUN, "rrd", "verify", str(path)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert _rows(_read(path)["/joints/puma_a/q"]) >= 500
