"""A task names a cell file: its robots (from URDF files) are checked as the Sandia robots are,
and a mistake in the cell file is reported at the cell file's line, by `smart check` too."""

import shutil
from pathlib import Path

import pytest

import tasklang
from tasklang.errors import TaskCheckError
from tasks.cli import main

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
TASK = """\
use cell "two_iiwa.toml"
object box { box 0.5 x 0.1 x 0.1 m  mass 8 kg  at (0.75, 0, 0.4)
             grip left at (-0.2, 0, 0.05) facing down yaw 180 deg  grip right at (0.2, 0, 0.05) }
initial state go { left move to box.left above 0.1 m in 3 s  when done -> finished }
final state finished { all hold }
"""


def _check(tmp_path: Path, task: str, cell: str | None = None):
    if cell is None:
        shutil.copy(EXAMPLES / "two_iiwa.toml", tmp_path / "two_iiwa.toml")
    else:
        (tmp_path / "two_iiwa.toml").write_text(cell)
    path = tmp_path / "job.task"
    path.write_text(task)
    return tasklang.load(path)


def _errors(tmp_path: Path, task: str, cell: str | None = None) -> list:
    with pytest.raises(TaskCheckError) as err:
        _check(tmp_path, task, cell)
    return err.value.diagnostics


def test_a_task_on_a_cell_file_resolves_it_next_to_the_task(tmp_path):
    program = _check(tmp_path, TASK)
    assert program.cell.name == "two_iiwa" and program.robots == ("left",)
    assert program.cell.robot("left").model == "kuka_iiwa/model.urdf"


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (("in 3 s", "in 0.2 s"), "left cannot move to 'box.left' in 0.2 s: joint lbr_iiwa_joint_"),
        (
            ("mass 8 kg", "mass 30 kg"),
            "left cannot carry 'box' (30 kg) alone: its payload is 14 kg",
        ),
        (("box.left above 0.1 m", "(2.9, 0, 0.4)"), "left cannot reach '(2.9, 0, 0.4)'"),
    ],
)
def test_reach_speed_and_payload_are_checked_for_robots_from_a_urdf(tmp_path, change, message):
    task = TASK.replace(*change)
    if "30 kg" in task:  # reach it, grip it, lift it
        task = task.replace(
            "initial state go { left move to box.left above 0.1 m in 3 s  when done -> finished }",
            "initial state go { left move to box.left in 3 s  when done -> grab }\n"
            "state grab { left grip box.left  when grasped -> lift }\n"
            "state lift { left move to box.left above 0.1 m in 2 s  when done -> finished }",
        )
    (d,) = _errors(tmp_path, task)
    assert d.message.startswith(message), d.message
    assert d.file.endswith("job.task")


def test_a_mistake_in_the_cell_file_is_reported_at_its_line_by_smart_check(tmp_path, capsys):
    broken = (
        (EXAMPLES / "two_iiwa.toml")
        .read_text()
        .replace('tool_link = "lbr_iiwa_link_7"', 'tool_link = "flange"', 1)
    )
    (d,) = _errors(tmp_path, TASK, broken)
    line = broken.splitlines().index('tool_link = "flange"') + 1
    assert (Path(d.file).name, d.line, d.column) == ("two_iiwa.toml", line, 1)
    assert d.message.startswith(
        "robot 'left': no link 'flange' in kuka_iiwa/model.urdf; links are: lbr_iiwa_link_0"
    )
    assert main(["check", str(tmp_path / "job.task")]) == 1
    err = capsys.readouterr().err
    assert f"two_iiwa.toml:{line}:1: error: robot 'left': no link 'flange'" in err
    assert '    tool_link = "flange"\n    ^' in err


def test_a_cell_file_that_is_not_there_is_an_error_at_the_use_line(tmp_path):
    (d,) = _errors(tmp_path, TASK.replace("two_iiwa.toml", "three_iiwa.toml"))
    assert (d.line, d.column) == (1, 10)
    assert d.message.startswith("no cell file 'three_iiwa.toml' (looked in")
