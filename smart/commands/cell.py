"""`smart cell`: show a work cell, and export its robots as URDF files."""

from __future__ import annotations

import argparse
import json
from math import degrees
from pathlib import Path

import numpy as np
import pinocchio as pin

from smart.errors import SimError
from smart.robots import CATALOG, to_urdf
from smart.sim.cell import CELLS, CellSpec, cell_named


def _joints(spec) -> list[str]:
    out = []
    for j in spec.joints:
        revolute = j.type.value == "revolute"
        scale, unit, speed = (degrees(1.0), "°", "°/s") if revolute else (1.0, " m", " m/s")
        out.append(
            f"      {j.name:6s} {j.type.value:9s} {j.lower * scale:8.1f} … {j.upper * scale:6.1f}{unit}  "
            f"{j.velocity * scale:5.1f}{speed}  {j.effort:g} {'N·m' if revolute else 'N'}"
        )
    return out


def describe(cell: CellSpec, verbose: bool = False) -> str:
    lines = [f"cell {cell.name}: {cell.notes}".rstrip(": "), "robots:"]
    for r in cell.robots:
        spec = CATALOG[r.model]()
        x, y, z = r.X_W_B.translation
        yaw = np.degrees(pin.rpy.matrixToRpy(r.X_W_B.rotation)[2])
        extra = " (optional)" if r.optional else ""
        lines.append(
            f"  {r.name:9s} {r.model:8s} {spec.dof} axes, payload {spec.payload_kg:g} kg, "
            f"base at ({x:.2f}, {y:.2f}, {z:.2f}) m, yaw {yaw:.0f}°{extra}"
        )
        if verbose:
            lines.extend(_joints(spec))
    for o in cell.obstacles:
        x, y, z = o.X_W.translation
        size = " × ".join(f"{s:g}" for s in o.size_m)
        lines.append(f"obstacle {o.name}: box {size} m at ({x:.2f}, {y:.2f}, {z:.2f}) m")
    for w in cell.runways:
        lines.append(f"runway: {w.a} and {w.b} share a rail (joint {w.axis}), kept {w.clearance_m:g} m apart")
    return "\n".join(lines)


def export(cell: CellSpec, out: Path) -> list[Path]:
    """One URDF per robot and ``cell.json`` (bases, start joints, obstacles, runways)."""
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise SimError(f"cannot create {out}: {err.strerror}") from err
    files, robots = [], []
    for r in cell.robots:
        spec = CATALOG[r.model]()
        path = out / f"{r.name}.urdf"
        path.write_text(to_urdf(spec))
        files.append(path)
        q0 = r.q0 if r.q0 is not None else tuple(spec.home_q())
        robots.append(
            {
                "name": r.name,
                "model": r.model,
                "urdf": path.name,
                "tool_frame": spec.tool_frame,
                "base_xyz_m": list(map(float, r.X_W_B.translation)),
                "base_quat_xyzw": list(map(float, pin.Quaternion(r.X_W_B.rotation).coeffs())),
                "q0": list(map(float, q0)),
            }
        )
    doc = {
        "cell": cell.name,
        "robots": robots,
        "obstacles": [
            {"name": o.name, "box_size_m": list(o.size_m), "xyz_m": list(map(float, o.X_W.translation))}
            for o in cell.obstacles
        ],
        "runways": [{"a": w.a, "b": w.b, "axis": w.axis, "clearance_m": w.clearance_m} for w in cell.runways],
    }
    (out / "cell.json").write_text(json.dumps(doc, indent=2) + "\n")
    return files + [out / "cell.json"]


def run(args: argparse.Namespace) -> int:
    cell = cell_named(args.cell)
    print(describe(cell, args.joints))
    if args.export:
        for path in export(cell, Path(args.export)):
            print(f"wrote {path}")
    return 0


def add_parser(sub) -> None:
    p = sub.add_parser(
        "cell",
        help="show a work cell; --export DIR writes its robots' URDFs and cell.json",
        description="Show the robots, obstacles and runways of a cell. With --export, write one URDF "
        "per robot (the same file pybullet and Pinocchio load) and cell.json with the base poses.",
    )
    p.add_argument("cell", nargs="?", default="sandia", choices=sorted(CELLS), help="cell (default: sandia)")
    p.add_argument("--export", metavar="DIR", help="directory to write the URDFs and cell.json into")
    p.add_argument("--joints", action="store_true", help="list each robot's joints: range, speed, effort")
    p.set_defaults(func=run)
