"""What every kernel shares: raising an event, and a flag that raises one on its rising edge."""

from __future__ import annotations

import numpy as np

from smart.kernels.jit import kernel
from smart.kernels.layout import EVENT_CAPACITY, EVENT_WIDTH, INDEX


@kernel
def event(events: np.ndarray, row: np.ndarray, key: int, v1: float, v2: float) -> None:
    """Tell the Python side that event ``key`` happened in the module of ``row``."""
    n = int(events[0])
    if n < EVENT_CAPACITY:
        k = 1 + EVENT_WIDTH * n
        events[k], events[k + 1], events[k + 2], events[k + 3] = row[INDEX], key, v1, v2
    events[0] = n + 1


@kernel
def flag(
    state: np.ndarray,
    at: int,
    active: bool,
    events: np.ndarray,
    row: np.ndarray,
    key: int,
    v1: float,
    v2: float,
) -> None:
    """``S[at]`` holds whether condition ``key`` holds; raise its event when it starts to."""
    if active and state[at] == 0.0:
        event(events, row, key, v1, v2)
    state[at] = 1.0 if active else 0.0
