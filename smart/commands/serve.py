"""`smart serve CELL`: run a cell on its own, for a task run elsewhere (`smart run --remote`)."""

from __future__ import annotations

import argparse
import json
import signal
import sys
from pathlib import Path

from smart.units import Kind, QuantityError, parse_quantity


def duration(text: str) -> float:
    try:
        return parse_quantity(text, Kind.DURATION, "s")
    except QuantityError as err:
        raise argparse.ArgumentTypeError(f"{err}, e.g. 100ms") from None


def share(text: str) -> float:
    """``1%`` or ``0.01``."""
    try:
        value = float(text[:-1]) / 100 if text.endswith("%") else float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not a share (e.g. 1% or 0.01)") from None
    if not 0.0 <= value < 1.0:
        raise argparse.ArgumentTypeError(f"a share of messages lost is 0–100 %, got '{text}'")
    return value


def add_link_options(p: argparse.ArgumentParser) -> None:
    """Options that make a link worse on purpose, on the side that gives them."""
    p.add_argument("--link-delay", type=duration, default=0.0, metavar="TIME",
                   help="hold every wave that comes in over the link this long (e.g. 50ms)")  # fmt: skip
    p.add_argument("--link-jitter", type=duration, default=0.0, metavar="TIME",
                   help="and up to this much more or less, at random (at most the delay)")  # fmt: skip
    p.add_argument("--link-loss", type=share, default=0.0, metavar="SHARE",
                   help="and lose this share of them (e.g. 1%%)")  # fmt: skip
    p.add_argument("--tls-ca", metavar="CA.pem",
                   help="with a tls/HOST:PORT endpoint: the authority that signed the other side's "
                   "certificate (given to a cell, it asks every task for one: mutual TLS)")  # fmt: skip
    p.add_argument("--tls-cert", metavar="CERT.pem", help="with tls/...: this side's certificate")
    p.add_argument("--tls-key", metavar="KEY.pem", help="with tls/...: this side's private key")
    p.add_argument("--insecure", action="store_true",
                   help="allow an address beyond loopback without TLS: the cell's waves, states and "
                   "requests then cross that network unencrypted and unauthenticated")  # fmt: skip


def tls_files(args: argparse.Namespace):
    from smart.links.zenoh_wire import TlsFiles

    if args.tls_ca is None and args.tls_cert is None and args.tls_key is None:
        return None
    return TlsFiles(args.tls_ca, args.tls_cert, args.tls_key)


def impairment(args: argparse.Namespace):
    from smart.links.shim import Impairment

    return Impairment(args.link_delay, args.link_jitter, args.link_loss)


def _stop(signum, frame) -> None:
    """SIGTERM stops the server as Ctrl-C does: the task's robots held, the figures printed."""
    raise KeyboardInterrupt


def run(args: argparse.Namespace) -> int:
    from smart.commands.cell import resolve
    from smart.remote import CellServer, ServeOptions

    spec = resolve(args.cell)
    options = ServeOptions(
        endpoint=args.listen,
        lockstep=args.lockstep,
        budget_s=args.link_budget,
        insecure=args.insecure,
        tls=tls_files(args),
        impairment=impairment(args),
        tasks=args.tasks,
    )
    server = CellServer(spec, options, say=lambda line: print(f"smart serve: {line}", flush=True))
    signal.signal(signal.SIGTERM, _stop)
    try:
        server.serve()
    except KeyboardInterrupt:
        print("smart serve: stopped", file=sys.stderr)
    finally:
        server.close()
        print(f"smart serve: {server.lateness.summary()}", flush=True)
        if args.figures:
            Path(args.figures).write_text(json.dumps(server.lateness.figures_ms()) + "\n")
    return 0


def add_parser(sub) -> None:
    p = sub.add_parser(
        "serve",
        help="run a cell on its own, for a task run elsewhere (smart run --remote)",
        description="Run CELL (a shipped cell's name or a cell file) with what must stay beside its\n"
        "drives: the physics, the servos, grasps, sensing and each robot's ROBOT-KIN and\n"
        "ROBOT-JOINTS. It ticks on the wall clock (1 kHz) and serves one task at a time; the\n"
        "task's own modules reach each robot over a wave link. Listens on loopback unless told\n"
        "otherwise; an address beyond it needs tls/... or --insecure.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    from smart.cells import CELLS

    p.add_argument("cell", help=f"a shipped cell ({', '.join(sorted(CELLS))}) or a cell file")
    p.add_argument("--listen", default="tcp/127.0.0.1:7447", metavar="ENDPOINT",
                   help="where to listen (default tcp/127.0.0.1:7447)")  # fmt: skip
    p.add_argument("--lockstep", action="store_true",
                   help="wait for each of the task's ticks instead of the wall clock: the run is then "
                   "the same as a local one, to the last digit (tests, reproducible runs)")  # fmt: skip
    p.add_argument("--link-budget", type=duration, default=0.1, metavar="TIME",
                   help="how long the task side may be silent before each robot brings its motion to "
                   "rest and holds (default 100ms)")  # fmt: skip
    p.add_argument("--tasks", type=int, default=0, metavar="N",
                   help="stop after serving N tasks (default: serve until stopped)")  # fmt: skip
    p.add_argument("--figures", metavar="LATENESS.json",
                   help="on exit, also write the tick lateness figures here, as JSON")  # fmt: skip
    add_link_options(p)
    p.set_defaults(func=run)
