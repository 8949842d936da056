"""The `smart` command as a user runs it: exit codes and what it prints."""

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from tasks.cli import main


def test_modules_lists_every_module_with_ports_and_constants(capsys):
    assert main(["modules"]) == 0
    out = capsys.readouterr().out
    for kind in ("PATH", "HOLD", "KBI", "FRAME", "DUAL-KIN", "ROBOT-KIN", "ROBOT-JOINTS", "WALL", "RUNWAY"):
        assert f"\n{kind}  [" in "\n" + out
    assert "port p      up   task  dim 6  B = [200, 200, 200, 10, 10, 10]" in out
    assert "force_max_N=300" in out


def test_demo_lifts_the_beam_in_the_simulated_cell_and_exits_zero(capsys):
    assert main(["demo", "--seconds", "2"]) == 0
    out = capsys.readouterr().out
    assert "puma_a + puma_b lift a 20 kg beam" in out and "beam_dual1" in out
    assert "grasped at puma_b" in out and "result: success" in out


def test_bad_arguments_exit_two_with_a_message_and_no_traceback():
    cases = [
        (["demo", "--robots", "puma_a"], "--robots needs two or three different robots, got 'puma_a'"),
        (
            ["demo", "--robots", "puma_a,robbie"],
            "unknown robot 'robbie'; valid choices: par_a, par_b, puma_560",
        ),
        (["cell", "lab"], "invalid choice: 'lab'"),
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
    doc = json.loads((tmp_path / "cell.json").read_text())
    assert [r["name"] for r in doc["robots"]] == ["puma_a", "puma_b", "par_a", "par_b", "puma_560"]
    for robot in doc["robots"]:
        r = subprocess.run([_check_urdf(), str(tmp_path / robot["urdf"])], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        assert "Successfully Parsed XML" in r.stdout and "tool0" in r.stdout


@pytest.mark.slow
def test_bench_prints_the_network_and_the_lift_tables(capsys):
    assert main(["bench", "--ticks", "200", "--lift-seconds", "0.5"]) == 0
    out = capsys.readouterr().out
    assert "3 robots, 2 DUAL-KIN" in out and "median µs" in out
    assert "lift in the pybullet cell (puma_a + puma_b + par_a)" in out and "real-time factor" in out
