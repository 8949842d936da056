"""`smart check FILE.task`: every error before anything moves."""

from __future__ import annotations

import argparse
import sys

import tasklang


def run(args: argparse.Namespace) -> int:
    try:
        program = tasklang.load(args.file)
    except tasklang.TaskError as err:
        print(err, file=sys.stderr)
        n = len(err.diagnostics)
        print(f"{args.file}: {n} error{'s' if n != 1 else ''}", file=sys.stderr)
        return 1
    print(
        f"{args.file}: ok: task {program.name}, {len(program.states)} states, robots "
        f"{', '.join(program.robots) or '(none)'}, objects {', '.join(program.objects) or '(none)'}"
    )
    return 0


def add_parser(sub) -> None:
    p = sub.add_parser(
        "check",
        help="check a .task file (syntax, names, units, reachability) without running it",
        description="Parse and check a .task file. Errors are printed as file:line:col: error: message "
        "with the line and a caret. Exit 0 when the file is valid, 1 when it has errors.",
    )
    p.add_argument("file", help="the .task file")
    p.set_defaults(func=run)
