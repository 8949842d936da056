"""`smart fmt`: one canonical layout, idempotent, comments kept, the same program."""

import dataclasses
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import tasklang
from tasklang.format import format_source
from tasks.cli import main

EXAMPLES = sorted((Path(__file__).resolve().parents[2] / "examples").glob("*.task"))


def _program(text: str, path: Path):
    """The checked program, without the source lines its states were written on."""

    def plain(v):
        if isinstance(v, pin.SE3):
            return np.round(v.homogeneous, 12).tolist()
        if isinstance(v, np.ndarray):
            return np.round(v, 12).tolist()
        if dataclasses.is_dataclass(v) and not isinstance(v, type):
            return {f.name: plain(getattr(v, f.name)) for f in dataclasses.fields(v) if f.name != "line"}
        if isinstance(v, dict):
            return {k: plain(x) for k, x in v.items()}
        if isinstance(v, list | tuple):
            return [plain(x) for x in v]
        return v

    return plain(tasklang.check(tasklang.parse(text, str(path))))


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_formatting_every_example_twice_changes_nothing_more_and_keeps_its_program(path):
    text = path.read_text()
    once = format_source(text, str(path))
    assert format_source(once, str(path)) == once
    assert _program(once, path) == _program(text, path)
    comments = [line.strip() for line in text.splitlines() if line.strip().startswith("#")]
    assert [line.strip() for line in once.splitlines() if line.strip().startswith("#")] == comments


def test_the_canonical_layout_one_part_a_line_one_space_between_words_comments_where_they_were():
    text = """\
use cell   sandia
# the part
object box{ box 0.1 x 0.1 x 0.1 m mass 1 kg   at (1.2,0.19 , 0.85) grip top at (0, 0, 0.05)}


pose p = ( 1.0, 0.19, 1.1 )   # above the table
initial state s { puma_a move to box.top above 5 cm in 1 s   when done -> e  # then stop
  # a fault ends it
  when fault or internal_force( box ) > 20 N -> e }
final state e {all hold}
"""
    assert (
        format_source(text)
        == """\
use cell sandia
# the part
object box {
    box 0.1 x 0.1 x 0.1 m
    mass 1 kg
    at (1.2, 0.19, 0.85)
    grip top at (0, 0, 0.05)
}

pose p = (1.0, 0.19, 1.1)  # above the table
initial state s {
    puma_a move to box.top above 5 cm in 1 s
    when done -> e  # then stop
    # a fault ends it
    when fault or internal_force(box) > 20 N -> e
}
final state e { all hold }
"""
    )


def test_smart_fmt_rewrites_in_place_and_check_says_which_files_would_change(tmp_path, capsys):
    f = tmp_path / "job.task"
    f.write_text("use cell sandia\ninitial final state s {all hold}\n")
    assert main(["fmt", "--check", str(f)]) == 1
    assert f"{f}: would be reformatted" in capsys.readouterr().err
    assert main(["fmt", str(f)]) == 0
    assert f.read_text() == "use cell sandia\ninitial final state s { all hold }\n"
    assert main(["fmt", "--check", str(f)]) == 0
    f.write_text("use cell sandia\nstate s { all hold \n")
    assert main(["fmt", str(f)]) == 1
    err = capsys.readouterr().err
    assert f"{f}:2:" in err and "a '}' is missing" in err
    assert f.read_text() == "use cell sandia\nstate s { all hold \n", "a file with errors is left as it is"
