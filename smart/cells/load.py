"""A cell from a TOML file: robots (catalog models or URDF files), obstacles, runways.

Every value is checked where it is read, and a wrong one is reported at its key's line
(`CellFileError`).  Units are in the key's name (``_m``, ``_deg``, ``_kg``); joint values
(``start``, ``lock``, ``joint_speeds``) are in the URDF's own units (rad, m; rad/s, m/s).
"""

from __future__ import annotations

import re
import tomllib
import xml.etree.ElementTree as ET
from dataclasses import replace
from math import degrees, radians
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from smart.cells.box import BoxSpec
from smart.cells.locate import Key, key_lines
from smart.cells.shipped import CELLS
from smart.cells.spec import CellSpec, RobotPlacement, Runway, catalog_robot
from smart.errors import CellFileError, RobotModelError
from smart.geometry.kinematics import RobotModel
from smart.robots import CATALOG, RobotDescription
from smart.robots.urdf_import import TOOL_FRAME, import_urdf

TOP_KEYS = ("name", "notes", "extends", "robot", "obstacle", "runway")
ROBOT_KEYS = (
    "name", "model", "urdf", "tool_link", "tool_xyz_m", "tool_rpy_deg", "base_xyz_m", "base_rpy_deg",
    "start", "start_deg", "payload_kg", "optional", "lock", "joint_speeds", "servo_ratio", "ik_damping",
)  # fmt: skip
OBSTACLE_KEYS = ("name", "box_m", "at_m", "yaw_deg", "rgba")
RUNWAY_KEYS = ("robots", "axis", "clearance_m")
NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*$")
# what a new model or URDF brings its own of
ROBOT_REPLACED = ("model", "urdf", "tool_link", "tool_xyz_m", "tool_rpy_deg", "start", "start_deg", "lock",
                  "joint_speeds", "payload_kg", "ik_damping")  # fmt: skip


def load_cell(path: Path, _extending: tuple[Path, ...] = ()) -> CellSpec:
    """The cell ``path`` describes; `CellFileError` at the first thing wrong in it."""
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as err:
        why = err.strerror if isinstance(err, OSError) else "not UTF-8 text"
        raise CellFileError(str(path), 1, 1, f"cannot read cell file: {why}") from err
    return _Reader(path, text, _extending).cell()


class _Reader:
    def __init__(self, path: Path, text: str, extending: tuple[Path, ...] = ()) -> None:
        self.path, self.text = path, text
        self.lines = key_lines(text)
        self.extending = (*extending, path.resolve())
        self.remap: dict[str, dict[int, int]] = {}  # extending: a table's index → its index here
        self.models: dict[str, RobotModel] = {}  # each robot's kinematics, read once

    def fail(self, key: Key, message: str) -> CellFileError:
        if key and key[0] in self.remap and len(key) > 1:
            mine = self.remap[str(key[0])].get(int(key[1]))
            key = ("extends",) if mine is None else (key[0], mine, *key[2:])
        return self._fail(key, message)

    def _fail(self, key: Key, message: str) -> CellFileError:
        while key and key not in self.lines:
            key = key[:-1]
        line, col = self.lines.get(key, (1, 1))
        return CellFileError(str(self.path), line, col, message)

    def document(self) -> dict:
        """The file's tables, those of the cell it extends merged in."""
        try:
            doc = tomllib.loads(self.text)
        except tomllib.TOMLDecodeError as err:
            m = re.search(r"\(at line (\d+), column (\d+)\)", str(err))
            line, col = (int(m.group(1)), int(m.group(2))) if m else (1, 1)
            message = re.sub(r"\s*\(at line \d+, column \d+\)", "", str(err))
            raise CellFileError(str(self.path), line, col, f"not valid TOML: {message}") from err
        self.known(doc, (), TOP_KEYS, "a cell")
        return self.extend(doc) if "extends" in doc else doc

    def cell(self) -> CellSpec:
        doc = self.document()
        name = self.string(doc, ("name",), default=self.path.stem)
        robots = [self.robot(r, i) for i, r in enumerate(self.tables(doc, "robot"))]
        if not robots:
            raise self.fail((), "a cell needs at least one [[robot]]")
        seen: dict[str, int] = {}
        for i, r in enumerate(robots):
            if r.name in seen:
                raise self.fail(("robot", i, "name"), f"two robots are named '{r.name}'")
            seen[r.name] = i
        obstacles = [self.obstacle(o, i) for i, o in enumerate(self.tables(doc, "obstacle"))]
        names = [o.name for o in obstacles]
        for i, n in enumerate(names):
            if n in names[:i]:
                raise self.fail(("obstacle", i, "name"), f"two obstacles are named '{n}'")
        runways = [self.runway(w, i, robots) for i, w in enumerate(self.tables(doc, "runway"))]
        notes = self.string(doc, ("notes",), default="")
        return CellSpec(name, tuple(robots), tuple(obstacles), tuple(runways), notes, str(self.path))

    def extend(self, doc: dict) -> dict:
        """``extends = "sandia"`` (a shipped cell, or a cell file relative to this one): its
        robots, obstacles and runways, then this file's.  A robot or obstacle of the same name
        takes this file's keys over the other's (a new model or URDF: its tool and start too)."""
        given = self.string(doc, ("extends",))
        path = CELLS.get(given) or (self.path.parent / given)
        if not path.is_file():
            shipped = ", ".join(sorted(CELLS))
            raise self.fail(
                ("extends",), f"extends '{given}': no such cell file, nor a shipped cell ({shipped})"
            )
        if path.resolve() in self.extending:
            raise self.fail(("extends",), f"extends '{given}', which extends this file: a cycle")
        load_cell(path, self.extending)  # its own mistakes, at its own lines
        base = _Reader(path, path.read_text(encoding="utf-8"), self.extending).document()
        for r in base.get("robot", []):
            if "urdf" in r and (path.parent / r["urdf"]).is_file():  # relative to the base file
                r["urdf"] = str((path.parent / r["urdf"]).resolve())
        out = {k: v for k, v in base.items() if k != "extends"}
        out.update({k: v for k, v in doc.items() if k not in ("extends", "robot", "obstacle", "runway")})
        out["robot"], self.remap["robot"] = _merged(
            base.get("robot", []), doc.get("robot", []), ROBOT_REPLACED
        )
        out["obstacle"], self.remap["obstacle"] = _merged(
            base.get("obstacle", []), doc.get("obstacle", []), ()
        )
        runways = base.get("runway", [])
        out["runway"] = runways + doc.get("runway", [])
        self.remap["runway"] = {len(runways) + i: i for i in range(len(doc.get("runway", [])))}
        return out

    # -- the parts -----------------------------------------------------------------
    def robot(self, t: dict, i: int) -> RobotPlacement:
        k = ("robot", i)
        self.known(t, k, ROBOT_KEYS, "a [[robot]]")
        name = self.string(t, (*k, "name"))
        if not NAME.match(name):
            raise self.fail(
                (*k, "name"), f"robot name '{name}' is not a name a task can use (letters, digits, _)"
            )
        what = f"robot '{name}'"
        robot = self.description(t, k, what)
        try:
            model = RobotModel(robot.urdf, robot.tool_frame, name)
        except RobotModelError as err:
            raise self.fail((*k, "urdf"), f"{what}: {err}") from err
        robot = self.overrides(t, k, what, robot, model)
        if robot.urdf is not model.urdf:
            model = RobotModel(robot.urdf, robot.tool_frame, name)
        X = pin.SE3(self.rotation(t, (*k, "base_rpy_deg")), self.vector(t, (*k, "base_xyz_m")))
        if not model.within_limits(np.array(robot.home)):  # a URDF's: zero, or nearest it
            robot = replace(robot, home=tuple(float(x) for x in np.clip(0.0, model.q_min, model.q_max)))
        q0 = self.start(t, k, what, model)
        ratio = self.number(t, (*k, "servo_ratio"), default=None)
        if ratio is not None and not 0 < ratio <= 0.5:
            raise self.fail((*k, "servo_ratio"), f"{what}: servo_ratio must be in (0, 0.5], got {ratio:g}")
        damping = self.number(t, (*k, "ik_damping"), default=robot.ik_damping)
        if not 0 < damping <= 1:
            raise self.fail((*k, "ik_damping"), f"{what}: ik_damping must be in (0, 1], got {damping:g}")
        robot = replace(robot, ik_damping=float(damping))
        optional = self.boolean(t, (*k, "optional"), default=False)
        self.models[name] = model
        return RobotPlacement(name, robot, X, q0, optional, ratio)

    def description(self, t: dict, k: Key, what: str) -> RobotDescription:
        has_model, has_urdf = "model" in t, "urdf" in t
        if has_model == has_urdf:
            raise self.fail(
                k,
                f"{what}: give either 'model' (one of: {', '.join(sorted(CATALOG))}) or 'urdf', "
                f"not {'both' if has_model else 'neither'}",
            )
        if has_model:
            model = self.string(t, (*k, "model"))
            if model not in CATALOG:
                raise self.fail(
                    (*k, "model"),
                    f"{what}: unknown model '{model}'; models are: {', '.join(sorted(CATALOG))}",
                )
            for key in ("tool_link", "tool_xyz_m", "tool_rpy_deg", "lock"):
                if key in t:
                    raise self.fail(
                        (*k, key), f"{what}: '{key}' is for a robot from a URDF; a catalog model has its tool"
                    )
            robot = catalog_robot(model)
            payload = self.number(t, (*k, "payload_kg"), default=robot.payload_kg)
            return replace(robot, payload_kg=self.nonnegative(payload, (*k, "payload_kg"), what))
        source = self.string(t, (*k, "urdf"))
        file = self.urdf_file(source, (*k, "urdf"), what)
        if "tool_link" not in t:
            raise self.fail(
                k, f"{what}: a robot from a URDF needs 'tool_link', the link its tool is fixed to"
            )
        if "payload_kg" not in t:
            raise self.fail(k, f"{what}: a robot from a URDF needs 'payload_kg', what it may carry")
        tool = self.string(t, (*k, "tool_link"))
        lock = self.lock(t, (*k, "lock"), what)
        try:
            chain = import_urdf(
                file,
                tool,
                tuple(self.vector(t, (*k, "tool_xyz_m"))),
                tuple(np.radians(self.vector(t, (*k, "tool_rpy_deg")))),
                lock,
                source,
            )
        except RobotModelError as err:
            at = "tool_link" if f"link '{tool}'" in str(err) else "lock" if "lock" in str(err) else "urdf"
            raise self.fail((*k, at), f"{what}: {err}") from err
        payload = self.nonnegative(self.number(t, (*k, "payload_kg")), (*k, "payload_kg"), what)
        return RobotDescription(source, chain.urdf, TOOL_FRAME, payload, (0.0,) * len(chain.joints))

    def urdf_file(self, source: str, key: Key, what: str) -> Path:
        """Relative to the cell file, else among the URDFs that ship with pybullet."""
        here = (self.path.parent / source).resolve()
        if here.is_file():
            return here
        import pybullet_data

        shipped = Path(pybullet_data.getDataPath()) / source
        if shipped.is_file():
            return shipped
        raise self.fail(
            key,
            f"{what}: no URDF file '{source}' (looked in {self.path.parent.resolve()} and in pybullet_data)",
        )

    def overrides(
        self, t: dict, k: Key, what: str, robot: RobotDescription, model: RobotModel
    ) -> RobotDescription:
        if "joint_speeds" not in t:
            return robot
        speeds = self.floats(t, (*k, "joint_speeds"), model.dof, "speeds (rad/s, m/s), one per joint")
        if min(speeds) <= 0:
            raise self.fail((*k, "joint_speeds"), f"{what}: every joint speed must be > 0")
        root = ET.fromstring(robot.urdf)
        for j in root.findall("joint"):
            if j.get("name") in model.joint_names and (limit := j.find("limit")) is not None:
                limit.set("velocity", f"{speeds[model.joint_names.index(j.get('name'))]:.12g}")
        return replace(robot, urdf=ET.tostring(root, encoding="unicode"))

    def start(self, t: dict, k: Key, what: str, model: RobotModel) -> tuple[float, ...] | None:
        if "start" in t and "start_deg" in t:
            raise self.fail(
                (*k, "start_deg"), f"{what}: give 'start' (rad, m) or 'start_deg' (°, m), not both"
            )
        key = "start_deg" if "start_deg" in t else "start"
        if key not in t:
            return None
        q = self.floats(
            t, (*k, key), model.dof, f"joint values, one per joint ({', '.join(model.joint_names)})"
        )
        if key == "start_deg":
            q = np.where(model.prismatic, q, np.radians(q))
        for j, name in enumerate(model.joint_names):
            lo, hi, v = model.q_min[j], model.q_max[j], q[j]
            if not lo - 1e-9 <= v <= hi + 1e-9:
                unit = (lambda x: f"{x:.3f} m") if model.prismatic[j] else (lambda x: f"{degrees(x):.1f}°")
                raise self.fail(
                    (*k, key),
                    f"{what}: start joint {name} at {unit(v)} is beyond its limits {unit(lo)} … {unit(hi)}",
                )
        return tuple(float(x) for x in q)

    def lock(self, t: dict, key: Key, what: str) -> dict[str, float]:
        value = t.get("lock", {})
        if not isinstance(value, dict) or not all(isinstance(v, int | float) for v in value.values()):
            raise self.fail(key, f"{what}: 'lock' is a table of joint = value (rad, m)")
        return {n: float(v) for n, v in value.items()}

    def obstacle(self, t: dict, i: int) -> BoxSpec:
        k = ("obstacle", i)
        self.known(t, k, OBSTACLE_KEYS, "an [[obstacle]]")
        name = self.string(t, (*k, "name"))
        size = self.floats(t, (*k, "box_m"), 3, "sizes (m)")
        if min(size) <= 0:
            raise self.fail((*k, "box_m"), f"obstacle '{name}': every size must be > 0 m")
        yaw = radians(self.number(t, (*k, "yaw_deg"), default=0.0))
        X = pin.SE3(pin.rpy.rpyToMatrix(0.0, 0.0, yaw), self.floats(t, (*k, "at_m"), 3, "coordinates (m)"))
        rgba = (
            tuple(self.floats(t, (*k, "rgba"), 4, "colour parts in [0, 1]"))
            if "rgba" in t
            else (0.5, 0.5, 0.55, 1.0)
        )
        return BoxSpec(name, tuple(size), 0.0, X, rgba=rgba)

    def runway(self, t: dict, i: int, robots: list[RobotPlacement]) -> Runway:
        k = ("runway", i)
        self.known(t, k, RUNWAY_KEYS, "a [[runway]]")
        names = t.get("robots")
        if not (isinstance(names, list) and len(names) == 2 and all(isinstance(n, str) for n in names)):
            raise self.fail(
                (*k, "robots"), 'a runway names the two robots that share it: robots = ["a", "b"]'
            )
        by_name = {r.name: r for r in robots}
        for n in names:
            if n not in by_name:
                raise self.fail((*k, "robots"), f"runway: no robot '{n}'; robots are: {', '.join(by_name)}")
        axis = self.number(t, (*k, "axis"), default=0)
        for n in names:
            model = self.models[n]
            if axis != int(axis) or not 0 <= axis < model.dof or not model.prismatic[int(axis)]:
                rails = [j for j in range(model.dof) if model.prismatic[j]]
                raise self.fail(
                    (*k, "axis"),
                    f"runway: joint {axis:g} of '{n}' is not a rail (prismatic joints: {rails or 'none'})",
                )
        clearance = self.number(t, (*k, "clearance_m"), default=1.5)
        if clearance <= 0:
            raise self.fail((*k, "clearance_m"), "runway: clearance_m must be > 0")
        return Runway(names[0], names[1], int(axis), clearance)

    # -- values --------------------------------------------------------------------
    def known(self, t: dict, key: Key, keys: tuple[str, ...], what: str) -> None:
        for name in t:
            if name not in keys:
                raise self.fail((*key, name), f"'{name}' is not a key of {what}; keys are: {', '.join(keys)}")

    def tables(self, doc: dict, name: str) -> list[dict]:
        value = doc.get(name, [])
        if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
            raise self.fail((name,), f"'{name}' is a list of tables: write each as [[{name}]]")
        return value

    def string(self, t: dict, key: Key, default: str | None = None) -> str:
        value = t.get(key[-1], default)
        if value is None:
            raise self.fail(key[:-1], f"'{key[-1]}' is missing")
        if not isinstance(value, str):
            raise self.fail(key, f"'{key[-1]}' is text: write it in quotes")
        return value

    def number(self, t: dict, key: Key, default: Any = ...) -> Any:
        value = t.get(key[-1], default)
        if value is ...:
            raise self.fail(key[:-1], f"'{key[-1]}' is missing")
        if value is not None and (isinstance(value, bool) or not isinstance(value, int | float)):
            raise self.fail(key, f"'{key[-1]}' is a number, got {value!r}")
        return value

    def nonnegative(self, value: float, key: Key, what: str) -> float:
        if value < 0:
            raise self.fail(key, f"{what}: '{key[-1]}' must be ≥ 0, got {value:g}")
        return float(value)

    def boolean(self, t: dict, key: Key, default: bool) -> bool:
        value = t.get(key[-1], default)
        if not isinstance(value, bool):
            raise self.fail(key, f"'{key[-1]}' is true or false")
        return value

    def floats(self, t: dict, key: Key, n: int, what: str) -> np.ndarray:
        value = t.get(key[-1])
        ok = isinstance(value, list) and all(
            isinstance(v, int | float) and not isinstance(v, bool) for v in value
        )
        if not ok or len(value) != n:
            got = f"{len(value)}" if isinstance(value, list) else repr(value)
            raise self.fail(key, f"'{key[-1]}' is {n} {what}, got {got}")
        return np.array(value, dtype=float)

    def vector(self, t: dict, key: Key) -> np.ndarray:
        return self.floats(t, key, 3, "numbers") if key[-1] in t else np.zeros(3)

    def rotation(self, t: dict, key: Key) -> np.ndarray:
        return pin.rpy.rpyToMatrix(*np.radians(self.vector(t, key)))


def _merged(
    base: list[dict], mine: list[dict], replaced: tuple[str, ...]
) -> tuple[list[dict], dict[int, int]]:
    """``base``'s tables, each that ``mine`` names again updated with its keys, then the rest;
    and where each of ``mine`` ended up (its index there → its index in ``mine``)."""
    out = [dict(t) for t in base]
    names = [t.get("name") for t in out]
    where = {}
    for i, t in enumerate(mine):
        if t.get("name") in names:
            at = names.index(t.get("name"))
            if "model" in t or "urdf" in t:
                for k in replaced:
                    out[at].pop(k, None)
            out[at].update(t)
        else:
            at = len(out)
            out.append(dict(t))
        where[at] = i
    return out, where


__all__ = ["load_cell"]
