"""The cell's reference job: robots grasp a beam on the table and carry it together.

Used by the tests and `smart bench`, so the figures they report
come from one scenario.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from smart.cells import BoxSpec, CellSpec, sandia
from smart.chains import Arm, Chain, arm_tail, coordinated, group_yield_rate_per_s, measured_grasps
from smart.errors import SimError
from smart.events import Event, EventKind
from smart.geometry.frames import DOWN, rotz
from smart.geometry.kinematics import pose_error, solve_ik
from smart.network import Network
from smart.sim.naive import NaivePaths
from smart.sim.world import World
from smart.trajectory import PoseTrajectory

BEAM_SIZE_M = (1.2, 0.1, 0.1)
X_W_BEAM = pin.SE3(np.eye(3), np.array([1.3, 0.19, 0.85]))  # resting on the sandia table


def beam(mass_kg: float = 20.0, X_W: pin.SE3 = X_W_BEAM) -> BoxSpec:
    """A 1.2 m steel-like beam with grasp points on its top face: ``left``, ``middle``, ``right``."""
    top = BEAM_SIZE_M[2] / 2
    grasps = {
        "left": pin.SE3(DOWN, np.array([-0.45, 0.0, top])),
        "middle": pin.SE3(DOWN, np.array([0.0, 0.0, top])),
        "right": pin.SE3(DOWN, np.array([0.45, 0.0, top])),
    }
    return BoxSpec("beam", BEAM_SIZE_M, mass_kg, X_W, grasps)


def place_tool(world: World, robot: str, X_W_tool: pin.SE3) -> np.ndarray:
    """Put ``robot``'s joints where its tool is at ``X_W_tool`` (before anything moves)."""
    r = world.robot(robot)
    q, residual = solve_ik(r.model, r.X_W_B.inverse() * X_W_tool, r.measure().q, iterations=500)
    if residual > 1e-6:
        raise SimError(
            f"{robot} cannot reach {np.round(X_W_tool.translation, 3)} (IK residual {residual:.1e})"
        )
    world.reset_joints(robot, q)
    return q


@dataclass(frozen=True)
class LiftPlan:
    """Who grasps where, and the carry: ``offset_m`` and ``turn_deg`` about z in ``duration_s``."""

    robots: tuple[str, ...]
    grasps: tuple[str, ...]
    offset_m: tuple[float, float, float] = (0.0, 0.26, 0.30)
    turn_deg: float = 20.0
    duration_s: float = 3.0
    settle_s: float = 0.5
    mass_kg: float = 20.0
    admittance_rate_per_s: float | None = None

    @property
    def yield_rate_per_s(self) -> float:
        """How fast each robot yields to the squeeze (0 = not at all); by default
        `smart.chains.group_yield_rate_per_s` for the group's size."""
        if self.admittance_rate_per_s is not None:
            return self.admittance_rate_per_s
        return group_yield_rate_per_s(len(self.robots))


@dataclass
class LiftReport:
    """What a lift measured, per tick where it says so."""

    ticks: int
    weight_N: float
    internal_N: np.ndarray
    tracking_mm: np.ndarray
    grasp_error_mm: np.ndarray
    events: list[Event] = field(default_factory=list)
    network_s: float = 0.0
    physics_s: float = 0.0
    wall_s: float = 0.0

    @property
    def peak_internal_N(self) -> float:
        return float(self.internal_N.max())

    @property
    def rms_internal_N(self) -> float:
        return float(np.sqrt(np.mean(self.internal_N**2)))

    @property
    def slipped(self) -> bool:
        return any(e.kind is EventKind.SLIP for e in self.events)


class Lift:
    """A world with the beam grasped by the plan's robots, and the coordinated network ready."""

    def __init__(
        self,
        plan: LiftPlan,
        cell: CellSpec | None = None,
        *,
        base_errors: dict[str, pin.SE3] | None = None,
        **world_args,
    ) -> None:
        self.plan = plan
        self.base_errors = base_errors or {}
        cell = (cell or sandia()).with_robots(list(plan.robots))
        self.world = World(cell, **world_args)
        self.spec = beam(plan.mass_kg)
        self.world.add_object(self.spec)
        for robot, g in zip(plan.robots, plan.grasps, strict=True):
            place_tool(self.world, robot, self.spec.X_W * self.spec.grasps[g])
            self.world.grasp(robot, "beam", g)
        self.X_W_start = self.spec.X_W
        R = rotz(np.radians(plan.turn_deg))
        self.target = pin.SE3(R, self.X_W_start.translation + np.array(plan.offset_m))
        self.network = Network(dt_s=self.world.dt_s)

    def believed_base(self, robot: str) -> pin.SE3:
        """Where the controller thinks ``robot``'s base is: the true pose, times any calibration error."""
        X = self.world.robot(robot).X_W_B
        return X * self.base_errors[robot] if robot in self.base_errors else X

    def arms(self) -> list[Arm]:
        return [Arm(self.world.robot(n), self.believed_base(n)) for n in self.plan.robots]

    def chain(self, **kwargs) -> Chain:
        arms = self.arms()
        grasps = measured_grasps(arms, [self.spec.grasps[g] for g in self.plan.grasps])
        rate = self.plan.yield_rate_per_s
        kwargs.setdefault("tails", [arm_tail(a, admittance_rate_per_s=rate) for a in arms])
        return coordinated(
            "beam", arms, grasps, target_W=self.target, duration_s=self.plan.duration_s, **kwargs
        )

    def build(self, **kwargs) -> Lift:
        e = self.network.edit()
        self.chain(**kwargs).add_to(e)
        e.commit()
        return self

    def path(self) -> PoseTrajectory:
        return PoseTrajectory(self.X_W_start, self.target, self.plan.duration_s)

    def naive(self) -> NaivePaths:
        """The baseline: per-robot IK paths of the same object path, no network."""
        robots = [self.world.robot(n) for n in self.plan.robots]
        grasps = [self.spec.grasps[g] for g in self.plan.grasps]
        bases = [self.believed_base(n) for n in self.plan.robots]
        return NaivePaths(robots, grasps, bases, self.path(), self.world.dt_s)

    def run(
        self,
        seconds: float | None = None,
        naive: NaivePaths | None = None,
        progress: Callable[[float, float], None] | None = None,
    ) -> LiftReport:
        """Step the network (or the ``naive`` baseline) and physics together; measure every tick.

        ``progress(t_s, total_s)`` is called every 100 ms of simulated time.
        """
        p = self.plan
        ticks = round((seconds if seconds is not None else p.duration_s + p.settle_s) / self.world.dt_s)
        internal, tracking, grasp_err = np.zeros(ticks), np.zeros(ticks), np.zeros(ticks)
        net_s = phys_s = 0.0
        clock = time.perf_counter
        start = clock()
        events: list[Event] = []
        for i in range(ticks):
            t0 = clock()
            if naive is None:
                events += self.network.step()
            else:
                naive.step()
            t1 = clock()
            self.world.step()
            t2 = clock()
            net_s += t1 - t0
            phys_s += t2 - t1
            internal[i] = self.world.internal_force_N("beam")
            if progress is not None and (i % 100 == 99 or i == ticks - 1):
                progress(self.world.t_s, ticks * self.world.dt_s)
            tracking[i], grasp_err[i] = self._errors()
        wall = clock() - start
        events += self.world.drain_events()
        return LiftReport(
            ticks, self.spec.weight_N, internal, tracking, grasp_err, events, net_s, phys_s, wall
        )

    def _errors(self) -> tuple[float, float]:
        """Beam pose against the plan's path (mm), and the worst tool-to-grasp-point distance (mm)."""
        X_obj = self.world.object("beam").pose_W()
        X_ref, _ = self.path().sample(self.world.t_s)
        track = float(np.linalg.norm(pose_error(X_ref, X_obj)[:3])) * 1e3
        worst = 0.0
        for name, g in zip(self.plan.robots, self.plan.grasps, strict=True):
            X_tool = self.world.robot(name).tool_pose_W()
            worst = max(
                worst, float(np.linalg.norm((X_obj * self.spec.grasps[g]).translation - X_tool.translation))
            )
        return track, worst * 1e3

    def close(self) -> None:
        self.world.close()

    def __enter__(self) -> Lift:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
