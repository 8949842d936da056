"""Run a checked program on the simulated cell: the loop, operator events, the summary."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

from smart.network import Network
from smart.sim.objects import BoxSpec
from smart.sim.world import Mode, World
from tasklang import program as prog
from tasks.controller import TaskController, Visit

SETTLE_S = 0.5  # after a final state is entered, keep running this long, then stop


@dataclass(frozen=True)
class RunOptions:
    gui: bool = False
    max_seconds: float = 600.0
    events: tuple[tuple[str, float], ...] = ()  # operator events (name, simulated time)


@dataclass
class RunSummary:
    task: str
    outcome: str  # success, failure, timeout
    final_state: str
    sim_s: float
    wall_s: float
    visits: list[Visit]
    peak_internal_N: dict[str, float]
    log: list[str] = field(default_factory=list)

    @property
    def real_time_factor(self) -> float:
        return self.sim_s / self.wall_s if self.wall_s > 0 else 0.0

    def as_dict(self) -> dict:
        return {
            "task": self.task,
            "outcome": self.outcome,
            "final_state": self.final_state,
            "sim_s": round(self.sim_s, 6),
            "states": [
                {"state": v.state, "entered_s": round(v.entered_s, 6), "left_s": v.left_s, "reason": v.reason}
                for v in self.visits
            ],
            "peak_internal_N": {k: round(v, 3) for k, v in self.peak_internal_N.items()},
            "log": self.log,
        }


def build_world(program: prog.Program, gui: bool = False) -> World:
    world = World(program.cell, mode=Mode.GUI if gui else Mode.DIRECT)
    for o in program.objects.values():
        world.add_object(BoxSpec(o.name, o.size_m, o.mass_kg, o.X_W, dict(o.grips)))
    return world


def run(
    program: prog.Program,
    options: RunOptions = RunOptions(),
    progress: Callable[[str, float, float], None] | None = None,
) -> RunSummary:
    """Run until a final state has held for `SETTLE_S`, or ``max_seconds`` of simulated time."""
    world = build_world(program, options.gui)
    try:
        net = Network(dt_s=world.dt_s)
        ctl = TaskController(program, world, net)
        pending = sorted(options.events, key=lambda e: e[1])
        peaks = dict.fromkeys(program.objects, 0.0)
        start = time.perf_counter()
        end_at: float | None = None
        max_ticks = round(options.max_seconds / world.dt_s)
        for tick in range(max_ticks):
            while pending and pending[0][1] <= world.t_s:
                ctl.inject(pending.pop(0)[0])
            events = net.step()
            world.step()
            ctl.observe(events + world.drain_events())
            ctl.step()
            for obj in peaks:
                peaks[obj] = max(peaks[obj], world.internal_force_N(obj))
            if ctl.finished and end_at is None:
                end_at = world.t_s + SETTLE_S
            if end_at is not None and world.t_s >= end_at:
                break
            if progress is not None and tick % 100 == 0:
                progress(ctl.state, world.t_s, time.perf_counter() - start)
        wall = time.perf_counter() - start
        ctl.close_visit()
        outcome = ctl.outcome if ctl.finished else "timeout"
        return RunSummary(program.name, outcome, ctl.state, world.t_s, wall, ctl.visits, peaks, ctl.log)
    finally:
        world.close()


def format_summary(s: RunSummary) -> str:
    lines = [f"{'state':18s} {'entered':>9s} {'left':>9s}  left because"]
    for v in s.visits:
        left = f"{v.left_s:9.3f}" if v.left_s is not None else " " * 9
        lines.append(f"{v.state:18s} {v.entered_s:9.3f} {left}  {v.reason}")
    for obj, peak in s.peak_internal_N.items():
        lines.append(f"peak internal force on {obj}: {peak:.1f} N")
    lines.append(
        f"simulated {s.sim_s:.2f} s in {s.wall_s:.1f} s (real-time factor {s.real_time_factor:.2f}); "
        f"result: {s.outcome} (final state {s.final_state})"
    )
    return "\n".join(lines)
