"""A recorded operator: a text file of time-stamped twists and events, for headless runs.

Format (``#`` starts a comment; times are simulated seconds, increasing)::

    # t_s   x    y    z    rx   ry   rz      six axes in [-1, 1], world axes
    0.0     0    0    0    0    0    0
    1.0     1    0    0    0    0    0       # full speed along +x from t = 1 s
    2.5     event nudged                     # a named operator event
    3.0     end                              # no more motion input (the dead-man holds)

A motion line holds until the next one; ``end`` stops motion input.  Events are
the ones a task's ``when event NAME`` waits for (and ``pause``, ``resume``,
``abort``, ``confirm``).
"""

from __future__ import annotations

import math
from pathlib import Path

from smart.operator.errors import OperatorInputError
from smart.operator.sample import NO_INPUT, OperatorSample

Axes = tuple[float, float, float, float, float, float]


class RecordedInput:
    """Plays a recorded file back against simulated time."""

    def __init__(self, motion: list[tuple[float, Axes | None]], events: list[tuple[float, str]]) -> None:
        self._motion, self._events = motion, events
        self._i = 0  # next motion line
        self._j = 0  # next event
        self._axes: Axes | None = None

    @classmethod
    def load(cls, path: str | Path) -> RecordedInput:
        try:
            text = Path(path).read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as err:
            raise OperatorInputError(f"{path}:1:1: error: cannot read the operator input: {err}") from err
        return cls.parse(text, str(path))

    @classmethod
    def parse(cls, text: str, path: str = "<input>") -> RecordedInput:
        motion: list[tuple[float, Axes | None]] = []
        events: list[tuple[float, str]] = []
        last = -math.inf
        for n, raw in enumerate(text.splitlines(), start=1):
            words = raw.split("#", 1)[0].split()
            if not words:
                continue

            def fail(message: str, col: int = 1, line: str = raw, n: int = n) -> OperatorInputError:
                return OperatorInputError(
                    f"{path}:{n}:{col}: error: {message}\n    {line}\n    {' ' * (col - 1)}^"
                )

            t = _number(words[0])
            if t is None or t < 0:
                raise fail(f"expected a time in seconds (≥ 0), found '{words[0]}'")
            if t < last:
                raise fail(f"times must not go back: {t:g} s comes after {last:g} s")
            last = t
            rest = words[1:]
            if rest[:1] == ["event"]:
                if len(rest) != 2 or not rest[1].isidentifier():
                    raise fail("expected 'event NAME' after the time", raw.find("event") + 1)
                events.append((t, rest[1]))
            elif rest == ["end"]:
                motion.append((t, None))
            else:
                values = [_number(w) for w in rest]
                if len(values) != 6 or any(v is None for v in values):
                    raise fail("expected six numbers (x y z rx ry rz), 'event NAME' or 'end' after the time")
                if any(abs(v) > 1.0 for v in values):
                    raise fail("each axis is in [-1, 1] (a fraction of the configured speed)")
                motion.append((t, tuple(values)))  # type: ignore[arg-type]
        return cls(motion, events)

    def poll(self, t_s: float) -> OperatorSample:
        while self._i < len(self._motion) and self._motion[self._i][0] <= t_s:
            self._axes = self._motion[self._i][1]
            self._i += 1
        fired = []
        while self._j < len(self._events) and self._events[self._j][0] <= t_s:
            fired.append(self._events[self._j][1])
            self._j += 1
        if self._axes is None and not fired:
            return NO_INPUT
        return OperatorSample(self._axes, tuple(fired))

    @property
    def end_s(self) -> float:
        """When the recording has nothing more to give."""
        times = [t for t, _ in self._motion] + [t for t, _ in self._events]
        return max(times, default=0.0)

    def close(self) -> None:
        pass


def _number(word: str) -> float | None:
    try:
        value = float(word)
    except ValueError:
        return None
    return value if math.isfinite(value) else None
