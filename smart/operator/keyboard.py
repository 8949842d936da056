"""The keyboard of a cell's window as an operator input (with ``smart run --gui``).

Arrows move along x and y, Page Up / Page Down along z; u/o, i/k and j/l turn about
x, y and z.  ``p`` pauses, ``r`` resumes, ``c`` confirms, ``x`` aborts.  The keys come from
the cell (`smart.workcell.Cell.key_events`: the codes and states of pybullet's window, the
one window a cell has today), read each tick.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

from smart.operator.sample import NO_INPUT, OperatorSample

# pybullet's key codes and key states (its B3G_* and KEY_* constants; a test holds them equal)
UP_ARROW, DOWN_ARROW, LEFT_ARROW, RIGHT_ARROW, PAGE_UP, PAGE_DOWN = 65297, 65298, 65295, 65296, 65299, 65300
KEY_IS_DOWN, KEY_WAS_TRIGGERED = 1, 2

_AXES = {  # key → (axis, sign)
    UP_ARROW: (0, 1.0),
    DOWN_ARROW: (0, -1.0),
    LEFT_ARROW: (1, 1.0),
    RIGHT_ARROW: (1, -1.0),
    PAGE_UP: (2, 1.0),
    PAGE_DOWN: (2, -1.0),
    ord("u"): (3, 1.0),
    ord("o"): (3, -1.0),
    ord("i"): (4, 1.0),
    ord("k"): (4, -1.0),
    ord("j"): (5, 1.0),
    ord("l"): (5, -1.0),
}
_EVENTS = {ord("p"): "pause", ord("r"): "resume", ord("c"): "confirm", ord("x"): "abort"}


def axes_from_keys(keys: Mapping[int, int]) -> OperatorSample:
    """What the keys held (and just pressed) mean: pybullet's ``getKeyboardEvents`` dict."""
    axes = [0.0] * 6
    for key, state in keys.items():
        if key in _AXES and state & KEY_IS_DOWN:
            axis, sign = _AXES[key]
            axes[axis] += sign
    events = tuple(_EVENTS[k] for k, s in sorted(keys.items()) if k in _EVENTS and s & KEY_WAS_TRIGGERED)
    moving = any(axes)
    if not moving and not events:
        return NO_INPUT
    return OperatorSample(tuple(axes) if moving else None, events)  # type: ignore[arg-type]


class KeyboardInput:
    """Reads the keys each tick from ``keys`` (a cell's `key_events`)."""

    def __init__(self, keys: Callable[[], Mapping[int, int]]) -> None:
        self.keys = keys

    def poll(self, t_s: float) -> OperatorSample:
        return axes_from_keys(self.keys())

    def close(self) -> None:
        pass
