"""`smart bench`: how fast the network and the simulated cell run on this machine."""

from __future__ import annotations

import argparse
import sys


def run(args: argparse.Namespace) -> int:
    from smart.bench import format_lift, format_table, time_lift, time_ticks

    results = []
    for n in (1, 2, 3):
        print(f"timing the {n}-robot network over {args.ticks} ticks...", file=sys.stderr)
        results.append(time_ticks(n, args.ticks))
    print(format_table(results))
    from tasklang.bench import format_parse, time_parse

    print(f"timing parse + check of generated {args.states}-state tasks...", file=sys.stderr)
    print(format_parse([time_parse(args.states), time_parse(args.states, busy=True)]))
    if not args.no_sim:
        print("timing the triple lift in the pybullet cell...", file=sys.stderr)
        print(format_lift(time_lift(seconds=args.lift_seconds)))
    return 0


def add_parser(sub) -> None:
    p = sub.add_parser(
        "bench",
        help="median time of a network tick (1, 2, 3 robots), of checking a large task, and of the "
        "simulated triple lift",
        description="Time one network tick on ideal robots for 1, 2 and 3 robots, then the triple "
        "lift in the pybullet cell split into network, physics and the rest, with its real-time factor.",
    )
    p.add_argument("--ticks", type=int, default=3000, help="ticks timed per network (default 3000)")
    p.add_argument("--lift-seconds", type=float, default=3.5, help="simulated seconds of the lift")
    p.add_argument("--states", type=int, default=1000, help="states of the generated tasks (default 1000)")
    p.add_argument("--no-sim", action="store_true", help="skip the simulated lift")
    p.set_defaults(func=run)
