"""The same file and options give the same run in two processes: summary and recording."""

import json
import os
import subprocess
import sys
from pathlib import Path

from rrd import read_rrd

ROOT = Path(__file__).resolve().parents[2]

TASK = """
use cell sandia
object box { box 0.12 x 0.12 x 0.1 m  mass 2 kg  at (1.15, 0.19, 0.85)  grip top at (0, 0, 0.05) facing down }
initial state go { puma_a move to box.top in 1 s  when done -> grab }
state grab { puma_a grip box.top  when grasped -> lift  when fault -> failed }
state lift { puma_a move to box.top above 0.1 m in 0.6 s  when done -> finished }
final state finished { all hold }
final failure state failed { all hold }
"""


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


def test_two_processes_give_identical_summaries_and_recordings(tmp_path):
    (tmp_path / "job.task").write_text(TASK)
    runs = []
    for k in (1, 2):
        cmd = [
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
        env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
        r = subprocess.run(cmd, cwd=tmp_path, capture_output=True, text=True, env=env)
        assert r.returncode == 0, r.stderr
        runs.append((json.loads((tmp_path / f"s{k}.json").read_text()), _contents(tmp_path / f"r{k}.rrd")))
    (s1, c1), (s2, c2) = runs
    assert s1["outcome"] == "success"
    assert s1 == s2, "bit-identical summaries"
    assert c1.keys() == c2.keys()
    for entity in c1:
        assert c1[entity] == c2[entity], entity
