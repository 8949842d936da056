"""The task side of a served cell: `RemoteCell`, a `smart.workcell.Cell` whose robots, objects
and grasps mirror the served cell's state each tick, whose requests (grasp, release, add an
object) are answered by the cell, and whose robots' tails are stand-ins (`RemoteTails`): each
robot's ROBOT-KIN is, on this side, the task end of a wave wire to the real one."""

from __future__ import annotations

import json
import time
import uuid
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from smart.cells import BoxSpec, CellSpec
from smart.chains import Arm
from smart.errors import GraspError, SimError, UnknownNameError
from smart.events import Event, EventKind
from smart.geometry.kinematics import RobotModel
from smart.links import LinkSpec, WireConstants, WireEnd
from smart.links.shim import Impairment
from smart.links.wire import CONNECT_S
from smart.links.zenoh_wire import TlsFiles
from smart.module import Module
from smart.modules.robot_kin import task_state
from smart.port import PortState, Role
from smart.remote.errors import RemoteError
from smart.remote.link import HELLO, Link, task_keys
from smart.remote.server import REANCHOR_TICKS, box_row, placement_row
from smart.remote.state import read_event, read_object_row
from smart.robot import JointCommand, JointIO, JointState
from smart.robot_side import ALONE_YIELD_PER_S, TailsBase, gap_mm_deg

ERRORS = {"GraspError": GraspError, "SimError": SimError}


class RemoteRobot:
    """A robot of the served cell, as its last state said."""

    def __init__(self, cell: RemoteCell, name: str, model: RobotModel, X_W_B: pin.SE3) -> None:
        self._cell = cell
        self.name, self.model, self.X_W_B = name, model, X_W_B
        self.io = JointIO(np.zeros(model.dof))
        self.braked = ""
        self.measuring = True
        self.tracking: list[float] | None = None
        self.held_off = False
        self.qm = np.zeros(model.dof)  # ROBOT-JOINTS' joint port, as it measures it (`RemoteCell.measure`)
        self.fm = np.zeros(model.dof)

    def measure(self) -> JointState:
        return JointState(self.io.q, self.io.qd)

    def command(self, cmd: JointCommand) -> None:
        raise RemoteError(f"{self.name} is commanded in the served cell, by its own ROBOT-JOINTS")

    def hold_here(self) -> None:
        self._cell.ask("hold", robot=self.name)  # a cell that is gone holds its robots itself

    def update(self, row: dict) -> None:
        self.io.q[:] = row["q"]
        self.io.qd[:] = row["qd"]
        self.braked, self.measuring = row["braked"], row["measuring"]
        self.tracking, self.held_off = row["track"], row.get("held_off", False)
        if "qm" in row:
            self.qm[:], self.fm[:] = row["qm"], row["fm"]


class RemoteObject:
    """A box of the served cell, where its last state put it."""

    def __init__(self, spec: BoxSpec, row: list[float]) -> None:
        self.name, self.spec = spec.name, spec
        self.update(row)

    def update(self, row: list[float]) -> None:
        self._c, self._R, self._v, self._w = read_object_row(row)

    def pose_W(self) -> pin.SE3:
        return pin.SE3(self._R, self._c)

    def point_velocity_W(self, p_W: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return self._v + np.cross(self._w, p_W - self._c), self._w.copy()


class RemoteGrasp:
    """A robot's hold on an object in the served cell; its wrench updated each tick, in place."""

    def __init__(self, robot: RemoteRobot, obj: RemoteObject, grasp: str, wrench: list[float]) -> None:
        self.robot, self.obj, self.grasp = robot, obj, grasp
        self._wrench = np.array(wrench, dtype=float)

    def wrench_on_object_W(self) -> np.ndarray:
        return self._wrench


@dataclass
class _JointsConstants:
    admittance_rate_per_s: float = ALONE_YIELD_PER_S


class _JointsStandIn:
    """Where the robot's ROBOT-JOINTS is named, on the task side: its yield rate."""

    def __init__(self, name: str) -> None:
        self.name = name
        self.constants = _JointsConstants()


class RemoteCell:
    """A served cell (`smart.remote.server`) at ``endpoint``, for task ``task``: ``impairment``
    makes the cell's incoming waves worse on purpose (tests); ``insecure``/``tls`` as
    `smart.links.zenoh_wire.open_session` takes them."""

    def __init__(
        self,
        spec: CellSpec,
        endpoint: str,
        *,
        task: str = "",
        impairment: Impairment | None = None,
        insecure: bool = False,
        tls: TlsFiles | None = None,
    ) -> None:
        from smart.links.zenoh_wire import open_session

        self.spec = spec
        self.endpoint = endpoint
        self.impairment = impairment or Impairment()
        self.events: list[Event] = []
        self.objects: dict[str, RemoteObject] = {}
        self.grasps: dict[str, RemoteGrasp] = {}
        self.grasp_revision = 0
        self.robots = {p.name: RemoteRobot(self, p.name, _model(p), p.X_W_B) for p in spec.robots}
        self._t, self._tick = 0.0, -1  # the newest state's time and tick
        self._forces: dict[str, float] = {}
        self._sources: dict[str, np.ndarray] = {}
        self._pending: list[dict] = []  # states that came while a reply was awaited
        self._next_id = 0
        self._go_for = -1
        self.lost = False
        self.session = open_session(endpoint, listen=False, insecure=insecure, tls=tls)
        client = uuid.uuid4().hex
        to_cell, to_task = task_keys(client)
        self.link = Link(self.session, to_cell, to_task, self.impairment)
        try:
            welcome = self._hello(client, task)
        except BaseException:
            self.link.close()
            self.session.close()
            raise
        self.dt_s = float(welcome["dt"])
        self.lockstep = bool(welcome["lockstep"])
        self.budget_s = float(welcome["budget"])
        self._apply(welcome["state"])
        for box in spec.obstacles:
            self.objects[box.name] = RemoteObject(box, welcome["fixed"][box.name])
        self._heard = self._due = time.perf_counter()
        self._paced_ticks = 0

    def _hello(self, client: str, task: str) -> dict:
        hello = json.dumps({"client": client, "task": task, "cell": self.spec.name,
                            "robots": [p.name for p in self.spec.robots],
                            "placements": {p.name: placement_row(p) for p in self.spec.robots}})  # fmt: skip
        pub = self.session.declare_publisher(HELLO)
        try:
            end = time.monotonic() + CONNECT_S
            while time.monotonic() < end:
                pub.put(hello)
                msg = self.link.receive_control(0.2)
                if msg is None:
                    continue
                if msg.get("op") == "refused":
                    raise RemoteError(f"the cell at {self.endpoint} refused the task: {msg['why']}")
                if msg.get("op") == "welcome":
                    return msg
        finally:
            pub.undeclare()
        raise RemoteError(
            f"no cell answered at {self.endpoint} within {CONNECT_S:g} s (is `smart serve` running?)"
        )

    # -- the mirror -------------------------------------------------------------------------------
    @property
    def t_s(self) -> float:
        return self._t

    @property
    def tick(self) -> int:
        return self._tick

    def _apply(self, state: dict) -> None:
        if int(state["tick"]) < self._tick:  # overtaken on the way (jitter): its events only
            self.events.extend(read_event(e) for e in state["events"])
            return
        self._t, self._tick = float(state["t"]), int(state["tick"])
        for name, row in state["robots"].items():
            self.robots[name].update(row)
        for name, row in state["objects"].items():
            if name in self.objects:
                self.objects[name].update(row)
        for r, (_obj, _grasp, wrench) in state["grasps"].items():
            if r in self.grasps:
                self.grasps[r]._wrench[:] = wrench
        self._set_forces(state["forces"])
        self.grasp_revision = int(state["rev"])
        self.events.extend(read_event(e) for e in state["events"])
        for e in state["events"]:
            if e[0] in (EventKind.RELEASED.value, EventKind.SLIP.value):
                self.grasps.pop(e[1], None)

    def _set_forces(self, forces: dict) -> None:
        self._forces = {k: float(v) for k, v in forces.items()}
        for obj, a in self._sources.items():
            a[0] = self._forces.get(obj, 0.0)

    # -- requests ---------------------------------------------------------------------------------
    def ask(self, op: str, **args) -> None:
        """A request whose answer changes nothing here but the internal forces: waited for in
        lockstep (the forces of the same moment as a local run's), told when paced (the next
        state brings them).  Nothing once the cell is gone."""
        if self.lost:
            return
        if self.lockstep:
            self.request(op, **args)
        else:
            self.tell(op, **args)

    def tell(self, op: str, **args) -> None:
        """A request no one waits for (its failure, if any, comes back as an event)."""
        self.link.send_control({"op": op, "async": True, **args})
        self.link.flush()

    def request(self, op: str, **args):
        """Ask the cell, and wait for its answer (the states that come meanwhile are kept): as
        long as the link's budget (in lockstep, as long as the cell may take to start).  A cell
        that does not answer in time is gone (a FAULT event)."""
        if self.lost:
            raise RemoteError(f"the served cell at {self.endpoint} is gone: cannot ask it to {op}")
        self._next_id += 1
        rid = self._next_id
        self.link.send_control({"op": op, "id": rid, **args})
        end = time.monotonic() + CONNECT_S
        heard = time.monotonic()
        paced = not self.lockstep and self._tick > 0  # the cell sends a state every tick
        while (left := end - time.monotonic()) > 0:
            msg = self.link.receive_control(min(left, self.budget_s))
            if msg is None:
                if paced and time.monotonic() - heard > self.budget_s:
                    ms = 1e3 * (time.monotonic() - heard)
                    self._lose(f"no state from the served cell for {ms:.0f} ms (asked to {op})", ms)
                    raise RemoteError(f"the cell at {self.endpoint} went silent while asked to {op}")
                continue
            if msg.get("op") == "state":
                heard = time.monotonic()
                self._pending.append(msg)
            elif msg.get("op") == "reply" and msg.get("id") == rid:
                if "error" in msg:
                    raise ERRORS.get(msg.get("kind", ""), RemoteError)(msg["error"])
                self._set_forces(msg["forces"])
                self.grasp_revision = int(msg["rev"])
                return msg["ok"]
        self._lose(f"the served cell did not answer '{op}' within {CONNECT_S:g} s", 1e3 * CONNECT_S)
        raise RemoteError(f"the cell at {self.endpoint} did not answer '{op}' within {CONNECT_S:g} s")

    def _lose(self, why: str, ms: float) -> None:
        """The cell is gone: a FAULT event says so, once."""
        if not self.lost:
            self.lost = True
            self.link.gone = True  # nothing more to wait for
            self.events.append(Event(EventKind.FAULT, "cell", self._t, why, ms))

    def robot(self, name: str) -> RemoteRobot:
        if name not in self.robots:
            raise UnknownNameError("robot", name, self.robots)
        return self.robots[name]

    def object(self, name: str) -> RemoteObject:
        if name not in self.objects:
            raise UnknownNameError("object", name, self.objects)
        return self.objects[name]

    def add_object(self, spec: BoxSpec) -> RemoteObject:
        row = self.request("add_object", spec=box_row(spec))
        obj = self.objects[spec.name] = RemoteObject(spec, row)
        return obj

    def grasp(self, robot: str, obj: str, grasp: str) -> RemoteGrasp:
        """Paced, the grasp is asked for and taken as made: if the cell cannot make it, a FAULT
        event from it says so a round trip later (a local cell raises `GraspError` at once)."""
        if self.lockstep:
            _, _, wrench = self.request("grasp", robot=robot, obj=obj, grasp=grasp)
        else:
            self.tell("grasp", robot=robot, obj=obj, grasp=grasp)
            wrench = [0.0] * 6
        g = self.grasps[robot] = RemoteGrasp(self.robot(robot), self.object(obj), grasp, wrench)
        return g

    def release(self, robot: str, why: EventKind = EventKind.RELEASED, reason: str = "") -> None:
        if robot in self.grasps:
            self.ask("release", robot=robot, why=why.value, reason=reason)
            self.grasps.pop(robot, None)

    def internal_force_N(self, obj: str) -> float:
        return self._forces.get(obj, 0.0)

    def internal_force_source(self, obj: str) -> np.ndarray:
        a = self._sources.setdefault(obj, np.zeros(1))
        a[0] = self._forces.get(obj, 0.0)
        return a

    def key_events(self) -> dict[int, int]:
        return {}

    def robot_side(self, robots: tuple[str, ...], clearance_m: float | None) -> RemoteTails:
        reply = self.request("robot_side", robots=list(robots), clearance=clearance_m)
        self._apply(reply["state"])
        return RemoteTails(self, robots, reply["B"])

    def measure(self, robot: str) -> PortState:
        """ROBOT-KIN's task port as the network would measure it, from the joint port ROBOT-JOINTS
        measured at the cell's last state (`smart.modules.robot_kin.task_state`): no question
        to the cell, so a state switch costs no round trip."""
        r = self.robot(robot)
        js = PortState(r.qm.copy(), np.array(r.io.qd, dtype=float), r.fm.copy())
        return task_state(r.model, js.seen_from_partner())

    # -- ticks ------------------------------------------------------------------------------------
    def begin_tick(self, _message=None) -> None:
        """In lockstep, tell the cell that this tick begins (once a tick)."""
        if self.lockstep and self._go_for != self._tick:
            self._go_for = self._tick
            self.link.send_control({"op": "tick"})

    def step(self) -> None:
        """The cell's state after this tick: in lockstep, the one it sends for this tick; paced,
        the newest by the time this tick is due (a silence longer than the budget is a fault)."""
        if self.lost:  # the robots' side holds them; this side's clock goes on to its run's end
            self._t += self.dt_s
            self._tick += 1
            self._pace()
            return
        self.begin_tick()
        if self.lockstep:
            self._await_state(self._tick + 1, CONNECT_S)
            return
        self._pace()
        for st in self._drain_states():
            self._apply(st)
            self._heard = time.perf_counter()
        if (silent_s := time.perf_counter() - self._heard) > self.budget_s:
            self._lose(f"no state from the served cell for {1e3 * silent_s:.0f} ms", 1e3 * silent_s)

    def _pace(self) -> None:
        """Wait for this tick's time on the wall clock (taken up afresh after a stall)."""
        now = time.perf_counter()
        if self._paced_ticks == 0 or now - self._due > REANCHOR_TICKS * self.dt_s:
            self._due = now  # the clock taken up from now: no burst to catch up
        self._paced_ticks += 1
        self._due += self.dt_s
        if (ahead := self._due - time.perf_counter()) > 0:
            time.sleep(ahead)

    def _drain_states(self) -> list[dict]:
        states, self._pending = self._pending, []
        while (msg := self.link.receive_control(None)) is not None:
            if msg.get("op") == "state":
                states.append(msg)
        return states

    def _await_state(self, tick: int, timeout_s: float) -> None:
        for st in self._drain_states():
            self._apply(st)
        end = time.monotonic() + timeout_s
        while self._tick < tick:
            msg = self.link.receive_control(max(0.0, end - time.monotonic()))
            if msg is None:
                self._lose(f"no state from the served cell for {1e3 * timeout_s:.0f} ms", 1e3 * timeout_s)
                return
            if msg.get("op") == "state":
                self._apply(msg)

    def drain_events(self) -> list[Event]:
        out, self.events = self.events, []
        return out

    def close(self) -> None:
        try:
            self.link.send_control({"op": "bye"})
            self.link.flush()
            time.sleep(0.02)
            self.link.close()
        finally:
            self.session.close()


def _model(placement) -> RobotModel:
    robot = placement.robot
    return RobotModel(robot.urdf, robot.tool_frame, placement.name, robot.ik_damping)


class RemoteTails(TailsBase):
    """The task side's tails: for each robot, the task end of the wire to its ROBOT-KIN (named
    as that module, port ``task``, so that a state's heads link to it as to the real one) and
    where its ROBOT-JOINTS is named.  Tool poses, tracking and the clearance's hold come from
    the cell's state; a change of yield rate or of the clearance's exemptions is a request."""

    def __init__(self, cell: RemoteCell, robots: tuple[str, ...], B: dict[str, list[float]]) -> None:
        self.cell = cell
        self.arms = {r: Arm(cell.robot(r), cell.robot(r).X_W_B) for r in robots}
        self.pairs: dict[str, tuple[WireEnd, _JointsStandIn]] = {}
        for i, r in enumerate(robots):
            wire = cell.link.channel(i, before_send=cell.begin_tick)
            constants = WireConstants(tuple(B[r]), budget_s=cell.budget_s, lockstep=cell.lockstep)
            end = WireEnd(f"{r}_kin", Role.UP, wire, constants, port="task", far_state=self._far(r))
            self.pairs[r] = (end, _JointsStandIn(f"{r}_joints"))
        self.names = {m.name for pair in self.pairs.values() for m in pair}
        self.unable: set[str] = set()
        self.delayed = not cell.lockstep  # paced, every wire has a delay; in lockstep, none
        self._exempt: set[frozenset[str]] = set()

    def _far(self, robot: str):
        return lambda: self.cell.measure(robot)

    def modules(self) -> list[Module]:
        return [end for end, _ in self.pairs.values()]

    def links(self) -> list[LinkSpec]:
        return []

    def tracking(self, robot: str) -> tuple[float, float] | None:
        return gap_mm_deg(self.cell.robot(robot).tracking)

    def yield_rate(self, robot: str, rate: float) -> None:
        joints = self.pairs[robot][1]
        if joints.constants.admittance_rate_per_s != rate:
            self.cell.ask("yield", robot=robot, rate=rate)
            joints.constants.admittance_rate_per_s = rate

    def set_exempt(self, pairs: set[frozenset[str]]) -> None:
        if pairs != self._exempt:
            self.cell.ask("exempt", pairs=[sorted(p) for p in pairs])
            self._exempt = set(pairs)

    def held_off(self, robot: str) -> bool:
        return self.cell.robot(robot).held_off
