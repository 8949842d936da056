"""Run a checked program on the simulated cell: the loop, operator events, the summary."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, TextIO

import numpy as np

from smart.cells import BoxSpec
from smart.faults import FaultInjector, FaultReport, FaultSpec
from smart.network import Network
from smart.operator import (
    InputSource,
    KeyboardInput,
    OperatorInputError,
    OperatorSample,
    RecordedInput,
    SpaceMouseInput,
    StdinCommands,
)
from smart.perturbation import Perturbation
from smart.recording import Recorder
from smart.remote.connect import Remote, connect_cell
from smart.remote.errors import RemoteError
from smart.workcell import Cell, open_cell
from tasklang import program as prog
from tasks.controller import TaskController, Visit
from tasks.run_recording import RunRecording

if TYPE_CHECKING:
    from smart.remote import RemoteOperator

SETTLE_S = 0.5  # after a final state is entered, keep running this long, then stop
TRACKING_EVERY = 5  # ticks between samples of the tool errors for the summary


class RunInterrupted(KeyboardInterrupt):
    """Ctrl-C during a run: when, so the user knows what the recording holds."""

    def __init__(self, t_s: float, tick: int) -> None:
        super().__init__(f"interrupted at {t_s:.3f} s (tick {tick})")
        self.t_s, self.tick = t_s, tick


@dataclass(frozen=True)
class RunOptions:
    gui: bool = False
    realtime: bool = False  # pace the run to the wall clock (for watching it in the GUI)
    max_seconds: float = 600.0
    events: tuple[tuple[str, float], ...] = ()  # operator events (name, simulated time)
    rerun: str | None = None  # write a Rerun recording here
    spawn: bool = False  # stream the recording to a Rerun viewer started for it
    record_every: int = 1  # keep one tick in this many for the per-tick signals
    input: str | None = None  # a recorded operator input (default: the task's 'use input')
    keyboard: bool = False  # the pybullet window's keyboard drives TELEOP heads (needs gui)
    spacemouse: bool = False  # a 3D mouse drives them
    commands: TextIO | None = None  # typed commands (events), e.g. the terminal's stdin
    faults: tuple[FaultSpec, ...] = ()  # faults to inject (testing the task's fault handling)
    probe: Callable[[int, TaskController], None] | None = None  # after every tick (monitoring, soak)
    settle_s: float = SETTLE_S  # how long a run goes on once a final state is entered
    perturbation: Perturbation | None = None  # the start moved by the last bits (None: SMART_PERTURB's)
    remote: Remote | None = None  # run against a cell served elsewhere (`smart serve`)
    operator: RemoteOperator | None = None  # a station elsewhere operates the TELEOP heads (the caller's)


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
    internal_by_visit: list[dict[str, tuple[float, float]]] = field(default_factory=list)  # (peak, RMS) N
    peak_feedback_N: dict[str, float] = field(default_factory=dict)  # operated robot or object → N
    tracking_mm_by_visit: list[float] = field(default_factory=list)  # worst tool error of any robot
    faults: list[FaultReport] = field(default_factory=list)  # injected, and when each was detected

    @property
    def real_time_factor(self) -> float:
        return self.sim_s / self.wall_s if self.wall_s > 0 else 0.0

    def as_dict(self) -> dict:
        """Times to the microsecond (they are whole ticks), measured values unrounded: the same
        run gives the same file, to the last bit."""
        return {
            "task": self.task,
            "outcome": self.outcome,
            "final_state": self.final_state,
            "sim_s": round(self.sim_s, 6),
            "states": [
                {
                    "state": v.state,
                    "entered_s": round(v.entered_s, 6),
                    "left_s": v.left_s,
                    "reason": v.reason,
                    "internal_N": {o: {"peak": p, "rms": r} for o, (p, r) in f.items()},
                    "worst_tracking_mm": e,
                }
                for v, f, e in zip(
                    self.visits, self.internal_by_visit, self.tracking_mm_by_visit, strict=False
                )
            ],
            "peak_internal_N": dict(self.peak_internal_N),
            "peak_operator_feedback_N": dict(self.peak_feedback_N),
            "faults": [f.as_dict() for f in self.faults],
            "log": self.log,
        }


def build_cell(
    program: prog.Program,
    gui: bool = False,
    perturbation: Perturbation | None = None,
    remote: Remote | None = None,
) -> Cell:
    """The task's cell, simulated here or served at ``remote``, with the task's objects in it."""
    if remote is not None:
        cell = connect_cell(program.cell, remote, task=program.name)
    else:
        cell = open_cell(program.cell, gui=gui, perturbation=perturbation)
    try:
        for o in program.objects.values():
            cell.add_object(BoxSpec(o.name, o.size_m, o.mass_kg, o.X_W, dict(o.grips)))
    except BaseException:
        cell.close()
        raise
    return cell


def operator_input(program: prog.Program, options: RunOptions, cell: Cell) -> list[InputSource]:
    """The operator inputs of a run: a 3D mouse, the keyboard or a recorded file (one of them),
    and typed commands."""
    sources: list[InputSource] = []
    if options.spacemouse:
        sources.append(SpaceMouseInput.open())
    elif options.keyboard:
        if not options.gui:
            raise OperatorInputError("--keyboard reads the keys of the pybullet window: add --gui")
        sources.append(KeyboardInput(cell.key_events))
    elif options.operator is not None:
        pass  # the station gives the motion and its events
    elif path := options.input or program.input_path:
        sources.append(RecordedInput.load(path))
    if options.commands is not None:
        sources.append(StdinCommands(options.commands))
    return sources


def _poll(sources: list[InputSource], t_s: float) -> OperatorSample:
    """One sample from every source: the first motion given, and all the events."""
    samples = [s.poll(t_s) for s in sources]
    axes = next((s.axes for s in samples if s.axes is not None), None)
    return OperatorSample(axes, tuple(e for s in samples for e in s.events))


def run(
    program: prog.Program,
    options: RunOptions = RunOptions(),
    progress: Callable[[str, float, float, str], None] | None = None,
) -> RunSummary:
    """Run until a final state has held for ``settle_s``, or ``max_seconds`` of simulated time.

    ``progress(state, t_s, wall_s, note)`` is called every 100 ticks; the note says what the
    run waits for, or what the operator feels."""
    # The recording's process first: it imports Rerun while this one builds the cell.
    recorder = (
        Recorder(
            options.rerun,
            recording_id=program.name,
            every=options.record_every,
            spawn=options.spawn,
            look_at_W=_centre_of_work(program),
        )
        if options.rerun or options.spawn
        else None
    )
    try:
        from smart.kernels.warm import warm_up

        warm_up()  # the compiled kernels loaded before the clock starts
        _check_remote(options)
        cell = build_cell(program, options.gui, options.perturbation, options.remote)
    except BaseException:
        if recorder is not None:
            recorder.close()  # an empty recording, finished
        raise
    recording: RunRecording | None = None
    sources: list[InputSource] = []
    try:
        sources = operator_input(program, options, cell)
        if options.operator is not None:
            options.operator.wait_for_station()
        net = Network(dt_s=cell.dt_s)
        ctl = TaskController(program, cell, net, options.operator)
        feedback: dict[str, float] = {}
        pending = sorted(options.events, key=lambda e: e[1])
        peaks = dict.fromkeys(program.objects, 0.0)
        per_visit: list[dict[str, list[float]]] = []  # obj → [peak, sum of squares, ticks]
        tracking: list[float] = []  # per visit, the worst tool error (mm) of any of its robots
        start = time.perf_counter()
        operated = False  # a station elsewhere operates a state now
        paced_from = start  # the wall clock's time at the run's 0 s, when it keeps to it
        end_at: float | None = None
        max_ticks = round(options.max_seconds / cell.dt_s)
        if recorder is not None:
            recording = RunRecording(recorder, ctl, cell, net)
        injector = _injector(options, cell, net, ctl)
        for tick in range(max_ticks):
            if injector is not None:
                injector.step()
            while pending and pending[0][1] <= cell.t_s:
                ctl.inject(pending.pop(0)[0])
            if sources:
                ctl.operate(_poll(sources, cell.t_s))
            if options.operator is not None:
                for name in options.operator.poll(set(net.modules)):
                    ctl.inject(name)
            for subject, teleop in ctl.teleops():
                f = float(np.linalg.norm(teleop.feedback_W[:3]))
                feedback[subject] = max(feedback.get(subject, 0.0), f)
            try:
                events = net.step()
            except Exception as err:  # a module failed: nothing it computed reaches a robot
                _hold_everything(cell, ctl, f"{type(err).__name__}: {err}", recording, options.settle_s)
                break
            cell.step()
            events += cell.drain_events()
            if injector is not None:
                injector.observe(events)
            ctl.observe(events)
            ctl.step()
            if recording is not None:
                recording.tick()
            if options.probe is not None:
                options.probe(tick, ctl)
            while len(per_visit) < len(ctl.visits):
                per_visit.append({o: [0.0, 0.0, 0] for o in peaks})
                tracking.append(0.0)
            if tick % TRACKING_EVERY == 0:
                _track(ctl, tracking)
            for obj in peaks:  # counted in every visit under way (the top level's and its regions')
                f = cell.internal_force_N(obj)
                peaks[obj] = max(peaks[obj], f)
                for i in ctl.open_visit_keys().values():
                    acc = per_visit[i][obj]
                    acc[0], acc[1], acc[2] = max(acc[0], f), acc[1] + f * f, acc[2] + 1
            if ctl.finished and end_at is None:
                end_at = cell.t_s + options.settle_s
            if end_at is not None and cell.t_s >= end_at:
                break
            if options.operator is not None and options.operator.operating != operated:
                operated = options.operator.operating  # an operator lives in real time: from now
                paced_from = time.perf_counter() - cell.t_s
            if options.realtime or operated:
                _keep_to_wall_clock(cell.t_s, paced_from)
            if progress is not None and tick % 100 == 0:
                progress(ctl.state, cell.t_s, time.perf_counter() - start, _note(ctl))
        wall = time.perf_counter() - start
        ctl.close_visit()
        outcome = "failure" if ctl.halted else (ctl.outcome if ctl.finished else "timeout")
        if options.operator is not None:
            options.operator.outcome = outcome  # what the station is told when it is closed
        by_visit = [
            {o: (a[0], (a[1] / a[2]) ** 0.5 if a[2] else 0.0) for o, a in d.items()} for d in per_visit
        ]
        return RunSummary(
            program.name,
            outcome,
            ctl.state,
            cell.t_s,
            wall,
            ctl.visits,
            peaks,
            ctl.log,
            by_visit,
            feedback,
            tracking,
            injector.reports if injector is not None else [],
        )
    except KeyboardInterrupt as err:
        raise RunInterrupted(cell.t_s, cell.tick) from err
    finally:
        for source in sources:
            source.close()
        try:
            if recorder is not None:
                recorder.close()  # flushed: the file holds every tick run
        except KeyboardInterrupt as err:  # while the file was finished: it was, all of it
            raise RunInterrupted(cell.t_s, cell.tick) from err
        finally:
            cell.close()


def _keep_to_wall_clock(t_s: float, zero: float) -> None:
    """Wait until the wall clock (`time.perf_counter`, ``zero`` at the run's 0 s) reaches ``t_s``."""
    if (ahead := t_s - (time.perf_counter() - zero)) > 0:
        time.sleep(ahead)


def _check_remote(options: RunOptions) -> None:
    """What a run against a served cell cannot do (yet): the cell's window, recording, faults,
    perturbation are the served cell's to give."""
    if options.remote is None:
        return
    unable = [
        ("--gui", options.gui),
        ("--keyboard", options.keyboard),
        ("--fault", bool(options.faults)),
        ("--rerun/--spawn", bool(options.rerun or options.spawn)),
        ("--perturb", options.perturbation is not None),
    ]
    if given := [name for name, on in unable if on]:
        raise RemoteError(
            f"{', '.join(given)} with --remote: not available in a run against a served cell "
            "(perturb the served cell with SMART_PERTURB where `smart serve` runs)"
        )


def _injector(options: RunOptions, cell: Cell, net: Network, ctl: TaskController) -> FaultInjector | None:
    if not options.faults:
        return None
    links = {r: (k.name + ".joint", j.name + ".joint") for r, (k, j) in ctl.tails.pairs.items()}
    return FaultInjector(options.faults, cell, net, links, ctl.log.append)


def _track(ctl: TaskController, tracking: list[float]) -> None:
    """Each open visit's worst tool error so far, over the robots it drives."""
    scopes = {s.key: s for s in ctl.scopes}
    for key, i in ctl.open_visit_keys().items():
        for r in scopes[key].robots if key in scopes else ():
            err = ctl.tails.tracking(r)
            if err is not None:
                tracking[i] = max(tracking[i], err[0])


def _note(ctl: TaskController) -> str:
    """What the progress line adds: a pause, a confirmation waited for, the operator's feel."""
    if ctl.paused:
        return "paused (send 'resume')"
    if (prompt := ctl.waiting_for) is not None:
        return f"waiting to confirm: {prompt}"
    felt = [f"{s} {np.linalg.norm(t.feedback_W[:3]):5.1f} N" for s, t in ctl.teleops()]
    return ("operator feels " + ", ".join(felt)) if felt else ""


def _centre_of_work(program: prog.Program):
    """Where the 3D view looks: the objects of the task, or the cell's obstacles."""
    places = [o.X_W.translation for o in program.objects.values()] or [
        o.X_W.translation for o in program.cell.obstacles
    ]
    return np.mean(places, axis=0) if places else None


def _hold_everything(
    cell: Cell, ctl: TaskController, why: str, recording: RunRecording | None, settle_s: float
) -> None:
    """A network fault: every robot holds where it is, for ``settle_s``, and the run ends."""
    ctl.log.append(f"[{cell.t_s:8.3f} s] network fault: {why}; every robot holds")
    ctl.halted = True
    for r in cell.robots.values():
        r.hold_here()
    for _ in range(round(settle_s / cell.dt_s)):
        cell.step()
        if recording is not None:
            recording.tick()


def format_summary(s: RunSummary) -> str:
    objs = list(s.peak_internal_N)
    head = "".join(f" {o[:14] + ' peak/RMS N':>22s}" for o in objs)
    lines = [f"{'state':14s} {'entered':>8s} {'left':>8s}{head} {'track mm':>8s}  left because"]
    for i, v in enumerate(s.visits):
        left = f"{v.left_s:8.3f}" if v.left_s is not None else " " * 8
        forces = s.internal_by_visit[i] if i < len(s.internal_by_visit) else {}
        cells = "".join(
            f" {forces[o][0]:11.1f} /{forces[o][1]:8.1f}" if o in forces else " " * 22 for o in objs
        )
        track = f"{s.tracking_mm_by_visit[i]:8.1f}" if i < len(s.tracking_mm_by_visit) else " " * 8
        lines.append(f"{v.state:14s} {v.entered_s:8.3f} {left}{cells} {track}  {v.reason}")
    for obj, peak in s.peak_internal_N.items():
        lines.append(f"peak internal force on {obj}: {peak:.1f} N")
    for subject, peak in s.peak_feedback_N.items():
        lines.append(f"peak force fed back to the operator from {subject}: {peak:.1f} N")
    for f in s.faults:
        seen = (
            f"detected at {f.detected_s:.3f} s, in {f.detected_ticks} ticks: {f.event}"
            if f.detected_s is not None
            else "not detected"
        )
        lines.append(f"fault {f.fault} injected at {f.injected_s:.3f} s: {seen}")
    lines.append(
        f"simulated {s.sim_s:.2f} s in {s.wall_s:.1f} s (real-time factor {s.real_time_factor:.2f}, "
        "every tick's network, cell and task controller, the cell's build not counted); "
        f"result: {s.outcome} (final state {s.final_state})"
    )
    return "\n".join(lines)
