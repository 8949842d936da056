"""The `smart` command as a user runs it: exit codes and what it prints."""

import argparse
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from tasks.cli import main

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def test_modules_lists_every_module_with_ports_and_constants(capsys):
    assert main(["modules"]) == 0
    out = capsys.readouterr().out
    for kind in (
        "PATH",
        "HOLD",
        "KBI",
        "FRAME",
        "DUAL-KIN",
        "ROBOT-KIN",
        "ROBOT-JOINTS",
        "WALL",
        "RUNWAY",
        "TELEOP",
        "CLEARANCE",
        "KEEP-OUT",
    ):
        assert f"\n{kind}  [" in "\n" + out
    assert "port p      up   task  dim 6  B = [200, 200, 200, 10, 10, 10]" in out
    assert "force_max_N=300" in out


def test_demo_lifts_the_beam_in_the_simulated_cell_and_exits_zero(capsys, tmp_path):
    assert main(["demo", "--seconds", "2", "--json", str(tmp_path / "demo.json")]) == 0
    out = capsys.readouterr().out
    assert "smart demo: demo (puma_a + puma_b lift a 20 kg beam 0.3 m" in out
    assert "grasped at puma_b" in out and "result: success" in out


def test_the_demo_is_the_task_it_prints_run_as_smart_run_runs_a_file(capsys, tmp_path):
    """One path: the demo's task, saved and run by `smart run`, gives the same summary to the
    last digit (but for the wall clock's figures)."""
    argv = ["--robots", "puma_a,puma_b,par_a", "--seconds", "2"]
    assert main(["demo", *argv, "--print-task"]) == 0
    task = tmp_path / "demo.task"
    task.write_text(capsys.readouterr().out)
    assert main(["demo", *argv, "--json", str(tmp_path / "demo.json")]) == 0
    assert main(["run", str(task), "--json", str(tmp_path / "run.json")]) == 0
    demo, ran = (json.loads((tmp_path / f"{n}.json").read_text()) for n in ("demo", "run"))
    for summary in (demo, ran):
        summary.pop("wall_s", None), summary.pop("real_time_factor", None)
    assert demo == ran


def test_bad_arguments_exit_two_with_a_message_and_no_traceback():
    cases = [
        (["demo", "--robots", "puma_a"], "--robots needs two or three different robots, got 'puma_a'"),
        (
            ["demo", "--robots", "puma_a,robbie"],
            "unknown robot 'robbie'; valid choices: par_a, par_b, puma_560",
        ),
        (["cell", "lab"], "unknown cell 'lab'; valid choices: a .toml cell file, sandia"),
        (
            [
                "run",
                str(Path(__file__).resolve().parents[2] / "examples" / "beam_carry.task"),
                "--link-delay",
                "5ms",
            ],
            "--link-*, --tls-* and --insecure go with --remote or --operator ENDPOINT",
        ),
        (
            [
                "run",
                str(Path(__file__).resolve().parents[2] / "examples" / "paper_demo.task"),
                "--operator",
                "tcp/127.0.0.1:9",
                "--input",
                "x.input",
            ],
            "with --operator the station gives the input: no --input, --keyboard, --spacemouse",
        ),
        (
            ["teleop", "--remote", "tcp/127.0.0.1:9"],
            "give one operator: --input FILE, --keyboard or --spacemouse",
        ),
        (
            ["teleop", "--remote", "tcp/10.1.2.3:7448", "--input", str(EXAMPLES / "paper_demo.input")],
            "endpoint 'tcp/10.1.2.3:7448' is reachable beyond this machine",
        ),
        (["serve", "sandia", "--link-loss", "150%"], "a share of messages lost is 0–100 %, got '150%'"),
    ]
    for argv, message in cases:
        r = subprocess.run([sys.executable, "-m", "tasks.cli", *argv], capture_output=True, text=True)
        assert r.returncode == 2, argv
        assert message in r.stderr
        assert "Traceback" not in r.stderr


def _check_urdf() -> str:
    found = shutil.which("check_urdf") or str(Path(sys.executable).parent / "check_urdf")
    assert Path(found).exists(), "check_urdf comes with Pinocchio's dependencies (urdfdom)"
    return found


def test_cell_export_writes_urdfs_that_check_urdf_accepts(tmp_path, capsys):
    assert main(["cell", "--export", str(tmp_path)]) == 0
    assert "runway: par_a and par_b share a rail" in capsys.readouterr().out
    assert main(["cell", "--joints"]) == 0
    out = capsys.readouterr().out
    assert "j1     revolute    -160.0 …  160.0°   90.0°/s  1200 N·m" in out
    assert "z      prismatic      0.0 …    2.0 m    0.5 m/s  20000 N" in out
    doc = json.loads((tmp_path / "cell.json").read_text())
    assert [r["name"] for r in doc["robots"]] == ["puma_a", "puma_b", "par_a", "par_b", "puma_560"]
    for robot in doc["robots"]:
        r = subprocess.run([_check_urdf(), str(tmp_path / robot["urdf"])], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        assert "Successfully Parsed XML" in r.stdout and "tool0" in r.stdout


def _cells() -> list[str]:
    from smart.cells import CELLS

    return sorted(CELLS) + sorted(str(p) for p in (Path(__file__).parents[2] / "examples").glob("*.toml"))


@pytest.mark.parametrize("cell", _cells())
def test_smart_cell_shows_and_checks_each_shipped_cell_and_each_example_cell_file(cell, capsys):
    assert main(["cell", cell, "--joints"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("cell ") and "robots:" in out
    agree_um = float(out.split("agrees with Pinocchio's within ")[1].split(" µm")[0])
    assert "every robot loads into pybullet" in out and agree_um < 1.0


def test_smart_cell_on_a_wrong_cell_file_exits_one_with_the_located_error(tmp_path, capsys):
    (tmp_path / "c.toml").write_text('[[robot]]\nname = "a"\nmodel = "puma760"\nstart = [0, 0, 0]\n')
    assert main(["cell", str(tmp_path / "c.toml")]) == 1
    err = capsys.readouterr().err
    assert err.startswith(f"{tmp_path / 'c.toml'}:4:1: error: 'start' is 6 joint values, one per joint (j1, ")
    assert "    start = [0, 0, 0]\n    ^" in err


@pytest.mark.slow
def test_bench_prints_one_table_of_medians_with_their_spread(capsys):
    argv = ["bench", "--ticks", "200", "--repeats", "1", "--states", "50", "--carry-seconds", "0.3"]
    assert main([*argv, "--run-seconds", "0.3", "--no-demo"]) == 0
    lines = capsys.readouterr().out.splitlines()[2:]
    rows = {line[:52].strip(): line[52:].split() for line in lines}
    for name in (
        "network tick, 3 robots, 2 DUAL-KIN",
        "controller step, nothing fires",
        "physics step (servos, grasps, pybullet)",
        "plain pybullet + Pinocchio loop, one tick",
        "full tick, triple lift, recorded",
        "real-time factor, triple lift, recorded",
        "full tick, beam carry, held through a stall",
        "round trip, a tick's waves (3 robots, Zenoh)",
        "CPU per link per tick, one side",
        "parse + check, 50 states (move, 3 transitions)",
    ):
        assert name in rows, sorted(rows)
        assert float(rows[name][0]) > 0
    tick = rows["network tick, 3 robots, 2 DUAL-KIN"]
    assert tick[1] == "µs" and rows["framework / plain loop"][1] == "×"
    how = "pybullet's Python module" if os.environ.get("SMART_BULLET_IO") == "python" else "pybullet's C API"
    assert how in " ".join(rows["physics step (servos, grasps, pybullet)"]), "says how"
    assert float(tick[2]) <= float(tick[0]) <= float(tick[4]), "the median lies within its spread"
    # Goals in milliseconds name the machine; their ratios to a baseline timed beside them do not.
    for ratio in ("/ Lark's own parse of the same file", "/ Python's start-up (python -c pass)"):
        assert rows[ratio][1] == "×" and float(rows[ratio][0]) > 1.0, rows[ratio]


TASK = """
use cell sandia
object box { box 0.12 x 0.12 x 0.1 m  mass 2 kg  at (1.15, 0.19, 0.85)  grip top at (0, 0, 0.05) }
initial state wait { puma_a hold  when event go -> done  after 2 s -> failed }
final state done { all hold }
final failure state failed { all hold }
"""


def test_run_exits_zero_on_success_and_writes_the_json_summary(tmp_path, capsys):
    path, out = tmp_path / "job.task", tmp_path / "summary.json"
    path.write_text(TASK)
    assert main(["run", str(path), "--event", "go@0.2", "--json", str(out)]) == 0
    text = capsys.readouterr().out
    assert "wait: when event go -> done" in text and "result: success (final state done)" in text
    summary = json.loads(out.read_text())
    assert summary["outcome"] == "success"
    assert [s["state"] for s in summary["states"]] == ["wait", "done"]
    assert all(0.0 <= s["worst_tracking_mm"] < 2.0 for s in summary["states"]), "holding still"
    assert "track mm" in text


def test_run_exits_three_on_a_failure_state_and_one_on_a_bad_file(tmp_path, capsys):
    path = tmp_path / "job.task"
    path.write_text(TASK)
    assert main(["run", str(path)]) == 3
    assert "result: failure (final state failed)" in capsys.readouterr().out
    path.write_text(TASK.replace("-> done", "-> dome"))
    assert main(["run", str(path)]) == 1
    assert "unknown state 'dome'; did you mean 'done'?" in capsys.readouterr().err
    r = subprocess.run(
        [sys.executable, "-m", "tasks.cli", "run", str(path), "--event", "go"], capture_output=True, text=True
    )
    assert r.returncode == 1 and "Traceback" not in r.stderr
    r = subprocess.run(
        [sys.executable, "-m", "tasks.cli", "run", str(path), "--event", "go@soon"],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert (
        "event 'go@soon' (NAME@TIME, e.g. go@2.5s): 'soon' is not a number with a unit (s, ms, min)"
        in r.stderr
    )


def test_times_on_the_command_line_take_units():
    from tasks.commands.run import _event, duration_s

    assert _event("go@2500ms") == ("go", 2.5) and _event("go@2.5") == ("go", 2.5)
    assert duration_s("1min") == 60.0 and duration_s("90s") == 90.0
    with pytest.raises(argparse.ArgumentTypeError, match="'5kg': 'kg' is not a duration; use s, ms, min"):
        duration_s("5kg")


def test_run_exits_three_when_time_runs_out_or_a_fault_goes_unhandled(tmp_path, capsys):
    path = tmp_path / "job.task"
    path.write_text(TASK)
    assert main(["run", str(path), "--max-seconds", "0.5"]) == 3
    out = capsys.readouterr().out
    assert "simulated 0.50 s in" in out and "result: timeout (final state wait)" in out
    # A grip out of reach is a fault; no state handles it and there is no failure state.
    path.write_text(
        TASK.replace(
            "puma_a hold  when event go -> done  after 2 s -> failed",
            "puma_a grip box.top  when grasped -> done",
        )
    )
    path.write_text(path.read_text().replace("final failure state failed { all hold }\n", ""))
    assert main(["run", str(path)]) == 3
    out = capsys.readouterr().out
    assert "unhandled fault: puma_a cannot grasp 'box' at 'top'" in out
    assert "result: failure (final state _safe_hold)" in out


def test_spawn_without_a_display_says_why_and_still_records_to_the_file(tmp_path, capsys, monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    path, rrd = tmp_path / "job.task", tmp_path / "job.rrd"
    path.write_text(TASK)
    assert main(["run", str(path), "--event", "go@0.2", "--spawn", "--rerun", str(rrd)]) == 0
    err = capsys.readouterr().err
    assert "--spawn: cannot open a Rerun viewer: no display" in err and f"recording to {rrd} only" in err
    assert rrd.stat().st_size > 10_000


def test_operator_input_problems_exit_two_with_the_reason(tmp_path, capsys):
    path, bad = tmp_path / "job.task", tmp_path / "bad.input"
    path.write_text(TASK)
    assert main(["run", str(path), "--keyboard"]) == 2
    assert "--keyboard reads the keys of the pybullet window: add --gui" in capsys.readouterr().err
    bad.write_text("0.0 0 0 0\n")
    assert main(["run", str(path), "--input", str(bad)]) == 2
    assert f"{bad}:1:1: error: expected six numbers" in capsys.readouterr().err


def test_graph_prints_the_state_diagram_as_mermaid_or_dot(tmp_path, capsys):
    path = tmp_path / "job.task"
    path.write_text(TASK)
    assert main(["graph", str(path)]) == 0
    out = capsys.readouterr().out
    assert out.splitlines()[:3] == ["stateDiagram-v2", "    [*] --> wait", "    wait --> done: when event go"]
    assert main(["graph", str(path), "--format", "dot"]) == 0
    assert '"failed" [shape=doublecircle, color=red3];' in capsys.readouterr().out


def test_check_accepts_every_example(capsys):
    examples = sorted((Path(__file__).resolve().parents[2] / "examples").glob("*.task"))
    assert len(examples) >= 3
    for path in examples:
        assert main(["check", str(path)]) == 0, capsys.readouterr().err
        assert f"{path}: ok: task " in capsys.readouterr().out


def test_faults_on_the_command_line_are_checked_before_anything_moves(tmp_path, capsys):
    path = tmp_path / "job.task"
    path.write_text(TASK)
    r = subprocess.run(
        [sys.executable, "-m", "tasks.cli", "run", str(path), "--fault", "wobble:puma_a@1"],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert "argument --fault: fault 'wobble:puma_a@1': kind must be one of slip, stall" in r.stderr
    assert main(["run", str(path), "--fault", "encoder:robbie.j2@0.1"]) == 2
    err = capsys.readouterr().err
    assert "fault 'encoder:robbie.j2@0.1': unknown robot 'robbie'; valid choices: puma_a" in err
    assert main(["run", str(path), "--fault", "stall:puma_a.j9@0.1"]) == 2
    assert "unknown joint of puma_a in fault 'stall:puma_a.j9@0.1' 'j9'; valid choices: j1, j2" in (
        capsys.readouterr().err
    )


def test_a_fault_naming_no_module_of_the_running_network_lists_what_there_is(tmp_path, capsys):
    path = tmp_path / "job.task"
    path.write_text(TASK)
    assert main(["run", str(path), "--fault", "raise:WOBBLE@0.1"]) == 2
    err = capsys.readouterr().err
    assert (
        "fault 'raise:WOBBLE@0.1': no module 'WOBBLE' in the network at 0.100 s; valid choices: a robot"
        in err
    )
    assert "a kind (FRAME, KBI, PATH, ROBOT-JOINTS, ROBOT-KIN)" in err and "Traceback" not in err


def test_check_loads_neither_the_compiler_nor_rerun():
    """`smart check` pays for no compilation (numba) and no recording (rerun): it imports neither."""
    example = Path(__file__).resolve().parents[2] / "examples" / "paper_demo.task"
    code = (
        "import sys\n"
        "from tasks.cli import main\n"
        f"status = main(['check', {str(example)!r}])\n"
        "print(status, 'numba' in sys.modules, 'rerun' in sys.modules)\n"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert r.stdout.split()[-3:] == ["0", "False", "False"], r.stdout + r.stderr
