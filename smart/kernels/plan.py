"""One tick of a network's compiled modules, in schedule order, in one call.

``plan`` lists the rows (of ``M``) to run; each row names its module's kernel, where its
data is, its injected fault and its rate divisor.  Then the tick's bookkeeping: whether any
wave is not finite, each port's energy, and the waves kept for the next tick's readers.
"""

from __future__ import annotations

import numpy as np

from smart.kernels import (
    Kernel,
    dual_kin,
    frame,
    hold,
    kbi,
    keep_out,
    path,
    robot_joints,
    robot_kin,
    teleop,
    wall,
)
from smart.kernels.base import event
from smart.kernels.bundle import Bundle, BundleType, declare
from smart.kernels.gather import gather
from smart.kernels.jit import kernel
from smart.kernels.layout import (
    DIV,
    FAULT,
    FAULT_NAN,
    FAULT_RAISE,
    KIND,
    MAX_PORTS,
    PORT_B,
    PORT_DIM,
    PORT_WIDTH,
    PORTS,
    RAISED,
)

_FRAME, _PATH, _KBI, _DUAL = int(Kernel.FRAME), int(Kernel.PATH), int(Kernel.KBI), int(Kernel.DUAL_KIN)
_KIN, _JOINTS = int(Kernel.ROBOT_KIN), int(Kernel.ROBOT_JOINTS)
_HOLD, _WALL, _TELEOP = int(Kernel.HOLD), int(Kernel.WALL), int(Kernel.TELEOP)
_KEEP_OUT = int(Kernel.KEEP_OUT)


@kernel
def run_plan(plan, M, W, R, P, S, X, ev, t_s, dt_s, tick) -> None:
    for i in range(plan.shape[0]):
        r = M[plan[i]]
        div = r[DIV]
        if div > 1 and tick % div != 0:
            continue
        dt = dt_s * div
        if r[FAULT] == FAULT_RAISE:
            event(ev, r, RAISED, 0.0, 0.0)
            continue
        k = r[KIND]
        if k == _FRAME:
            frame.update(r, W, R, P, S, X, ev, t_s, dt)
        elif k == _PATH:
            path.update(r, W, R, P, S, X, ev, t_s, dt)
        elif k == _KBI:
            kbi.update(r, W, R, P, S, X, ev, t_s, dt)
        elif k == _DUAL:
            dual_kin.update(r, W, R, P, S, X, ev, t_s, dt)
        elif k == _KIN:
            robot_kin.update(r, W, R, P, S, X, ev, t_s, dt)
        elif k == _JOINTS:
            robot_joints.update(r, W, R, P, S, X, ev, t_s, dt)
        elif k == _HOLD:
            hold.update(r, W, R, P, S, X, ev, t_s, dt)
        elif k == _WALL:
            wall.update(r, W, R, P, S, X, ev, t_s, dt)
        elif k == _TELEOP:
            teleop.update(r, W, R, P, S, X, ev, t_s, dt)
        elif k == _KEEP_OUT:
            keep_out.update(r, W, R, P, S, X, ev, t_s, dt)
        if r[FAULT] == FAULT_NAN:
            for j in range(MAX_PORTS):
                o = PORTS + PORT_WIDTH * j
                for x in range(r[o + PORT_DIM]):
                    W[r[o + PORT_B] + x] = np.nan


class NetArraysType(BundleType):
    pass


class NetArrays(Bundle):
    """A network's arrays for `run_all`: the plan, the rows, waves, references, parameters,
    state, scratch and events (`run_plan`'s), what `settle` takes, then what the tick gathers
    into the state first (`smart.kernels.gather`)."""

    FIELDS = ("plan", "M", "W", "R", "P", "S", "X", "ev", "a_idx", "offsets", "E", "G")


@kernel
def _make(*arrays):
    return NetArrays(*arrays)


declare(NetArrays, NetArraysType, _make)


@kernel
def run_all(net, t_s, dt_s, tick, nb) -> int:
    """A network of compiled modules only (``net``: its `NetArrays`): the plan and, if no module
    raised an event, the tick's bookkeeping, in one call.  0: done; else the caller handles the
    events, then calls `settle` (again, if a wave was not finite)."""
    gather(net.G, net.S)
    run_plan(net.plan, net.M, net.W, net.R, net.P, net.S, net.X, net.ev, t_s, dt_s, tick)
    if net.ev[0] != 0.0:
        return 1
    return 0 if settle(net.W, net.a_idx, net.offsets, net.E, nb, dt_s) else -1


@kernel
def settle(W, a_idx, offsets, E, nb, dt_s) -> bool:
    """If every wave written is finite: count each port's energy (``½·dt·(|a|² − |b|²)``) and keep
    this tick's waves for the readers that run before their writers, and say so; else change
    nothing (the caller deals with the culprit, then settles again)."""
    for x in range(nb):
        if not np.isfinite(W[x]):
            return False
    n_ports = offsets.shape[0]
    for p in range(n_ports):
        end = offsets[p + 1] if p + 1 < n_ports else nb
        acc = 0.0
        for x in range(offsets[p], end):
            a, b = W[a_idx[x]], W[x]
            acc += a * a - b * b
        E[p] += 0.5 * dt_s * acc
    off = W.shape[0] - nb
    for x in range(nb):
        W[off + x] = W[x]
    return True
