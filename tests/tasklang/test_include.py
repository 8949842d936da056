"""`include "file.task"`: shared objects, poses and states, with errors located in the file they are in."""

import pytest

import tasklang

PARTS = """\
# objects and end states shared by several jobs
use cell sandia
object beam {
    box 1.2 x 0.1 x 0.1 m  mass 20 kg  at (1.3, 0.19, 0.85)
    grip left at (-0.45, 0, 0.05) facing down
}
pose high = (0.85, 0.19, 1.1) facing down
final success state finished { all hold }
final failure state failed { all hold }
"""

MAIN = """\
task job "uses the shared parts"
include "parts.task"
initial state reach {
    puma_a move to beam.left above 0.1 m in 2 s
    when done -> up
    after 5 s -> failed
}
state up { puma_a move to high in 1 s  when done -> finished }
"""


def _files(tmp_path, **texts):
    for name, text in texts.items():
        (tmp_path / f"{name}.task").write_text(text)
    return tmp_path / "main.task"


def _errors(path) -> str:
    with pytest.raises(tasklang.TaskError) as err:
        tasklang.load(path)
    return str(err.value)


def test_an_included_file_adds_its_objects_poses_and_states(tmp_path):
    program = tasklang.load(_files(tmp_path, main=MAIN, parts=PARTS))
    assert program.name == "job" and program.cell.name == "sandia"
    assert set(program.objects) == {"beam"}
    assert set(program.states) == {"reach", "up", "finished", "failed"}
    assert program.states["failed"].final == "failure"


def test_an_error_in_an_included_file_names_that_file_and_line(tmp_path):
    parts = PARTS.replace("pose high = (0.85, 0.19, 1.1) facing down", "pose high = (0.85, 0.19, 1.1 s)")
    text = _errors(_files(tmp_path, main=MAIN, parts=parts))
    assert f"{tmp_path / 'parts.task'}:7:" in text and "pose high = (0.85, 0.19, 1.1 s)" in text


def test_a_syntax_error_in_an_included_file_is_located_there(tmp_path):
    text = _errors(_files(tmp_path, main=MAIN, parts=PARTS.replace("all hold }", "all hold", 1)))
    assert f"{tmp_path / 'parts.task'}:" in text and "error:" in text and "Traceback" not in text


def test_a_missing_include_is_located_at_the_include_line(tmp_path):
    text = _errors(_files(tmp_path, main=MAIN))
    assert (
        f"{tmp_path / 'main.task'}:2:9: error: cannot include 'parts.task': no such file in {tmp_path}"
        in text
    )


def test_files_that_include_each_other_are_an_error_not_a_hang(tmp_path):
    parts = 'include "main.task"\n' + PARTS
    text = _errors(_files(tmp_path, main=MAIN, parts=parts))
    assert "'main.task' includes itself (through main.task -> parts.task)" in text


def test_an_included_file_on_another_cell_or_with_its_own_task_line_is_refused(tmp_path):
    main = MAIN.replace('include "parts.task"', 'use cell sandia_560\ninclude "parts.task"')
    text = _errors(_files(tmp_path, main=main, parts=PARTS))
    assert "parts.task:2:10: error: uses cell 'sandia', but the including file uses 'sandia_560'" in text
    text = _errors(_files(tmp_path, main=MAIN, parts="task other\n" + PARTS))
    assert "'parts.task' has its own 'task' line" in text


def test_a_state_declared_in_both_files_is_a_duplicate(tmp_path):
    main = MAIN + "final state finished { all hold }\n"
    text = _errors(_files(tmp_path, main=main, parts=PARTS))
    assert f"{tmp_path / 'parts.task'}:8:1: error: state 'finished' is declared twice" in text
