"""Cell files: the shipped Sandia cell read from its TOML, and every kind of mistake in a cell
file reported at its line with what is wrong and what would be right."""

from math import pi

import numpy as np
import pytest

from smart.cells import CELLS, cell_named, load_cell, sandia
from smart.errors import CellFileError

GOOD = """\
name = "bench"
notes = "two iiwas"

[[robot]]
name = "left"
urdf = "kuka_iiwa/model.urdf"
tool_link = "lbr_iiwa_link_7"
tool_xyz_m = [0, 0, 0.1]
payload_kg = 14
start_deg = [0, 30, 0, -90, 0, 60, 0]

[[robot]]
name = "right"
model = "puma760"
base_xyz_m = [1.5, 0, 0]
base_rpy_deg = [0, 0, 180]

[[obstacle]]
name = "table"
box_m = [0.4, 0.6, 0.35]
at_m = [0.75, 0, 0.175]
"""


def _load(tmp_path, text: str):
    path = tmp_path / "cell.toml"
    path.write_text(text)
    return load_cell(path)


def test_the_sandia_cell_is_a_shipped_cell_file():
    cell = sandia()
    assert "sandia" in CELLS and CELLS["sandia"].suffix == ".toml"
    assert [r.name for r in cell.robots] == ["puma_a", "puma_b", "par_a", "par_b", "puma_560"]
    assert [r.model for r in cell.robots] == ["puma760", "puma760", "par6", "par6", "puma560"]
    assert cell.robot("puma_560").optional and not cell.robot("puma_a").optional
    X = cell.robot("puma_b").X_W_B
    assert X.translation == pytest.approx([2.6, 0.38, 0.0])
    assert np.allclose(X.rotation, [[-1, 0, 0], [0, -1, 0], [0, 0, 1]], atol=1e-12)
    assert cell.robot("par_a").q0 == (3.3, 2.0, 0.9, 0.0, 0.0, 0.0)
    (w,) = cell.runways
    assert (w.a, w.b, w.axis, w.clearance_m) == ("par_a", "par_b", 0, 1.5)
    (table,) = cell.obstacles
    assert table.size_m == (0.6, 0.6, 0.8) and table.mass_kg == 0.0
    assert cell_named("sandia") is cell, "read once"


def test_a_cell_file_with_a_urdf_robot_and_a_catalog_robot(tmp_path):
    cell = _load(tmp_path, GOOD)
    left, right = cell.robots
    assert left.model == "kuka_iiwa/model.urdf" and left.robot.payload_kg == 14
    assert np.degrees(left.q0) == pytest.approx([0, 30, 0, -90, 0, 60, 0])
    assert right.model == "puma760" and right.q0 is None and right.robot.payload_kg == 20
    assert right.X_W_B.rotation[0, 0] == pytest.approx(np.cos(pi))
    assert cell.name == "bench" and cell.notes == "two iiwas" and cell.source.endswith("cell.toml")


def _swap(old: str, new: str) -> str:
    assert old in GOOD, old
    return GOOD.replace(old, new, 1)


# a mistake → (line, column, the message's start)
MISTAKES = {
    "not TOML": (_swap("payload_kg = 14", "payload_kg = "), 9, 14, "not valid TOML: Invalid value"),
    "missing URDF": (
        _swap('"kuka_iiwa/model.urdf"', '"kuka/nothing.urdf"'),
        6,
        1,
        "robot 'left': no URDF file 'kuka/nothing.urdf' (looked in",
    ),
    "unknown link": (
        _swap('"lbr_iiwa_link_7"', '"tool0"'),
        7,
        1,
        "robot 'left': no link 'tool0' in kuka_iiwa/model.urdf; links are: lbr_iiwa_link_0, lbr_iiwa_link_1",
    ),
    "start beyond a limit": (
        _swap("[0, 30, 0, -90, 0, 60, 0]", "[0, 130, 0, -90, 0, 60, 0]"),
        10,
        1,
        "robot 'left': start joint lbr_iiwa_joint_2 at 130.0° is beyond its limits -120.0° … 120.0°",
    ),
    "two robots with one name": (
        _swap('name = "right"', 'name = "left"'),
        13,
        1,
        "two robots are named 'left'",
    ),
    "unknown model": (
        _swap('"puma760"', '"puma670"'),
        14,
        1,
        "robot 'right': unknown model 'puma670'; models are: par4, par6, puma560, puma760",
    ),
    "runway naming an unknown robot": (
        GOOD + '\n[[runway]]\nrobots = ["left", "middle"]\n',
        24,
        1,
        "runway: no robot 'middle'; robots are: left, right",
    ),
    "runway on a joint that is no rail": (
        GOOD + '\n[[runway]]\nrobots = ["left", "right"]\naxis = 0\n',
        25,
        1,
        "runway: joint 0 of 'left' is not a rail (prismatic joints: none)",
    ),
    "unknown key": (
        _swap("payload_kg = 14", "payload = 14"),
        9,
        1,
        "'payload' is not a key of a [[robot]]; keys are: name, model, urdf, tool_link",
    ),
    "start of the wrong length": (
        _swap("[0, 30, 0, -90, 0, 60, 0]", "[0, 30, 0, -90, 0, 60]"),
        10,
        1,
        "'start_deg' is 7 joint values, one per joint (lbr_iiwa_joint_1, lbr_iiwa_joint_2",
    ),
    "both model and urdf": (
        _swap('model = "puma760"', 'model = "puma760"\nurdf = "kuka_iiwa/model.urdf"'),
        12,
        1,
        "robot 'right': give either 'model' (one of: par4, par6, puma560, puma760) or 'urdf', not both",
    ),
    "a URDF robot without payload": (
        _swap("payload_kg = 14\n", ""),
        4,
        1,
        "robot 'left': a robot from a URDF needs 'payload_kg', what it may carry",
    ),
    "a base that is not a vector": (
        _swap("base_xyz_m = [1.5, 0, 0]", "base_xyz_m = 1.5"),
        15,
        1,
        "'base_xyz_m' is 3 numbers, got 1.5",
    ),
    "a negative obstacle size": (
        _swap("[0.4, 0.6, 0.35]", "[0.4, -0.6, 0.35]"),
        20,
        1,
        "obstacle 'table': every size must be > 0 m",
    ),
    "no robots": ('name = "empty"\n', 1, 1, "a cell needs at least one [[robot]]"),
    "a robot name a task cannot use": (
        _swap('name = "right"', 'name = "right arm"'),
        13,
        1,
        "robot name 'right arm' is not a name a task can use (letters, digits, _)",
    ),
    "a lock on a joint that is not there": (
        _swap("payload_kg = 14", "payload_kg = 14\nlock = { finger = 0.0 }"),
        10,
        1,
        "robot 'left': no joint 'finger' to lock in kuka_iiwa/model.urdf; joints are: lbr_iiwa_joint_1",
    ),
}


@pytest.mark.parametrize("mistake", sorted(MISTAKES))
def test_a_mistake_in_a_cell_file_is_reported_at_its_line(tmp_path, mistake):
    text, line, column, message = MISTAKES[mistake]
    with pytest.raises(CellFileError) as err:
        _load(tmp_path, text)
    e = err.value
    assert (e.line, e.column) == (line, column), str(e)
    assert e.message.startswith(message), e.message
    assert str(e).startswith(f"{tmp_path / 'cell.toml'}:{line}:{column}: error: {message}")
    assert text.splitlines()[line - 1] in e.located(), "the line it is on, with a caret"


def test_a_cell_file_extends_another_and_changes_one_robot(tmp_path):
    par4 = cell_named("sandia_par4")
    assert [r.name for r in par4.robots] == [r.name for r in sandia().robots]
    assert par4.robot("par_a").model == "par4" and par4.robot("par_a").q0 == (3.3, 2.0, 1.3, 0.0)
    assert par4.robot("puma_b") == sandia().robot("puma_b") and par4.runways == sandia().runways
    (tmp_path / "base.toml").write_text(GOOD)
    (tmp_path / "mid.toml").write_text(
        'extends = "base.toml"\n[[robot]]\nname = "third"\nmodel = "puma560"\n'
    )
    (tmp_path / "top.toml").write_text(
        'extends = "mid.toml"\nname = "top"\n[[robot]]\nname = "right"\nbase_xyz_m = [2, 0, 0]\n'
    )
    top = load_cell(tmp_path / "top.toml")
    assert [r.name for r in top.robots] == ["left", "right", "third"], "the chain's robots, all of them"
    assert (
        top.robot("right").X_W_B.translation == pytest.approx([2, 0, 0])
        and top.robot("right").model == "puma760"
    )
    assert top.robot("left").model == "kuka_iiwa/model.urdf" and top.name == "top"


@pytest.mark.parametrize(
    ("text", "line", "message"),
    [
        (
            'extends = "nowhere"\n',
            1,
            "extends 'nowhere': no such cell file, nor a shipped cell (sandia, sandia_par4)",
        ),
        ('extends = "self.toml"\n', 1, "extends 'self.toml', which extends this file: a cycle"),
        (
            'extends = "sandia"\n\n[[robot]]\nname = "par_a"\nmodel = "par4"\nstart = [1, 2]\n',
            6,
            "'start' is 4 joint",
        ),
    ],
)
def test_a_wrong_extends_is_reported_in_the_file_that_says_it(tmp_path, text, line, message):
    path = tmp_path / "self.toml"
    path.write_text(text)
    with pytest.raises(CellFileError) as err:
        load_cell(path)
    assert (err.value.path, err.value.line) == (str(path), line)
    assert err.value.message.startswith(message), err.value.message
