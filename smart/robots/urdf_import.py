"""A robot from a URDF file no one here wrote: its serial chain to a tool, as one URDF text.

The text is what pybullet, Pinocchio and the recording load: the file's own links,
inertias, limits and meshes (paths made absolute, ``package://`` resolved), the joints
off the chain from the root link to the tool link locked (made fixed where they stand),
and a tool frame added at the given offset from the tool link.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from smart.errors import RobotModelError

TOOL_FRAME = "smart_tool"  # the frame added at the tool offset
MOVABLE = {"revolute", "prismatic"}


class UrdfError(RobotModelError):
    """A URDF file cannot serve as a robot: unreadable, no such link, a chain it cannot move."""


@dataclass(frozen=True)
class ImportedChain:
    urdf: str  # the text to load
    joints: tuple[str, ...]  # the chain's movable joints, base to tool
    locked: tuple[str, ...]  # movable joints off the chain (or asked to be), now fixed


def import_urdf(
    path: Path,
    tool_link: str,
    tool_xyz: tuple[float, float, float] = (0.0, 0.0, 0.0),
    tool_rpy: tuple[float, float, float] = (0.0, 0.0, 0.0),
    lock: dict[str, float] | None = None,
    shown: str = "",
) -> ImportedChain:
    """The chain of ``path`` from its root link to ``tool_link``; ``lock`` fixes joints at a
    value (rad, m); every movable joint off the chain is fixed at its value nearest zero.
    ``shown``: the file's name in messages (default: its own)."""
    lock = dict(lock or {})
    label = shown or path.name
    root = _read(path, label)
    links = [e.get("name", "") for e in root.findall("link")]
    joints = {e.get("name", ""): e for e in root.findall("joint")}
    if tool_link not in links:
        raise UrdfError(f"no link '{tool_link}' in {label}; links are: {', '.join(links)}")
    for name in lock:
        if name not in joints:
            raise UrdfError(f"no joint '{name}' to lock in {label}; joints are: {', '.join(joints)}")
    if TOOL_FRAME in links:
        raise UrdfError(f"{label} has a link named '{TOOL_FRAME}', the name of the tool frame added")
    chain = _chain(joints, tool_link)
    locked = []
    for name, e in joints.items():
        kind = e.get("type", "")
        on_chain = name in chain and name not in lock
        if on_chain and kind not in MOVABLE | {"fixed"}:
            raise UrdfError(
                f"joint '{name}' of {label} is {kind}: a robot's chain moves through revolute and "
                "prismatic joints with limits (give it type revolute and a <limit>)"
            )
        if on_chain and kind in MOVABLE and e.find("limit") is None:
            raise UrdfError(f"joint '{name}' of {label} has no <limit>: its range, speed and effort")
        if not on_chain and kind != "fixed":
            _fix(e, lock.get(name), label)
            locked.append(name)
    _absolute_files(root, path, label)
    _add_tool(root, tool_link, tool_xyz, tool_rpy)
    moving = tuple(n for n in chain if joints[n].get("type") in MOVABLE)
    if not moving:
        raise UrdfError(f"no joint moves between the root of {label} and '{tool_link}'")
    return ImportedChain(ET.tostring(root, encoding="unicode"), moving, tuple(locked))


def _read(path: Path, label: str) -> ET.Element:
    try:
        root = ET.parse(path).getroot()
    except OSError as err:
        raise UrdfError(f"cannot read {path}: {err.strerror}") from err
    except ET.ParseError as err:
        line, col = err.position
        raise UrdfError(f"{label} is not valid XML (line {line}, column {col + 1})") from err
    if root.tag != "robot":
        raise UrdfError(f"{label} is not a URDF: its root element is <{root.tag}>, not <robot>")
    return root


def _chain(joints: dict[str, ET.Element], tool_link: str) -> list[str]:
    """The joints from the root link down to ``tool_link``, in order."""
    parent_joint = {}
    for name, e in joints.items():
        child = e.find("child")
        if child is not None:
            parent_joint[child.get("link")] = name
    out, link, seen = [], tool_link, set()
    while link in parent_joint and link not in seen:
        seen.add(link)
        name = parent_joint[link]
        out.append(name)
        parent = joints[name].find("parent")
        link = parent.get("link") if parent is not None else None
    return out[::-1]


def _origin(e: ET.Element) -> pin.SE3:
    o = e.find("origin")
    xyz = _floats(o.get("xyz", "0 0 0")) if o is not None else np.zeros(3)
    rpy = _floats(o.get("rpy", "0 0 0")) if o is not None else np.zeros(3)
    return pin.SE3(pin.rpy.rpyToMatrix(*rpy), xyz)


def _floats(text: str) -> np.ndarray:
    return np.array([float(x) for x in text.split()])


def _fix(e: ET.Element, value: float | None, label: str) -> None:
    """Make a movable joint fixed where it stands at ``value`` (default: the value in its range
    nearest zero)."""
    name, kind = e.get("name"), e.get("type")
    limit = e.find("limit")
    lo = float(limit.get("lower", "0")) if limit is not None else -np.inf
    hi = float(limit.get("upper", "0")) if limit is not None else np.inf
    if kind == "continuous":
        lo, hi = -np.inf, np.inf
    if value is None:
        value = float(np.clip(0.0, lo, hi))
    elif not lo - 1e-12 <= value <= hi + 1e-12:
        raise UrdfError(
            f"joint '{name}' of {label} cannot be locked at {value:g}: its range is {lo:g} … {hi:g}"
        )
    axis_el = e.find("axis")
    axis = _floats(axis_el.get("xyz", "1 0 0")) if axis_el is not None else np.array([1.0, 0.0, 0.0])
    axis = axis / np.linalg.norm(axis)
    if kind == "prismatic":
        motion = pin.SE3(np.eye(3), axis * value)
    else:
        motion = pin.SE3(pin.exp3(axis * value), np.zeros(3))
    X = _origin(e) * motion
    for tag in ("origin", "axis", "limit", "dynamics", "mimic", "safety_controller", "calibration"):
        for child in e.findall(tag):
            e.remove(child)
    e.set("type", "fixed")
    ET.SubElement(e, "origin", xyz=_v(X.translation), rpy=_v(pin.rpy.matrixToRpy(X.rotation)))


def _absolute_files(root: ET.Element, path: Path, label: str) -> None:
    """Mesh and texture files as absolute paths: the text is loaded from elsewhere."""
    here = path.resolve().parent
    for e in root.iter():
        if e.tag in ("mesh", "texture") and e.get("filename"):
            e.set("filename", str(_resolve(e.get("filename", ""), here, label)))


def _resolve(name: str, here: Path, label: str) -> Path:
    if name.startswith("package://"):
        rest = Path(name.removeprefix("package://"))
        tries = [here / rest] + [d / rest for d in here.parents] + [here / Path(*rest.parts[1:])]
    elif name.startswith("file://"):
        tries = [Path(name.removeprefix("file://"))]
    else:
        tries = [here / name]
    for t in tries:
        if t.is_file():
            return t
    raise UrdfError(f"{label}: mesh '{name}' not found (looked for {tries[0]})")


def _add_tool(root: ET.Element, link: str, xyz, rpy) -> None:
    j = ET.SubElement(root, "joint", name=f"{TOOL_FRAME}_joint", type="fixed")
    ET.SubElement(j, "parent", link=link)
    ET.SubElement(j, "child", link=TOOL_FRAME)
    ET.SubElement(j, "origin", xyz=_v(xyz), rpy=_v(rpy))
    tool = ET.SubElement(root, "link", name=TOOL_FRAME)
    inertial = ET.SubElement(tool, "inertial")  # pybullet gives a link with none a mass of 1 kg
    ET.SubElement(inertial, "origin", xyz="0 0 0", rpy="0 0 0")
    ET.SubElement(inertial, "mass", value="0.001")
    ET.SubElement(inertial, "inertia", ixx="1e-7", iyy="1e-7", izz="1e-7", ixy="0", ixz="0", iyz="0")


def _v(x) -> str:
    return " ".join(f"{float(c):.12g}" for c in x)


__all__ = ["TOOL_FRAME", "ImportedChain", "UrdfError", "import_urdf"]
