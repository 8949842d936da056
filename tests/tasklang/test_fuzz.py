"""The fuzzing of the task language (`fuzz_examples.py`, run here in a pytest of its own, on two
workers as CI runs it): 300 damaged files, each a valid program or a located error, and the count
printed at the end of the run."""

import re
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
TRIED = {"inputs": 0, "valid": 0, "errors": 0}  # printed at the end of this run too (conftest)


def test_300_damaged_files_are_tried_and_the_count_is_printed_at_the_end_of_the_run():
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "pytest",
            str(HERE / "fuzz_examples.py"),
            "-n",
            "2",
            "-q",
            "-p",
            "no:cacheprovider",
        ],
        cwd=HERE.parents[1],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert r.returncode == 0, r.stdout[-3000:]
    (line,) = re.findall(r"task-language fuzzing: .*", r.stdout)
    tried, valid, errors = map(int, re.findall(r"\d+", line))
    assert tried == 300 and valid + errors == 300 and valid > 0 and errors > 0, line
    assert (
        line
        == f"task-language fuzzing: 300 damaged files tried, {valid} checked valid, {errors} gave located errors"
    )
    TRIED.update(inputs=tried, valid=valid, errors=errors)
