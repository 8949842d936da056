"""A cell served on its own: the simulated cell, and what must stay beside its drives (each
robot's ROBOT-KIN and ROBOT-JOINTS, the runways and clearance), for one task at a time over a
`smart.remote.link.Link`.  The task's heads reach each robot's ROBOT-KIN over a wave wire
(`smart.links.wire.WireEnd`, robot side); everything else the task needs crosses as control
messages: its requests (grasp, release, add an object, ...) and, after each step, the cell's
state (`smart.remote.state`).

Paced, the cell ticks on the wall clock (1 kHz for a 1 ms cell) whether or not the task keeps
up; in lockstep it waits for each of the task's ticks (tests, reproducible runs)."""

from __future__ import annotations

import gc
import queue
import time
import uuid
from collections.abc import Callable
from contextlib import suppress
from dataclasses import dataclass, field

import numpy as np

from smart.cells import BoxSpec, CellSpec
from smart.errors import SmartError
from smart.events import Event, EventKind
from smart.links import LinkSpec, WireConstants, WireEnd
from smart.links.shim import Impairment
from smart.links.wire import CONNECT_S, DEFAULT_BUDGET_S
from smart.links.zenoh_wire import TlsFiles
from smart.network import Network
from smart.port import Role
from smart.remote.errors import RemoteError
from smart.remote.lateness import Lateness
from smart.remote.link import HELLO, Link, send_once, task_keys
from smart.remote.state import cell_state, object_now
from smart.robot_side import RobotSide
from smart.workcell import open_cell


@dataclass(frozen=True)
class ServeOptions:
    """Where to listen and how: ``lockstep`` waits for each of the task's ticks; ``budget_s``
    is how long a silent task side may be before its robots come to rest; ``impairment`` makes
    the task's incoming waves worse on purpose (tests); ``tasks``: stop after serving this many
    (0: serve until stopped)."""

    endpoint: str = "tcp/127.0.0.1:7447"
    lockstep: bool = False
    budget_s: float = DEFAULT_BUDGET_S
    insecure: bool = False
    tls: TlsFiles | None = None
    impairment: Impairment = field(default_factory=Impairment)
    tasks: int = 0


def wire_name(robot: str) -> str:
    return f"{robot}_wire"


class Served:
    """One task's session with the cell: its link, the cell, its robots' side of the network."""

    def __init__(
        self, spec: CellSpec, link: Link, options: ServeOptions, task: str, say: Callable[[str], None]
    ) -> None:
        self.spec, self.link, self.options, self.task, self.say = spec, link, options, task, say
        self.silence = Silence()
        self.cell = open_cell(spec)
        self.side: RobotSide | None = None
        self.net = Network(dt_s=self.cell.dt_s)
        self.objects: list[str] = []  # the task's objects, whose internal forces it sees
        self.ends: list[WireEnd] = []
        self.done = False

    # -- requests -------------------------------------------------------------------------------
    def handle(self, msg: dict) -> None:
        """Answer one control message (``tick`` answers nothing: it lets the cell step)."""
        op = msg.get("op")
        if op == "bye":
            self.done = True
            return
        handler: Callable[[dict], object] | None = getattr(self, f"_op_{op}", None)
        if handler is None:
            self._reply(msg, error=f"the cell does not know the request '{op}'")
            return
        try:
            value = handler(msg)
            self._reply(msg, ok=value, forces=self._forces(), rev=self.cell.grasp_revision)
        except SmartError as err:
            self._reply(msg, error=str(err), kind=type(err).__name__)
            if msg.get("async") and "robot" in msg:  # nobody waits for the answer: an event says it
                self.cell.events.append(Event(EventKind.FAULT, msg["robot"], self.cell.t_s, str(err)))
        except (KeyError, TypeError, ValueError) as err:  # a request this cell cannot read
            self._reply(msg, error=f"the cell cannot read the request '{op}': {type(err).__name__}: {err}")

    def _reply(self, msg: dict, **body) -> None:
        self.link.send_control({"op": "reply", "id": msg.get("id"), **body})
        self.link.flush()

    def _op_add_object(self, msg: dict) -> list:
        spec = _box(msg["spec"])
        obj = self.cell.add_object(spec)
        if spec.mass_kg > 0:
            self.objects.append(spec.name)
        return object_now(obj)

    def _op_robot_side(self, msg: dict) -> dict:
        if self.side is not None:
            raise RemoteError("the task's robots are already set up")
        robots, clearance = tuple(msg["robots"]), msg["clearance"]
        self.side = side = RobotSide(self.cell, robots, clearance)
        ends, links = [], []
        for i, r in enumerate(robots):
            kin = side.pairs[r][0]
            wire = self.link.channel(i)
            name = wire_name(r)
            constants = WireConstants(
                tuple(kin.task.B), budget_s=self.options.budget_s, lockstep=self.options.lockstep
            )
            ends.append(
                WireEnd(
                    name,
                    Role.DOWN,
                    wire,
                    constants,
                    announce=False,
                    on_rewired=self._rewire(name),
                    send_after_step=True,
                )
            )
            links.append(LinkSpec(f"{name}.end", f"{kin.name}.task"))
        self.net.build([*ends, *side.modules()], [*links, *side.links()])
        self.ends = ends
        gc.collect()
        gc.freeze()  # what the task's session is made of is never scanned again: no long pause
        return {"B": {r: list(side.pairs[r][0].task.B) for r in robots}, "state": self.state()}

    def _rewire(self, name: str) -> Callable[[], None]:
        return lambda: self.net.rewired_below(name)

    def _op_grasp(self, msg: dict) -> list:
        g = self.cell.grasp(msg["robot"], msg["obj"], msg["grasp"])
        return [g.obj.name, g.grasp, g.wrench_on_object_W().tolist()]

    def _op_release(self, msg: dict) -> None:
        self.cell.release(msg["robot"], EventKind(msg["why"]), msg["reason"])

    def _op_yield(self, msg: dict) -> None:
        self._side().yield_rate(msg["robot"], float(msg["rate"]))

    def _op_exempt(self, msg: dict) -> None:
        self._side().set_exempt({frozenset(p) for p in msg["pairs"]})

    def _op_hold(self, msg: dict) -> None:
        for r in self.cell.robots.values():
            r.hold_here()

    def _side(self) -> RobotSide:
        if self.side is None:
            raise RemoteError("the task has not said which robots it uses")
        return self.side

    # -- ticks ------------------------------------------------------------------------------------
    def fixed_objects(self) -> dict[str, list[float]]:
        """Where the cell's fixed objects (obstacles) are: they never move."""
        return {name: object_now(o) for name, o in self.cell.objects.items() if o.spec.mass_kg == 0}

    def _forces(self) -> dict[str, float]:
        return {o: self.cell.internal_force_N(o) for o in self.objects}

    def state(self, events=()) -> dict:
        side = self.side
        forces = self._forces()
        out = cell_state(self.cell, side, list(events), forces)
        if side is not None:
            for r, row in out["robots"].items():
                row["held_off"] = side.held_off(r)
                js = side.pairs[r][1].measure({})["joint"]  # what a new head on it starts from
                row["qm"], row["fm"] = np.asarray(js.x).tolist(), np.asarray(js.f).tolist()
        return out

    def tick(self) -> None:
        """One tick: the robots' side of the network, the cell's step, the state sent."""
        events = self.net.step() if self.side is not None else []
        for end in self.ends:
            end.after_step()
        self.cell.step()
        events += self.cell.drain_events()
        state = self.state(events)
        self.link.send_control({"op": "state", **state})
        self.link.flush()  # this tick's waves and state, as one message
        self._watch_silence(events, state)

    def _watch_silence(self, events, state: dict) -> None:
        """Once the task side's waves stop: say so, and how the robots come to rest."""
        wires = {e.name for e in self.ends}
        if self.silence.since_s is None:
            fault = next((e for e in events if e.kind is EventKind.FAULT and e.source in wires), None)
            if fault is not None:
                self.silence.begin(self.cell.t_s, fault.value * self.cell.dt_s)
                self.say(
                    f"at {self.cell.t_s:.3f} s: {fault.message}: each robot brings its motion to rest "
                    "along its path and holds"
                )
            return
        speed = max((float(np.abs(r["qd"]).max()) for r in state["robots"].values()), default=0.0)
        self.silence.track(self.cell.t_s, speed, max(state["forces"].values(), default=0.0))

    def close(self) -> None:
        self.cell.close()


REANCHOR_TICKS = 10  # a paced cell this many ticks late takes up the clock from now, no burst
REST_RAD_PER_S = 1e-3  # a robot whose joints all move slower than this is at rest


@dataclass
class Silence:
    """From when the task side went silent: how long its robots took to come to rest (every
    joint slower than `REST_RAD_PER_S`), and the largest squeeze on a held part meanwhile."""

    since_s: float | None = None
    detected_s: float = 0.0  # how long the silence was when it was found
    rest_s: float | None = None
    peak_N: float = 0.0
    speed: float = 0.0

    def begin(self, t_s: float, detected_s: float) -> None:
        self.since_s, self.detected_s = t_s, detected_s

    def track(self, t_s: float, speed: float, force_N: float) -> None:
        self.peak_N = max(self.peak_N, force_N)
        self.speed = speed
        if speed < REST_RAD_PER_S:
            if self.rest_s is None:
                self.rest_s = t_s
        else:
            self.rest_s = None

    def summary(self) -> str | None:
        if self.since_s is None:
            return None
        rest = (
            f"at rest {self.rest_s - self.since_s:.3f} s after the fault"
            if self.rest_s is not None
            else f"not at rest (a joint at {self.speed:.4f} rad/s)"
        )
        return (
            f"the task went silent {self.detected_s:.3f} s before the fault at {self.since_s:.3f} s; "
            f"its robots {rest}; peak squeeze since {self.peak_N:.1f} N"
        )


def placement_row(p) -> list:
    """What must agree between the served cell's robot and the task's: model, base, start."""
    q0 = None if p.q0 is None else [float(x) for x in p.q0]
    return [
        p.model,
        [float(x) for x in p.X_W_B.translation],
        [float(x) for x in p.X_W_B.rotation.ravel()],
        q0,
    ]


def _box(row: dict) -> BoxSpec:
    import pinocchio as pin

    X = pin.SE3(np.array(row["R"]).reshape(3, 3), np.array(row["p"]))
    grasps = {k: pin.SE3(np.array(v["R"]).reshape(3, 3), np.array(v["p"])) for k, v in row["grasps"].items()}
    return BoxSpec(row["name"], tuple(row["size"]), row["mass"], X, grasps, tuple(row["rgba"]))


def box_row(spec: BoxSpec) -> dict:
    """A box as a request carries it."""

    def pose(X) -> dict:
        return {"p": X.translation.tolist(), "R": X.rotation.ravel().tolist()}

    return {"name": spec.name, "size": list(spec.size_m), "mass": spec.mass_kg, **pose(spec.X_W),
            "grasps": {k: pose(v) for k, v in spec.grasps.items()}, "rgba": list(spec.rgba)}  # fmt: skip


class CellServer:
    """Serves ``spec`` on ``options.endpoint``: one task at a time; ``say`` reports."""

    def __init__(self, spec: CellSpec, options: ServeOptions, say: Callable[[str], None] = print) -> None:
        from smart.kernels.warm import warm_up
        from smart.links.zenoh_wire import open_session

        warm_up()  # the compiled kernels loaded before the clock starts
        self.spec, self.options, self.say = spec, options, say
        self.session = open_session(options.endpoint, listen=True, insecure=options.insecure, tls=options.tls)
        self._hellos: queue.SimpleQueue[dict] = queue.SimpleQueue()
        self._hello_sub = self.session.declare_subscriber(HELLO, self._on_hello)
        self.lateness = Lateness()
        self.served = 0
        self._clients: set[str] = set()  # every task's link, once served (its hello may repeat)

    def _on_hello(self, sample) -> None:
        import json

        with suppress(ValueError):  # not a task's hello
            self._hellos.put(json.loads(sample.payload.to_bytes()))

    def serve(self, stop: Callable[[], bool] = lambda: False) -> None:
        """Serve tasks, one at a time, until ``stop()`` or ``options.tasks`` have been served."""
        mode = (
            "in lockstep with the task"
            if self.options.lockstep
            else f"paced to the wall clock, {1 / 1e-3:g} Hz"
        )
        self.say(f"serving cell {self.spec.name} on {self.options.endpoint}, {mode}; Ctrl-C stops")
        while not stop() and not (self.options.tasks and self.served >= self.options.tasks):
            try:
                hello = self._hellos.get(timeout=0.1)
            except queue.Empty:
                continue
            if str(hello.get("client")) not in self._clients:
                self._serve_one(hello, stop)

    def _serve_one(self, hello: dict, stop: Callable[[], bool]) -> None:
        client = str(hello.get("client", uuid.uuid4().hex))
        self._clients.add(client)
        to_cell, to_task = task_keys(client)
        link = Link(self.session, to_task, to_cell, self.options.impairment)
        try:
            if (why := self._refusal(hello)) is not None:
                link.send_control({"op": "refused", "why": why})
                link.flush()
                return
            spec = self.spec.with_robots(list(hello["robots"]))
            served = Served(spec, link, self.options, str(hello.get("task", "?")), self.say)
            self.say(f"serving task {served.task}")
            link.send_control({"op": "welcome", "dt": served.cell.dt_s, "lockstep": self.options.lockstep,
                               "budget": self.options.budget_s, "state": served.state(),
                               "fixed": served.fixed_objects()})  # fmt: skip
            link.flush()
            try:
                self._run(served, stop)
            finally:
                served.close()
                gc.unfreeze()
                self.served += 1
                if (rest := served.silence.summary()) is not None:
                    self.say(rest)
                self.say(f"task {served.task} ended at {served.cell.t_s:.3f} s; " + self.lateness.summary())
        finally:
            time.sleep(0.05)  # the last messages out before the publisher goes
            link.close()

    def _refusal(self, hello: dict) -> str | None:
        if hello.get("cell") != self.spec.name:
            return f"this is cell '{self.spec.name}', the task asks for cell '{hello.get('cell')}'"
        mine = {p.name: placement_row(p) for p in self.spec.robots}
        missing = [r for r in hello.get("robots", []) if r not in mine]
        if missing:
            return f"cell '{self.spec.name}' has no robot {', '.join(missing)} (it has {', '.join(mine)})"
        for name, row in hello.get("placements", {}).items():
            if row != mine[name]:
                return (
                    f"robot {name} of cell '{self.spec.name}' is not the task's: here {mine[name]}, "
                    f"in the task's cell {row} (model, base position, start joints)"
                )
        return None

    def _run(self, served: Served, stop: Callable[[], bool]) -> None:
        dt = served.cell.dt_s
        start = heard_at = time.perf_counter()
        anchor = served.cell.tick
        heard = served.link.received
        while not served.done and not stop():
            self._refuse_others(served)
            if self.options.lockstep:
                if not self._until_tick(served):
                    return
            else:
                due = start + (served.cell.tick - anchor) * dt
                late = time.perf_counter() - due
                if late < 0:
                    time.sleep(-late)
                    late = time.perf_counter() - due
                if served.side is not None:
                    self.lateness.add(late, dt)
                if late > REANCHOR_TICKS * dt or served.side is None:  # no burst to catch up
                    start, anchor = time.perf_counter(), served.cell.tick
                while (msg := served.link.receive_control(None)) is not None and not served.done:
                    served.handle(msg)
                if served.done:
                    return
                if served.link.received != heard:
                    heard, heard_at = served.link.received, time.perf_counter()
                elif time.perf_counter() - heard_at > CONNECT_S:
                    self.say(f"task {served.task} said nothing for {CONNECT_S:g} s: it is gone")
                    return
            served.tick()

    def _until_tick(self, served: Served) -> bool:
        """Lockstep: answer the task's requests until it says its tick begins."""
        quiet_since = time.monotonic()
        while True:
            msg = served.link.receive_control(0.1)
            if msg is None:
                self._refuse_others(served)
                if time.monotonic() - quiet_since > CONNECT_S:
                    self.say(f"task {served.task} said nothing for {CONNECT_S:g} s: it is gone")
                    return False
                continue
            quiet_since = time.monotonic()
            if msg.get("op") == "tick":
                return True
            served.handle(msg)
            if served.done:
                return False

    def _refuse_others(self, served: Served) -> None:
        while True:
            try:
                hello = self._hellos.get_nowait()
            except queue.Empty:
                return
            if str(hello.get("client")) in self._clients:
                continue  # the served task's hello, again
            _, to_task = task_keys(str(hello.get("client")))
            why = f"the cell is serving task '{served.task}': one task at a time"
            send_once(self.session, to_task, {"op": "refused", "why": why})

    def close(self) -> None:
        self._hello_sub.undeclare()
        self.session.close()


__all__ = ["CellServer", "ServeOptions", "box_row", "placement_row"]
