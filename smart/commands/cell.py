"""`smart cell`: show a work cell, and export its robots as URDF files."""

from __future__ import annotations

import argparse
import json
from math import degrees
from pathlib import Path

import numpy as np
import pinocchio as pin

from smart.cells import CELLS, CellSpec, cell_named, load_cell
from smart.errors import SimError, UnknownNameError
from smart.geometry.kinematics import RobotModel


def _joints(m: RobotModel) -> list[str]:
    out = []
    for j, name in enumerate(m.joint_names):
        rail = bool(m.prismatic[j])
        scale, unit, speed = (1.0, " m", " m/s") if rail else (degrees(1.0), "°", "°/s")
        out.append(
            f"      {name:6s} {'prismatic' if rail else 'revolute':9s} {m.q_min[j] * scale:8.1f} … "
            f"{m.q_max[j] * scale:6.1f}{unit}  {m.qd_max[j] * scale:5.1f}{speed}  {m.effort[j]:g} "
            f"{'N' if rail else 'N·m'}"
        )
    return out


def describe(cell: CellSpec, verbose: bool = False) -> str:
    lines = [f"cell {cell.name}: {cell.notes}".rstrip(": "), "robots:"]
    for r in cell.robots:
        m = RobotModel(r.robot.urdf, r.robot.tool_frame, r.name)
        x, y, z = r.X_W_B.translation
        yaw = np.degrees(pin.rpy.matrixToRpy(r.X_W_B.rotation)[2])
        extra = " (optional)" if r.optional else ""
        lines.append(
            f"  {r.name:9s} {r.model:8s} {m.dof} axes, payload {r.robot.payload_kg:g} kg, "
            f"base at ({x:.2f}, {y:.2f}, {z:.2f}) m, yaw {yaw:.0f}°{extra}"
        )
        if verbose:
            lines.extend(_joints(m))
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
        path = out / f"{r.name}.urdf"
        path.write_text(r.robot.urdf)
        files.append(path)
        q0 = tuple(r.start_q())
        robots.append(
            {
                "name": r.name,
                "model": r.model,
                "urdf": path.name,
                "tool_frame": r.robot.tool_frame,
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


def resolve(name: str) -> CellSpec:
    """A shipped cell by name, or a cell file."""
    if name in CELLS:
        return cell_named(name)
    path = Path(name)
    if path.suffix != ".toml" and not path.exists():
        raise UnknownNameError("cell", name, [*CELLS, "a .toml cell file"])
    return load_cell(path)


def in_pybullet(cell: CellSpec) -> str:
    """Load every robot into pybullet as a run would, and compare its tool pose there with
    Pinocchio's at the start joints: the two engines read the same URDF the same way."""
    from smart.sim.world import World

    worst_m = 0.0
    with World(cell) as world:
        for r in world.robots.values():
            X_pb = r.tool_pose_W()
            X_pin = r.X_W_B * r.model.fk(r.measure().q)
            worst_m = max(worst_m, float(np.linalg.norm(X_pb.translation - X_pin.translation)))
    agree = f"{worst_m * 1e6:.3f} µm"
    return f"checked: every robot loads into pybullet; its tool pose agrees with Pinocchio's within {agree}"


def run(args: argparse.Namespace) -> int:
    cell = resolve(args.cell)
    print(describe(cell, args.joints))
    print(in_pybullet(cell))
    if args.export:
        for path in export(cell, Path(args.export)):
            print(f"wrote {path}")
    return 0


def add_parser(sub) -> None:
    p = sub.add_parser(
        "cell",
        help="show and check a work cell (shipped, or a .toml cell file); --export writes its URDFs",
        description="Show the robots, obstacles and runways of a cell, a shipped one by name "
        f"({', '.join(sorted(CELLS))}) or a cell file (TOML), and check it: every value of the file, "
        "every robot loaded into pybullet, its tool where Pinocchio puts it. A wrong cell file is "
        "reported as FILE:LINE:COL: error: ... and exits 1. With --export, write one URDF per robot "
        "(the same text pybullet and Pinocchio load) and cell.json with the base poses.",
    )
    p.add_argument(
        "cell", nargs="?", default="sandia", help="a shipped cell's name or a cell file (default: sandia)"
    )
    p.add_argument("--export", metavar="DIR", help="directory to write the URDFs and cell.json into")
    p.add_argument("--joints", action="store_true", help="list each robot's joints: range, speed, effort")
    p.set_defaults(func=run)
