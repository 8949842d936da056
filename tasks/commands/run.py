"""`smart run FILE.task`: execute a task on the simulated cell."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # imported when the command runs: `smart --help` and other commands stay quick
    from smart.faults import FaultSpec

EXIT_HELP = """exit status:
  0  the task reached a success final state
  1  the .task file has errors (nothing moved)
  2  bad command line or a problem with the cell
  3  the task ended in a failure state, a fault no state handled, or ran out of time
  130  interrupted (Ctrl-C); a recording keeps every tick run until then"""


def duration_s(text: str) -> float:
    """A command line's duration (``2.5``, ``2.5s``, ``300ms``, ``1min``; a bare number is in
    seconds), in seconds."""
    from smart.units import Kind, QuantityError, parse_quantity

    try:
        return parse_quantity(text, Kind.DURATION, "s")
    except QuantityError as err:
        raise argparse.ArgumentTypeError(f"{err}, e.g. 2.5s or 300ms") from None


def _event(text: str) -> tuple[str, float]:
    name, at, t = text.partition("@")
    if not name.isidentifier():
        raise argparse.ArgumentTypeError(f"'{name}' is not an event name")
    if not at:
        return name, 0.0
    try:
        return name, duration_s(t)
    except argparse.ArgumentTypeError as err:
        raise argparse.ArgumentTypeError(f"event '{text}' (NAME@TIME, e.g. go@2.5s): {err}") from None


def _fault(text: str) -> FaultSpec:
    from smart.errors import FaultSpecError
    from smart.faults import parse_fault

    try:
        return parse_fault(text)
    except FaultSpecError as err:
        raise argparse.ArgumentTypeError(str(err)) from None


def _progress(state: str, t_s: float, wall_s: float, note: str = "") -> None:
    rtf = t_s / wall_s if wall_s > 0 else 0.0
    line = f"  {state:18s} t = {t_s:7.2f} s  ({rtf:.2f}× real time)  {note}"
    print(f"\r{line:<100.100s}", end="", file=sys.stderr, flush=True)


def _perturbation(text: str):
    from smart.perturbation import Perturbation, PerturbationError

    try:
        return Perturbation.parse(text)
    except PerturbationError as err:
        raise argparse.ArgumentTypeError(str(err)) from None


def _remote(args: argparse.Namespace):
    from smart.commands.serve import impairment, tls_files
    from smart.remote import Remote

    if args.remote is None:
        if args.operator is None and (
            args.link_delay or args.link_loss or args.insecure or tls_files(args) is not None
        ):
            raise ValueError("--link-*, --tls-* and --insecure go with --remote or --operator ENDPOINT")
        return None
    return Remote(args.remote, impairment(args), args.insecure, tls_files(args))


def _operator(args: argparse.Namespace):
    """The operator station's link (None: the operator is here): listening at once, a station
    waited for once the run is ready to start."""
    if args.operator is None:
        return None
    if args.input or args.keyboard or args.spacemouse:
        raise ValueError("with --operator the station gives the input: no --input, --keyboard, --spacemouse")
    from smart.commands.serve import impairment, tls_files
    from smart.remote import RemoteOperator

    return RemoteOperator(
        args.operator,
        impairment=impairment(args),
        insecure=args.insecure,
        tls=tls_files(args),
        wait_s=args.operator_wait,
        say=lambda line: print(f"smart {args.command}: {line}", file=sys.stderr, flush=True),
    )


def cmd(args: argparse.Namespace) -> int:
    import tasklang

    try:
        program = tasklang.load(args.file)
    except tasklang.TaskError as err:
        print(err, file=sys.stderr)
        return 1
    return execute(program, args)


def execute(program, args: argparse.Namespace) -> int:
    """Run a checked ``program`` as `smart run` does, with ``args``' options: its log, its
    summary and its exit status (also `smart demo`'s, whose task is made from its options)."""
    from smart.errors import SmartError

    print(f"smart {args.command}: {program.name}" + (f" ({program.title})" if program.title else ""))
    try:
        remote = _remote(args)
        operator = _operator(args)
    except (ValueError, SmartError) as err:
        print(f"smart {args.command}: error: {err}", file=sys.stderr)
        return 2
    try:
        return _execute(program, args, remote, operator)
    finally:
        if operator is not None:
            operator.close()


def _execute(program, args: argparse.Namespace, remote, operator) -> int:
    from smart.errors import SmartError
    from smart.recording import viewer_unavailable
    from tasks.runner import RunInterrupted, RunOptions, format_summary, run

    spawn = args.spawn
    if spawn and (why := viewer_unavailable()) is not None:
        kept = f"recording to {args.rerun} only" if args.rerun else "running without a viewer"
        print(f"smart run: --spawn: cannot open a Rerun viewer: {why}; {kept}", file=sys.stderr)
        spawn = False
    options = RunOptions(
        gui=args.gui,
        realtime=args.realtime,
        max_seconds=args.max_seconds,
        events=tuple(args.event),
        rerun=args.rerun,
        spawn=spawn,
        record_every=args.record_every,
        input=args.input,
        keyboard=args.keyboard,
        spacemouse=args.spacemouse,
        commands=sys.stdin if sys.stdin.isatty() else None,
        faults=tuple(args.fault),
        perturbation=args.perturb,
        remote=remote,
        operator=operator,
    )
    from smart.kernels.warm import compiled_already

    if not compiled_already():  # `run` compiles them before the clock starts
        print("smart run: compiling the network (first run only)...", file=sys.stderr, flush=True)
    tty = sys.stderr.isatty()
    if options.commands is not None:
        print("type pause, resume, abort or confirm (or an event name) and Enter, any time", file=sys.stderr)
    try:
        summary = run(program, options, progress=_progress if tty else None)
    except SmartError as err:
        print(f"smart: error: {err}", file=sys.stderr)
        return 2
    except RunInterrupted as stop:
        kept = f"; the recording holds every tick up to there: {args.rerun}" if args.rerun else ""
        print(f"\nsmart: {stop}{kept}", file=sys.stderr)
        return 130
    if tty:
        print(file=sys.stderr)
    for line in summary.log:
        print(f"  {line}")
    print(format_summary(summary))
    if args.rerun:
        print(f"recording: {args.rerun} (open it with: rerun {args.rerun})")
    if args.json:
        Path(args.json).write_text(json.dumps(summary.as_dict(), indent=2) + "\n")
    return 0 if summary.outcome == "success" else 3


def add_run_options(p: argparse.ArgumentParser) -> None:
    """The options of a run (`smart run`'s, `smart demo`'s)."""
    p.add_argument("--gui", action="store_true", help="open the pybullet window (needs a display)")
    p.add_argument("--realtime", action="store_true", help="run no faster than the wall clock")
    p.add_argument(
        "--event",
        type=_event,
        action="append",
        default=[],
        metavar="NAME@T",
        help="inject operator event NAME at simulated time T (e.g. confirm@4.5s; a bare number "
        "is in seconds; repeatable)",
    )
    p.add_argument(
        "--input",
        metavar="OPERATOR.input",
        help="play back a recorded operator input (twists and events; overrides the task's 'use input')",
    )
    p.add_argument(
        "--keyboard",
        action="store_true",
        help="drive teleoperated states from the pybullet window's keys (with --gui): arrows and "
        "PgUp/PgDn move, u/o i/k j/l turn, p pause, r resume, c confirm, x abort",
    )
    p.add_argument("--spacemouse", action="store_true", help="drive teleoperated states from a 3D mouse")
    p.add_argument(
        "--fault",
        type=_fault,
        action="append",
        default=[],
        metavar="KIND:TARGET@T[+S][=V]",
        help="inject a fault at simulated time T for S (repeatable; times and values take units, "
        "e.g. link-delay:puma_a@3s+3s=50ms; a bare number is in s or N): slip:ROBOT (grip "
        "weakens to V N), stall:ROBOT.JOINT (drive keeps V of its torque), ft-nan:ROBOT, "
        "ft-spike:ROBOT (V N), encoder:ROBOT.JOINT (freezes), link-drop:ROBOT, "
        "link-delay:ROBOT (V s), raise:MODULE, nan:MODULE (a robot names its ROBOT-KIN). "
        "The summary says when each was detected",
    )
    p.add_argument(
        "--perturb",
        type=_perturbation,
        default=None,
        metavar="joints=RAD,gravity=REL,seed=N",
        help="move the run by the last bits, as another machine's CPU or libraries would: each "
        "start joint by ±RAD (e.g. 1e-9), the physics' gravity by 1 + REL (e.g. 1e-12); a result "
        "that changes with it is not one to rely on (default: the SMART_PERTURB variable's, else none)",
    )
    p.add_argument(
        "--max-seconds",
        type=duration_s,
        default=600.0,
        metavar="TIME",
        help="stop after this much simulated time (e.g. 60, 90s, 2min; default 600 s)",
    )
    p.add_argument(
        "--remote",
        metavar="ENDPOINT",
        help="run against a cell served at ENDPOINT (smart serve CELL --listen ENDPOINT, e.g. "
        "tcp/127.0.0.1:7447): this process runs the task and its modules, the cell its robots",
    )
    p.add_argument(
        "--operator",
        metavar="ENDPOINT",
        help="listen at ENDPOINT (e.g. tcp/127.0.0.1:7448) for an operator station (smart teleop "
        "--remote ENDPOINT) that drives the teleoperated states over a wave link and feels the "
        "push-back; the run then keeps to the wall clock",
    )
    p.add_argument(
        "--operator-wait",
        type=duration_s,
        default=30.0,
        metavar="TIME",
        help="with --operator: how long to wait for the station before starting (default 30 s)",
    )
    from smart.commands.serve import add_link_options

    add_link_options(p)
    p.add_argument("--json", metavar="SUMMARY.json", help="also write the summary as JSON")
    p.add_argument(
        "--rerun", metavar="RUN.rrd", help="record the run for Rerun (open it with: rerun RUN.rrd)"
    )
    p.add_argument(
        "--spawn",
        action="store_true",
        help="stream the recording live to a Rerun viewer opened for it (needs a display)",
    )
    p.add_argument(
        "--record-every",
        type=int,
        default=1,
        metavar="N",
        help="record the per-tick signals (joints, forces, errors, energies) every N ticks "
        "(default 1; the 3D cell moves every 10 recorded ticks)",
    )


def add_parser(sub) -> None:
    p = sub.add_parser(
        "run",
        help="run a .task file on the simulated cell (headless unless --gui)",
        description="Check, then run a .task file on its cell in pybullet, rebuilding the SMART\n"
        "network on every state entry. Prints the states visited, the events and the peak\n"
        "internal force per object. While it runs in a terminal, type pause, resume, abort or\n"
        "confirm (or any event name) and Enter.",
        epilog=EXIT_HELP,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("file", help="the .task file")
    add_run_options(p)
    p.set_defaults(func=cmd)
