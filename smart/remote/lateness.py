"""How late a paced cell's ticks start against the wall clock."""

from __future__ import annotations

import numpy as np


class Lateness:
    """Each tick's lateness (s) past its due time; a tick more than a whole tick late is missed."""

    def __init__(self) -> None:
        self._late: list[float] = []
        self.missed = 0

    def add(self, late_s: float, dt_s: float) -> None:
        self._late.append(late_s)
        if late_s > dt_s:
            self.missed += 1

    @property
    def ticks(self) -> int:
        return len(self._late)

    def figures_ms(self) -> dict[str, float]:
        """Median, p99 and p99.9 lateness (ms), and the ticks missed."""
        if not self._late:
            return {"ticks": 0, "median_ms": 0.0, "p99_ms": 0.0, "p999_ms": 0.0, "missed": 0}
        a = 1e3 * np.maximum(np.asarray(self._late), 0.0)
        q = np.percentile(a, [50, 99, 99.9])
        return {"ticks": len(a), "median_ms": float(q[0]), "p99_ms": float(q[1]), "p999_ms": float(q[2]),
                "missed": self.missed}  # fmt: skip

    def summary(self) -> str:
        f = self.figures_ms()
        if not f["ticks"]:
            return "no paced ticks"
        return (
            f"tick lateness over {f['ticks']} ticks: median {f['median_ms']:.3f} ms, "
            f"p99 {f['p99_ms']:.3f} ms, p99.9 {f['p999_ms']:.3f} ms, {f['missed']} ticks missed"
        )
