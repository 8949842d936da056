"""What may come next at the cursor: the grammar says which words fit there (Lark's
interactive parser on the text before the cursor), the file and its cell say which names."""

from __future__ import annotations

import re
from dataclasses import dataclass
from enum import Enum
from functools import cache
from pathlib import Path

from lark import Token
from lark.exceptions import UnexpectedInput

from smart.cells import CELLS
from tasklang.lsp.document import Analysis
from tasklang.parser import grammar_parser
from tasklang.symbols import SymbolKind

_PARTIAL = re.compile(r"[A-Za-z_][A-Za-z0-9_]*$")
_ALTERNATIVES = re.compile(r"^\(([\w|]+)\)\\b$")


class ItemKind(Enum):
    KEYWORD = "keyword"
    ROBOT = "robot"
    STATE = "state"
    POSE = "pose"
    OBJECT = "object"
    GRIP = "grip"
    RESOURCE = "resource"
    REGION = "region"
    UNIT = "unit"
    CELL = "cell"


@dataclass(frozen=True)
class Item:
    label: str
    kind: ItemKind
    detail: str = ""


def completions(a: Analysis, line: int, column: int) -> list[Item]:
    """What fits at 1-based ``line``, ``column`` of the document (the word being typed there
    is left for the editor to match)."""
    lines = a.text.splitlines()
    here = lines[line - 1][: column - 1] if 0 < line <= len(lines) else ""
    typed = _PARTIAL.search(here)
    before = "\n".join([*lines[: line - 1], here[: typed.start() if typed else len(here)]])
    try:
        cursor = grammar_parser().parse_interactive(before)
        fed = cursor.exhaust_lexer()
        accepts = cursor.accepts()
    except UnexpectedInput:
        return _names(a, None, None) + [Item(w, ItemKind.KEYWORD) for w in sorted(keywords())]
    items = [Item(w, ItemKind.UNIT if t == "UNIT" else ItemKind.KEYWORD) for t, w in _words(accepts)]
    if "NAME" in accepts:
        items += _names(a, fed[-1] if fed else None, fed[-2] if len(fed) > 1 else None)
    return items


def _names(a: Analysis, last: Token | None, before: Token | None) -> list[Item]:
    """The names that fit after ``last`` (and ``before`` it)."""
    defined = {k: [o.key for o in a.symbols.defined(k)] for k in SymbolKind}
    robots = [Item(r, ItemKind.ROBOT, "robot") for r in _robots(a)]
    objects = [Item(o, ItemKind.OBJECT, "object") for o in defined[SymbolKind.OBJECT]]
    grips = [Item(g, ItemKind.GRIP, "grip point") for g in defined[SymbolKind.GRIP]]
    poses = [Item(p, ItemKind.POSE, "pose") for p in defined[SymbolKind.POSE]]
    states = [Item(s.rsplit("/", 1)[-1], ItemKind.STATE, "state") for s in defined[SymbolKind.STATE]]
    kind = last.type if last is not None else None
    word = str(last) if last is not None else ""
    if kind == "ARROW":
        return _unique(states)
    if kind == "DOT" and before is not None:
        return [
            Item(g.label.split(".", 1)[1], ItemKind.GRIP, "grip point")
            for g in grips
            if g.label.startswith(f"{before}.")
        ]
    if word == "to":
        return poses + grips
    if word in ("holding", "carry"):
        return objects
    if word == "teleop":
        return robots + objects
    if word == "uses" or (word == "," and _in_uses(a, last)):
        return [Item(r, ItemKind.RESOURCE, "resource") for r in defined[SymbolKind.RESOURCE]]
    if word == "cell":
        here = Path(a.path).parent
        files = sorted(p.name for p in here.glob("*.toml")) if a.path else []
        return [Item(c, ItemKind.CELL, "built-in cell") for c in sorted(CELLS)] + [
            Item(f'"{f}"', ItemKind.CELL, "cell file") for f in files
        ]
    if kind == "SENSOR" or word == "(":
        return objects + robots
    if word in ("state", "pose", "object", "region", "resource", "task", "event", "at"):
        return []  # a new name, or a number, comes next
    if last is None:
        return robots + objects + poses + _unique(states)
    return robots  # a behaviour's or a condition's robot


def _robots(a: Analysis) -> list[str]:
    if a.tree is None:
        return []
    _, ctx = a.resolved
    return list(ctx.robots)


def _in_uses(a: Analysis, comma: Token) -> bool:
    lines = a.text.splitlines()
    line = lines[comma.line - 1][: comma.column] if comma.line <= len(lines) else ""
    return bool(re.search(r"\b(uses)\b[^{}]*$", line))


def _unique(items: list[Item]) -> list[Item]:
    seen: set[str] = set()
    return [i for i in items if not (i.label in seen or seen.add(i.label))]


def _words(accepts: set[str]) -> list[tuple[str, str]]:
    """The keywords, events, units, ... among the terminals the parser accepts next."""
    out = []
    for t in sorted(accepts):
        out += [(t, w) for w in _terminal_words(t)]
    return out


@cache
def keywords() -> frozenset[str]:
    """Every reserved word of the language."""
    terminals = grammar_parser().terminals
    return frozenset(w for t in terminals for w in _terminal_words(t.name) if w.replace("_", "").isalpha())


def _terminal_words(name: str) -> list[str]:
    if name in ("NAME", "NUMBER", "STRING", "COMMENT", "WS", "$END"):
        return []
    try:
        pattern = grammar_parser().get_terminal(name).pattern
    except KeyError:
        return []
    if pattern.type == "str":
        return [pattern.value]
    alternatives = _ALTERNATIVES.match(pattern.value)
    return alternatives.group(1).split("|") if alternatives else []
