"""What a run puts in its Rerun recording: the cell, the task's states and events, the network,
and the signals a user needs to see why the run went as it did."""

from __future__ import annotations

from functools import partial

import numpy as np

from smart.modules import Path as PathModule
from smart.network import Network, held_energy
from smart.recording import Recorder
from smart.robot import JointIO
from smart.workcell import Cell, CellGrasp
from tasklang import program as prog
from tasks.controller import TaskController
from tasks.scope import SAFE_HOLD

PLAN_POINTS = 40  # samples of each planned path
WRENCH_NAMES = ("fx (N)", "fy (N)", "fz (N)", "mx (N·m)", "my (N·m)", "mz (N·m)")
TWIST_NAMES = ("vx (m/s)", "vy (m/s)", "vz (m/s)", "wx (rad/s)", "wy (rad/s)", "wz (rad/s)")
FINAL_RGBA = {"success": 0x4CAF50FF, "failure": 0xE53935FF}
STATE_RGBA = (0x5C8FD6FF, 0x8E7CC3FF, 0x4DB6ACFF, 0xF0A35EFF, 0x90A4AEFF, 0xD4A017FF)


class RunRecording:
    """Feeds a `Recorder` from the controller, the cell and the network, once a tick."""

    def __init__(self, rec: Recorder, ctl: TaskController, cell: Cell, net: Network) -> None:
        self.rec, self.ctl, self.cell, self.net = rec, ctl, cell, net
        self._visits = 0
        self._operated = True  # whether a head of the states under way is operated
        self._log = 0
        self._held: dict[str, tuple[str, str]] = {}  # robot → (object, grasp point)
        self._grasp_revision = -1  # the cell's, when `_held` was taken
        self._grasps: list[tuple[str, CellGrasp]] = []  # each grasp's wrench plot, and the grasp
        self._joints: list[tuple[str, JointIO]] = []  # each robot's joints plot, and its signals
        self._tapped: tuple[int, int] | None = None  # (grasps, bindings) the recorder's taps are for
        self._slow_tapped = -1  # the network's layout its diagnostics' taps are for
        self._plans: set[str] = set()
        self._energy_entity: dict[str, str] = {}  # link → its energy plot, stable across entries
        for name, r in cell.robots.items():
            rec.robot(name, r.model.urdf, r.X_W_B, r.model.joint_names)
            self._joints.append((rec.entity(name), r.io))
        for name, o in cell.objects.items():
            rec.box(name, o.spec.size_m, o.spec.rgba, o.pose_W(), o.spec.grasps, fixed=o.spec.mass_kg == 0)
        self._moving = [n for n, o in cell.objects.items() if o.spec.mass_kg > 0]
        self._moving_entities = [
            (n, rec.entity(n), cell.objects[n], f"forces/internal/{n}") for n in self._moving
        ]
        self._wrench_entity: dict[tuple[str, str], str] = {}  # (robot, object) → its grasp wrench plot
        self._tail_entities = {
            r: (f"errors/{r}", f"waves/{r}", f"joints/{r}/qd_cmd") for r in ctl.tails.pairs
        }
        self._named: set[str] = set()
        for robot in ctl.tails.pairs:
            rec.names(f"errors/{robot}", [f"{robot} position (mm)", f"{robot} rotation (deg)"])
        lanes = _lanes(ctl.program)
        for lane, states in lanes.items():
            rec.lane(lane, list(states), state_colors(states))
        self._lane_of: dict[str, str] = {}  # a region's state → its region (else the top lane)
        for lane, states in lanes.items():
            if lane != "state":
                for state in states:
                    self._lane_of.setdefault(state, lane)
        self.tick()

    def tick(self) -> None:
        t, tick = self.cell.t_s, self.cell.tick
        if len(self.ctl.visits) > self._visits:
            self._changed(t, tick)
        if self.cell.grasp_revision != self._grasp_revision:
            self._holders(t, tick)
        if (self.cell.grasp_revision, JointIO.bindings) != self._tapped:
            self._tap()
        if self.net.layout_revision != self._slow_tapped:
            self._tap_diagnostics()
        if self.rec.keeps(tick):
            if self.rec.animates(tick):
                self._poses()
            self._operator()
        if self.rec.keeps(tick, slow=True):
            self._diagnostics()
        self.rec.end_tick(t, tick)
        if len(self.ctl.log) > self._log:
            for line in self.ctl.log[self._log :]:
                self.rec.event(t, tick, line, warning="fault" in line or "slip" in line)
            self._log = len(self.ctl.log)

    def _holders(self, t: float, tick: int) -> None:
        """Who holds which grasp point, for each object whose holders changed; each grasp's
        wrench plot."""
        self._grasp_revision = self.cell.grasp_revision
        self._grasps = [(self._wrench_plot(r, g.obj.name), g) for r, g in self.cell.grasps.items()]
        held = {r: (g.obj.name, g.grasp) for r, g in self.cell.grasps.items()}
        if held != self._held:
            for obj in {o for o, _ in (*held.values(), *self._held.values())}:
                self.rec.holders(t, tick, obj, {g: r for r, (o, g) in held.items() if o == obj})
            self._held = held

    def _tap(self) -> None:
        """Joints, internal forces and grasp wrenches, read where they are kept at each tick
        (`Recorder.tap`), from the arrays of who holds what now."""
        cell = self.cell
        sources = [(entity, io.q) for entity, io in self._joints]
        sources += [(force, cell.internal_force_source(name)) for name, _, _, force in self._moving_entities]
        sources += [(entity, g.wrench_on_object_W()) for entity, g in self._grasps]
        self.rec.tap(sources)
        self._tapped = (cell.grasp_revision, JointIO.bindings)

    def _tap_diagnostics(self) -> None:
        """Reflected waves, commanded joint speeds and link energies, read where the network
        keeps them (`Recorder.tap`, every `SLOW_EVERY` ticks kept), from its layout now; and
        whether any head is operated."""
        taps = []
        for robot, (kin, joints) in self.ctl.tails.pairs.items():
            _, waves, qd_cmd = self._tail_entities[robot]
            taps += [(waves, kin.task.b, _norm), (qd_cmd, joints.qd_cmd)]
        self._energy_entity = self._link_entities()
        names, E, base, ends = self.net.link_energy_parts()
        for k, name in enumerate(names):  # E read once for all, each link's energy from it
            energy = partial(held_energy, base[k : k + 1], ends[k : k + 1])
            taps.append((self._energy_entity[name], E, energy))
        self.rec.tap(taps, slow=True)
        self._slow_tapped = self.net.layout_revision
        self._operated = any(scope.heads.teleops for scope in self.ctl.scopes)  # heads change with it

    def _poses(self) -> None:
        """The objects' poses, on the 3D cell's frames."""
        for _, pose, obj, _ in self._moving_entities:
            self.rec.signal(pose, obj.pose_row())

    def _wrench_plot(self, robot: str, obj: str) -> str:
        entity = self._wrench_entity.get((robot, obj))
        if entity is None:
            entity = self._wrench_entity[(robot, obj)] = f"forces/grasps/{obj}/{robot}"
            self.rec.names(entity, [f"{robot} {n}" for n in WRENCH_NAMES])
        return entity

    def _operator(self) -> None:
        """Each operated head's command and the wrench fed back to the operator."""
        if not self._operated:  # most runs
            return
        for subject, teleop in self.ctl.teleops():
            entity = f"operator/{subject}"
            if entity not in self._named:
                self.rec.names(f"{entity}/feedback", [f"{subject} {n}" for n in WRENCH_NAMES])
                self.rec.names(f"{entity}/command", [f"{subject} {n}" for n in TWIST_NAMES])
                self._named.add(entity)
            self.rec.signal(f"{entity}/feedback", teleop.feedback_W)
            self.rec.signal(f"{entity}/command", teleop.v_cmd)

    def _diagnostics(self) -> None:
        """Tool errors once each robot has a goal, runway clearances (at a slower rate: they
        are bulky; the waves and energies are tapped)."""
        rec, tails = self.rec, self.ctl.tails
        for robot, (errors, _, _) in self._tail_entities.items():
            tracking = tails.tracking(robot)
            if tracking is not None:
                rec.signal(errors, np.array(tracking))
        clearance = self.ctl.tails.clearance
        if clearance is not None:
            for pair, gap in clearance.gaps_m.items():
                rec.signal(f"clearance/{pair}", gap)

    def _changed(self, t: float, tick: int) -> None:
        """New states were entered: their lanes, the network as it is now, the planned paths."""
        dt = self.cell.dt_s
        for v in self.ctl.visits[self._visits :]:
            self.rec.state(v.entered_s, round(v.entered_s / dt), self._lane_of.get(v.state, "state"), v.state)
        self._visits = len(self.ctl.visits)
        nodes = [(m.name, f"{m.KIND} {m.name}") for m in self.net.modules.values()]
        edges = [(link.down.split(".")[0], link.up.split(".")[0]) for link in self.net.links]
        self.rec.graph(t, tick, nodes, edges)
        plans = self._plan_points()
        for key in self._plans - plans.keys():
            self.rec.plan(t, tick, key, None)
        for key, points in plans.items():
            self.rec.plan(t, tick, key, points)
        self._plans = set(plans)

    def _link_entities(self) -> dict[str, str]:
        """Each link's energy plot, named by the robots of its chain and the roles of its ends
        (``energy/puma_a/path.out-kbi.up``), so one plot follows a chain through every entry."""
        owner: dict[str, tuple[str, str]] = {}  # module → (robots, role)
        for r, (kin, joints) in self.ctl.tails.pairs.items():
            owner[kin.name], owner[joints.name] = (r, kin.name), (r, joints.name)
        for scope in self.ctl.scopes:
            for name, robots in scope.heads.robots_of.items():
                owner[name] = ("+".join(robots), name.rsplit("_", 1)[1])
        out = {}
        for link in self.net.links:
            (dm, dp), (um, up) = link.down.split("."), link.up.split(".")
            key, down_role = owner.get(dm, (dm, dm))
            up_role = owner.get(um, (um, um))[1]
            if um in self.ctl.tails.names and dm in self.ctl.tails.names:
                down_role, up_role = "kin", "joints"
            out[f"{link.down}->{link.up}"] = f"energy/{key}/{down_role}.{dp}-{up_role}.{up}"
        return out

    def _plan_points(self) -> dict[str, np.ndarray]:
        """Each moving head's path in the world: the tool of one robot, or a held object's centre."""
        out = {}
        for scope in self.ctl.scopes:
            for m in scope.heads.modules:
                if not isinstance(m, PathModule) or m.trajectory is None:
                    continue
                traj = m.trajectory
                taus = np.linspace(0.0, traj.duration_s, PLAN_POINTS)
                points = np.array([traj.sample(tau)[0].translation for tau in taus])
                if np.linalg.norm(points[-1] - points[0]) > 1e-3:
                    out["+".join(scope.heads.robots_of[m.name])] = points
        return out


def _norm(waves: np.ndarray) -> np.ndarray:
    """Each row's length (a port's reflected wave, each tick)."""
    return np.sqrt(np.einsum("ij,ij->i", waves, waves))


def _lanes(program: prog.Program) -> dict[str, dict[str, str]]:
    """Each lane's states and their kind (``success``, ``failure`` or ``""``)."""
    top = {n: s.final or "" for n, s in program.states.items()}
    top[SAFE_HOLD] = "failure"
    lanes = {"state": top}
    for s in program.states.values():
        for region in s.regions:
            lanes[region.name] = {n: rs.final or "" for n, rs in region.states.items()}
    return lanes


def state_colors(states: dict[str, str]) -> list[int]:
    """Final states in green (success) or red (failure); the others from a muted palette."""
    colors, k = [], 0
    for kind in states.values():
        if kind in FINAL_RGBA:
            colors.append(FINAL_RGBA[kind])
        else:
            colors.append(STATE_RGBA[k % len(STATE_RGBA)])
            k += 1
    return colors
