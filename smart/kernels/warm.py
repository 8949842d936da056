"""Load every kernel a run calls from Python before the run starts: from the disk cache in
well under a second, or, the first time ever on a machine, by compiling them (tens of
seconds: `compiled_already` tells a caller to say so first).  Each is called once on empty
data of the types a run gives it.

numba compiles on one core; a first compile shares the work with a second process (the
modules' kernels split between them, and the cell's calls: the drives here, the readings
there), which leaves its machine code in the disk cache, where this process then finds it.
Should that process fail, this one compiles what it left.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
from numba import types

from smart.kernels import (
    bullet,
    cell,
    dual_kin,
    frame,
    ft_guard,
    gather,
    grasp,
    group_torques,
    kmath,
    obstacle,
    path,
    plan,
    registered,
    robot_kin,
    servo,
    trajectory,
)
from smart.kernels.dispatch import plan_for
from smart.kernels.held_io import empty_held
from smart.kernels.jit import cached, compiled, entry
from smart.kernels.layout import ROW, events_buffer
from smart.kernels.robot_io import RobotIO
from smart.kernels.trajectory import TASK_SIZE

_ENTRIES = (
    plan.settle,
    frame.forward,
    dual_kin.forward,
    trajectory.sample,
    kmath.plus,
    kmath.minus,
    kmath.gap,
    kmath.tool_kinematics,
    gather.gather,
    servo.torque,
    servo.encoders,
    servo.finite,
    ft_guard.check,
    grasp.load_into,
    grasp.squeeze_excess,
    grasp.shares_into,
    obstacle.box_offsets,
    bullet.drive,
    bullet.sense_joints,
    cell.drive_all,
    cell.sense_all,
    cell.tick_all,
    bullet.step,
    bullet.sense_weld,
    bullet.send_torques,
    grasp.squeeze_held,
    bullet.weld_gap,
    bullet.held_shares,
    bullet.held_gaps,
    group_torques.group_torques_into,
    group_torques.put_holder,
)


def _kinds() -> tuple:
    """The module kinds' kernels: those the shipped modules register, and any other defined."""
    import smart.modules  # noqa: F401 - defining the shipped modules registers their kernels

    return registered()


def compiled_already() -> bool:
    """Whether every kernel has machine code on disk (else the first run compiles them)."""
    dispatch = plan_for(_kinds())
    return all(cached(k) for k in (dispatch.run_all, dispatch.run_plan, *_ENTRIES))


# Each module kind's update, as the plan calls it: (row, waves, refs, params, state, scratch,
# events, t_s, dt_s).
_A, _I = types.Array(types.float64, 1, "C"), types.Array(types.int64, 1, "C")
_UPDATE = (_I, _A, _A, _A, _A, _A, _A, types.float64, types.float64)
_THERE = (robot_kin, path)  # the other process's share, with the cell's readings


def warm_up() -> None:
    """Load (or compile) the kernels."""
    helper = _helper() if compiled() and not compiled_already() else None
    if helper is not None:
        _compile_updates(k for k in _kinds() if k not in _THERE)
        _warm_math()
        _bind_drives()
        helper.wait()
    _warm_network()
    _warm_cell()


def _helper() -> subprocess.Popen | None:
    """A second process compiling its share of the kernels into the disk cache (None if it
    cannot be started: this one compiles them all)."""
    root = str(Path(__file__).resolve().parents[2])
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(filter(None, [root, os.environ.get("PYTHONPATH")]))}
    try:
        return subprocess.Popen(
            [sys.executable, "-m", "smart.kernels.warm"],
            env=env,
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
    except OSError:
        return None


def _compile_updates(kinds) -> None:
    for kind in kinds:
        kind.update.compile(_UPDATE)


def _warm_network() -> None:
    """The plan, which calls every module kind's update, and its bookkeeping."""
    v, i = np.zeros(0), np.zeros(0, dtype=np.int64)
    ev, rows = events_buffer(), np.zeros((0, ROW), dtype=np.int64)
    dispatch = plan_for(_kinds())
    dispatch.run_plan(i, rows, v, v, v, v, v, ev, 0.0, 1e-3, 0)
    G = np.zeros((0, 6), dtype=np.int64)
    dispatch.run_all(plan.NetArrays(i, rows, v, v, v, v, v, ev, i, i, v, G), 0.0, 1e-3, 0, 0)
    gather.gather(G, v)
    plan.settle(v, i, i, v, 0, 1e-3)
    row = np.zeros(ROW, dtype=np.int64)
    for fn in (frame.forward, dual_kin.forward):  # what modules run at insertion: no references yet
        row[:] = 0
        fn(row, np.zeros(8), np.zeros(60), np.zeros(420), np.zeros(12), np.zeros(64), ev, 0.0, 0.0)


def _warm_cell() -> None:
    """The trajectory, pose, servo, sensor and grasp kernels the cell and the modules call, and
    the cell's calls into pybullet."""
    _warm_math()
    _bind_bullet()


def _warm_math() -> None:
    """The trajectory, pose, servo, sensor and grasp kernels."""
    v = np.zeros(0)
    T = np.zeros(TASK_SIZE)
    T[1] = 1.0
    trajectory.sample(T, 0.0, np.zeros(18), np.zeros(trajectory.SAMPLE_SCRATCH))
    R, p = np.eye(3), np.zeros(3)
    kmath.plus(p, R, np.zeros(6), np.zeros(3), np.eye(3), np.zeros(kmath.PLUS_SCRATCH))
    kmath.minus(p, R, p, R, np.zeros(6), np.zeros(kmath.MINUS_SCRATCH))
    kmath.gap(p, R, p, R)
    Jw, R_i = np.zeros((6, 2), order="F"), np.eye(3, order="F")  # as Pinocchio keeps them
    kmath.tool_kinematics(Jw, R_i, p, np.zeros(12), np.zeros((3, 4)), np.zeros((6, 0)))
    servo.torque(v, v, v, v, v, v, np.zeros((6, 0)), v, v, v, np.zeros(1), 1e-3, v, 30)
    ft_guard.check(np.zeros(6), np.zeros(6), np.zeros(3), 500.0, 3)
    servo.encoders(v, np.zeros(1), v, v, v, 1e-3, 3)
    servo.finite(v, v)
    points = np.zeros((2, 3))
    six, rows = np.zeros((2, 6)), np.zeros(2, dtype=np.int64)
    grasp.squeeze_excess(points, six, six, np.zeros((2, 3, 3)), six, rows, np.zeros((2, 7)), np.zeros(1))
    grasp.squeeze_held(empty_held(2))
    grasp.load_into(points + [[1.0, 0, 0], [0, 0, 0]], p, np.zeros(6), np.zeros((2, 6)))
    obstacle.box_offsets(points, p, R, np.ones(3), np.zeros((2, 3)), np.zeros((2, 3)))
    _warm_group_torques()


def _warm_group_torques() -> None:
    """A part's holders driven together (one holder of one joint), with the types a run gives:
    Pinocchio's dynamics, a base's rotation as Pinocchio keeps it."""
    one, no, F = np.zeros(1), np.zeros(1, dtype=np.bool_), np.eye(3, order="F")
    M, J, drift, p_W = np.ones((1, 1)), np.zeros((6, 1)), np.zeros(6), np.zeros((1, 3))
    packed = (M, J, drift, p_W, one, one, one, one, np.ones(1))
    dynamics = (M, one, J, drift, np.zeros(3))
    group_torques.put_holder(packed, 0, 0, dynamics, F, np.zeros(3), one, one, one, no, no, one)
    ns, I_W, p = np.ones(1, dtype=np.int64), np.eye(3), np.zeros(3)
    group_torques.group_torques_into(
        ns, M, one, J, drift, p_W, one, one, one, np.ones(1), 1.0, I_W, p, p, 1e-3, 2, np.zeros(1)
    )


def _held_by_two() -> tuple[np.ndarray, ...]:
    """A held object's arrays, two holders: offsets, wrenches (or the weight), points, parts
    (or shares), the holders' base axes, their loads (or shares) in them."""
    return (
        np.zeros((2, 3)),
        np.zeros((2, 6)),
        np.zeros((2, 3)),
        np.zeros((2, 6)),
        np.zeros((2, 3, 3)),
        np.zeros((2, 6)),
    )


def _bind_bullet() -> None:
    """pybullet's C calls, compiled for the types a run gives them, not called (they would
    call pybullet): those before the physics step, then those after it."""
    _bind_drives()
    _bind_senses()
    _, _, _, arrays = _cell_arrays()
    entry(cell.tick_all, _I, _N, arrays, 1e-3)  # the drives and the readings, and the step


_V, _I, _N = np.zeros(0), np.zeros(0, dtype=np.int64), 0  # empty data; a handle or an id


def _cell_arrays():
    """A robot's, a weld's and a held part's bundles, and the cell's lists of them."""
    v, i = _V, _I
    p = np.zeros(3)
    kinematics = (np.zeros((6, 2), order="F"), np.eye(3, order="F"), p, v, np.zeros((3, 4)), np.zeros((6, 0)))
    r = RobotIO(i, i, v, v, v, v, v, v, v, v, v, v, v, v, v, v, v, *kinematics, i, v, v, v, v, np.eye(3))
    held, weld = empty_held(2), cell.empty_weld()
    for kind in (r, weld, held):  # lists of none and of two, of each kind
        cell.bundles([], kind)
    robots, welds, holds = (cell.bundles([kind, kind], kind) for kind in (r, weld, held))
    return r, weld, held, cell.CellArrays(robots, welds, holds, i)


def _bind_drives() -> None:
    """The drives, one by one and all at once; the payload shares and the welds' stretch."""
    v, i, n = _V, _I, _N
    r, _, _, arrays = _cell_arrays()
    entry(bullet.drive, i, n, n, r, 1e-3, 30)
    entry(bullet.send_torques, i, n, n, i, v)
    entry(cell.drive_all, i, n, arrays, 1e-3)
    p, R = np.zeros(3), np.eye(3)
    shares = list(_held_by_two())
    shares[1] = np.zeros(6)  # the weight: one wrench
    entry(bullet.held_shares, i, n, n, i, p, R, *shares)
    G, room = np.zeros((0, 6), dtype=np.int64), np.zeros(bullet.WELD_GAP_SCRATCH)
    entry(
        bullet.held_gaps,
        i,
        n,
        n,
        i,
        p,
        R,
        G,
        v,
        np.zeros((2, 3)),
        np.zeros((2, 3, 3)),
        room,
        np.zeros((2, 3)),
    )
    grasp.shares_into(p, R, *shares)
    entry(bullet.read_pose, i, n, n, i, p, R)
    bullet.weld_gap(p, R, p, R, p, R, np.zeros(bullet.WELD_GAP_SCRATCH), np.zeros(2))


def _bind_senses() -> None:
    """The joints, wrists and squeezes read, one by one and all at once."""
    v, i, n = _V, _I, _N
    r, _, _, arrays = _cell_arrays()
    entry(bullet.sense_joints, i, n, n, r, 1e-3, 1, True)
    entry(bullet.sense_weld, i, n, n, v, v, v, v, 500.0, 3)
    entry(cell.sense_all, i, n, arrays)


if __name__ == "__main__":  # the helper of a first compile (`warm_up`)
    _compile_updates(_THERE)
    _bind_senses()
