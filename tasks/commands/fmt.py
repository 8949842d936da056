"""`smart fmt FILE.task...`: lay .task files out the one canonical way, comments kept."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

EXIT_HELP = """exit status:
  0  every file is formatted (with --check: every file already was)
  1  a file has syntax errors, or (with --check) would be reformatted"""


def run(args: argparse.Namespace) -> int:
    import tasklang
    from tasklang.format import format_source

    status = 0
    for name in args.files:
        try:
            text = tasklang.read_source(name)
            out = format_source(text, name)
        except tasklang.TaskError as err:
            print(err, file=sys.stderr)
            status = 1
            continue
        if args.stdout:
            sys.stdout.write(out)
        elif out != text:
            if args.check:
                print(f"{name}: would be reformatted", file=sys.stderr)
                status = 1
            else:
                Path(name).write_text(out, encoding="utf-8")
                print(f"{name}: reformatted", file=sys.stderr)
    return status


def add_parser(sub) -> None:
    p = sub.add_parser(
        "fmt",
        help="lay .task files out the canonical way (in place; --check to only tell)",
        description="Rewrite .task files in one canonical layout: each declaration and each part "
        "of a block on its own line, four spaces a level, one space between words; comments and "
        "single blank lines are kept, and the file means exactly what it meant (checked). "
        "Formatting an already formatted file changes nothing.",
        epilog=EXIT_HELP,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("files", nargs="+", metavar="FILE", help="the .task files")
    mode = p.add_mutually_exclusive_group()
    mode.add_argument("--check", action="store_true", help="change nothing; exit 1 if a file would change")
    mode.add_argument("--stdout", action="store_true", help="print the formatted text instead of writing it")
    p.set_defaults(func=run)
