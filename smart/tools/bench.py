"""The network tick on ideal robots and the triple lift's tick in the simulated cell, for `smart bench`
(`tasks.bench` builds the whole table)."""

from __future__ import annotations

import time

import numpy as np
import pinocchio as pin

from smart.chains import autonomous, coordinated
from smart.network import Network
from smart.tools.scenes import beam_scene, rotz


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


def tick_samples_us(n_robots: int, ticks: int = 2000, warmup: int = 200) -> tuple[str, np.ndarray]:
    """What the network is, and each tick's wall time (µs) of it plus the ideal robots' integration."""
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
    label = "1 robot, autonomous chain" if n_robots == 1 else f"{n_robots} robots, {n_robots - 1} DUAL-KIN"
    return label, samples / 1e3


TRIPLE = ("puma_a", "puma_b", "par_a"), ("left", "right", "middle")


def lift_samples_ns(seconds: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, float, str]:
    """The triple lift's carry in the simulated cell, each tick's wall time (ns): pybullet's
    step alone and the whole physics step (`World.step`: servos, grasps, pybullet) on
    alternate ticks (one compiled call has the whole step, so its pybullet step cannot be
    timed inside it), pair by pair; network and physics; then the same motion in a plain
    hand-written pybullet + Pinocchio loop, and how far off it tracked (mm); then how the
    robots called pybullet."""
    from smart.sim.lift import Lift, LiftPlan
    from smart.sim.plain_loop import PlainLoop

    pairs = round(seconds / 1e-3) // 2
    clock = time.perf_counter_ns
    with Lift(LiftPlan(*TRIPLE)) as lift:
        lift.build()
        net, world = lift.network, lift.world
        io = "pybullet's C API" if world.api is not None else f"pybullet's Python module: {world.api_why}"
        bare, phys, whole = np.empty(pairs), np.empty(pairs), np.empty(pairs)
        for i in range(pairs):
            t0 = clock()
            net.step()
            t1 = clock()
            world.step()
            t2 = clock()
            phys[i], whole[i] = t2 - t1, t2 - t0
            net.step()  # the next tick one phase at a time, its pybullet step timed alone
            world.servo()
            t0 = clock()
            world.physics()
            bare[i] = clock() - t0
            world.sense()
    with Lift(LiftPlan(*TRIPLE)) as lift:
        loop = PlainLoop(lift)
        plain = np.empty(2 * pairs)
        for i in range(2 * pairs):
            t0 = clock()
            loop.tick()
            plain[i] = clock() - t0
        off_mm = loop.tracking_mm()
    return bare, phys, whole, plain, off_mm, io
