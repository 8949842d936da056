"""The `smart` command: run and check tasks, show cells and modules, measure speed."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from smart.commands import cell, modules, serve, teleop
from smart.errors import CellFileError, SmartError
from tasks.commands import bench, check, demo, fmt, graph, lsp
from tasks.commands import run as run_cmd


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="smart",
        description="smart-tasks: command several industrial robots from a .task file. Each state's "
        "behaviours become a network of passive SMART modules (wave variables; DUAL-KIN for robots "
        "that hold one object), rebuilt at run time on the simulated Sandia cell.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for command in (run_cmd, check, fmt, graph, lsp, demo, cell, modules, serve, teleop, bench):
        command.add_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args))
    except CellFileError as err:  # already FILE:LINE:COL: error: ...
        print(err.located(), file=sys.stderr)
        return 1
    except SmartError as err:
        print(f"smart: error: {err}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # output piped into head & co.
        return 0
    except KeyboardInterrupt:
        print("smart: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
