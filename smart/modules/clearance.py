"""CLEARANCE: keeps robots apart, and off the cell's fixed obstacles, through their joints.

Each link is a capsule (its joint-to-joint segment, with the radius of its URDF
collision shape, at least ``link_radius_m``); every few ticks the
closest pair of points between two robots (or a robot and an obstacle box) is
found, and when the gap nears the clearance each robot's ROBOT-JOINTS is told
not to close it faster than ``gain·(gap − clearance)``.  ROBOT-JOINTS reflects
what asks for more, as it does at a joint limit: passive, so a robot driven at
another slows and stops short of it, and what pushed is felt up its chain.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from smart.errors import ConstantsError
from smart.events import EventKind
from smart.module import Module
from smart.modules.obstacle import Obstacle
from smart.modules.robot_joints import RobotJoints

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


@dataclass(frozen=True)
class ClearanceConstants:
    clearance_m: float = 0.10  # between two robots' capsule surfaces
    link_radius_m: float = 0.08
    obstacle_clearance_m: float = 0.03  # between a robot and a fixed obstacle
    tool_radius_m: float = 0.02  # the last link, the tool, is thinner: it works close to parts
    samples_per_link: int = 4
    gain_per_s: float = 5.0  # a gap may close at most this fast, relative to its margin
    watch_m: float = 0.15  # constraints start this far outside the clearance
    margin_m: float = 0.01  # robots are stopped this far outside it (what the servos overshoot)
    every_ticks: int = 5  # how often the gaps are measured (constraints hold in between)
    enforce: bool = True  # False: only measure the gaps and report them (a monitor)
    pairs_constrained: int = 6  # the closest point pairs of two robots that are constrained

    def __post_init__(self) -> None:
        if self.clearance_m <= 0 or self.link_radius_m < 0 or self.gain_per_s <= 0 or self.watch_m <= 0:
            raise ConstantsError("CLEARANCE: clearance, watch distance and gain must be > 0, radius ≥ 0")
        if self.every_ticks < 1:
            raise ConstantsError("CLEARANCE: every_ticks must be ≥ 1")
        if self.samples_per_link < 2:
            raise ConstantsError("CLEARANCE: at least 2 samples per link")


class _Body:
    """One robot seen as sample points on its links, with each point's Jacobian."""

    def __init__(self, joints: RobotJoints, X_W_B: pin.SE3, samples: int) -> None:
        self.joints = joints
        self.name = joints.robot.name
        m = joints.robot.model
        self.model, self.data = m.model, m.model.createData()
        self.tool_id = m.tool_id
        self.R, self.p = X_W_B.rotation, X_W_B.translation
        self.s = np.linspace(0.0, 1.0, samples)
        self.constraints: list[tuple[np.ndarray, float, float]] = []
        self.link_radii = _collision_radii(
            m.urdf, [self.model.names[j] for j in range(1, self.model.njoints)]
        )

    def radii(self, floor_m: float, tool_m: float) -> np.ndarray:
        """Each sample point's capsule radius; the tool's (the last segment) is ``tool_m``."""
        r = np.repeat(np.maximum(self.link_radii, floor_m), len(self.s))
        r[-len(self.s) :] = tool_m
        return r

    def points(self) -> tuple[np.ndarray, list[int]]:
        """Sample points (world) on every link segment, and the joint each belongs to."""
        q = self.joints.robot.measure().q
        pin.computeJointJacobians(self.model, self.data, q)
        pin.framesForwardKinematics(self.model, self.data, q)
        ends = [self.data.oMi[j].translation for j in range(self.model.njoints)]  # base first
        ends.append(self.data.oMf[self.tool_id].translation)
        pts, owner = [], []
        for i in range(len(ends) - 1):  # segment i is moved by joints 1..i (0: the fixed base)
            seg = ends[i][None, :] + self.s[:, None] * (ends[i + 1] - ends[i])[None, :]
            pts.append(seg)
            owner += [i] * len(self.s)
        return self.p + np.vstack(pts) @ self.R.T, owner

    def keep_off(self, point_W: np.ndarray, joint: int, away_W: np.ndarray, room: float, gain: float) -> None:
        """The robot may not move ``point_W`` against ``away_W`` faster than ``gain · room``,
        nor past the ``room`` (m) left to its stop."""
        if joint == 0:
            return  # the fixed base cannot move away
        g = self.gradient(point_W, joint, away_W)
        if float(g @ g) > 1e-12:
            self.constraints.append((g, room, gain))

    def gradient(self, point_W: np.ndarray, joint: int, away_W: np.ndarray) -> np.ndarray:
        """How the point moves along ``away_W`` per joint velocity: ``awayᵀ J(point)``."""
        J = pin.getJointJacobian(self.model, self.data, joint, _LWA)
        r = self.R.T @ (point_W - self.p) - self.data.oMi[joint].translation
        J_p = J[:3] - np.cross(r[None, :], J[3:].T).T  # v_p = v_o + ω × r
        return (self.R.T @ away_W) @ J_p


def _collision_radii(urdf: str, joints: list[str]) -> np.ndarray:
    """The collision radius of the base link and of each joint's child link (0 if none)."""
    import xml.etree.ElementTree as ET

    root = ET.fromstring(urdf)
    radius = {}
    for link in root.iter("link"):
        found = [
            float(g.get("radius", 0.0)) for c in link.iter("collision") for g in c.iter() if g.get("radius")
        ]
        radius[link.get("name")] = max(found, default=0.0)
    child = {j.get("name"): j.find("child").get("link") for j in root.iter("joint")}
    children = set(child.values())
    base = next((n for n in radius if n not in children), "")
    return np.array([radius.get(base, 0.0)] + [radius.get(child.get(j, ""), 0.0) for j in joints])


class Clearance(Module):
    """No ports: it narrows what each robot's ROBOT-JOINTS may do, every tick."""

    KIND = "CLEARANCE"

    def __init__(
        self,
        name: str,
        robots: list[tuple[RobotJoints, pin.SE3]],
        obstacles: list[Obstacle],
        constants: ClearanceConstants = ClearanceConstants(),
    ) -> None:
        super().__init__(name, rate_divisor=constants.every_ticks)
        self.bodies = [_Body(j, X, constants.samples_per_link) for j, X in robots]
        self.obstacles = obstacles
        self.gaps_m: dict[str, float] = {}
        self.exempt: set[frozenset[str]] = set()  # pairs that move together (one held object)
        self.set_constants(constants)

    def set_constants(self, constants: ClearanceConstants) -> None:
        self.constants = constants
        for b in self.bodies:
            b.s = np.linspace(0.0, 1.0, constants.samples_per_link)

    def update(self, t_s: float, dt_s: float) -> None:
        c = self.constants
        for b in self.bodies:
            b.constraints = []
        self._measure(c, t_s)
        if c.enforce:
            for b in self.bodies:
                b.joints.keep_off(b.constraints)

    def _measure(self, c: ClearanceConstants, t_s: float) -> None:
        """Find each pair's closest points; constrain the ones inside the watch distance."""
        sampled = [b.points() for b in self.bodies]
        radii = [b.radii(c.link_radius_m, c.tool_radius_m) for b in self.bodies]
        for i, (a, (pa, oa)) in enumerate(zip(self.bodies, sampled, strict=True)):
            for j, (b, (pb, ob)) in enumerate(zip(self.bodies[i + 1 :], sampled[i + 1 :], strict=True)):
                if frozenset((a.name, b.name)) in self.exempt:
                    continue
                d = np.linalg.norm(pa[:, None, :] - pb[None, :, :], axis=2)
                surface = d - radii[i][:, None] - radii[i + 1 + j][None, :]
                closest = np.argsort(surface, axis=None)[: c.pairs_constrained]
                self._gap(f"{a.name}/{b.name}", float(surface.flat[closest[0]]), t_s, c.clearance_m)
                for flat in closest:
                    ia, ib = np.unravel_index(int(flat), d.shape)
                    gap = float(surface[ia, ib])
                    if gap >= c.clearance_m + c.margin_m + c.watch_m:
                        break
                    n = (pa[ia] - pb[ib]) / max(float(d[ia, ib]), 1e-9)  # from b towards a
                    # each may close half of what is left; inside the clearance, nothing (and
                    # nobody is made to back away: a robot holding still is not pushed)
                    room = gap - c.clearance_m - c.margin_m
                    a.keep_off(pa[ia], oa[ia], n, room, 0.5 * c.gain_per_s)
                    b.keep_off(pb[ib], ob[ib], -n, room, 0.5 * c.gain_per_s)
            radius = radii[i]
            for o in self.obstacles:
                _, off = o.offsets(pa)
                d = np.linalg.norm(off, axis=1)
                k = int(np.argmin(d - radius))
                gap = float(d[k] - radius[k])
                self._gap(f"{a.name}/{o.name}", gap, t_s, c.obstacle_clearance_m)
                if gap < c.obstacle_clearance_m + c.margin_m + c.watch_m and d[k] > 1e-9:
                    n = o.X_W.rotation @ (off[k] / d[k])
                    a.keep_off(pa[k], oa[k], n, gap - c.obstacle_clearance_m - c.margin_m, c.gain_per_s)

    def held_off(self, robot: str) -> bool:
        """Whether the robot is being held at its clearance from another robot or an obstacle."""
        return any(robot in pair.split("/") for pair in self._active_flags)

    def _gap(self, pair: str, gap: float, t_s: float, clearance_m: float) -> None:
        self.gaps_m[pair] = gap
        near = gap < clearance_m + 0.01
        self._flag(
            pair, near, EventKind.CLEARANCE, t_s, f"{pair.replace('/', ' and ')} held {gap:.3f} m apart", gap
        )
