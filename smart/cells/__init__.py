"""Work cells as data: the shipped cells and cell files (TOML) a task names."""

from __future__ import annotations

from functools import cache
from pathlib import Path

from smart.cells.box import BoxSpec
from smart.cells.load import load_cell
from smart.cells.shipped import CELLS
from smart.cells.spec import CellSpec, RobotPlacement, Runway, catalog_robot, with_model
from smart.errors import UnknownNameError


@cache
def cell_named(name: str) -> CellSpec:
    """A shipped cell (``sandia``); `UnknownNameError` lists them."""
    if name not in CELLS:
        raise UnknownNameError("cell", name, CELLS)
    return load_cell(CELLS[name])


def cell_file(path: Path) -> CellSpec:
    """The cell in ``path``, read again only when the file changes (an editor checks often)."""
    st = path.stat()
    return _read(path.resolve(), st.st_mtime_ns, st.st_size)


@cache
def _read(path: Path, mtime_ns: int, size: int) -> CellSpec:
    return load_cell(path)


def sandia() -> CellSpec:
    """The seed paper's laboratory (`sandia.toml`)."""
    return cell_named("sandia")


__all__ = [
    "CELLS",
    "BoxSpec",
    "CellSpec",
    "RobotPlacement",
    "Runway",
    "catalog_robot",
    "cell_file",
    "cell_named",
    "load_cell",
    "sandia",
    "with_model",
]
