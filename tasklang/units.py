"""Units of the language: every number that is a physical quantity says what it is."""

from __future__ import annotations

from enum import Enum
from math import pi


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
