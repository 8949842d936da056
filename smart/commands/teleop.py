"""`smart teleop --remote ENDPOINT`: an operator station in its own process, for a task run with
``smart run TASK --operator ENDPOINT``."""

from __future__ import annotations

import argparse
import json
import signal
import sys
from pathlib import Path

from smart.commands.serve import add_link_options, duration, impairment, tls_files

EXIT_HELP = """exit status:
  0  the task ended in success
  2  bad command line, or no task answered at ENDPOINT
  3  the task ended otherwise, or went silent
  130  interrupted (Ctrl-C)"""


def _stop(signum, frame) -> None:
    raise KeyboardInterrupt


def _source(args: argparse.Namespace):
    """The operator: a recorded file, the keyboard of a window of the station's own, or a 3D
    mouse."""
    from smart.operator import KeyboardInput, RecordedInput, SpaceMouseInput

    if args.spacemouse:
        return SpaceMouseInput.open()
    if args.keyboard:
        from smart.sim.quiet_pybullet import pb

        try:
            client = pb.connect(pb.GUI)
        except pb.error as err:
            raise ValueError(
                f"--keyboard reads the keys of a pybullet window, which cannot open: {err}"
            ) from None
        return KeyboardInput(lambda: pb.getKeyboardEvents(physicsClientId=client))
    return RecordedInput.load(args.input)


def run(args: argparse.Namespace) -> int:
    from smart.errors import SmartError
    from smart.operator import OperatorInputError
    from smart.remote import OperatorStation, RemoteError

    if sum(map(bool, (args.input, args.keyboard, args.spacemouse))) != 1:
        print(
            "smart teleop: error: give one operator: --input FILE, --keyboard or --spacemouse",
            file=sys.stderr,
        )
        return 2
    try:
        source = _source(args)
        station = OperatorStation(
            args.remote,
            source,
            impairment=impairment(args),
            insecure=args.insecure,
            tls=tls_files(args),
            budget_s=args.link_budget,
            say=lambda line: print(f"smart teleop: {line}", flush=True),
        )
    except OperatorInputError as err:  # already FILE:LINE:COL: error: ...
        print(err, file=sys.stderr)
        return 2
    except (ValueError, SmartError) as err:
        print(f"smart teleop: error: {err}", file=sys.stderr)
        return 2
    signal.signal(signal.SIGTERM, _stop)
    try:
        print(f"smart teleop: waiting for the task at {args.remote}", flush=True)
        station.connect(args.wait)
        print(f"smart teleop: connected to the task at {args.remote}", flush=True)
        report = station.serve()
    except RemoteError as err:
        print(f"smart teleop: {err}", file=sys.stderr)
        if args.json:
            Path(args.json).write_text(json.dumps({**station.report.as_dict(), "error": str(err)}) + "\n")
        return 2 if not station.report.operated and not station.report.outcome else 3
    except KeyboardInterrupt:
        print("smart teleop: interrupted", file=sys.stderr)
        return 130
    finally:
        station.close()
    for run_ in report.operated:
        print(
            f"smart teleop: operated {run_.subject} from {run_.began_s:.3f} s for {run_.ticks / 1000:.2f} s; "
            f"felt up to {run_.peak_feedback_N:.1f} N"
        )
    if report.lateness.ticks:
        print(f"smart teleop: {report.lateness.summary()}")
    print(f"smart teleop: the task ended: {report.outcome or 'unknown'}")
    if args.json:
        Path(args.json).write_text(json.dumps(report.as_dict()) + "\n")
    return 0 if report.outcome == "success" else 3


def add_parser(sub) -> None:
    p = sub.add_parser(
        "teleop",
        help="an operator station for a task run elsewhere (smart run TASK --operator ENDPOINT)",
        description="Connect to a task run with --operator ENDPOINT and drive its teleoperated\n"
        "states from here: each runs its TELEOP head in this process, on the wall clock, fed by a\n"
        "recorded input, the keyboard of a window of its own or a 3D mouse; the head's waves and\n"
        "the push-back the operator feels cross the link, so the loop stays stable whatever its\n"
        "delay. The operator's events (confirm, pause, resume, abort, any name) go to the task.",
        epilog=EXIT_HELP,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--remote", required=True, metavar="ENDPOINT",
                   help="where the task listens (its --operator, e.g. tcp/127.0.0.1:7448)")  # fmt: skip
    p.add_argument("--input", metavar="OPERATOR.input",
                   help="play a recorded operator input (the format of a task's 'use input' file), "
                   "its times the task's")  # fmt: skip
    p.add_argument("--keyboard", action="store_true",
                   help="the keys of a pybullet window this station opens (needs a display): arrows "
                   "and PgUp/PgDn move, u/o i/k j/l turn, p pause, r resume, c confirm, x abort")  # fmt: skip
    p.add_argument("--spacemouse", action="store_true", help="a 3D mouse")
    p.add_argument("--link-budget", type=duration, default=0.1, metavar="TIME",
                   help="how long the task may be silent during an operated state before the "
                   "station gives up (default 100ms)")  # fmt: skip
    p.add_argument("--wait", type=duration, default=120.0, metavar="TIME",
                   help="how long to wait for the task (default 2min: it may compile first)")  # fmt: skip
    p.add_argument("--json", metavar="STATION.json",
                   help="also write what the station did as JSON: each operated state (the force "
                   "felt every 10 ticks), the task's outcome, the tick lateness")  # fmt: skip
    add_link_options(p)
    p.set_defaults(func=run)
