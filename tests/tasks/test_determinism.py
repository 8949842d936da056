"""The same file and options give the same run in two processes, to the last bit: the JSON summary
(measured values unrounded) and the recording's contents, for a coordinated carry, a run with a
fault, a teleoperated run and robots from URDF files (their meshes in the recording)."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from rrd import read_rrd
from task_sources import BASE, OPERATED

ROOT = Path(__file__).resolve().parents[2]

TELEOP = OPERATED.replace("use cell sandia", 'use cell sandia\nuse input "op.input"', 1)
INPUT = """\
0.0  0 0 0 0 0 0
2.2  0 0.3 1 0 0 0.5
3.5  0 0 0 0 0 0
3.8  event placed
"""
RUNS = {  # name: (task source, extra arguments, the outcome)
    "a coordinated carry": (BASE, (), "success"),
    "a fault": (BASE, ("--fault", "encoder:puma_b.j3@3.2"), "failure"),
    "teleoperation": (TELEOP, (), "success"),
    "robots from URDF files": ((ROOT / "examples" / "iiwa_carry.task").read_text(), (), "success"),
}


def _contents(path) -> dict[str, list]:
    """Each entity's rows, in order of tick, without the row ids (they are unique per write)."""
    out = {}
    for entity, chunks in read_rrd(path).items():
        rows = []
        for c in chunks:
            names = sorted(n for n in c if n not in ("rerun.controls.RowId", "tick"))
            ticks = c.get("tick", [None] * len(c[names[0]]))
            rows += [
                (t if t is not None else -1, repr([c[n][i] for n in names])) for i, t in enumerate(ticks)
            ]
        out[entity] = sorted(rows)
    return out


@pytest.mark.parametrize("name", sorted(RUNS))
def test_two_processes_give_bit_identical_summaries_and_recordings(tmp_path, name):
    source, extra, outcome = RUNS[name]
    (tmp_path / "job.task").write_text(source)
    (tmp_path / "op.input").write_text(INPUT)
    (tmp_path / "two_iiwa.toml").write_text((ROOT / "examples" / "two_iiwa.toml").read_text())
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    procs = [
        subprocess.Popen(
            [
                sys.executable,
                "-m",
                "tasks.cli",
                "run",
                "job.task",
                "--json",
                f"s{k}.json",
                "--rerun",
                f"r{k}.rrd",
            ]
            + list(extra),
            cwd=tmp_path,
            env=env,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        for k in (1, 2)
    ]
    for p in procs:
        _, err = p.communicate(timeout=300)
        assert p.returncode in (0, 3), err
    s1, s2 = (json.loads((tmp_path / f"s{k}.json").read_text()) for k in (1, 2))
    assert s1["outcome"] == outcome, s1["log"]
    assert s1 == s2, "bit-identical summaries"
    c1, c2 = (_contents(tmp_path / f"r{k}.rrd") for k in (1, 2))
    assert c1.keys() == c2.keys()
    for entity in c1:
        assert c1[entity] == c2[entity], entity
    if name == "a fault":
        assert s1["faults"][0]["detected_ticks"] == 1
    if name == "teleoperation":
        assert s1["peak_operator_feedback_N"]["beam"] > 0.0, "the operator moved the beam"
