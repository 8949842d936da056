"""`smart graph FILE.task`: the state diagram as Mermaid (default) or Graphviz DOT text."""

from __future__ import annotations

import argparse
import sys

import tasklang
from tasklang.program import Program


def _edges(states, indent: str) -> list[str]:
    lines = []
    for name, s in states.items():
        for t in s.transitions:
            label = t.text.split("->")[0].strip().replace(":", " ")
            lines.append(f"{indent}{name} --> {t.target}: {label}")
        if s.final:
            lines.append(f"{indent}{name} --> [*]")
    return lines


def mermaid(p: Program) -> str:
    lines = ["stateDiagram-v2", f"    [*] --> {p.initial}"]
    lines += _edges(p.states, "    ")
    for name, s in p.states.items():
        if s.regions:  # a parallel state: its regions side by side, split by "--"
            lines.append(f"    state {name} {{")
            for i, region in enumerate(s.regions):
                if i:
                    lines.append("        --")
                lines.append(f"        [*] --> {region.initial}")
                lines += _edges(region.states, "        ")
            lines.append("    }")
    return "\n".join(lines)


def dot(p: Program) -> str:
    lines = [f'digraph "{p.name}" {{', "    rankdir=LR;", '    start [shape=point, label=""];']
    for name, s in p.states.items():
        shape = "doublecircle" if s.final else "box"
        color = {"success": "darkgreen", "failure": "red3"}.get(s.final or "", "black")
        lines.append(f'    "{name}" [shape={shape}, color={color}];')
    lines.append(f'    start -> "{p.initial}";')
    for name, s in p.states.items():
        for t in s.transitions:
            label = t.text.split("->")[0].strip().replace('"', "'")
            lines.append(f'    "{name}" -> "{t.target}" [label="{label}"];')
    lines.append("}")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    try:
        program = tasklang.load(args.file)
    except tasklang.TaskError as err:
        print(err, file=sys.stderr)
        return 1
    print(dot(program) if args.format == "dot" else mermaid(program))
    return 0


def add_parser(sub) -> None:
    p = sub.add_parser("graph", help="print a .task file's state diagram (Mermaid or DOT)")
    p.add_argument("file", help="the .task file")
    p.add_argument("--format", choices=("mermaid", "dot"), default="mermaid", help="output format")
    p.set_defaults(func=run)
