"""Signals a recording reads where they are kept (`smart.recording.Recorder.tap`): at each tick
of their cadence one compiled copy of them all (`smart.kernels.gather`) into a block, turned
into each entity's rows once, when the batch is sent."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

Post = Callable[[np.ndarray], np.ndarray]  # a block of an array's rows → the entity's rows
Tap = tuple[str, np.ndarray] | tuple[str, np.ndarray, Post]


class Taps:
    """The entities read at the ticks of one cadence, from their arrays (float64, which must
    keep their place until `set` is called again); ``post`` turns the rows read from an array
    into the entity's (a norm, a sum, a change of units: over the whole block at once)."""

    def __init__(self, capacity: int) -> None:
        self._capacity = capacity  # rows: the most ticks a batch holds
        self._outs: list[tuple[str, slice, Post | None]] = []
        self._sources: list[np.ndarray] = []  # kept alive: read by address
        self._rows = np.zeros((0, 6), dtype=np.int64)
        self._block = np.zeros((0, 0))
        self._at: list[int] = []  # the batch's index of each tick read
        self._gather = None

    def set(self, taps: list[Tap]) -> None:
        """Read these from now on (what was read before is to be `close`\\ d first); an array
        given for several entities is read once, each entity's ``post`` taking it from there."""
        from smart.kernels.gather import gather
        from smart.kernels.jit import Bound
        from smart.kernels.layout import gather_rows

        columns: dict[int, slice] = {}  # each array's columns in the block, by its identity
        sources: list[tuple[np.ndarray, int]] = []
        width = 0
        self._outs = []
        for tap in taps:
            a = tap[1]
            cols = columns.get(id(a))
            if cols is None:
                cols = columns[id(a)] = slice(width, width + int(np.size(a)))
                sources.append((a, width))
                width = cols.stop
            self._outs.append((tap[0], cols, tap[2] if len(tap) > 2 else None))  # type: ignore[misc]
        self._sources = [a for a, _ in sources]
        self._rows = gather_rows(sources)
        self._block = np.empty((self._capacity, width))
        self._gather = self._gather or Bound(gather)

    def read(self, at: int) -> None:
        """This tick's values, the batch's tick ``at``."""
        if self._outs:
            self._gather.call(self._rows, self._block[len(self._at)])
            self._at.append(at)

    def close(self, series_of: Callable[[str, int], object]) -> None:
        """The rows read since the last close into their entities' series (``series_of(entity,
        width)``: a `smart.recording.recorder._Series`), with the batch's indexes of their ticks."""
        n = len(self._at)
        if n:
            at = np.array(self._at, dtype=np.intp)
            for entity, cols, post in self._outs:
                rows = self._block[:n, cols]
                rows = rows.copy() if post is None else np.asarray(post(rows), dtype=float).reshape(n, -1)
                series_of(entity, rows.shape[1]).blocks.append((at, rows))
        self._at = []
