"""The robots of the seed paper's Sandia cell, as parameter tables.

Kinematics follow the published tables (Craig's modified DH for the PUMA 760, Corke's
standard DH for the PUMA 560).  Masses,
inertias, torque limits and the PaR travels are *estimates* (not published),
sized so each arm carries the payload named in its table with margin.
"""

from __future__ import annotations

from math import pi, radians

from smart.robots.spec import JointSpec, JointType, RobotSpec, modified_dh, standard_dh

R, P = JointType.REVOLUTE, JointType.PRISMATIC


def _deg(lo: float, hi: float) -> tuple[float, float]:
    return radians(lo), radians(hi)


def puma760() -> RobotSpec:
    """Unimation PUMA 760, Craig's modified DH; shoulder 1.12 m above the floor, reach ≈ 1.25 m."""
    rows = [  # α_{i−1}, a_{i−1}, d_i
        (0.0, 0.0, 0.0),
        (-pi / 2, 0.0, 0.0),
        (0.0, 0.650, 0.190),
        (-pi / 2, 0.0, 0.600),
        (pi / 2, 0.0, 0.0),
        (-pi / 2, 0.0, 0.0),
    ]
    ranges = [(-160, 160), (-200, 20), (-225, 45), (-266, 266), (-100, 100), (-266, 266)]
    speeds = [90, 90, 90, 180, 180, 180]
    efforts = [1200.0, 1500.0, 700.0, 120.0, 120.0, 80.0]
    masses = [60.0, 45.0, 25.0, 5.0, 3.0, 1.5]
    radii = [0.15, 0.12, 0.09, 0.06, 0.05, 0.04]
    joints = []
    for i, (alpha, a, d) in enumerate(rows):
        xyz, rpy = modified_dh(alpha, a, d)
        if i == 0:
            xyz = (0.0, 0.0, 1.12)
        lo, hi = _deg(*ranges[i])
        joints.append(
            JointSpec(
                f"j{i + 1}",
                R,
                xyz,
                rpy,
                lo,
                hi,
                radians(speeds[i]),
                efforts[i],
                masses[i],
                radius_m=radii[i],
            )
        )
    return RobotSpec(
        "puma760",
        tuple(joints),
        tool_xyz=(0.0, 0.0, 0.25),
        base_mass_kg=250.0,
        payload_kg=20.0,
        home=(0.0, radians(-40.5), radians(-2.0), 0.0, radians(42.5), 0.0),
        notes="tool 0.25 m past the wrist centre; link masses, efforts estimated for a 20 kg payload",
    )


def puma560() -> RobotSpec:
    """Unimation PUMA 560, standard DH (Corke); base height 0.672 m."""
    rows = [  # d_i, a_i, α_i (standard DH)
        (0.6718, 0.0, pi / 2),
        (0.0, 0.4318, 0.0),
        (0.15005, 0.0203, -pi / 2),
        (0.4318, 0.0, pi / 2),
        (0.0, 0.0, -pi / 2),
        (0.0, 0.0, 0.0),
    ]
    ranges = [(-160, 160), (-45, 225), (-225, 45), (-110, 170), (-100, 100), (-266, 266)]
    speeds = [90, 90, 90, 180, 180, 180]
    efforts = [100.0, 180.0, 90.0, 20.0, 20.0, 15.0]
    masses = [15.0, 17.4, 4.8, 0.82, 0.34, 0.09]
    joints = []
    origin: tuple = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    for i, (d, a, alpha) in enumerate(rows):
        lo, hi = _deg(*ranges[i])
        joints.append(
            JointSpec(
                f"j{i + 1}",
                R,
                origin[0],
                origin[1],
                lo,
                hi,
                radians(speeds[i]),
                efforts[i],
                masses[i],
                radius_m=0.05,
            )
        )
        origin = standard_dh(alpha, a, d)
    tool = (origin[0][0], origin[0][1], origin[0][2] + 0.15)
    return RobotSpec(
        "puma560",
        tuple(joints),
        tool_xyz=tool,
        base_mass_kg=60.0,
        payload_kg=2.5,
        home=(0.0, radians(22.0), radians(-171.8), 0.0, radians(-30.2), radians(180.0)),
        notes="masses from Armstrong et al. as used by Corke; payload 2.5 kg",
    )


def _axis(
    name: str, axis: tuple[float, float, float], travel_m: float, mass_kg: float, radius_m: float
) -> JointSpec:
    """A gantry's Cartesian axis: 0.5 m/s, 20 kN."""
    zero = (0.0, 0.0, 0.0)
    return JointSpec(name, P, zero, zero, 0.0, travel_m, 0.5, 20000.0, mass_kg, axis=axis, radius_m=radius_m)


def par_gantry(with_wrist: bool = True) -> RobotSpec:
    """PaR overhead gantry: runway X, bridge Y, mast Z pointing down, yaw; optional 2-axis wrist.

    Travels (estimated): X 0–8 m, Y 0–4 m, Z 0–2 m at 0.5 m/s; the base frame
    is the runway origin, 3.5 m above the floor.  Without its wrist it lifts
    680 kg (1500 lb) as a 4-axis robot.
    """
    joints = [
        _axis("x", (1.0, 0.0, 0.0), 8.0, 800.0, 0.2),
        _axis("y", (0.0, 1.0, 0.0), 4.0, 400.0, 0.15),
        _axis("z", (0.0, 0.0, -1.0), 2.0, 200.0, 0.12),
        JointSpec(
            "yaw",
            R,
            (0.0, 0.0, -0.6),
            (pi, 0.0, 0.0),
            *_deg(-270, 270),
            radians(90),
            1500.0,
            40.0,
            radius_m=0.1,
        ),
    ]
    if with_wrist:
        joints += [
            JointSpec(
                "pitch",
                R,
                (0.0, 0.0, 0.3),
                (-pi / 2, 0.0, 0.0),
                *_deg(-120, 120),
                radians(90),
                800.0,
                20.0,
                radius_m=0.08,
            ),
            JointSpec(
                "roll",
                R,
                (0.0, -0.25, 0.0),
                (pi / 2, 0.0, 0.0),
                *_deg(-270, 270),
                radians(180),
                400.0,
                8.0,
                radius_m=0.06,
            ),
        ]
        tool, payload, home = (0.0, 0.0, 0.2), 200.0, (2.0, 1.0, 1.0, 0.0, 0.5, 0.0)
        name = "par6"
    else:
        tool, payload, home = (0.0, 0.0, 0.3), 680.0, (2.0, 1.0, 1.0, 0.0)
        name = "par4"
    # Hanging straight down, the wrist's yaw and roll are in line (pitch 0, a singularity): its
    # inverse kinematics is damped, or the two counter-rotate (1 rad/s in the paper demo) at the
    # smallest turn it is asked for across the singular axis, and squeeze what it holds.
    return RobotSpec(
        name,
        tuple(joints),
        tool_xyz=tool,
        base_mass_kg=2000.0,
        payload_kg=payload,
        home=home,
        notes="travels, speeds, masses estimated (no public figures); mast axis points down",
        ik_damping=0.1 if with_wrist else 1e-3,
    )


CATALOG = {
    "puma760": puma760,
    "puma560": puma560,
    "par6": lambda: par_gantry(True),
    "par4": lambda: par_gantry(False),
}
