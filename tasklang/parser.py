"""Text → syntax tree, with syntax errors in words a robot programmer reads."""

from __future__ import annotations

import threading
from dataclasses import replace
from functools import cache
from importlib.resources import files
from pathlib import Path

from lark import Lark, Token, Tree, UnexpectedCharacters, UnexpectedEOF, UnexpectedInput

from tasklang import ast
from tasklang.errors import Diagnostic, TaskFileError, TaskSyntaxError

MAX_INCLUDE_DEPTH = 8

_WORDS = {
    "NAME": "a name",
    "NUMBER": "a number",
    "UNIT": "a unit (m, mm, deg, s, kg, N, ...)",
    "STRING": "a quoted title",
    "ARROW": "'->'",
    "EVENT": "an event (done, grasped, released, slip, limit, fault)",
    "SENSOR": "a sensor (internal_force, wrench)",
    "COMPARE": "a comparison (>, <, >=, <=)",
    "DIRECTION": "'down' or 'up'",
    "OUTCOME": "'success' or 'failure'",
    "ALL": "'all'",
    "ANY": "'any'",
    "$END": "the end of the file",
}


_COMMENTS: list[Token] = []  # the comments of the text `_full_parser` is reading
_FULL_LOCK = threading.Lock()


def _grammar() -> str:
    return files("tasklang").joinpath("task.lark").read_text(encoding="utf-8")


@cache
def _parser() -> Lark:
    return Lark(_grammar(), parser="lalr", propagate_positions=True, maybe_placeholders=False, cache=True)


@cache
def _dropped() -> frozenset[str]:
    """The tokens the check's parser leaves out of its tree: keywords and punctuation."""
    return frozenset(t.name for r in _parser().rules for t in r.expansion if t.is_term and t.filter_out)


def grammar_parser() -> Lark:
    """The language's LALR parser, for tools that ask it what may come next (completion)."""
    return _parser()


@cache
def _full_parser() -> Lark:
    """The same grammar, keeping every token (keywords, braces) and collecting comments: for
    tools that show or rewrite the text (the formatter, the language server)."""
    return Lark(
        _grammar(),
        parser="lalr",
        propagate_positions=True,
        maybe_placeholders=False,
        keep_all_tokens=True,
        lexer_callbacks={"COMMENT": _COMMENTS.append},
    )


def _word(terminal: str) -> str:
    if terminal in _WORDS:
        return _WORDS[terminal]
    try:
        pattern = _parser().get_terminal(terminal).pattern
    except KeyError:
        return terminal.lower()
    return f"'{pattern.value}'"


def _expected(names: set[str]) -> str:
    words = sorted({_word(n) for n in names})
    if len(words) > 8:
        words = words[:8] + ["..."]
    return ", ".join(words)


def _syntax_message(err: UnexpectedInput, text: str) -> str:
    expected = set(getattr(err, "expected", None) or getattr(err, "allowed", None) or ())
    if isinstance(err, UnexpectedCharacters):
        ch = text[err.pos_in_stream] if err.pos_in_stream < len(text) else ""
        if ch in "-=>" and "ARROW" in expected:
            return "a transition needs '->' before its target state"
        return f"unexpected character {ch!r}" + (f"; expected {_expected(expected)}" if expected else "")
    at_end = getattr(err, "token", None) is not None and err.token.type == "$END"
    if isinstance(err, UnexpectedEOF) or at_end:
        if "RBRACE" in expected:
            return "the file ends inside a block: a '}' is missing"
        return f"the file ends too early; expected {_expected(expected)}"
    token: Token = err.token
    if "ARROW" in expected and (token.type == "NAME" or token.value.startswith("=")):
        return f"a transition needs '->' before its target state, found {token.value!r}"
    if expected and expected <= {"UNIT", "NUMBER"}:
        return f"expected a number, found {token.value!r}"
    got = f"'{token.value}'" if token.type != "NAME" else f"name '{token.value}'"
    return f"unexpected {got}; expected {_expected(expected)}"


def _pos(meta_or_token) -> ast.Pos:
    m = meta_or_token
    return ast.Pos(m.line, m.column, "", m.end_line, m.end_column)


class _ToAst:
    """Lark tree → `tasklang.ast` dataclasses: one method per rule, given its node's position
    and its children built (a plain walk: Lark's `Transformer` took twice as long)."""

    def build(self, tree: Tree):
        """The syntax tree of `syntax_tree`'s tree."""
        return self._rule(tree, [self.build(c) if isinstance(c, Tree) else c for c in tree.children])

    def build_full(self, tree: Tree):
        """The same from `full_tree`'s, which keeps the keywords and punctuation the check's
        parser leaves out (and so keeps a parenthesised condition as a node of its own)."""
        dropped = _dropped()
        kids = [
            self.build_full(c) if isinstance(c, Tree) else c
            for c in tree.children
            if isinstance(c, Tree) or c.type not in dropped
        ]
        return kids[0] if tree.data == "atom" else self._rule(tree, kids)

    def _rule(self, tree: Tree, kids: list):
        try:
            return getattr(self, tree.data)(tree.meta, kids)
        except (ValueError, OverflowError) as err:  # a number too large for a float, and the like
            raise _BadValueError(tree.meta, err) from None

    def start(self, meta, items):
        return items

    def task_decl(self, meta, c):
        title = c[1][1:-1] if len(c) > 1 else None
        return ("task", str(c[0]), title, _pos(meta))

    def include_decl(self, meta, c):
        return ("include", str(c[0])[1:-1], _pos(c[0]))

    def clearance_decl(self, meta, c):
        return ("clearance", c[0])

    def resource_decl(self, meta, c):
        return ("resource", tuple((str(t), _pos(t)) for t in c))

    def uses(self, meta, c):
        return ("uses", tuple(str(t) for t in c))

    def region(self, meta, c):
        return ("region", ast.RegionDecl(str(c[0]), tuple(c[1:]), _pos(meta)))

    def parallel_decl(self, meta, c):
        state = self.state_decl(meta, [p for p in c if not (isinstance(p, tuple) and p[0] == "region")])
        regions = tuple(p[1] for p in c if isinstance(p, tuple) and p[0] == "region")
        return replace(state, regions=regions)

    def input_decl(self, meta, c):
        return ("input", str(c[0])[1:-1], _pos(c[0]))

    def teleop(self, meta, c):
        return ast.Teleop(str(c[0]), _pos(meta))

    def cell_decl(self, meta, c):
        quoted = c[0].type == "STRING"
        return ("cell", str(c[0])[1:-1] if quoted else str(c[0]), _pos(c[0]), quoted)

    def quantity(self, meta, c):
        return ast.Quantity(float(c[0]), str(c[1]) if len(c) > 1 else None, _pos(meta))

    def vector(self, meta, c):
        return ast.Vector(c[0], c[1], c[2], str(c[3]) if len(c) > 3 else None, _pos(meta))

    def facing(self, meta, c):
        return ("facing", str(c[0]))

    def yaw(self, meta, c):
        return ("yaw", c[0])

    def above(self, meta, c):
        return ("above", c[0])

    def _options(self, parts):
        return {p[0]: p[1] for p in parts if isinstance(p, tuple)}

    def world_pose(self, meta, c):
        opts = self._options(c[1:])
        return ast.WorldPose(c[0], opts.get("facing"), opts.get("yaw"), _pos(meta))

    def place_ref(self, meta, c):
        return (str(c[0]), str(c[1]) if len(c) > 1 else None)

    def relative_pose(self, meta, c):
        (name, part), opts = c[0], self._options(c[1:])
        return ast.RelativePose(name, part, opts.get("above"), _pos(meta))

    def box(self, meta, c):
        return ("box", tuple(c))

    def mass(self, meta, c):
        return ("mass", c[0])

    def placed(self, meta, c):
        return ("at", (c[0], self._options(c[1:]).get("yaw")))

    def grip_point(self, meta, c):
        opts = self._options(c[2:])
        return ("grip", ast.GripPoint(str(c[0]), c[1], opts.get("facing"), _pos(meta), opts.get("yaw")))

    def object_decl(self, meta, c):
        parts = c[1:]
        opts = {k: v for k, v in parts if k != "grip"}
        at, yaw = opts.get("at", (None, None))
        grips = tuple(v for k, v in parts if k == "grip")
        return ast.ObjectDecl(str(c[0]), opts.get("box"), opts.get("mass"), at, yaw, grips, _pos(meta))

    def pose_decl(self, meta, c):
        return ast.PoseDecl(str(c[0]), c[1], _pos(meta))

    # behaviours
    def actor(self, meta, c):
        return str(c[0])

    def timing(self, meta, c):
        return c[0]

    def hold(self, meta, c):
        return ast.Hold(c[0], _pos(meta))

    def move(self, meta, c):
        return ast.Move(c[0], c[1], c[2], _pos(meta))

    def grip(self, meta, c):
        return ast.Grip(str(c[0]), str(c[1]), str(c[2]), _pos(meta))

    def release(self, meta, c):
        return ast.Release(str(c[0]), _pos(meta))

    def coordinate(self, meta, c):
        return ast.Coordinate(tuple(str(t) for t in c[:-1]), str(c[-1]), _pos(meta))

    def carry(self, meta, c):
        return ast.Carry(str(c[0]), c[1], c[2], _pos(meta))

    # conditions and transitions
    def who(self, meta, c):
        return str(c[0])

    def happened(self, meta, c):
        who = c[0] if len(c) > 1 else None
        return ast.Happened(who, str(c[-1]), _pos(meta))

    def operator(self, meta, c):
        return ast.OperatorEvent(str(c[0]), _pos(meta))

    def sensor(self, meta, c):
        return ast.Sensor(str(c[0]), str(c[1]), str(c[2]), c[3], _pos(meta))

    def either(self, meta, c):
        return ast.Either(c[0], c[1], _pos(meta))

    def both(self, meta, c):
        return ast.Both(c[0], c[1], _pos(meta))

    def when(self, meta, c):
        return ast.When(c[0], str(c[2]), _pos(meta), _pos(c[2]))

    def confirm(self, meta, c):
        prompt = str(c[0])[1:-1] if len(c) > 2 else ""
        return ast.Confirm(prompt, str(c[-1]), _pos(meta), _pos(c[-1]))

    def after(self, meta, c):
        return ast.After(c[0], str(c[2]), _pos(meta), _pos(c[2]))

    def initial(self, meta, c):
        return ("initial", True)

    def final(self, meta, c):
        return ("final", str(c[0]) if c else "success")

    def state_decl(self, meta, c):
        opts = {p[0]: p[1] for p in c if isinstance(p, tuple) and p[0] in ("initial", "final")}
        name_i = next(i for i, p in enumerate(c) if isinstance(p, Token))
        parts = c[name_i + 1 :]
        uses = tuple(r for p in parts if isinstance(p, tuple) and p[0] == "uses" for r in p[1])
        parts = [p for p in parts if not isinstance(p, tuple)]
        behaviours = tuple(p for p in parts if not isinstance(p, ast.When | ast.After | ast.Confirm))
        transitions = tuple(p for p in parts if isinstance(p, ast.When | ast.After | ast.Confirm))
        return ast.StateDecl(
            str(c[name_i]),
            opts.get("initial", False),
            opts.get("final"),
            behaviours,
            transitions,
            _pos(meta),
            uses,
        )


class _BadValueError(Exception):
    def __init__(self, meta, err: Exception) -> None:
        self.meta, self.err = meta, err


def read_source(path: str | Path) -> str:
    p = Path(path)
    try:
        data = p.read_bytes()
    except OSError as err:
        raise TaskFileError([Diagnostic(str(path), 1, 1, f"cannot read the file: {err.strerror}")]) from err
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as err:
        line = data[: err.start].count(b"\n") + 1
        raise TaskFileError([Diagnostic(str(path), line, 1, "the file is not UTF-8 text")]) from err


def syntax_tree(text: str, path: str = "<task>") -> Tree:
    """Lark's tree of ``text`` (its named tokens, with positions); `TaskSyntaxError` on failure."""
    try:
        return _parser().parse(text)
    except UnexpectedInput as err:
        raise _located(err, text, path) from None


def full_tree(text: str, path: str = "<task>") -> tuple[Tree, list[Token]]:
    """Lark's tree of ``text`` with every token, and its comments, in order; `TaskSyntaxError`
    on failure."""
    with _FULL_LOCK:
        _COMMENTS.clear()
        try:
            tree = _full_parser().parse(text)
        except UnexpectedInput as err:
            raise _located(err, text, path) from None
        return tree, list(_COMMENTS)


def _located(err: UnexpectedInput, text: str, path: str) -> TaskSyntaxError:
    """A syntax error, located and worded."""
    lines = text.splitlines()
    line, col = max(err.line, 1), max(err.column, 1)
    end_line, end_col = line, col + 1
    token = getattr(err, "token", None)
    if isinstance(token, Token) and token.end_line is not None and token.type != "$END":
        end_line, end_col = token.end_line, token.end_column
    if isinstance(err, UnexpectedEOF) or err.line < 0:
        line = end_line = max(len(lines), 1)
        col = len(lines[-1]) + 1 if lines else 1
        end_col = col
    src = lines[line - 1] if 0 < line <= len(lines) else ""
    message = _syntax_message(err, text)
    return TaskSyntaxError([Diagnostic(path, line, col, message, src, end_line, end_col)])


def parse(
    text: str, path: str = "<task>", *, tree: Tree | None = None, _including: tuple[str, ...] = ()
) -> ast.TaskFile:
    """Parse ``.task`` source, and the files it includes (relative to its own directory);
    `TaskSyntaxError` or `TaskFileError` with a located, worded message on failure.  ``tree``:
    `full_tree`'s of ``text``, when a tool has it already (not parsed again)."""
    if "\x00" in text:
        line = text[: text.index("\x00")].count("\n") + 1
        raise TaskSyntaxError([Diagnostic(path, line, 1, "the file contains binary data (a NUL byte)")])
    lines = text.splitlines()
    try:
        items = _ToAst().build(syntax_tree(text, path)) if tree is None else _ToAst().build_full(tree)
    except _BadValueError as bad:
        line, col = getattr(bad.meta, "line", 1), getattr(bad.meta, "column", 1)
        src = lines[line - 1] if 0 < line <= len(lines) else ""
        msg = f"cannot read this value: {bad.err}"
        raise TaskSyntaxError([Diagnostic(path, line, col, msg, src)]) from None
    out = _assemble(items, text, path)
    for _, name, pos in (i for i in items if isinstance(i, tuple) and i[0] == "include"):
        out = _merge(out, _included(name, pos, path, lines, _including))
    return out


def _included(
    name: str, pos: ast.Pos, path: str, lines: list[str], including: tuple[str, ...]
) -> ast.TaskFile:
    """The file ``name`` that ``path`` includes at ``pos``, parsed, its positions naming it."""

    def fail(message: str) -> TaskFileError:
        return TaskFileError([Diagnostic(path, pos.line, pos.column, message, lines[pos.line - 1])])

    base = Path(path).parent if path != "<task>" else Path.cwd()
    target = base / name
    chain = (*including, str(Path(path).resolve()))
    if str(target.resolve()) in chain:
        raise fail(f"'{name}' includes itself (through {' -> '.join(Path(c).name for c in chain)})")
    if len(chain) > MAX_INCLUDE_DEPTH:
        raise fail(f"includes nest deeper than {MAX_INCLUDE_DEPTH} files")
    if not target.is_file():
        raise fail(f"cannot include '{name}': no such file in {base}")
    sub = parse(read_source(target), str(target), _including=chain)
    if sub.name is not None:
        raise fail(
            f"'{name}' has its own 'task' line: an included file only declares objects, poses and states"
        )
    return _relocate(sub, str(target))


def _relocate(sub: ast.TaskFile, file: str) -> ast.TaskFile:
    """A copy of ``sub`` whose positions without a file are in ``file``."""

    def there(p: ast.Pos) -> ast.Pos:
        return p if p.file else replace(p, file=file)

    parts = ("cell_pos", "resources", "objects", "poses", "states")
    return replace(sub, **{k: ast.map_positions(getattr(sub, k), there) for k in parts})


def _merge(tree: ast.TaskFile, sub: ast.TaskFile) -> ast.TaskFile:
    """What ``sub`` declares, added to ``tree`` (which keeps its own cell if it names one)."""
    if tree.cell is not None and sub.cell is not None and sub.cell != tree.cell:
        p = sub.cell_pos
        message = f"uses cell '{sub.cell}', but the including file uses '{tree.cell}'"
        src = sub.line(p.line, "" if p.file == sub.path else p.file)
        raise TaskFileError([Diagnostic(p.file, p.line, p.column, message, src)])
    return replace(
        tree,
        cell=tree.cell or sub.cell,
        cell_pos=tree.cell_pos or sub.cell_pos,
        cell_file=tree.cell_file if tree.cell is not None else sub.cell_file,
        resources=tree.resources + sub.resources,
        objects=tree.objects + sub.objects,
        poses=tree.poses + sub.poses,
        states=tree.states + sub.states,
        included={**tree.included, sub.path: sub.lines, **sub.included},
    )


def _assemble(items: list, text: str, path: str) -> ast.TaskFile:
    task = next((i for i in items if isinstance(i, tuple) and i[0] == "task"), None)
    cells = [i for i in items if isinstance(i, tuple) and i[0] == "cell"]
    given = next((i for i in items if isinstance(i, tuple) and i[0] == "input"), None)
    cell = cells[0] if cells else None
    return ast.TaskFile(
        path=path,
        source=text,
        name=task[1] if task else None,
        title=task[2] if task else None,
        cell=cell[1] if cell else None,
        cell_pos=cell[2] if cell else None,
        cell_file=cell[3] if cell else False,
        resources=tuple(r for i in items if isinstance(i, tuple) and i[0] == "resource" for r in i[1]),
        objects=tuple(i for i in items if isinstance(i, ast.ObjectDecl)),
        poses=tuple(i for i in items if isinstance(i, ast.PoseDecl)),
        states=tuple(i for i in items if isinstance(i, ast.StateDecl)),
        lines=tuple(text.splitlines()),
        input=(given[1], given[2]) if given else None,
        clearance=next((i[1] for i in items if isinstance(i, tuple) and i[0] == "clearance"), None),
    )
