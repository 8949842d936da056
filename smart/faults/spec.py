"""What fault to inject, where, when and for how long: ``KIND:TARGET@T[+DURATION][=VALUE]``."""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

from smart.errors import FaultSpecError
from smart.units import Kind, QuantityError, parse_quantity


class FaultKind(Enum):
    """The faults smart-tasks can inject, with what their target and value are."""

    SLIP = "slip"  # ROBOT's grip weakens to VALUE N (default 50): the part slips out
    STALL = "stall"  # ROBOT.JOINT's drive keeps VALUE of its torque (default 0.1)
    FT_NAN = "ft-nan"  # ROBOT's wrist sensor reads NaN
    FT_SPIKE = "ft-spike"  # ROBOT's wrist sensor reads VALUE N more (default 2000) along x
    ENCODER = "encoder"  # ROBOT.JOINT's encoder freezes at its present value
    LINK_DROP = "link-drop"  # the link into ROBOT's joints loses every wave
    LINK_DELAY = "link-delay"  # the link into ROBOT's joints delays waves by VALUE s (default 0.2)
    RAISE = "raise"  # MODULE (or ROBOT's ROBOT-KIN) raises in its update
    NAN = "nan"  # MODULE (or ROBOT's ROBOT-KIN) writes NaN waves


JOINT_TARGETS = {FaultKind.STALL, FaultKind.ENCODER}
MODULE_TARGETS = {FaultKind.RAISE, FaultKind.NAN}
DEFAULT_VALUE = {
    FaultKind.SLIP: 50.0,
    FaultKind.STALL: 0.1,
    FaultKind.FT_SPIKE: 2000.0,
    FaultKind.LINK_DELAY: 0.2,
}
DEFAULT_FOR_S = {
    FaultKind.FT_NAN: 0.1,
    FaultKind.FT_SPIKE: 0.05,
    FaultKind.LINK_DROP: 0.2,
    FaultKind.LINK_DELAY: 1.0,
}
FORM = "KIND:TARGET@T[+DURATION][=VALUE], e.g. slip:puma_a@4.5 or link-delay:puma_b@4s+200ms=50ms"
VALUE_KIND = {  # what a fault's value is, and the unit of a bare number (a stall's is a fraction)
    FaultKind.SLIP: (Kind.FORCE, "N"),
    FaultKind.FT_SPIKE: (Kind.FORCE, "N"),
    FaultKind.LINK_DELAY: (Kind.DURATION, "s"),
}
MAX_DELAY_S = 1.0  # what a faulty link keeps in flight


@dataclass(frozen=True)
class FaultSpec:
    """One fault: ``kind`` on ``target`` from ``at_s`` for ``for_s`` (``None``: to the end)."""

    kind: FaultKind
    target: str
    at_s: float
    for_s: float | None = None
    value: float | None = None

    @property
    def robot(self) -> str:
        return self.target.split(".")[0]

    @property
    def amount(self) -> float:
        v = self.value if self.value is not None else DEFAULT_VALUE.get(self.kind)
        return 0.0 if v is None else v

    def __str__(self) -> str:
        text = f"{self.kind.value}:{self.target}@{self.at_s:g}"
        if self.for_s is not None:
            text += f"+{self.for_s:g}"
        return text + (f"={self.value:g}" if self.value is not None else "")


def parse_fault(text: str) -> FaultSpec:
    """``slip:puma_a@4.5``, ``stall:puma_a.j2@4+1=0.2``; `FaultSpecError` naming what is wrong."""
    head, colon, rest = text.partition(":")
    kinds = {k.value: k for k in FaultKind}
    if not colon or head not in kinds:
        raise FaultSpecError(f"fault '{text}': kind must be one of {', '.join(kinds)} ({FORM})")
    kind = kinds[head]
    rest, eq, value_text = rest.partition("=")
    target, at, when = rest.partition("@")
    if not at or not target:
        raise FaultSpecError(f"fault '{text}': expected {FORM}")
    if kind in JOINT_TARGETS and "." not in target:
        raise FaultSpecError(f"fault '{text}': {kind.value} needs ROBOT.JOINT, e.g. puma_a.j2")
    start, plus, duration = when.partition("+")
    at_s = _number(text, start, "start time (s)", (Kind.DURATION, "s"))
    for_s = _number(text, duration, "duration (s)", (Kind.DURATION, "s")) if plus else DEFAULT_FOR_S.get(kind)
    value = _number(text, value_text, "value", VALUE_KIND.get(kind)) if eq else None
    if at_s < 0 or (for_s is not None and for_s <= 0):
        raise FaultSpecError(f"fault '{text}': the start must be ≥ 0 s and a duration > 0 s")
    if kind is FaultKind.STALL and value is not None and not 0.0 <= value < 1.0:
        raise FaultSpecError(f"fault '{text}': a stalled drive keeps a fraction of its torque in [0, 1)")
    if kind in (FaultKind.SLIP, FaultKind.LINK_DELAY) and value is not None and value <= 0:
        raise FaultSpecError(f"fault '{text}': the value must be > 0")
    if kind is FaultKind.LINK_DELAY and value is not None and value > MAX_DELAY_S:
        raise FaultSpecError(f"fault '{text}': a link delays waves by at most {MAX_DELAY_S:g} s")
    return FaultSpec(kind, target, at_s, for_s, value)


def _number(text: str, part: str, what: str, unit: tuple[Kind, str] | None) -> float:
    """``part`` in SI units: a quantity of ``unit``'s kind (a bare number in its default unit),
    or a plain number where the value has no unit."""
    if part.strip().lower() in ("nan", "inf", "+inf", "-inf"):
        raise FaultSpecError(f"fault '{text}': {what} must be finite")
    if unit is not None:
        try:
            return parse_quantity(part, *unit)
        except QuantityError as err:
            raise FaultSpecError(f"fault '{text}': {what} {err} ({FORM})") from None
    try:
        x = float(part)
    except ValueError:
        raise FaultSpecError(f"fault '{text}': {what} '{part}' is not a number ({FORM})") from None
    if x != x or x in (float("inf"), float("-inf")):
        raise FaultSpecError(f"fault '{text}': {what} must be finite")
    return x
