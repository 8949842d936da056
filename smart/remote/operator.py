"""The task's side of a remote operator station (`smart run --operator ENDPOINT`, `smart
teleop --remote ENDPOINT`): the task listens, one station connects, and each TELEOP head of
the task is cut where it meets its chain.

The operator's TELEOP module runs in the station's process; in the task's network an
`OperatorEnd` stands where it would be: a wire end whose port is the head's, carrying the
station's waves to the chain and the chain's waves back.  Only waves cross (not the station's
pose: `OperatorEnd._write_reference`), so the operator's loop stays passive whatever the delay;
what the operator feels is the force at that port, as the station's TELEOP module finds it
from the waves that come to it.

On the link, besides each head's waves (channel 0): the station's ``hello`` (answered
``welcome``, or ``busy`` to a second station), the task's ``begin`` (a head's name, its
constants and the task's time) and ``end`` for each operated state, the station's ``event``
(an operator event, e.g. ``confirm``), and the task's ``finished`` (its outcome) at the end.
"""

from __future__ import annotations

import dataclasses
import json
import queue
import time
from collections.abc import Callable, Mapping
from contextlib import suppress

import numpy as np

from smart.events import Event, EventKind
from smart.links.shim import Impairment
from smart.links.wire import WireConstants, WireEnd, WireError
from smart.links.zenoh_wire import TlsFiles, open_session
from smart.modules import Teleop
from smart.port import PortState, Role
from smart.remote.link import Link, send_once

OPERATOR = "smart/operator"
STATION_HELLO = f"{OPERATOR}/hello"  # {"station": id}
WAVES = 0  # the channel of the operated head's waves
STATION_ANSWER_S = 2.0  # how long a station connected already may take to start a state
LINGER_S = 0.2  # after the last message, before the session closes
ALIVE_S = 0.5  # how often a task with no operated state says it is still there


def station_keys(station: str) -> tuple[str, str]:
    """The two keys of a station's link: toward the task, toward the station."""
    return f"{OPERATOR}/{station}/to-task", f"{OPERATOR}/{station}/to-station"


def teleop_constants(head: Teleop) -> dict:
    """What the station needs to build the same TELEOP module: its constants, as JSON."""
    return dataclasses.asdict(head.constants)


class OperatorEnd(WireEnd):
    """Where a TELEOP head would be in the task's network: its port (``out``), on the wire to
    the station.  ``feedback_W``: the force of the chain on the operated point, at this end
    (the station's operator feels it a link's delay later)."""

    def __init__(self, head: Teleop, wire, budget_s: float) -> None:
        B = tuple(float(b) for b in head.out.B)
        constants = WireConstants(B, budget_s=budget_s, connect_s=STATION_ANSWER_S)
        super().__init__(head.name, Role.DOWN, wire, constants, port="out")
        self._unanswered = ""  # why the station did not answer, until it is said

    def measure(self, known: Mapping[str, PortState]) -> dict[str, PortState]:
        """Where the chain starts, said to the station; a station that does not answer is a
        fault (the chain then meets a matched termination: it comes to rest), not an error."""
        try:
            return super().measure(known)
        except WireError as err:
            self.silent, self._unanswered = True, f"the operator station did not answer: {err}"
            return dict(known)

    def update(self, t_s: float, dt_s: float) -> None:
        if self._unanswered:  # said at the first tick, when the time is known
            self._events.append(Event(EventKind.FAULT, self.name, t_s, self._unanswered, 0.0))
            self._unanswered = ""
        super().update(t_s, dt_s)

    @property
    def feedback_W(self) -> np.ndarray:
        return self.end.force()

    @property
    def v_cmd(self) -> np.ndarray:
        """The operated point's velocity, as the waves at this end give it."""
        return self.end.velocity()

    def set_input(self, axes: np.ndarray, t_s: float) -> None:
        """The station gives the input: nothing to set here."""

    def _write_reference(self, floats: np.ndarray) -> None:
        """The station's pose does not go forward: the chain's KBI follows the waves alone."""


class RemoteOperator:
    """The task's end of an operator station's link: it listens on ``endpoint`` (loopback
    unless ``insecure`` or a ``tls/...`` endpoint with ``tls``), takes the first station that
    says hello, refuses any other, and cuts each TELEOP head the task builds (`head`)."""

    def __init__(
        self,
        endpoint: str,
        *,
        impairment: Impairment | None = None,
        insecure: bool = False,
        tls: TlsFiles | None = None,
        budget_s: float = 0.1,
        wait_s: float = 30.0,
        say: Callable[[str], None] = lambda line: None,
    ) -> None:
        self.endpoint = endpoint
        self.budget_s, self.wait_s, self.say = budget_s, wait_s, say
        self._impairment = impairment or Impairment()
        self.session = open_session(endpoint, listen=True, insecure=insecure, tls=tls)
        self._hellos: queue.SimpleQueue[dict] = queue.SimpleQueue()
        self._hello_sub = self.session.declare_subscriber(STATION_HELLO, self._on_hello)
        self.link: Link | None = None
        self.station: str | None = None
        self._ends: dict[str, OperatorEnd] = {}  # operated heads, by name, while their state runs
        self._alive_at = 0.0
        self.outcome = "interrupted"  # what the station is told at the end (a run sets it)

    def _on_hello(self, sample) -> None:
        with suppress(ValueError):
            self._hellos.put(json.loads(sample.payload.to_bytes()))

    # -- the station ----------------------------------------------------------------------------
    @property
    def connected(self) -> bool:
        return self.link is not None and not self.link.gone

    def wait_for_station(self) -> bool:
        """Before the run starts: wait up to ``wait_s`` for a station's hello (one that said
        hello already is answered at once)."""
        self._answer_hellos()
        if self.connected:
            return True
        how = f"smart teleop --remote {self.endpoint}"
        self.say(f"waiting up to {self.wait_s:g} s for an operator station ({how})")
        self._answer_hellos(self.wait_s)
        if self.connected:
            self.say(f"operator station {self.station} connected")
        else:
            self.say("no operator station: the teleoperated states hold")
        return self.connected

    def _answer_hellos(self, timeout_s: float | None = None) -> None:
        while True:
            try:
                hello = self._hellos.get(timeout=timeout_s) if timeout_s else self._hellos.get_nowait()
            except queue.Empty:
                return
            timeout_s = None
            station = str(hello.get("station", ""))
            to_task, to_station = station_keys(station)
            if self.link is None:
                self.link, self.station = Link(self.session, to_station, to_task, self._impairment), station
                self.link.send_control({"op": "welcome"})
                self.link.flush()
            elif station != self.station:
                why = f"this task already has an operator station ({self.station})"
                send_once(self.session, to_station, {"op": "busy", "why": why})

    def head(self, teleop: Teleop, t_s: float, subject: str, dt_s: float) -> OperatorEnd | None:
        """The end to put where ``teleop`` would be (None when no station is connected: the
        head stays here and, given no input, holds)."""
        self._answer_hellos()
        if not self.connected:
            return None
        assert self.link is not None
        begin = {"op": "begin", "name": teleop.name, "subject": subject, "t_s": t_s, "dt_s": dt_s}
        self.link.send_control({**begin, "constants": teleop_constants(teleop)})
        self.link.flush()
        end = OperatorEnd(teleop, self.link.channel(WAVES), self.budget_s)
        self._ends[teleop.name] = end
        return end

    @property
    def operating(self) -> bool:
        """Whether a state the station operates runs now (the run then keeps to the wall clock)."""
        return bool(self._ends)

    # -- every tick -----------------------------------------------------------------------------
    def poll(self, present: set[str]) -> list[str]:
        """The station's events since the last tick; each end no longer in the network
        (``present``: the names of its modules) told to the station as ended."""
        self._answer_hellos()
        if self.link is None:
            return []
        for name in [n for n in self._ends if n not in present]:
            del self._ends[name]
            self.link.send_control({"op": "end", "name": name})
        now = time.monotonic()
        if not self._ends and now - self._alive_at >= ALIVE_S:
            self._alive_at = now
            self.link.send_control({"op": "alive"})  # between operated states: still here
        events = []
        while (message := self.link.receive_control(None)) is not None:
            if message.get("op") == "event" and str(message.get("name", "")).isidentifier():
                events.append(str(message["name"]))
        self.link.flush()
        return events

    def close(self) -> None:
        """The run is over: the station is told (its ``outcome``), the link and the session
        closed."""
        if self.link is not None:
            for name in list(self._ends):
                self.link.send_control({"op": "end", "name": name})
            self.link.send_control({"op": "finished", "outcome": self.outcome})
            self.link.flush()
            time.sleep(LINGER_S)  # Zenoh sends in the background: let the last message go
            self.link.close()
        self._hello_sub.undeclare()
        self.session.close()
