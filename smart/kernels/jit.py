"""Compiled kernels: numba's ``njit``, cached on disk (``~/.cache/smart-tasks/numba``).

Every per-tick equation of the network and the cell is written once, as a kernel
in plain Python over arrays; numba compiles it (once per install: the machine code
is cached), and ``NUMBA_DISABLE_JIT=1`` runs the very same functions as Python,
for debugging.  IEEE arithmetic is kept (no fast-math): the same inputs give the
same bits, run to run.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import TypeVar

from numba import njit
from numba.core import config

F = TypeVar("F", bound=Callable)
_SMART = Path(__file__).resolve().parents[1]
_ALSO_COMPILED = (
    "geometry/grasp_matrix.py",
    "gravity.py",
    "port.py",
    "trajectory.py",
    "waves.py",
)  # outside kernels/ and modules/


def _sources_digest() -> str:
    """A digest of every file whose code or constants the kernels compile in."""
    files = sorted(
        [*_SMART.glob("kernels/*.py"), *_SMART.glob("modules/*.py"), *(_SMART / f for f in _ALSO_COMPILED)]
    )
    h = hashlib.sha256()
    for f in files:
        h.update(f.name.encode())
        h.update(f.read_bytes())
    return h.hexdigest()[:16]


def _cache_dir() -> Path:
    """Where the machine code is kept: one folder per version of the kernels' sources (numba
    checks only a function's own file, so a kernel changed under a cached caller would run
    stale code); older versions' folders are removed."""
    base = os.environ.get("NUMBA_CACHE_DIR") or Path(
        os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    )
    digest = _sources_digest()
    here = Path(base) / "smart-tasks" / "numba" / digest
    for root in (here.parent, Path(tempfile.gettempdir()) / f"smart-tasks-{os.getuid()}"):
        here = root / digest
        try:
            if not here.exists() and root.exists():
                for old in root.iterdir():
                    shutil.rmtree(old, ignore_errors=True)
            here.mkdir(parents=True, exist_ok=True)
        except OSError:  # not writable there (a read-only home): the next place
            continue
        return here
    return here


config.CACHE_DIR = str(_cache_dir())


def kernel(fn: F) -> F:
    """Compile ``fn`` (cached; numpy's error model: a division by zero gives inf, not an
    exception, as in the array code it replaces)."""
    return njit(cache=True, nogil=True, error_model="numpy")(fn)  # type: ignore[return-value]


def entry(fn: F, *args) -> F:
    """The machine code ``fn`` runs for arguments of the types of ``args``, to call without
    numba's dispatch on types (about 0.2 µs an array argument): for a call made every tick
    whose arguments are always of these types.  ``fn`` itself when kernels are not compiled."""
    if not compiled():
        return fn
    from numba import typeof

    sig = tuple(typeof(a) for a in args)
    fn.compile(sig)  # type: ignore[attr-defined]
    return fn.overloads[sig].entry_point  # type: ignore[attr-defined]


class Bound:
    """``fn``, called through ``call``: its first call binds it to its arguments' types
    (`entry`), later calls go straight to that machine code.  For a call made every tick
    whose arguments keep their types."""

    __slots__ = ("call", "fn")

    def __init__(self, fn: Callable) -> None:
        self.fn = fn
        self.call: Callable = self._first

    def _first(self, *args):
        self.call = entry(self.fn, *args)
        return self.call(*args)


def compiled() -> bool:
    """Whether kernels run as machine code (False with ``NUMBA_DISABLE_JIT=1``)."""
    return not config.DISABLE_JIT


def cached(fn) -> bool:
    """Whether ``fn`` (a kernel) has machine code cached on disk from an earlier run."""
    cache = getattr(fn, "_cache", None)
    index = getattr(getattr(cache, "_cache_file", None), "_index_path", None)
    return not compiled() or (index is not None and os.path.exists(index))
