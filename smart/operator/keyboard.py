"""The keyboard of the pybullet window as an operator input (with ``smart run --gui``).

Arrows move along x and y, Page Up / Page Down along z; u/o, i/k and j/l turn about
x, y and z.  ``p`` pauses, ``r`` resumes, ``c`` confirms, ``x`` aborts.
"""

from __future__ import annotations

from smart.operator.sample import NO_INPUT, OperatorSample
from smart.sim.quiet_pybullet import pb

_AXES = {  # key → (axis, sign)
    pb.B3G_UP_ARROW: (0, 1.0),
    pb.B3G_DOWN_ARROW: (0, -1.0),
    pb.B3G_LEFT_ARROW: (1, 1.0),
    pb.B3G_RIGHT_ARROW: (1, -1.0),
    pb.B3G_PAGE_UP: (2, 1.0),
    pb.B3G_PAGE_DOWN: (2, -1.0),
    ord("u"): (3, 1.0),
    ord("o"): (3, -1.0),
    ord("i"): (4, 1.0),
    ord("k"): (4, -1.0),
    ord("j"): (5, 1.0),
    ord("l"): (5, -1.0),
}
_EVENTS = {ord("p"): "pause", ord("r"): "resume", ord("c"): "confirm", ord("x"): "abort"}


def axes_from_keys(keys: dict[int, int]) -> OperatorSample:
    """What the keys held (and just pressed) mean: pybullet's ``getKeyboardEvents`` dict."""
    axes = [0.0] * 6
    for key, state in keys.items():
        if key in _AXES and state & pb.KEY_IS_DOWN:
            axis, sign = _AXES[key]
            axes[axis] += sign
    events = tuple(_EVENTS[k] for k, s in sorted(keys.items()) if k in _EVENTS and s & pb.KEY_WAS_TRIGGERED)
    moving = any(axes)
    if not moving and not events:
        return NO_INPUT
    return OperatorSample(tuple(axes) if moving else None, events)  # type: ignore[arg-type]


class KeyboardInput:
    """Reads the keys of the pybullet GUI window of ``client`` each tick."""

    def __init__(self, client: int) -> None:
        self.client = client

    def poll(self, t_s: float) -> OperatorSample:
        return axes_from_keys(pb.getKeyboardEvents(physicsClientId=self.client))

    def close(self) -> None:
        pass
