"""A wave link cut in two: each half ends at a `WireEnd`, and the waves and the forward
reference cross between the halves over a `Wire` (another process, another machine).

Each end stands in for what is on the other side: the task side's end is an UP port where the
robot side's chain would be, the robot side's end a DOWN port where the task side's would be.
Every tick an end sends what it received from its own side (the incoming wave, and on the
task side the forward reference) stamped with the tick, and writes as its outgoing wave the
newest wave that came over the wire.  Only waves cross: whatever their delay, a link of
waves stays passive.

When no new sample arrives, the last one is written again fading linearly to zero (a late
sample or two are bridged, never a step); a sample older than one already written is dropped.
What every sample carried counts as received when it comes, written or not.  An end
never writes more energy than it has received (each wave's ``½·dt·|w|²``), but for one fade
of its last wave over the budget (``½·dt·|w|²·budget/3``), which the samples that come after
a gap pay back.  So a gap is bridged by the fading last wave, never cut short to a zero wave
(a held part's weight would drop with it), and no delay, jitter or loss gives out more than
was sent, beyond that one bounded advance.  A silence longer than the link's budget is a
fault (`EventKind.FAULT`), and the end then writes zero waves (a matched termination:
the side it serves comes to rest, with its last reference).

``lockstep``: each end waits for the other's sample of this tick (the task side's end for the
robot side's reply to what it sent), so that the two halves run as one network would, to the
bit: for tests and reproducible runs.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from enum import Enum
from typing import Protocol

import numpy as np
import pinocchio as pin

from smart.errors import SmartError
from smart.events import Event, EventKind
from smart.kernels.layout import pose_floats, read_pose
from smart.module import Module
from smart.port import PortSpec, PortState, Reference, Role, Space, slot_size

DEFAULT_BUDGET_S = 0.1  # a silence this long on a wire is a fault
CONNECT_S = 10.0  # how long an end waits for the other to start
PLAYOUT_MARGIN = 2  # paced: samples an end keeps waiting beyond the one it writes (jitter it absorbs)
RESEND_S = 0.05  # how often the robot side says its state until the task side has it
REWIRED, ANSWERS_NEW = 1.0, 2.0  # a sample's flags: the task side's chain is new; this answers it


class WireError(SmartError):
    """A wire's other end did not answer in time, or answered with what this end cannot read."""


class Sample(Enum):
    """What a message on a wire carries (its first float)."""

    STATE = 0.0  # the robot side's steady state, before the first tick: where the task side starts
    TICK = 1.0  # one tick's wave (and reference)
    READY = 2.0  # the task side has the state: the first tick may come


class Wire(Protocol):
    """How samples cross between the two ends: each a flat float64 array."""

    def send(self, message: np.ndarray) -> None: ...

    def receive(self, timeout_s: float | None) -> np.ndarray | None:
        """The next message from the other end, waiting up to ``timeout_s`` (``None``: none that
        has not already arrived); ``None`` if there is none."""
        ...


@dataclass(frozen=True)
class WireConstants:
    """The link's impedance and budget; ``lockstep``: wait for the other end each tick."""

    B: tuple[float, ...]
    space: Space = Space.TASK
    budget_s: float = DEFAULT_BUDGET_S
    lockstep: bool = False
    connect_s: float = CONNECT_S  # how long the robot side says its state before it gives up

    def __post_init__(self) -> None:
        if not (self.budget_s > 0 and np.isfinite(self.budget_s)):
            raise WireError(f"a wire's budget must be a positive time, got {self.budget_s} s")


class WireEnd(Module):
    """Port ``port`` (default ``end``): UP (``role`` UP) on the task side, where the robot side's
    chain would be; DOWN on the robot side, where the task side's would be.

    Where the chain beyond starts: by default the two ends say it to each other once, before
    the first tick (the robot side's end its chain's state, the task side's end waits for it).
    A served cell answers instead each time the task side asks: ``far_state`` (task side) is
    that question, and the robot side's end is built with ``announce=False``.
    ``on_rewired`` (robot side): the task side's end got a new neighbour, as the chain beyond
    would have (`Module.rewired`); it is told with the next tick's sample.  ``send_after_step``
    (robot side): the caller sends each tick's sample with `after_step`.
    """

    KIND = "WIRE"

    def __init__(
        self,
        name: str,
        role: Role,
        wire: Wire,
        constants: WireConstants,
        *,
        port: str = "end",
        far_state: Callable[[], PortState] | None = None,
        announce: bool = True,
        on_rewired: Callable[[], None] | None = None,
        send_after_step: bool = False,
    ) -> None:
        super().__init__(name)
        self.role = role
        self.wire = wire
        self.constants = constants
        self._far_state = far_state
        self._announce = announce
        self._on_rewired = on_rewired
        self._send_after_step = send_after_step
        self._rewired = False
        self._answering = False  # robot side: the next sample is the first to answer a new chain
        self._awaiting = 0  # task side: ticks left waiting for the answer to a new chain
        self._primed: np.ndarray | None = None  # task side: the wave written meanwhile
        n = len(constants.B)
        what = "the robot side, over the wire" if role is Role.UP else "the task side, over the wire"
        self.end = self._declare(PortSpec(port, n, role, constants.space, what), np.array(constants.B))
        self._slot = slot_size(constants.space, n)
        self._last = np.zeros(n)  # the newest wave from the other end
        self._age = 0  # ticks since it came
        self._energy = 0.0  # received minus written (J): what the fade may still give out
        self._came_sq = 0.0  # Σ|w|² of the samples come since the last tick written
        self._ref_fade = 1.0  # how much of the last reference's motion it still has
        self._started = False
        self._tick = 0
        self._newest = -(2**62)  # the tick of the newest sample written
        self._queue: dict[int, np.ndarray] = {}  # paced: samples come, by stamp, not yet written
        self._far: PortState | None = None
        self.silent = False  # the budget ran out

    def set_constants(self, constants: WireConstants) -> None:
        self.constants = constants
        self.end.set_impedance(np.array(constants.B))

    # -- the far side's state, before the first tick -------------------------------------------
    def measure(self, known: Mapping[str, PortState]) -> dict[str, PortState]:
        """The robot side's end tells the task side where its chain starts; the task side's end
        starts from that."""
        port = self.end.name
        if self.role is Role.DOWN:
            if self._announce:
                self._say_state(known[port])
            return dict(known)
        if self._far_state is not None:
            return {port: self._far_state()}
        if self._far is None:
            self._far = self._wait_state()
        return {port: self._far}

    def rewired(self) -> None:
        """The task side's end has a new neighbour: the robot side's chain is told so.  Until
        its answer to the new chain comes (a round trip), what comes answers the chain before:
        meanwhile the end writes the wave the new chain was primed with, as the steady state of
        the motion under way (`_write`)."""
        self._rewired = True
        if self.role is Role.UP and not self.constants.lockstep:
            self._awaiting, self._primed = -1, None  # counted from the next write

    def _say_state(self, state: PortState) -> None:
        """The robot side: its chain's state, again and again until the task side has it."""
        message = _state_message(state, self.constants.space)
        for _ in range(max(1, round(self.constants.connect_s / RESEND_S))):
            self.wire.send(message)
            reply = self.wire.receive(RESEND_S)
            while reply is not None and reply[0] != Sample.READY.value:
                reply = self.wire.receive(None)
            if reply is not None:
                return
        raise WireError(f"{self.name}: no task side answered in {self.constants.connect_s:g} s")

    def _wait_state(self) -> PortState:
        """The task side: the robot side's state (its end's partner's, as the partner sees it)."""
        for _ in range(round(CONNECT_S / RESEND_S)):
            message = self.wire.receive(RESEND_S)
            if message is not None and message[0] == Sample.STATE.value:
                self.wire.send(np.array([Sample.READY.value, 0.0]))
                return _read_state(message, self.constants.space, self.end.dim).seen_from_partner()
        raise WireError(f"{self.name}: the robot side sent no state to start from in {CONNECT_S:g} s")

    def init(self, states: Mapping[str, PortState]) -> None:
        super().init(states)
        self._last = self.end.b.copy()
        self._age = 0
        self._tick = 0
        self._started = False  # a sample has come: the budget counts from then
        self._queue.clear()

    # -- every tick ---------------------------------------------------------------------------------
    def update(self, t_s: float, dt_s: float) -> None:
        if self.role is Role.UP:  # what the task side asks this tick; the answer at its end
            self._send(self._tick)
            return
        budget = max(1, round(self.constants.budget_s / dt_s))
        if not self._send_after_step:  # what the robot side did last tick
            self._send(self._tick - 1)
        self._write(self._take(self._tick, budget), budget, t_s, dt_s)  # the task side's tick
        self._tick += 1

    def complete(self, t_s: float, dt_s: float) -> None:
        """Task side, once every module of the tick has run (and every wire end has sent): the
        robot side's answer to this tick.  Its chain reads the answer next tick, as it would read
        a module scheduled after it; waiting for it here rather than in `update` lets a robot
        side with several wires have all of this tick's samples before it steps."""
        if self.role is Role.DOWN:
            return
        budget = max(1, round(self.constants.budget_s / dt_s))
        self._write(self._take(self._tick, budget), budget, t_s, dt_s)
        self._tick += 1

    def after_step(self) -> None:
        """Robot side, built with ``send_after_step``: send what its chain did this tick now,
        once the network's step is over, rather than at the start of the next (a served cell
        waits between ticks for the task to begin its next)."""
        self._send(self._tick - 1)

    def _send(self, tick: int) -> None:
        ref = np.zeros(self._slot)
        if self.role is Role.UP and self.end.fwd.value is not None:
            buf, off = self.end.fwd.buf, self.end.fwd.off
            ref = buf[off : off + self._slot].copy()
        flags = (REWIRED if self._rewired else 0.0) + (ANSWERS_NEW if self._answering else 0.0)
        self._rewired = self._answering = False
        self.wire.send(np.concatenate([[Sample.TICK.value, float(tick), flags], self.end.a, ref]))

    def _take(self, tick: int, budget: int) -> np.ndarray | None:
        """The sample to write this tick: in lockstep, the one stamped ``tick`` (waited for as
        long as the other end may take to start); paced, the oldest not yet written (`_play`)."""
        if not self.constants.lockstep:
            return self._play(tick)
        newest = None
        timeout = CONNECT_S
        while True:
            message = self.wire.receive(timeout)
            if message is None:
                return newest
            if message[0] == Sample.STATE.value and self.role is Role.UP:  # our READY was lost
                self.wire.send(np.array([Sample.READY.value, 0.0]))
            if message[0] != Sample.TICK.value:
                continue
            self._came(message)
            if int(message[1]) <= self._newest:  # older than one already written
                continue
            if newest is None or message[1] > newest[1]:
                newest = message
            if int(message[1]) >= tick:
                return newest

    def _play(self, tick: int) -> np.ndarray | None:
        """Paced: the oldest sample come and not yet written, one a tick, with no more than
        `PLAYOUT_MARGIN` left waiting (older ones dropped).  A sample a tick late is bridged
        once (the last wave again); the one after it then waits a tick, and from there on the
        queue holds a sample in hand: a link whose samples come a tick or two early or late
        acts as a link of constant delay, which waves keep passive.  If the other side's clock
        runs faster, the queue is kept short by dropping; if slower, the last wave bridges."""
        while (message := self.wire.receive(None)) is not None:
            if message[0] == Sample.STATE.value and self.role is Role.UP:  # our READY was lost
                self.wire.send(np.array([Sample.READY.value, 0.0]))
            if message[0] != Sample.TICK.value:
                continue
            self._came(message)
            stamp = int(message[1])
            if stamp <= self._newest or stamp in self._queue:  # older than one written, or again
                continue
            self._queue[stamp] = message
        if not self._queue:
            return None
        stamps = sorted(self._queue)
        for stamp in stamps[: max(0, len(stamps) - PLAYOUT_MARGIN - 1)]:
            del self._queue[stamp]
        return self._queue.pop(min(self._queue))

    def _came(self, message: np.ndarray) -> None:
        """A sample has come: what it carried is in this end's hands from now on, written or
        not (a sample kept waiting, or dropped for a newer one, was still received)."""
        w = message[3 : 3 + self.end.dim]
        self._came_sq += float(w @ w)

    def _write(self, message: np.ndarray | None, budget: int, t_s: float, dt_s: float) -> None:
        n = self.end.dim
        half_dt = 0.5 * dt_s
        self._energy += half_dt * self._came_sq  # received: what may be written
        self._came_sq = 0.0
        if self._awaiting and self._write_primed(message, budget, half_dt):
            return
        if message is None and not self._started:  # the other side still starting: hold as begun
            self._age += 1
            budget = round(CONNECT_S / dt_s)
            if self._age > budget and not self.silent:
                self.silent = True
                msg = f"the other end sent no wave in {CONNECT_S:g} s"
                self._events.append(Event(EventKind.FAULT, self.name, t_s, msg, float(self._age)))
                self.end.b[:] = 0.0
            return
        if message is not None:
            self._started = True
            self._newest = int(message[1])
            self._last = message[3 : 3 + n].copy()
            self._age = 0

            if self.role is Role.DOWN:
                self._write_reference(message[3 + n : 3 + n + self._slot])
                self._ref_fade = 1.0
                if int(message[2]) & int(REWIRED):
                    self._answering = True
                    if self._on_rewired is not None:
                        self._on_rewired()
            self.silent = False  # it answers again
        else:
            self._age += 1
        if self._age > 0 and self.role is Role.DOWN:
            self._ease_reference(max(0.0, 1.0 - self._age / budget), dt_s)
        if self._age > budget and not self.silent:
            self.silent = True
            msg = f"no wave over the wire for {self._age} ticks (budget {self.constants.budget_s * 1e3:g} ms)"
            self._events.append(Event(EventKind.FAULT, self.name, t_s, msg, float(self._age)))
        fade = 0.0 if self.silent else max(0.0, 1.0 - self._age / budget)
        b = self._last * (1.0 if self._age == 0 else fade)
        e = half_dt * float(b @ b)
        # never more out than came in, but for the one fade of the last wave over the budget
        limit = self._energy + half_dt * float(self._last @ self._last) * budget / 3.0
        if e > limit and e > 0.0:
            b = b * (max(limit, 0.0) / e) ** 0.5
            e = max(limit, 0.0)
        self._energy -= e
        self.end.b[:] = b

    def _write_primed(self, message: np.ndarray | None, budget: int, half_dt: float) -> bool:
        """Task side, after a rewire: whether this tick's wave is the primed one (the samples
        that come answer the chain before); no longer once the answer to the new chain has
        come, or after three budgets' worth of ticks.  What comes meanwhile still counts as
        received, and the primed wave it writes is drawn from that count."""
        if self._awaiting < 0:  # a round trip, each way as late as the budget, and a margin
            self._awaiting, self._primed = 3 * budget, self.end.b.copy()
        answered = message is not None and int(message[2]) & int(ANSWERS_NEW)
        self._awaiting -= 1
        if answered or self._awaiting <= 0 or self._primed is None:
            self._awaiting = 0
            return False
        if message is not None:
            self._started, self._newest, self._age = True, int(message[1]), 0
        self.end.b[:] = self._primed
        self._energy -= half_dt * float(self._primed @ self._primed)
        return True

    def _ease_reference(self, fade: float, dt_s: float) -> None:
        """With no new sample, the last reference goes on along its motion, slowing with the
        waves' fade: the robot side comes to rest along its path, not with a jolt."""
        slot = self.end.fwd
        ref = slot.value
        if ref is None:
            return
        v0 = np.asarray(ref.v, dtype=float)
        v = v0 * (fade / self._ref_fade if self._ref_fade > 0 else 0.0)
        self._ref_fade = fade
        if self.constants.space is Space.TASK:
            X = pin.SE3(pin.exp3(v[3:] * dt_s) @ ref.x.rotation, ref.x.translation + v[:3] * dt_s)
            slot.value = Reference(X, v)
        else:
            slot.value = Reference(np.asarray(ref.x, dtype=float) + v * dt_s, v)

    def _write_reference(self, floats: np.ndarray) -> None:
        if floats[0] == 0.0:
            return  # none sent: the last stays, as a controller keeps its last setpoint
        slot = self.end.fwd
        slot.buf[slot.off : slot.off + self._slot] = floats


def _state_message(state: PortState, space: Space) -> np.ndarray:
    x = pose_floats(state.x) if space is Space.TASK else np.asarray(state.x, dtype=float)
    return np.concatenate([[Sample.STATE.value, 0.0], x, state.v, state.f])


def _read_state(message: np.ndarray, space: Space, n: int) -> PortState:
    body = message[2:]
    k = 12 if space is Space.TASK else n
    x = read_pose(body, 0) if space is Space.TASK else body[:k].copy()
    return PortState(x, body[k : k + n].copy(), body[k + n : k + 2 * n].copy())
