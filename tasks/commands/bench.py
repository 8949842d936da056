"""`smart bench`: how fast the network, the task layer and the simulated cell run on this machine."""

from __future__ import annotations

import argparse
import platform
import sys
import tempfile
from pathlib import Path


def cmd(args: argparse.Namespace) -> int:
    from tasks.bench import bench, format_figures

    def say(what: str) -> None:
        print(f"timing {what}", file=sys.stderr, flush=True)

    with tempfile.TemporaryDirectory(prefix="smart-bench-") as tmp:
        figures = bench(
            ticks=args.ticks,
            repeats=args.repeats,
            states=args.states,
            carry_s=args.carry_seconds,
            run_s=args.run_seconds,
            sim=not args.no_sim,
            demo=not args.no_demo,
            tmp=Path(tmp),
            say=say,
        )
    print(f"smart bench: Python {platform.python_version()} on {platform.machine()}, 1 ms ticks")
    print(format_figures(figures))
    return 0


def add_parser(sub) -> None:
    p = sub.add_parser(
        "bench",
        help="time the network, the controller, physics, whole runs and smart check; one table",
        description="Measure, side by side in one run: the network tick for 1, 2 and 3 robots, the "
        "controller step, the physics step, a full tick of the triple lift against the same motion "
        "in a plain pybullet + Pinocchio loop, whole runs of the triple lift (recorded and not) and "
        "of the paper's demonstration with their real-time factors, and parse + check of generated "
        "1000-state tasks. Each figure is a median with its spread (p10–p90 over ticks, min–max over "
        "runs). The default takes about a minute.",
    )
    p.add_argument("--ticks", type=int, default=3000, help="ticks timed per network (default 3000)")
    p.add_argument("--repeats", type=int, default=3, help="runs of each whole task (default 3)")
    p.add_argument("--states", type=int, default=1000, help="states of the generated tasks (default 1000)")
    p.add_argument("--carry-seconds", type=float, default=3.0, help="simulated seconds of the carry timed")
    p.add_argument(
        "--run-seconds", type=float, default=600.0, help="stop each whole run after this much simulated time"
    )
    p.add_argument("--no-sim", action="store_true", help="skip everything in the pybullet cell")
    p.add_argument("--no-demo", action="store_true", help="skip the paper's demonstration (the longest run)")
    p.set_defaults(func=cmd)
