"""What every kernel shares: raising an event, and a flag that raises one on its rising edge."""

from __future__ import annotations

import numpy as np

from smart.kernels.jit import kernel
from smart.kernels.layout import EVENT_CAPACITY, EVENT_WIDTH, INDEX


@kernel
def event(ev: np.ndarray, row: np.ndarray, key: int, v1: float, v2: float) -> None:
    """Tell the Python side that event ``key`` happened in the module of ``row``."""
    n = int(ev[0])
    if n < EVENT_CAPACITY:
        k = 1 + EVENT_WIDTH * n
        ev[k], ev[k + 1], ev[k + 2], ev[k + 3] = row[INDEX], key, v1, v2
    ev[0] = n + 1


@kernel
def flag(
    S: np.ndarray, at: int, active: bool, ev: np.ndarray, row: np.ndarray, key: int, v1: float, v2: float
) -> None:
    """``S[at]`` holds whether condition ``key`` holds; raise its event when it starts to."""
    if active and S[at] == 0.0:
        event(ev, row, key, v1, v2)
    S[at] = 1.0 if active else 0.0
