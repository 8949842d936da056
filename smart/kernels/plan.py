"""A network's compiled tick, besides running its modules (`smart.kernels.dispatch`): its arrays
as one argument, and the bookkeeping after the modules: whether any wave is not finite, each
port's energy, and the waves kept for the next tick's readers.
"""

from __future__ import annotations

import numpy as np

from smart.kernels.bundle import Bundle, BundleType, declare
from smart.kernels.jit import kernel


class NetArraysType(BundleType):
    pass


class NetArrays(Bundle):
    """A network's arrays for the dispatch's ``run_all``: the plan, the rows, waves, references,
    parameters, state, scratch and events (``run_plan``'s), what `settle` takes, then what the
    tick gathers into the state first (`smart.kernels.gather`)."""

    FIELDS = (
        "plan",
        "rows",
        "waves",
        "refs",
        "params",
        "state",
        "scratch",
        "events",
        "a_idx",  # each outgoing wave's incoming partner
        "offsets",  # where each port's waves start
        "energy",  # each port's, so far
        "gathers",  # what the tick copies into the state first
    )


@kernel
def _make(*arrays):
    return NetArrays(*arrays)


declare(NetArrays, NetArraysType, _make)


@kernel
def settle(waves, a_idx, offsets, energy, nb, dt_s) -> bool:
    """If every wave written is finite: count each port's energy (``½·dt·(|a|² − |b|²)``) and keep
    this tick's waves for the readers that run before their writers, and say so; else change
    nothing (the caller deals with the culprit, then settles again)."""
    for x in range(nb):
        if not np.isfinite(waves[x]):
            return False
    n_ports = offsets.shape[0]
    for p in range(n_ports):
        end = offsets[p + 1] if p + 1 < n_ports else nb
        acc = 0.0
        for x in range(offsets[p], end):
            a, b = waves[a_idx[x]], waves[x]
            acc += a * a - b * b
        energy[p] += 0.5 * dt_s * acc
    off = waves.shape[0] - nb
    for x in range(nb):
        waves[off + x] = waves[x]
    return True
