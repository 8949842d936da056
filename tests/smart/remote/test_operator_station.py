"""A remote operator station (`smart teleop --remote`) driving a task's teleoperated state over a
wave link on loopback, 100 ms added each way: the beam moves as the operator asks, its squeeze
stays within the examples' bounds, the operator feels the robots push back and, at rest, the
push fades (stable); a second station is refused; a station that dies faults the task."""

from __future__ import annotations

import json
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest
from processes import ENV, free_port, smart, stop
from rrd import column, read_rrd
from task_sources import OPERATED

import tasklang
from smart.links.shim import Impairment
from smart.remote import RemoteOperator
from tasks.runner import RunOptions, run

# Paced on the wall clock, each with a process of its own: run alone (tests/conftest.py).
pytestmark = pytest.mark.alone

MOTION = """# up for 2 s, then along +y for 2 s, at full speed (0.1 m/s); then at rest
0.0  0 0 0 0 0 0
3.5  0 0 1 0 0 0
5.5  0 1 0 0 0 0
7.5  0 0 0 0 0 0
11.0 event placed
11.1 end
"""
WEIGHT_N = 20 * 9.81  # the beam the two PUMAs hold


def _files(tmp_path: Path) -> tuple[Path, Path]:
    (tmp_path / "op.input").write_text(MOTION)
    task = tmp_path / "op.task"
    task.write_text(OPERATED)
    return task, tmp_path / "op.input"


def _station(endpoint: str, recorded: Path, *extra: str) -> subprocess.Popen:
    cmd = smart("teleop", "--remote", endpoint, "--input", str(recorded), *extra)
    return subprocess.Popen(cmd, env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _operated_100_ms_away(task: Path, recorded: Path, tmp_path: Path, **options):
    """``task`` run here, a station playing ``recorded`` in a process of its own, 100 ms added
    each way: the run's summary, the station's exit status, stderr and report."""
    endpoint = f"tcp/127.0.0.1:{free_port()}"
    operator = RemoteOperator(endpoint, impairment=Impairment(delay_s=0.1), wait_s=60.0)
    station = _station(endpoint, recorded, "--link-delay", "100ms", "--json", str(tmp_path / "st.json"))
    try:
        summary = run(tasklang.load(task), RunOptions(operator=operator, **options))
    finally:
        operator.close()
        _, err = stop(station, 30.0)
    return summary, station.returncode, err, json.loads((tmp_path / "st.json").read_text())


def _beam_path(rrd: Path) -> np.ndarray:
    entities = read_rrd(rrd)
    return np.array([t[0] for t in column(entities["/tf/objects/beam"], "Transform3D:translation")])


@pytest.mark.slow
def test_a_station_100_ms_away_moves_the_beam_feels_the_push_back_and_settles(tmp_path):
    task, recorded = _files(tmp_path)
    rrd = tmp_path / "op.rrd"
    summary, code, err, report = _operated_100_ms_away(task, recorded, tmp_path, rerun=str(rrd))
    assert summary.outcome == "success", summary.log
    assert code == 0, err
    assert report["outcome"] == "success"
    (operated,) = report["operated"]
    felt = np.array(operated["felt_N_every_10_ticks"])  # every 10 ms from the task's 2.09 s
    moving, resting = felt[140:540], felt[-150:]  # 3.5-7.5 s; the last 1.5 s, at rest since 7.5 s
    assert moving.max() > 10.0, "the operator feels the robots push back"
    assert resting.max() < 0.5 * moving.max(), "at rest the push fades: no echo rings on the link"
    assert np.ptp(resting) < 5.0
    moved = _beam_path(rrd)[-1] - _beam_path(rrd)[0]
    assert moved == pytest.approx([0.0, 0.2, 0.2], abs=0.02), "the beam went where the operator drove it"
    (visit,) = [i for i, v in enumerate(summary.visits) if v.state == "operate"]
    peak, rms = summary.internal_by_visit[visit]["beam"]
    assert peak <= 0.15 * WEIGHT_N and rms <= 0.05 * WEIGHT_N


@pytest.mark.slow
def test_a_second_station_is_refused_and_a_station_that_dies_faults_the_task(tmp_path):
    task, recorded = _files(tmp_path)
    endpoint = f"tcp/127.0.0.1:{free_port()}"
    operator = RemoteOperator(endpoint, wait_s=60.0)
    first = _station(endpoint, recorded)
    assert operator.wait_for_station()
    second = _station(endpoint, recorded, "--wait", "30s")
    deadline = time.monotonic() + 60.0
    while second.poll() is None and time.monotonic() < deadline:
        operator.poll(set())  # the task answers hellos every tick; here, before it starts
        time.sleep(0.05)
    _, refused = stop(second, 5.0)
    t_killed: list[float] = []

    def probe(tick, ctl):
        if not t_killed and ctl.cell.t_s > 4.0:
            first.kill()
            t_killed.append(ctl.cell.t_s)

    try:
        summary = run(tasklang.load(task), RunOptions(operator=operator, probe=probe))
    finally:
        operator.close()
        stop(first, 10.0)
    assert second.returncode == 2, refused
    assert "refused this station: this task already has an operator station" in refused
    assert summary.outcome == "failure"
    assert any("no wave over the wire" in line for line in summary.log), "\n".join(summary.log)
    fault = next(line for line in summary.log if "no wave over the wire" in line)
    detected_s = float(fault.split("]")[0].strip("[ s"))
    assert 0.1 <= detected_s - t_killed[0] <= 0.2, fault  # the budget, and a sample or two


def test_a_station_with_no_task_says_so_and_exits_2(tmp_path):
    _, recorded = _files(tmp_path)
    start = time.monotonic()
    p = _station(f"tcp/127.0.0.1:{free_port()}", recorded, "--wait", "1s")
    _, err = stop(p, 30.0)
    assert p.returncode == 2
    assert "no task answered at tcp/127.0.0.1:" in err and "--operator" in err
    assert time.monotonic() - start < 20.0


@pytest.mark.slow
def test_the_paper_demos_nudge_from_a_station_100_ms_away_squeezes_within_the_local_bounds(tmp_path):
    """Its states before and after the nudge run as fast as the machine allows; the nudge keeps
    to the wall clock, as the operator does."""
    demo = Path(__file__).resolve().parents[3] / "examples"
    summary, code, err, report = _operated_100_ms_away(
        demo / "paper_demo.task", demo / "paper_demo.input", tmp_path
    )
    assert summary.outcome == "success", summary.log
    assert code == 0, err
    (operated,) = report["operated"]
    assert operated["peak_feedback_N"] > 10.0, "the operator feels the robots push back"
    for i, visit in enumerate(summary.visits):
        peak, rms = summary.internal_by_visit[i]["beam"]
        assert peak <= 0.15 * WEIGHT_N and rms <= 0.05 * WEIGHT_N, (visit.state, peak, rms)
    assert summary.wall_s < summary.sim_s, "only the nudge kept to the wall clock"
