"""Units: every number that is a physical quantity says what it is, in a task file and on the
command line alike (``50ms``, ``2.5 s``, ``1e-9rad``)."""

from __future__ import annotations

import re
from enum import Enum
from math import isfinite, pi


class Kind(Enum):
    LENGTH = "a length"
    ANGLE = "an angle"
    DURATION = "a duration"
    MASS = "a mass"
    FORCE = "a force"


SCALE: dict[Kind, dict[str, float]] = {
    Kind.LENGTH: {"m": 1.0, "cm": 0.01, "mm": 0.001},
    Kind.ANGLE: {"deg": pi / 180.0, "rad": 1.0},
    Kind.DURATION: {"s": 1.0, "ms": 0.001, "min": 60.0},
    Kind.MASS: {"kg": 1.0, "g": 0.001},
    Kind.FORCE: {"N": 1.0, "kN": 1000.0},
}


def si(value: float, unit: str | None, kind: Kind, default: str | None = None) -> float | str:
    """The value in SI units, or the message of why ``unit`` does not fit ``kind``."""
    units = SCALE[kind]
    choices = ", ".join(units)
    if unit is None:
        if default is None:
            return f"{kind.value} needs a unit ({choices})"
        unit = default
    if unit not in units:
        return f"'{unit}' is not {kind.value}; use {choices}"
    return value * units[unit]


class QuantityError(ValueError):
    """A quantity that is not a finite number with a unit of its kind; the message says which."""


_QUANTITY = re.compile(r"\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*([A-Za-z]*)\s*")


def parse_quantity(text: str, kind: Kind, default: str | None = None) -> float:
    """``text`` (a number and a unit of ``kind``: ``50ms``, ``0.05 s``; ``default`` is the unit of
    a bare number) in SI units; `QuantityError` says what is wrong."""
    m = _QUANTITY.fullmatch(text)
    if m is None:
        raise QuantityError(f"'{text}' is not a number with a unit ({', '.join(SCALE[kind])})")
    value = si(float(m.group(1)), m.group(2) or None, kind, default)
    if isinstance(value, str):
        raise QuantityError(f"'{text}': {value}")
    if not isfinite(value):
        raise QuantityError(f"'{text}' is not finite")
    return value
