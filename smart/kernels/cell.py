"""A cell's per-tick calls over all its robots, welds and held parts at once: the drives
before pybullet's step, the joints, wrist readings and squeezes after it; or all three, the
step too, in one call (`tick_all`).

Each is the very kernel a robot, a weld or a held part calls on its own (`smart.kernels.
bullet`), in a loop over their bundles (`CellArrays`): one call from Python a phase instead
of one per robot and weld.  What each found goes to ``codes``, for the Python side to act
on whatever is not nominal (a stall, a frozen encoder, a wrist reading held out).
"""

from __future__ import annotations

import numpy as np
from numba.typed import List

from smart.kernels.bullet import drive, sense_joints, sense_weld, step
from smart.kernels.bundle import Bundle, BundleType, declare
from smart.kernels.grasp import squeeze_held
from smart.kernels.jit import compiled, kernel
from smart.kernels.servo import short


class WeldIOType(BundleType):
    pass


class WeldIO(Bundle):
    """A weld's arrays for `smart.kernels.bullet.sense_weld`: its id and the guard's
    persistence (ints), the state buffer, the raw reading, the guard's last good reading and
    state, the guard's jump limit (a float)."""

    FIELDS = ("ids", "buf", "raw", "good", "state", "limits")


@kernel
def _make_weld(*arrays):
    return WeldIO(*arrays)


declare(WeldIO, WeldIOType, _make_weld)


def empty_weld() -> WeldIO:
    """A `WeldIO` on empty arrays, of the types a weld's has (to compile for)."""
    v, i = np.zeros(0), np.zeros(0, dtype=np.int64)
    return WeldIO(i, v, v, v, v, v)


class CellArraysType(BundleType):
    pass


class CellArrays(Bundle):
    """The robots' bundles (`smart.kernels.robot_io.RobotIO`, typed list), the welds'
    (`WeldIO`), the held parts' (`smart.kernels.held_io.HeldIO`), and what each call found
    (robots, then welds)."""

    FIELDS = ("robots", "welds", "held", "codes")


@kernel
def _make_cell(*arrays):
    return CellArrays(*arrays)


declare(CellArrays, CellArraysType, _make_cell)


@kernel
def _one(item):
    out = List()
    out.append(item)
    return out


@kernel
def _append(items, item) -> None:
    items.append(item)


@kernel
def _clear(items) -> None:
    items.clear()


def bundles(items: list, like) -> List:
    """``items`` (bundles of one kind) as the list `CellArrays` holds; ``like``: one of that
    kind, for an empty list.  Made by cached kernels (numba's own list calls from Python
    compile anew in each process)."""
    if not compiled():
        return list(items)
    out = _one(items[0] if items else like)
    for item in items[1:]:
        _append(out, item)
    if not items:
        _clear(out)
    return out


@kernel
def drive_all(api, handle: int, cell, dt_s: float) -> bool:
    """Each robot's drive (`smart.kernels.bullet.drive`: ``ids`` its body and stall ticks), what
    it returned into ``codes``; whether every one drove as commanded, and none that holds a
    part with others (``ids[4]``) fell short of its servo (`smart.kernels.servo.short`: the
    group is then driven together before the step)."""
    nominal = True
    for k in range(len(cell.robots)):
        r = cell.robots[k]
        code = drive(api, handle, r.ids[0], r, dt_s, r.ids[1])
        cell.codes[k] = code
        nominal = nominal and code == -1 and not (r.ids[4] != 0 and short(r.servo, r.tau))
    return nominal


@kernel
def sense_all(api, handle: int, cell) -> bool:
    """Each robot's joints read and watched (`smart.kernels.bullet.sense_joints`: ``ids`` its
    body and frozen ticks, ``limits`` its moving speed), each weld's wrist reading checked
    (`sense_weld`), what each returned into ``codes``, then the squeeze on each held part
    (`smart.kernels.grasp.squeeze_held`); whether all were nominal."""
    nominal = True
    n_r, n_w = len(cell.robots), len(cell.welds)
    for k in range(n_r):
        r = cell.robots[k]
        code = sense_joints(api, handle, r.ids[0], r, r.limits[0], r.ids[2], True)
        cell.codes[k] = code
        nominal = nominal and code == -1
    for k in range(n_w):
        w = cell.welds[k]
        code = sense_weld(api, handle, w.ids[0], w.buf, w.raw, w.good, w.state, w.limits[0], w.ids[1])
        cell.codes[n_r + k] = code
        nominal = nominal and code == 0
    for k in range(len(cell.held)):
        squeeze_held(cell.held[k])
    return nominal


TICKED, DRIVEN, READ = 0, 1, 2  # what `tick_all` returns


@kernel
def tick_all(api, handle: int, cell, dt_s: float) -> int:
    """`drive_all`, pybullet's step and `sense_all` in one call: `TICKED` when every one was
    nominal; `DRIVEN` when a drive was not (nothing stepped: the caller acts on ``codes``,
    drives a group together where a holder fell short, then steps); `READ` when a reading
    was not (stepped and read: the caller acts on ``codes``)."""
    if not drive_all(api, handle, cell, dt_s):
        return DRIVEN
    step(api, handle)
    return TICKED if sense_all(api, handle, cell) else READ
