"""`smart modules`: every module with its ports, impedances and constants."""

from __future__ import annotations

import argparse


def run(args: argparse.Namespace) -> int:
    from smart.modules.catalog import describe_modules

    print(describe_modules())
    return 0


def add_parser(sub) -> None:
    p = sub.add_parser("modules", help="list every module with its ports, impedances and constants")
    p.set_defaults(func=run)
