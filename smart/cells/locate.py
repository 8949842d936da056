"""Where each key of a TOML file is written, so an error about a value can name its line."""

from __future__ import annotations

import re

_HEADER = re.compile(r"^\s*\[(\[)?\s*([A-Za-z0-9_.\-]+)\s*\]?\]\s*(#.*)?$")
_KEY = re.compile(r"^\s*([A-Za-z0-9_\-]+)\s*=")

Key = tuple[str | int, ...]


def key_lines(text: str) -> dict[Key, tuple[int, int]]:
    """``("robot", 1, "start")`` → (line, column) of ``start =`` in the second ``[[robot]]``;
    a table's own key (``("robot", 1)``) → its header.  Lines and columns start at 1."""
    out: dict[Key, tuple[int, int]] = {}
    counts: dict[str, int] = {}
    table: Key = ()
    for n, line in enumerate(text.splitlines(), start=1):
        if m := _HEADER.match(line):
            parts = m.group(2).split(".")
            if m.group(1):  # [[robot]]: the next element of an array of tables
                head = parts[0]
                counts[head] = counts.get(head, -1) + 1
                table = (head, counts[head], *parts[1:])
            elif parts[0] in counts:  # [robot.lock]: a table inside the last [[robot]]
                table = (parts[0], counts[parts[0]], *parts[1:])
            else:
                table = tuple(parts)
            out.setdefault(table, (n, line.index("[") + 1))
        elif m := _KEY.match(line):
            out.setdefault((*table, m.group(1)), (n, m.start(1) + 1))
    return out


__all__ = ["key_lines"]
