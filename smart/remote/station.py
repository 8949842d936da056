"""An operator station in a process of its own (`smart teleop --remote ENDPOINT`): it connects
to a task run with ``--operator ENDPOINT`` and, each time the task enters a teleoperated
state, runs that state's TELEOP module here, on the wall clock, fed by the operator's input
(a recorded file, the keyboard, a 3D mouse), its port on a wire to the task's chain
(`smart.remote.operator`).  The operator's events (confirm, pause, …) go to the task."""

from __future__ import annotations

import json
import time
import uuid
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from smart.links import LinkSpec
from smart.links.shim import Impairment
from smart.links.wire import WireConstants, WireEnd
from smart.links.zenoh_wire import TlsFiles, open_session
from smart.modules import Teleop, TeleopConstants
from smart.network import Network
from smart.operator import InputSource
from smart.port import Role
from smart.remote.errors import RemoteError
from smart.remote.lateness import Lateness
from smart.remote.link import Link
from smart.remote.operator import STATION_HELLO, WAVES, station_keys

CONNECT_S = 120.0  # how long a station waits for a task to answer its hello (it may be compiling)
HELLO_EVERY_S = 0.2
FELT_EVERY = 10  # ticks between the felt force's samples kept
IDLE_SILENCE_S = 10.0  # between operated states: a task silent this long is gone
ZERO = (0.0,) * 6


@dataclass
class Operated:
    """One operated state, as the station saw it."""

    subject: str
    began_s: float  # the task's time when it began
    ticks: int = 0
    peak_feedback_N: float = 0.0
    felt_N: list[float] = field(default_factory=list)  # the force felt, every `FELT_EVERY` ticks
    lost: str = ""  # why it ended early (the task went silent), else empty

    def as_dict(self, dt_s: float = 1e-3) -> dict:
        return {
            "subject": self.subject,
            "began_s": self.began_s,
            "seconds": self.ticks * dt_s,
            "peak_feedback_N": self.peak_feedback_N,
            f"felt_N_every_{FELT_EVERY}_ticks": self.felt_N,
            "lost": self.lost,
        }


@dataclass
class StationReport:
    """What a station did: each operated state, and how the task ended (empty if unknown)."""

    operated: list[Operated] = field(default_factory=list)
    outcome: str = ""
    lateness: Lateness = field(default_factory=Lateness)  # each operated tick's start after its time

    def as_dict(self) -> dict:
        return {
            "outcome": self.outcome,
            "operated": [o.as_dict() for o in self.operated],
            "lateness": self.lateness.figures_ms(),
        }


class OperatorStation:
    """A station connected to a task at ``endpoint``; ``source`` is the operator."""

    def __init__(
        self,
        endpoint: str,
        source: InputSource,
        *,
        impairment: Impairment | None = None,
        insecure: bool = False,
        tls: TlsFiles | None = None,
        budget_s: float = 0.1,
        say: Callable[[str], None] = lambda line: None,
    ) -> None:
        self.endpoint, self.source, self.budget_s, self.say = endpoint, source, budget_s, say
        self.session = open_session(endpoint, listen=False, insecure=insecure, tls=tls)
        self.id = uuid.uuid4().hex[:12]
        to_task, to_station = station_keys(self.id)
        self.link = Link(self.session, to_task, to_station, impairment)
        self._hello = self.session.declare_publisher(STATION_HELLO)
        self.report = StationReport()
        self._paused = False

    def connect(self, timeout_s: float = CONNECT_S) -> None:
        """Say hello until the task answers (a `RemoteError` if it refuses or says nothing); the
        compiled kernels loaded first, so that no tick waits for them."""
        from smart.kernels.warm import warm_up

        warm_up()
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            self._hello.put(json.dumps({"station": self.id}))
            message = self.link.receive_control(HELLO_EVERY_S)
            if message is None:
                continue
            if message.get("op") == "welcome":
                return
            if message.get("op") == "busy":
                raise RemoteError(f"the task at {self.endpoint} refused this station: {message.get('why')}")
        raise RemoteError(
            f"no task answered at {self.endpoint} in {timeout_s:g} s "
            "(is one running with --operator at that endpoint?)"
        )

    def serve(self) -> StationReport:
        """Operate each teleoperated state the task enters, until the task says it is finished
        (or goes silent between states)."""
        quiet_since = time.monotonic()
        while True:
            message = self.link.receive_control(0.1)
            if message is None:
                if time.monotonic() - quiet_since > IDLE_SILENCE_S:
                    why = f"the task at {self.endpoint} has said nothing for {IDLE_SILENCE_S:g} s"
                    raise RemoteError(why)
                continue
            op = message.get("op")
            if op == "finished":
                self.report.outcome = str(message.get("outcome", ""))
                return self.report
            if op == "begin" and self._operate(message):
                return self.report
            quiet_since = time.monotonic()  # heard from it (an operated state: until its end)

    def _operate(self, begin: dict) -> bool:
        """Run one operated state's TELEOP module until the task ends the state; whether the
        task then said it is finished."""
        teleop = Teleop(str(begin["name"]), TeleopConstants(**begin["constants"]))
        B = tuple(float(b) for b in teleop.out.B)
        wire = WireEnd("wire", Role.UP, self.link.channel(WAVES), WireConstants(B, budget_s=self.budget_s))
        dt_s = float(begin.get("dt_s", 1e-3))
        net = Network(dt_s=dt_s).build([teleop, wire], [LinkSpec(f"{teleop.name}.out", "wire.end")])
        run = Operated(str(begin.get("subject", teleop.name)), float(begin.get("t_s", 0.0)))
        self.report.operated.append(run)
        self.say(f"operating {run.subject} ({teleop.name}) from the task's {run.began_s:.3f} s")
        start = time.perf_counter()
        while True:
            t_s = run.began_s + run.ticks * dt_s
            self._input(teleop, t_s)
            net.step()
            run.ticks += 1
            felt = float(np.linalg.norm(teleop.feedback_W[:3]))
            run.peak_feedback_N = max(run.peak_feedback_N, felt)
            if run.ticks % FELT_EVERY == 0:
                run.felt_N.append(felt)
            while (message := self.link.receive_control(None)) is not None:
                if message.get("op") == "finished":
                    self.report.outcome = str(message.get("outcome", ""))
                    return True
                if message.get("op") == "end" and message.get("name") == teleop.name:
                    peak = f"felt up to {run.peak_feedback_N:.1f} N"
                    self.say(f"{run.subject}: the task ended the operated state; {peak}")
                    return False
            if wire.silent:
                run.lost = f"no waves from the task for {self.budget_s * 1e3:g} ms"
                raise RemoteError(f"{run.subject}: {run.lost}")
            late = time.perf_counter() - (start + run.ticks * dt_s)
            self.report.lateness.add(late, dt_s)
            if late < 0:
                time.sleep(-late)
            if run.ticks % 500 == 0:
                self.say(f"{run.subject}: t = {t_s:.2f} s, feeling {felt:.1f} N")

    def _input(self, teleop: Teleop, t_s: float) -> None:
        """The operator's input now: events to the task (pause and resume also stop and free
        the station's own motion), the twist to the TELEOP module."""
        sample = self.source.poll(t_s)
        for name in sample.events:
            self.link.send_control({"op": "event", "name": name})
            if name in ("pause", "resume"):
                self._paused = name == "pause"
        if self._paused:
            teleop.set_input(np.array(ZERO), t_s)
        elif sample.axes is not None:
            teleop.set_input(np.asarray(sample.axes, dtype=float), t_s)

    def close(self) -> None:
        self.link.close()
        self._hello.undeclare()
        self.session.close()
        self.source.close()
