"""URDF text from a `RobotSpec`: links with estimated inertias, joints with limits, a tool frame."""

from __future__ import annotations

import numpy as np

from smart.robots.spec import JointSpec, RobotSpec


def _v(x: tuple[float, ...] | np.ndarray) -> str:
    return " ".join(f"{float(c):.9g}" for c in x)


def _inertial(mass: float, com: np.ndarray, length: float, radius: float) -> str:
    length = max(length, 2 * radius)
    i_axial = 0.5 * mass * radius**2
    i_trans = mass * (3 * radius**2 + length**2) / 12.0
    i = max(i_axial, i_trans)
    return (
        f'    <inertial><origin xyz="{_v(com)}" rpy="0 0 0"/><mass value="{mass:.6g}"/>'
        f'<inertia ixx="{i:.6g}" iyy="{i:.6g}" izz="{i:.6g}" ixy="0" ixz="0" iyz="0"/></inertial>\n'
    )


def _segment_visual(to: np.ndarray, radius: float) -> str:
    """A cylinder from the link origin to ``to`` (the next joint), for viewers."""
    length = float(np.linalg.norm(to))
    if length < 1e-6:
        return (
            f'    <visual><geometry><sphere radius="{radius:.4g}"/></geometry></visual>\n'
            f'    <collision><geometry><sphere radius="{radius:.4g}"/></geometry></collision>\n'
        )
    z = to / length
    pitch = float(np.arccos(np.clip(z[2], -1.0, 1.0)))
    yaw = float(np.arctan2(z[1], z[0]))
    origin = f'<origin xyz="{_v(to / 2)}" rpy="0 {pitch:.9g} {yaw:.9g}"/>'
    geom = f'<geometry><cylinder radius="{radius:.4g}" length="{length:.6g}"/></geometry>'
    return f"    <visual>{origin}{geom}</visual>\n    <collision>{origin}{geom}</collision>\n"


def _link(name: str, mass: float, to_next: np.ndarray, radius: float) -> str:
    length = float(np.linalg.norm(to_next))
    return (
        f'  <link name="{name}">\n'
        + _inertial(mass, to_next / 2, length, radius)
        + _segment_visual(to_next, radius)
        + "  </link>\n"
    )


def _joint(j: JointSpec, parent: str, child: str) -> str:
    return (
        f'  <joint name="{j.name}" type="{j.type.value}">\n'
        f'    <parent link="{parent}"/><child link="{child}"/>\n'
        f'    <origin xyz="{_v(j.xyz)}" rpy="{_v(j.rpy)}"/><axis xyz="{_v(j.axis)}"/>\n'
        f'    <limit lower="{j.lower:.9g}" upper="{j.upper:.9g}" velocity="{j.velocity:.9g}" '
        f'effort="{j.effort:.9g}"/>\n'
        f'    <dynamics damping="0" friction="0"/>\n'
        "  </joint>\n"
    )


def to_urdf(spec: RobotSpec) -> str:
    """The robot as a URDF document; link ``base`` is the robot's base frame."""
    parts = [f'<?xml version="1.0"?>\n<robot name="{spec.name}">\n']
    first = np.array(spec.joints[0].xyz)
    parts.append(_link("base", spec.base_mass_kg, first, 0.15))
    parent = "base"
    for i, j in enumerate(spec.joints):
        child = f"link{i + 1}"
        nxt = np.array(spec.joints[i + 1].xyz) if i + 1 < spec.dof else np.array(spec.tool_xyz)
        parts.append(_joint(j, parent, child))
        parts.append(_link(child, j.mass_kg, nxt, j.radius_m))
        parent = child
    parts.append(
        f'  <joint name="tool_joint" type="fixed"><parent link="{parent}"/>'
        f'<child link="{spec.tool_frame}"/>'
        f'<origin xyz="{_v(spec.tool_xyz)}" rpy="{_v(spec.tool_rpy)}"/></joint>\n'
    )
    parts.append(
        f'  <link name="{spec.tool_frame}"><inertial><origin xyz="0 0 0"/><mass value="0.2"/>'
        '<inertia ixx="1e-4" iyy="1e-4" izz="1e-4" ixy="0" ixz="0" iyz="0"/></inertial></link>\n'
    )
    parts.append("</robot>\n")
    return "".join(parts)
