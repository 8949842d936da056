"""What has happened since the current state was entered, and the conditions read from it."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

from smart.events import Event, EventKind
from tasklang import program as prog

EVENT_WORD = {
    EventKind.MOTION_DONE: "done",
    EventKind.GRASPED: "grasped",
    EventKind.RELEASED: "released",
    EventKind.SLIP: "slip",
    EventKind.JOINT_LIMIT: "limit",
    EventKind.FAULT: "fault",
}


@dataclass
class Situation:
    """Per event word, the robots it happened to since entry; operator events; the clock."""

    entered_s: float
    movers: tuple[str, ...]
    grippers: tuple[str, ...]
    releasers: tuple[str, ...]
    robots: tuple[str, ...]
    happened: dict[str, set[str]] = field(
        default_factory=lambda: {w: set() for w in (*EVENT_WORD.values(), "finished")}
    )
    operator: set[str] = field(default_factory=set)
    faults: list[Event] = field(default_factory=list)
    regions: tuple[str, ...] = ()  # a parallel state's regions, for ``finished``

    def record(self, event: Event, robots: tuple[str, ...]) -> None:
        word = EVENT_WORD.get(event.kind)
        if word is None:
            return
        self.happened[word].update(robots)
        if word in ("fault", "slip"):
            self.faults.append(event)

    def _who(self, event: str) -> tuple[str, ...]:
        return {"done": self.movers, "grasped": self.grippers, "released": self.releasers}.get(
            event, self.robots
        )

    def has(self, c: prog.Happened) -> bool:
        got = self.happened[c.event]
        if c.event == "finished":
            if c.who is prog.Who.REGION:
                return c.robot in got
            return bool(got) if c.who is prog.Who.ANY else all(r in got for r in self.regions)
        if c.who is prog.Who.ROBOT:
            return c.robot in got
        if c.event in ("slip", "limit", "fault"):
            return bool(got) if c.who is not prog.Who.ALL else all(r in got for r in self.robots)
        expected = self._who(c.event)
        if c.who is prog.Who.ANY:
            return bool(got & set(expected)) or not expected
        return all(r in got for r in expected)


Sensors = Callable[[str, str], float]  # (sensor, subject) → value in N

_COMPARE = {
    ">": float.__gt__,
    "<": float.__lt__,
    ">=": float.__ge__,
    "<=": float.__le__,
}


def holds(c: prog.Condition, s: Situation, sensors: Sensors) -> bool:
    """Whether the condition is true now."""
    if isinstance(c, prog.Happened):
        return s.has(c)
    if isinstance(c, prog.Either):
        return holds(c.left, s, sensors) or holds(c.right, s, sensors)
    if isinstance(c, prog.Both):
        return holds(c.left, s, sensors) and holds(c.right, s, sensors)
    if isinstance(c, prog.OperatorEvent):
        return c.name in s.operator
    return _COMPARE[c.compare](float(sensors(c.sensor, c.subject)), c.threshold)


def evidence(c: prog.Condition, s: Situation, sensors: Sensors) -> list[str]:
    """The parts of a condition that hold now, with their values: what made it fire."""
    if isinstance(c, prog.Either | prog.Both):
        return evidence(c.left, s, sensors) + evidence(c.right, s, sensors)
    if not holds(c, s, sensors):
        return []
    if isinstance(c, prog.Happened):
        who = sorted(s.happened[c.event])
        return [f"{c.event}: {', '.join(who)}" if who else c.event]
    if isinstance(c, prog.OperatorEvent):
        return [f"operator event {c.name}"]
    return [f"{c.sensor}({c.subject}) = {float(sensors(c.sensor, c.subject)):.1f} N"]


def mentions(c: prog.Condition | None, words: set[str]) -> bool:
    """Whether a condition reacts to any of the event ``words`` (e.g. a fault handler)."""
    if c is None:
        return False
    if isinstance(c, prog.Either | prog.Both):
        return mentions(c.left, words) or mentions(c.right, words)
    return isinstance(c, prog.Happened) and c.event in words
