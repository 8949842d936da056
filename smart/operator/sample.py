"""One tick of operator input, and the interface every input source has."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol


@dataclass(frozen=True)
class OperatorSample:
    """Six axes in [-1, 1] (move along x y z, turn about x y z, world axes) or None when the
    operator gives no motion input now; and the named events given at this tick."""

    axes: tuple[float, float, float, float, float, float] | None = None
    events: tuple[str, ...] = ()


NO_INPUT = OperatorSample()


class InputSource(Protocol):
    """Polled once a tick with the simulated time; `close` when the run ends."""

    def poll(self, t_s: float) -> OperatorSample: ...

    def close(self) -> None: ...
