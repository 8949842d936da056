"""The `smart` command as a user runs it: exit codes and what it prints."""

import subprocess
import sys

import pytest

from smart.cli import main


def test_modules_lists_every_module_with_ports_and_constants(capsys):
    assert main(["modules"]) == 0
    out = capsys.readouterr().out
    for kind in ("PATH", "HOLD", "KBI", "FRAME", "DUAL-KIN", "ROBOT-KIN", "ROBOT-JOINTS", "WALL"):
        assert f"\n{kind}  [" in "\n" + out
    assert "port p      up   task  dim 6  B = [200, 200, 200, 10, 10, 10]" in out
    assert "force_max_N=300" in out


def test_demo_carries_the_beam_and_exits_zero(capsys):
    assert main(["demo", "--robots", "2", "--seconds", "2"]) == 0
    out = capsys.readouterr().out
    assert "result: success" in out and "beam_dual1" in out


def test_bad_arguments_exit_two_without_traceback():
    r = subprocess.run(
        [sys.executable, "-m", "smart.cli", "demo", "--robots", "5"], capture_output=True, text=True
    )
    assert r.returncode == 2
    assert "invalid choice: 5 (choose from 2, 3)" in r.stderr
    assert "Traceback" not in r.stderr


@pytest.mark.slow
def test_bench_prints_a_table(capsys):
    assert main(["bench", "--ticks", "200"]) == 0
    out = capsys.readouterr().out
    assert "3 robots, 2 DUAL-KIN" in out and "median µs" in out
