"""Every run can be recorded for Rerun; the file says what the run did, even when interrupted."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from figures import readme
from rrd import column, read_rrd
from sigint import default_sigint
from task_sources import BASE, PARALLEL

import tasklang
from smart.geometry.kinematics import RobotModel
from smart.robots import CATALOG
from tasks.runner import RunOptions, run

RERUN = str(Path(sys.executable).parent / "rerun")
ROOT = Path(__file__).resolve().parents[2]


def _rows(chunks: list[dict]) -> int:
    return sum(len(c["tick"]) for c in chunks)


def _states(chunks: list[dict]) -> list[tuple[int, str]]:
    rows = [
        (t, s[0])
        for c in chunks
        if "tick" in c
        for t, s in zip(c["tick"], c["StateChange:state"], strict=True)
    ]
    return sorted(rows)


def test_the_recording_holds_states_events_network_and_signals(tmp_path):
    path = tmp_path / "run.rrd"
    program = tasklang.check(tasklang.parse(PARALLEL, "bin.task"))
    s = run(program, RunOptions(rerun=str(path)))
    assert s.outcome == "success"
    entities = read_rrd(path)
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
    assert sorted(t for c in entities["/network"] for t in c["tick"]) == sorted(changes), (
        "a graph at each change"
    )
    assert all("log_time" not in c for chunks in entities.values() for c in chunks), "no wall-clock timeline"
    # The cell in 3D: each robot's URDF, its joints animated (one frame every ANIMATE_EVERY ticks).
    assert any(e.startswith("/cell_puma_a/") for e in entities) and any(
        e.startswith("/cell_puma_b/") for e in entities
    )
    frames = _rows(entities["/tf/puma_a/j1"])
    assert frames == pytest.approx(s.sim_s / 1e-3 / 10, abs=30)
    assert subprocess.run([RERUN, "rrd", "verify", str(path)], capture_output=True).returncode == 0


def _X(translation, quaternion_xyzw) -> pin.SE3:
    return pin.XYZQUATToSE3(np.array([*translation, *quaternion_xyzw]))


@pytest.fixture(scope="module")
def carry(tmp_path_factory):
    """The base task (reach, grip, carry the beam together), recorded."""
    path = tmp_path_factory.mktemp("carry") / "carry.rrd"
    program = tasklang.check(tasklang.parse(BASE, "carry.task"))
    summary = run(program, RunOptions(rerun=str(path)))
    assert summary.outcome == "success"
    return program, read_rrd(path)


def test_robots_stand_on_their_bases_and_the_beam_starts_where_the_task_puts_it(carry):
    program, entities = carry
    for placement in program.cell.robots:
        (t,) = column(entities[f"/tf_static/{placement.name}_base"], "Transform3D:translation", True)
        assert np.allclose(t[0], placement.X_W_B.translation, atol=1e-6), placement.name
    (half,) = column(entities["/objects/beam"], "Boxes3D:half_sizes", True)
    assert np.allclose(half[0], np.array(program.objects["beam"].size_m) / 2, atol=1e-6)
    first = column(entities["/tf/objects/beam"], "Transform3D:translation")[0][0]
    assert np.allclose(first, program.objects["beam"].X_W.translation, atol=1e-6)


def test_the_beam_ends_where_the_task_carried_it_held_at_its_grasp_points(carry):
    program, entities = carry
    poses = entities["/tf/objects/beam"]
    translations = column(poses, "Transform3D:translation")
    quats = column(poses, "Transform3D:quaternion")
    X_W_beam = _X(translations[-1][0], quats[-1][0])
    (carry,) = program.states["lift"].behaviours
    raised = carry.X_W
    assert np.linalg.norm(X_W_beam.translation - raised.translation) < 5e-3
    assert np.degrees(np.linalg.norm(pin.log3(raised.rotation.T @ X_W_beam.rotation))) < 1.0
    # Each tool, from the recorded joints of the same frame, is at its grasp point.
    tick = sorted(t for c in poses if "tick" in c for t in c["tick"])[-1]
    for robot, grip in (("puma_a", "left"), ("puma_b", "right")):
        chunks = entities[f"/joints/{robot}/q"]
        q = next(v for c in chunks for t, v in zip(c["tick"], c["Scalars:scalars"], strict=True) if t == tick)
        placement = program.cell.robot(robot)
        model = RobotModel.from_spec(CATALOG[placement.model]())
        X_W_tool = placement.X_W_B * model.fk(np.array(q))
        X_W_grip = X_W_beam * program.objects["beam"].grips[grip]
        assert np.linalg.norm(X_W_tool.translation - X_W_grip.translation) < 5e-3, robot
    labels = column(entities["/objects/beam/grips"], "Points3D:labels")
    assert labels[-1] == ["left: puma_a", "right: puma_b"]
    plans = column(entities["/plans/puma_a\\+puma_b"], "LineStrips3D:strips")
    carried, after = plans[-2], plans[-1]
    assert np.linalg.norm(np.array(carried[0][-1]) - raised.translation) < 1e-3, "the carry's planned path"
    assert after == [], "no path once the carry is over"


def test_the_signals_a_user_needs_are_recorded_and_the_links_stay_passive(carry):
    _, entities = carry
    for entity in (
        "/errors/puma_a",
        "/joints/puma_a/qd_cmd",
        "/errors/puma_b",
        "/waves/puma_a",
        "/forces/internal/beam",
        "/forces/grasps/beam/puma_a",
        "/forces/grasps/beam/puma_b",
    ):
        assert entity in entities, entity
    links = [e for e in entities if e.startswith("/energy/")]
    assert "/energy/puma_a/kin.joint-joints.joint" in links and any("dual1.p" in e for e in links)
    lowest = {e: min(v[0] for v in column(entities[e], "Scalars:scalars")) for e in links}
    # A link gives back no more than it took in plus the waves it was primed with, ½·dt·|b|²,
    # and no wave in this run is larger than the largest one a robot returns.
    b_max = max(
        v[0] for r in ("puma_a", "puma_b") for v in column(entities[f"/waves/{r}"], "Scalars:scalars")
    )
    assert min(lowest.values()) >= -0.5 * 1e-3 * b_max**2, lowest
    # Grasp wrenches only while held: the beam's weight shared by the two grippers.
    fz = [v[2] for v in column(entities["/forces/grasps/beam/puma_a"], "Scalars:scalars")]
    assert 0.3 * 9.81 * 20 < np.median(fz) < 0.7 * 9.81 * 20
    colors = dict(
        zip(
            column(entities["/task/state"], "StateConfiguration:values", True)[0],
            column(entities["/task/state"], "StateConfiguration:colors", True)[0],
            strict=True,
        )
    )
    assert colors["finished"] != colors["failed"] and colors["finished"] not in (
        colors["reach"],
        colors["lift"],
    )


EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@pytest.mark.slow
@pytest.mark.parametrize(("every", "MB_per_minute"), [(1, 40.4), (10, 9.1)])
def test_record_every_keeps_one_tick_in_n_and_the_triple_lift_records_its_megabytes(
    tmp_path, every, MB_per_minute
):
    """Joints, poses and forces every N ticks, tool errors, waves and energies every 5 N, the 3D
    cell every 10 N; the triple lift takes 40 MB a simulated minute, 9.1 MB one tick in ten."""
    path = tmp_path / "lift.rrd"
    s = run(tasklang.load(EXAMPLES / "triple_lift.task"), RunOptions(rerun=str(path), record_every=every))
    assert s.outcome == "success"
    entities = read_rrd(path)
    ticks = round(s.sim_s / 1e-3)

    def kept(entity: str) -> list[int]:
        return sorted(t for c in entities[entity] if "tick" in c for t in c["tick"])

    assert kept("/joints/puma_a/q") == list(range(0, ticks + 1, every))
    assert kept("/forces/internal/pipe") == list(range(0, ticks + 1, every))
    assert kept("/waves/puma_a") == list(range(0, ticks + 1, 5 * every))
    assert kept("/errors/puma_a") == list(range(5 * every, ticks + 1, 5 * every)), "once it has a goal"
    assert set(kept("/tf/puma_a/j1")) <= set(range(0, ticks + 1, 10 * every))
    assert len(kept("/tf/puma_a/j1")) == pytest.approx(ticks / (10 * every), abs=2)
    assert path.stat().st_size / 1e6 / s.sim_s * 60 == readme(MB_per_minute)


def _smart_run(*args: str, cwd: Path) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    return subprocess.Popen(
        [sys.executable, "-m", "tasks.cli", "run", *args],
        cwd=cwd,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=default_sigint,  # a Ctrl-C that reaches it, as from a terminal
    )


# Long enough that the Ctrl-C lands mid-run however far the recording's process lags behind.
DWELLING = PARALLEL.replace("when all finished -> finished", "when all finished -> dwell").replace(
    "final success state finished",
    "state dwell { all hold  after 60 s -> finished }\nfinal success state finished",
)


def test_ctrl_c_during_smart_run_exits_130_and_leaves_a_valid_recording_to_the_last_tick(tmp_path):
    assert DWELLING.count("dwell") == 2
    (tmp_path / "bin.task").write_text(DWELLING)
    rrd = tmp_path / "bin.rrd"
    proc = _smart_run("bin.task", "--rerun", str(rrd), cwd=tmp_path)
    deadline = time.monotonic() + 60.0
    while rrd.stat().st_size < 400_000 if rrd.exists() else True:  # under way: a few flushes written
        assert proc.poll() is None and time.monotonic() < deadline, proc.communicate()
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 130, err
    assert "Traceback" not in err
    (line,) = [x for x in err.splitlines() if x.startswith("smart: interrupted at ")]
    tick = int(line.split("(tick ")[1].split(")")[0])
    assert f"the recording holds every tick up to there: {rrd}" in line
    r = subprocess.run([RERUN, "rrd", "verify", str(rrd)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    entities = read_rrd(rrd)
    assert tick > 500, "interrupted mid-run"
    assert max(t for c in entities["/joints/puma_a/q"] for t in c["tick"]) in (tick - 1, tick)
    assert _states(entities["/task/state"])[0] == (0, "fetch")
