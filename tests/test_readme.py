"""The README's Python example runs as printed, and its two-robot carry ends where it was sent."""

import contextlib
import io
import re
from pathlib import Path

import numpy as np

README = Path(__file__).resolve().parents[1] / "README.md"


def test_the_python_example_runs_and_carries_the_beam_to_its_target():
    (code,) = re.findall(r"## Using the network from Python\n\n```python\n(.*?)```", README.read_text(), re.S)
    scope: dict = {}
    with contextlib.redirect_stdout(io.StringIO()) as out:
        exec(compile(code, str(README), "exec"), scope)
    energies = eval(out.getvalue().strip(), {})  # what it prints: J per module
    assert energies and all(np.isfinite(e) for e in energies.values()), energies
    passive = {name: e for name, e in energies.items() if not name.endswith("_path")}  # the source gives
    assert min(passive.values()) >= -1e-9, passive
    scene, target = scope["scene"], scope["target"]
    for i, grasp in enumerate(scene.grasps):  # each tool at its grasp point of the carried beam
        error = scene.tool_world(i).actInv(target * grasp)
        assert np.linalg.norm(error.translation) < 1e-3, i


def test_the_cell_file_example_is_a_cell_file(tmp_path):
    (text,) = re.findall(r"## Cells and robots of your own\n.*?```toml\n(.*?)```", README.read_text(), re.S)
    from smart.cells import load_cell

    (tmp_path / "cell.toml").write_text(text)
    cell = load_cell(tmp_path / "cell.toml")
    assert [(r.name, r.model) for r in cell.robots] == [
        ("left", "kuka_iiwa/model.urdf"),
        ("right", "puma760"),
    ]
    assert [o.name for o in cell.obstacles] == ["table"]


def test_ci_runs_the_readmes_test_command_with_the_locked_versions():
    (block,) = re.findall(r"## Quick start \(Python 3.11\)\n\n```sh\n(.*?)```", README.read_text(), re.S)
    install_and_run, install_and_test = block.strip().splitlines()
    ci = (README.parent / ".ci" / "run").read_text()
    assert install_and_test in ci
    assert "-c constraints.txt" in install_and_run and "-c constraints.txt" in install_and_test
    pinned = dict(
        line.split("==")
        for line in (README.parent / "constraints.txt").read_text().splitlines()
        if "==" in line
    )
    words = " ".join(README.read_text().split())
    for name in ("numpy", "pin", "pybullet", "numba", "lark"):
        assert f"{name} {pinned[name]}" in words, f"the README names {name}'s locked version"


def test_every_test_path_ci_names_exists():
    """A test file moved or renamed without CI's stage that names it would run nothing of it."""
    ci = (README.parent / ".ci" / "run").read_text()
    named = set(re.findall(r"\btests/[\w/]+(?:\.py)?", ci))
    assert named and all((README.parent / p).exists() for p in named), sorted(
        p for p in named if not (README.parent / p).exists()
    )
