"""`smart bench`: the network tick on ideal robots, and the simulated triple lift split by part."""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from smart.chains import autonomous, coordinated
from smart.demo_scene import beam_scene, rotz
from smart.network import Network


@dataclass(frozen=True)
class BenchResult:
    name: str
    median_us: float
    p10_us: float
    p90_us: float
    ticks: int


def _network(n_robots: int):
    scene = beam_scene(max(n_robots, 1) if n_robots > 1 else 1)
    net = Network()
    e = net.edit()
    if n_robots == 1:
        X = scene.tool_world(0)
        target = pin.SE3(X.rotation, X.translation + np.array([0.0, 0.3, 0.2]))
        autonomous(scene.arms[0], target_W=target, duration_s=10.0).add_to(e)
    else:
        target = pin.SE3(rotz(np.radians(30)), scene.X_W_obj.translation + [0.0, 0.3, 0.4])
        coordinated("beam", scene.arms, scene.grasps, target_W=target, duration_s=10.0).add_to(e)
    e.commit()
    return net, scene


def time_ticks(n_robots: int, ticks: int = 2000, warmup: int = 200) -> BenchResult:
    """Per-tick wall time of the network plus the ideal robots' integration."""
    net, scene = _network(n_robots)
    for _ in range(warmup):
        net.step()
        scene.step_robots(net.dt_s)
    samples = np.empty(ticks)
    clock = time.perf_counter_ns
    for i in range(ticks):
        t0 = clock()
        net.step()
        scene.step_robots(net.dt_s)
        samples[i] = clock() - t0
    us = samples / 1e3
    label = "1 robot, autonomous chain" if n_robots == 1 else (f"{n_robots} robots, {n_robots - 1} DUAL-KIN")
    return BenchResult(
        label,
        float(np.median(us)),
        float(np.percentile(us, 10)),
        float(np.percentile(us, 90)),
        ticks,
    )


def format_table(results: list[BenchResult]) -> str:
    rows = [f"{'network tick (ideal robots)':34s} {'median µs':>10s} {'p10':>8s} {'p90':>8s}"]
    for r in results:
        rows.append(f"{r.name:34s} {r.median_us:10.1f} {r.p10_us:8.1f} {r.p90_us:8.1f}")
    return "\n".join(rows)


@dataclass(frozen=True)
class LiftTiming:
    """Median wall time per simulated tick of a lift, by part, and the real-time factor."""

    robots: tuple[str, ...]
    network_us: float
    physics_us: float
    rest_us: float
    total_us: float
    real_time_factor: float
    ticks: int


def time_lift(robots: tuple[str, ...] = ("puma_a", "puma_b", "par_a"), seconds: float = 3.5) -> LiftTiming:
    """The whole lift in the pybullet cell: network step, physics step (servos included), the rest."""
    from smart.sim.lift import Lift, LiftPlan

    grasps = ("left", "right", "middle")[: len(robots)]
    with Lift(LiftPlan(robots, grasps)) as lift:
        lift.build()
        ticks = round(seconds / lift.world.dt_s)
        t = np.empty((ticks, 3))
        clock = time.perf_counter_ns
        net, world = lift.network, lift.world
        start = clock()
        for i in range(ticks):
            t0 = clock()
            net.step()
            t1 = clock()
            world.step()
            t2 = clock()
            t[i] = t0, t1, t2
        wall_s = (clock() - start) * 1e-9
    ends = np.append(t[1:, 0], t[-1, 2])
    us = np.column_stack([t[:, 1] - t[:, 0], t[:, 2] - t[:, 1], ends - t[:, 2]]) / 1e3
    med = np.median(us, axis=0)
    total = float(np.median(us.sum(axis=1)))
    return LiftTiming(robots, *map(float, med), total, ticks * 1e-3 / wall_s, ticks)


def format_lift(r: LiftTiming) -> str:
    name = " + ".join(r.robots)
    return "\n".join(
        [
            f"{'lift in the pybullet cell (' + name + ')':58s} {'median µs':>10s}",
            f"  {'network':56s} {r.network_us:10.1f}",
            f"  {'physics (servos, grasps, pybullet step)':56s} {r.physics_us:10.1f}",
            f"  {'rest of the loop':56s} {r.rest_us:10.1f}",
            f"  {'one simulated tick (1 ms)':56s} {r.total_us:10.1f}",
            f"  real-time factor over {r.ticks} ticks: {r.real_time_factor:.2f}× (goal ≥ 3×)",
        ]
    )
