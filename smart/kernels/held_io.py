"""A held object's arrays for its compiled squeeze each tick (`smart.kernels.grasp`'s
``squeeze_held``), bundled into one argument (`smart.kernels.bundle`)."""

from __future__ import annotations

import numpy as np

from smart.kernels.bundle import Bundle, BundleType, declare
from smart.kernels.jit import kernel


class HeldIOType(BundleType):
    pass


class HeldIO(Bundle):
    """The gather rows of the holders' wrist readings and tool positions (`smart.kernels.
    gather`), where they go (``readings``: the wrenches, k×6, then the points, k×3, viewed
    as such), the squeeze on each holder, their base axes, their loads from it (base axes),
    their rows in the robots' loads, those loads, the largest internal force."""

    FIELDS = (
        "G",
        "readings",
        "wrenches",
        "points",
        "parts",
        "R_BW",
        "excess",
        "rows",
        "loads",
        "peak",
    )


@kernel
def _make(*arrays):
    return HeldIO(*arrays)


declare(HeldIO, HeldIOType, _make)


def empty_held(k: int = 0) -> HeldIO:
    """A `HeldIO` of ``k`` holders on zeros, of the types a held part's has (to compile for)."""
    readings = np.zeros(9 * k)
    wrenches, points = readings[: 6 * k].reshape(k, 6), readings[6 * k :].reshape(k, 3)
    G, rows = np.zeros((0, 6), dtype=np.int64), np.zeros(k, dtype=np.int64)
    parts, R_BW, excess = np.zeros((k, 6)), np.zeros((k, 3, 3)), np.zeros((k, 6))
    return HeldIO(G, readings, wrenches, points, parts, R_BW, excess, rows, np.zeros((k, 7)), np.zeros(1))
