"""One open ``.task`` document, analysed: its diagnostics (every error `smart check` finds),
its names (`tasklang.symbols`), and what hover needs (the cell, objects, poses)."""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import pinocchio as pin

from tasklang import ast
from tasklang import program as prog
from tasklang.check import check
from tasklang.checker import Checker
from tasklang.context import Context
from tasklang.errors import Diagnostic, TaskError
from tasklang.parser import full_tree, parse
from tasklang.places import declared, target_W
from tasklang.reach import TOLERANCE_M, ReachCache
from tasklang.symbols import Span, SymbolIndex, SymbolKind, index

_WORD = re.compile(r"[A-Za-z0-9_.]+|->|\S")


@dataclass
class Analysis:
    path: str
    text: str
    diagnostics: list[tuple[Span, str]] = field(default_factory=list)
    symbols: SymbolIndex = field(default_factory=SymbolIndex)
    tree: ast.TaskFile | None = None  # None: it does not parse
    program: prog.Program | None = None  # None: it has errors
    reaches: ReachCache = field(default_factory=ReachCache)

    @cached_property
    def resolved(self) -> tuple[Checker, Context]:
        """The file's cell, objects and poses resolved as the checker does (errors ignored),
        once per analysis."""
        assert self.tree is not None
        c = Checker(self.tree)
        cell = c.cell()
        objects = c.objects()
        poses = c.poses(objects)
        ctx = Context(cell, [r.name for r in cell.robots], objects, poses, [], [])
        return c, ctx

    def pose_W(self, name: str) -> pin.SE3 | None:
        """Where the tool goes for the named pose, in the world (None: not known here)."""
        if self.tree is None:
            return None
        c, ctx = self.resolved
        pose = ctx.poses.get(name)
        target = c.tool_target(pose, ctx) if pose is not None else None
        return target_W(target, ctx.objects, declared(ctx.objects)) if target is not None else None

    def reaching(self, X_W: pin.SE3) -> list[str]:
        """The cell's robots that can put their tool at ``X_W`` from their start joints."""
        _, ctx = self.resolved
        reach = self.reaches.of(ctx.cell)
        return [r for r in ctx.robots if reach.miss_m(r, X_W) <= TOLERANCE_M]


def analyse(path: str, text: str, reaches: ReachCache, before: Analysis | None = None) -> Analysis:
    """Parse and check ``text`` (the document at ``path``), keeping what can be kept of each.
    While the text does not parse (mid-word, say), the names are those of ``before``."""
    a = Analysis(path, text, reaches=reaches)
    try:
        tree, _ = full_tree(text, path)
    except TaskError as err:
        a.diagnostics = [_located(d, a) for d in err.diagnostics]
        if before is not None:
            a.symbols, a.tree = before.symbols, before.tree
        return a
    a.symbols = index(tree)
    try:
        a.tree = parse(text, path, tree=tree)
        a.program = check(a.tree, reaches=reaches)
    except TaskError as err:
        a.diagnostics = [_located(d, a) for d in err.diagnostics]
    return a


def _located(d: Diagnostic, a: Analysis) -> tuple[Span, str]:
    """A diagnostic's span in this document; one in an included file is shown at its include."""
    if d.file != a.path:
        line = _include_line(a, d.file)
        return Span(line, 1, line, 1 + len(_line(a.text, line))), f"in {d.file}:{d.line}: {d.message}"
    if d.end_line:
        return Span(d.line, d.column, d.end_line, d.end_column), d.message
    word = _WORD.match(_line(a.text, d.line), d.column - 1)
    end = word.end() + 1 if word else d.column + 1
    return Span(d.line, d.column, d.line, end), d.message


def _line(text: str, n: int) -> str:
    lines = text.splitlines()
    return lines[n - 1] if 0 < n <= len(lines) else ""


def _include_line(a: Analysis, file: str) -> int:
    """The line of the include that names ``file`` (by its name), else the first line."""
    name = Path(file).name
    includes = (o for o in a.symbols.occurrences if o.kind is SymbolKind.INCLUDE)
    return next((o.span.line for o in includes if Path(o.key).name == name), 1)
