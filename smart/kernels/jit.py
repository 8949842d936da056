"""Compiled kernels: numba's ``njit``, cached on disk next to the source.

Every per-tick equation of the network and the cell is written once, as a kernel
in plain Python over arrays; numba compiles it (once per install: the machine code
is cached), and ``NUMBA_DISABLE_JIT=1`` runs the very same functions as Python,
for debugging.  IEEE arithmetic is kept (no fast-math): the same inputs give the
same bits, run to run.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from typing import TypeVar

from numba import njit
from numba.core import config

F = TypeVar("F", bound=Callable)


def kernel(fn: F) -> F:
    """Compile ``fn`` (cached; numpy's error model: a division by zero gives inf, not an
    exception, as in the array code it replaces)."""
    return njit(cache=True, nogil=True, error_model="numpy")(fn)  # type: ignore[return-value]


def compiled() -> bool:
    """Whether kernels run as machine code (False with ``NUMBA_DISABLE_JIT=1``)."""
    return not config.DISABLE_JIT


def cached(fn) -> bool:
    """Whether ``fn`` (a kernel) has machine code cached on disk from an earlier run."""
    cache = getattr(fn, "_cache", None)
    index = getattr(getattr(cache, "_cache_file", None), "_index_path", None)
    return not compiled() or (index is not None and os.path.exists(index))
