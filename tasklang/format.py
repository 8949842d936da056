"""One canonical layout for ``.task`` files (`smart fmt`, and an editor's "format document"):
each declaration and each part of a block on its own line, four spaces a level, one space
between words, comments kept where they were, blank lines kept (one at most).  A block of one
short part stays on one line.  Formatting twice gives the same text, and the same program."""

from __future__ import annotations

from lark import Token, Tree

from tasklang import ast
from tasklang.errors import Diagnostic, TaskError
from tasklang.parser import full_tree, parse
from tasklang.symbols import tokens

INDENT = "    "
WIDTH = 100  # a one-part block longer than this is written over three lines
BLOCKS = {"object_decl", "state_decl", "parallel_decl", "region"}
_NO_SPACE_BEFORE = {",", ")", "."}
_NO_SPACE_AFTER = {"(", "."}


class TaskFormatError(TaskError):
    """The formatter would have changed what the file means (a bug: the file is left as it was)."""


def format_source(text: str, path: str = "<task>") -> str:
    """``text`` laid out canonically; `TaskSyntaxError` if it does not parse."""
    tree, comments = full_tree(text, path)
    out = _Layout(text, comments).render(tree)
    if _meaning(parse(out, path)) != _meaning(parse(text, path)):
        where = Diagnostic(path, 1, 1, "formatting would change what this file means; it was left as it is")
        raise TaskFormatError([where])
    return out


def _join(words: list[Token]) -> str:
    out: list[str] = []
    for i, t in enumerate(words):
        before = words[i - 1] if i else None
        if before is not None and not (
            t in _NO_SPACE_BEFORE or before in _NO_SPACE_AFTER or (t == "(" and before.type == "SENSOR")
        ):
            out.append(" ")
        out.append(str(t))
    return "".join(out)


class _Layout:
    def __init__(self, text: str, comments: list[Token]) -> None:
        self.blank = [not line.strip() for line in text.splitlines()]
        self.comments = list(comments)
        self.lines: list[str] = []
        self.last = 0  # the source line of what was written last
        self.code_end: dict[int, int] = {}

    def render(self, tree: Tree) -> str:
        for t in tokens(tree):  # where each line's code ends: a comment after it is that code's
            self.code_end[t.end_line] = t.end_column
        for item in tree.children:
            self.node(item, 0)
        self.leading(10**9, 0)
        return "\n".join(self.lines).rstrip("\n") + "\n" if self.lines else ""

    # -- comments and blank lines ---------------------------------------------------
    def gap(self, line: int, opening: bool) -> None:
        """One blank line where the source had one or more since what was written last (none
        first thing in a block)."""
        if self.lines and not opening and any(self.blank[self.last : line - 1]):
            self.lines.append("")

    def leading(self, line: int, depth: int, opening: bool = False) -> bool:
        """The comments on their own lines before source line ``line``, at ``depth``; whether
        nothing was written (still the first thing in the block)."""
        while self.comments and self.comments[0].line < line:
            c = self.comments.pop(0)
            self.gap(c.line, opening)
            opening = False
            self.lines.append(INDENT * depth + str(c).rstrip())
            self.last = c.line
        return opening

    def trailing(self, last: Token) -> str:
        """The comment after ``last`` at the end of its line, if nothing else comes between."""
        c = self.comments[0] if self.comments else None
        if c is None or c.line != last.end_line or self.code_end.get(c.line) != last.end_column:
            return ""
        return "  " + str(self.comments.pop(0)).rstrip()

    def write(self, words: list[Token], depth: int, opening: bool = False) -> None:
        first, last = words[0], words[-1]
        self.gap(first.line, self.leading(first.line, depth, opening))
        for c in [c for c in self.comments if first.line <= c.line < last.line]:
            self.comments.remove(c)  # a comment inside a part written on one line goes above it
            self.lines.append(INDENT * depth + str(c).rstrip())
        self.lines.append(INDENT * depth + _join(words) + self.trailing(last))
        self.last = last.end_line

    # -- declarations ---------------------------------------------------------------
    def node(self, node: Tree | Token, depth: int, opening: bool = False) -> None:
        if isinstance(node, Tree) and node.data in BLOCKS:
            self.block(node, depth, opening)
        else:
            self.write(list(tokens(node)) if isinstance(node, Tree) else [node], depth, opening)

    def block(self, node: Tree, depth: int, opening: bool) -> None:
        kids = node.children
        brace = next(i for i, c in enumerate(kids) if isinstance(c, Token) and c.type == "LBRACE")
        head = [t for c in kids[:brace] for t in (tokens(c) if isinstance(c, Tree) else [c])]
        parts, close = kids[brace + 1 : -1], kids[-1]
        one = self.one_line([*head, kids[brace]], parts, close, depth)
        if one is not None:
            self.write(one, depth, opening)
            return
        self.write([*head, kids[brace]], depth, opening)
        for i, part in enumerate(parts):
            self.node(part, depth + 1, opening=i == 0)
        self.leading(close.line, depth + 1, opening=not parts)
        self.lines.append(INDENT * depth + "}" + self.trailing(close))
        self.last = close.line

    def one_line(self, head: list[Token], parts, close: Token, depth: int) -> list[Token] | None:
        """The block's words on one line, if it has one short part and no comment inside."""
        if len(parts) != 1 or (isinstance(parts[0], Tree) and parts[0].data in BLOCKS):
            return None
        start, end = head[0].line, close.line
        if any(start <= c.line <= end for c in self.comments if c.line != end or c.column < close.column):
            return None
        words = [*head, *tokens(parts[0]), close]
        text = _join(words)
        return words if len(INDENT * depth) + len(text) + 2 <= WIDTH else None


def _meaning(tree: ast.TaskFile) -> tuple:
    """A syntax tree without its positions and text: what two layouts of a file share."""
    kept = ("name", "title", "cell", "resources", "objects", "poses", "states", "input", "clearance")
    return tuple(ast.map_positions(getattr(tree, k), lambda p: None) for k in kept)
