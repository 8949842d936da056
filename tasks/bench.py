"""`smart bench`: one table of the figures a user can quote, each a median with its spread.

Per-tick figures are medians over the ticks timed, their spread p10–p90; whole runs
are medians over ``repeats`` runs, their spread min–max.  All are measured in one
invocation, side by side, on this machine.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

import tasklang
from smart.network import Network
from smart.tools.bench import lift_samples_ns, tick_samples_us
from tasklang.bench import time_parse
from tasks.controller import TaskController
from tasks.runner import RunOptions, build_cell, run

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
IDLE_TASK = """use cell sandia
initial state wait { puma_a hold  puma_b hold  after 1000 s -> done }
final state done { all hold }
"""


@dataclass(frozen=True)
class Figure:
    """One line of the table."""

    name: str
    unit: str
    median: float
    low: float
    high: float
    note: str = ""


def _per_tick(name: str, samples_us: np.ndarray, note: str = "") -> Figure:
    return Figure(
        name,
        "µs",
        float(np.median(samples_us)),
        float(np.percentile(samples_us, 10)),
        float(np.percentile(samples_us, 90)),
        note,
    )


def _over_runs(name: str, unit: str, values: list[float], note: str = "") -> Figure:
    return Figure(name, unit, statistics.median(values), min(values), max(values), note)


def network_ticks(ticks: int) -> list[Figure]:
    out = []
    for n in (1, 2, 3):
        label, samples = tick_samples_us(n, ticks)
        goal = "; goal ≤ 20 µs" if n == 3 else ""
        out.append(_per_tick(f"network tick, {label}", samples, f"ideal robots{goal}"))
    return out


def controller_step(ticks: int) -> Figure:
    """`TaskController.observe` + `step` when nothing fires: what the task layer adds to a tick."""
    program = tasklang.check(tasklang.parse(IDLE_TASK, "idle.task"))
    cell = build_cell(program)
    try:
        ctl = TaskController(program, cell, Network(dt_s=cell.dt_s))
        samples = np.empty(ticks)
        clock = time.perf_counter_ns
        for i in range(ticks):
            t0 = clock()
            ctl.observe([])
            ctl.step()
            samples[i] = clock() - t0
    finally:
        cell.close()
    return _per_tick("controller step, nothing fires", samples / 1e3)


def lift_ticks(seconds: float) -> list[Figure]:
    """The triple lift's carry in the cell: physics step, the framework's whole tick, and the same
    motion in a plain hand-written pybullet + Pinocchio loop."""
    bare, phys, whole, plain, off_mm, io = lift_samples_ns(seconds)
    ratio = float(np.median(whole) / np.median(plain))
    physics_x, full_x = (float(np.median(x / bare)) for x in (phys, whole))
    return [
        _per_tick("bare physics step, same scene", bare / 1e3, "pybullet's stepSimulation alone"),
        _per_tick("physics step (servos, grasps, pybullet)", phys / 1e3, f"triple lift; {io}"),
        Figure("physics step / bare physics", "×", physics_x, physics_x, physics_x, "goal ≤ 1.25"),
        _per_tick("network + physics, one tick", whole / 1e3, "triple lift carry"),
        Figure("full tick / bare physics", "×", full_x, full_x, full_x, "goal ≤ 1.5"),
        _per_tick("plain pybullet + Pinocchio loop, one tick", plain / 1e3, f"same carry ({off_mm:.1f} mm)"),
        Figure("framework / plain loop", "×", ratio, ratio, ratio, "goal ≤ 1.0"),
    ]


def task_runs(task: str, repeats: int, max_seconds: float, recorded: bool, tmp: Path) -> list[Figure]:
    """Whole runs of an example through `smart run`: wall time per simulated tick and real-time factor."""
    program = tasklang.load(EXAMPLES / task)
    per_tick, rtf = [], []
    for k in range(repeats):
        rrd = str(tmp / f"bench{k}.rrd") if recorded else None
        s = run(program, RunOptions(rerun=rrd, max_seconds=max_seconds))
        per_tick.append(s.wall_s / (s.sim_s / 1e-3) * 1e6)
        rtf.append(s.real_time_factor)
    how = "recorded" if recorded else "not recorded"
    name = task.removesuffix(".task").replace("_", " ")
    goal = "; goal ≥ 3×" if task in ("triple_lift.task", "paper_demo.task") else ""
    return [
        _over_runs(f"full tick, {name}, {how}", "µs", per_tick, f"{repeats} runs"),
        _over_runs(f"real-time factor, {name}, {how}", "×", rtf, f"{repeats} runs{goal}"),
    ]


STALL = "stall:puma_a.j2@4s+3s=0.1"  # beam_carry's lift: then its fault state, held by group torques


def stall_ticks() -> list[Figure]:
    """beam_carry's ticks while a stalled drive's holders are driven together
    (`smart.sim.group_torques`, every tick of its fault state) against its ticks in the lift
    before the stall: what a served cell beside the drives pays through a fault."""
    from smart.faults import parse_fault

    stamps: list[tuple[float, int]] = []

    def probe(tick: int, ctl: TaskController) -> None:
        stamps.append((ctl.cell.t_s, time.perf_counter_ns()))

    run(tasklang.load(EXAMPLES / "beam_carry.task"), RunOptions(faults=(parse_fault(STALL),), probe=probe))
    t_s = np.array([t for t, _ in stamps])
    dt_us = np.diff([ns for _, ns in stamps]) / 1e3
    before = dt_us[(t_s[1:] > 3.5) & (t_s[1:] < 3.99)]
    held = dt_us[t_s[1:] > 4.05]
    ratio = float(np.median(held) / np.median(before))
    return [
        _per_tick("full tick, beam carry, lift", before, "before the stall"),
        _per_tick("full tick, beam carry, held through a stall", held, f"group torques every tick ({STALL})"),
        Figure("  / the lift's tick", "×", ratio, ratio, ratio, "a served cell has 1 ms a tick"),
    ]


def served_cell(task: str, tmp: Path, lockstep: bool) -> tuple[dict, float]:
    """``task`` run against a cell served by `smart serve` in a process of its own on loopback:
    the served cell's tick lateness (`smart.remote.Lateness` figures) and the run's real-time
    factor."""
    import json
    import socket
    import subprocess
    import sys

    from smart.remote import Remote

    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        endpoint = f"tcp/127.0.0.1:{sock.getsockname()[1]}"
    figures = tmp / "lateness.json"
    program = tasklang.load(EXAMPLES / task)
    cmd = [
        sys.executable,
        "-m",
        "tasks.cli",
        "serve",
        program.cell.name,
        "--listen",
        endpoint,
        "--tasks",
        "1",
    ]
    cmd += ["--figures", str(figures)] + (["--lockstep"] if lockstep else [])
    server = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    try:
        assert server.stdout is not None
        server.stdout.readline()  # it listens
        s = run(program, RunOptions(remote=Remote(endpoint)))
        server.wait(timeout=60)
    finally:
        if server.poll() is None:
            server.kill()
            server.wait(timeout=10)
    return json.loads(figures.read_text()), s.real_time_factor


def link_costs(ticks: int, robots: int = 3) -> list[Figure]:
    """One tick's waves of ``robots`` robots, each way over Zenoh on loopback between two
    sessions (`smart.remote.Link`, as a served cell and its task use it): the round trip, and
    the CPU time (every thread of this process: Zenoh's too) per link per tick on one side."""
    import socket

    from smart.links.zenoh_wire import open_session
    from smart.remote.link import Link

    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        endpoint = f"tcp/127.0.0.1:{sock.getsockname()[1]}"
    listener = open_session(endpoint, listen=True)
    caller = open_session(endpoint, listen=False)
    try:
        here = Link(caller, "bench/link/out", "bench/link/back")
        there = Link(listener, "bench/link/back", "bench/link/out")
        wave = np.zeros(3 + 6 + 22)  # a sample: kind, stamp, flags, the wave, a task reference
        time.sleep(0.5)  # the sessions meet
        rtt_us, cpu_ns = np.empty(ticks), np.empty(ticks)
        for i in range(ticks):
            t0, c0 = time.perf_counter_ns(), time.process_time_ns()
            for r in range(robots):
                here.send_wave(r, wave)
            here.flush()
            for r in range(robots):
                while there.receive_wave(r, 1.0) is None:
                    pass
                there.send_wave(r, wave)
            there.flush()
            for r in range(robots):
                while here.receive_wave(r, 1.0) is None:
                    pass
            rtt_us[i] = (time.perf_counter_ns() - t0) / 1e3
            cpu_ns[i] = time.process_time_ns() - c0
    finally:
        for session in (caller, listener):
            session.close()
    per_link = cpu_ns / 2 / robots / 1e3  # both sides ran here: one side's share, per link
    return [
        _per_tick(
            f"round trip, a tick's waves ({robots} robots, Zenoh)",
            rtt_us,
            f"loopback; p99 {np.percentile(rtt_us, 99):.0f} µs; {ticks} ticks",
        ),
        _per_tick("  CPU per link per tick, one side", per_link, "every thread of the process"),
    ]


def remote_runs(task: str, tmp: Path) -> list[Figure]:
    """A task against a served cell: paced (the cell's tick lateness, with the task's process
    beside it), and in lockstep (the real-time factor, against the local run's)."""
    name = task.removesuffix(".task").replace("_", " ")
    late, _ = served_cell(task, tmp, lockstep=False)
    _, rtf_lockstep = served_cell(task, tmp, lockstep=True)
    local = run(tasklang.load(EXAMPLES / task), RunOptions()).real_time_factor
    note = (
        f"p99 {late['p99_ms']:.3f}, p99.9 {late['p999_ms']:.3f} ms; {late['missed']} of {late['ticks']} "
        "ticks missed; goal p99 ≤ 1 ms, none missed"
    )
    return [
        Figure(
            f"served cell's tick lateness, {name} beside it",
            "ms",
            late["median_ms"],
            late["median_ms"],
            late["p99_ms"],
            note,
        ),
        Figure(
            f"real-time factor, {name}, remote in lockstep",
            "×",
            rtf_lockstep,
            rtf_lockstep,
            rtf_lockstep,
            f"local: {local:.2f}×",
        ),
    ]


def parse_check(states: int, repeats: int) -> list[Figure]:
    out = []
    for busy in (False, True):
        r = time_parse(states, busy, repeats=repeats)
        name = f"parse + check, {states} states ({r.kind})"
        out.append(Figure(name, "ms", r.median_ms, r.min_ms, r.max_ms, f"{repeats} runs; goal ≤ 500 ms"))
        out.append(
            Figure(
                "  / Lark's own parse of the same file",
                "×",
                r.over_lark,
                r.over_lark,
                r.over_lark,
                f"Lark alone: {r.lark_ms:.0f} ms (the machine's speed cancels out)",
            )
        )
    return out


def editor(runs: int) -> list[Figure]:
    """What a user waits for while writing a task: the check command, and the language
    server's diagnostics after a change (both on the paper's demonstration)."""
    from tasklang.lsp.bench import check_command_ms, diagnostics_latency_ms, python_start_ms

    demo = EXAMPLES / "paper_demo.task"
    checks, starts = [], []
    for _ in range(runs):  # in turn, so that the machine's drift touches both alike
        checks += check_command_ms(demo, 1)
        starts += python_start_ms(1)
    ratio = statistics.median(checks) / statistics.median(starts)
    return [
        _over_runs("smart check, paper demo (whole command)", "ms", checks, f"{runs} runs; goal ≤ 500 ms"),
        Figure(
            "  / Python's start-up (python -c pass)",
            "×",
            ratio,
            ratio,
            ratio,
            f"Python alone: {statistics.median(starts):.0f} ms",
        ),
        _over_runs(
            "diagnostics after a change, paper demo (smart lsp)",
            "ms",
            diagnostics_latency_ms(demo, 20),
            "20 changes; goal ≤ 150 ms",
        ),
    ]


def format_figures(figures: list[Figure]) -> str:
    rows = [f"{'':52s} {'median':>10s} {'spread':>21s}  "]
    for f in figures:
        digits = 2 if f.unit == "×" else 1
        spread = f"{f.low:9.{digits}f} – {f.high:<9.{digits}f}" if f.high > f.low else " " * 21
        rows.append(f"{f.name:52s} {f.median:8.2f} {f.unit:2s}{spread}  {f.note}")
    return "\n".join(rows)


def bench(
    *,
    ticks: int,
    repeats: int,
    states: int,
    carry_s: float,
    run_s: float,
    sim: bool,
    demo: bool,
    tmp: Path,
    say: Callable[[str], None],
) -> list[Figure]:
    figures: list[Figure] = []
    say(f"network ticks (1, 2, 3 robots, {ticks} ticks each)...")
    figures += network_ticks(ticks)
    say("controller step...")
    figures.append(controller_step(ticks))
    if sim:
        say(f"the triple lift's carry, framework and plain loop ({carry_s:g} s simulated each)...")
        figures += lift_ticks(carry_s)
        for recorded in (False, True):
            say(f"examples/triple_lift.task, {repeats} runs, {'recorded' if recorded else 'not recorded'}...")
            figures += task_runs("triple_lift.task", repeats, run_s, recorded, tmp)
        if demo:
            say(f"examples/paper_demo.task, {repeats} runs...")
            figures += task_runs("paper_demo.task", repeats, run_s, False, tmp)
        say(f"examples/beam_carry.task through a stalled drive ({STALL})...")
        figures += stall_ticks()
        remote_task = "paper_demo.task" if demo else "beam_carry.task"
        say(f"examples/{remote_task} against a served cell (smart serve): paced, then in lockstep...")
        figures += remote_runs(remote_task, tmp)
        say(f"a tick's waves over Zenoh on loopback ({ticks} round trips)...")
        figures += link_costs(ticks)
    say(f"parse + check of generated {states}-state tasks...")
    figures += parse_check(states, max(repeats, 3))
    say("smart check and smart lsp on the paper demo...")
    figures += editor(max(repeats, 3))
    return figures
