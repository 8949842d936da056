"""Every name in a ``.task`` file, where it is defined and where it is used: what an editor's
go-to-definition, find-references, rename, outline and hover are answered from."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from enum import Enum

from lark import Token, Tree


class SymbolKind(Enum):
    STATE = "state"
    REGION = "region"
    POSE = "pose"
    OBJECT = "object"
    GRIP = "grip"
    RESOURCE = "resource"
    ROBOT = "robot"
    CELL = "cell"
    INCLUDE = "include"
    QUANTITY = "quantity"


@dataclass(frozen=True)
class Span:
    """A stretch of text: 1-based line and column of its start, and the column after its end."""

    line: int
    column: int
    end_line: int
    end_column: int

    @staticmethod
    def of(node: Token | Tree) -> Span:
        m = node if isinstance(node, Token) else node.meta
        return Span(m.line, m.column, m.end_line, m.end_column)

    def contains(self, line: int, column: int) -> bool:
        return (self.line, self.column) <= (line, column) <= (self.end_line, self.end_column)


@dataclass(frozen=True)
class Occurrence:
    """One name as written: what it names (``key`` tells apart a region's state from another's,
    and gives a grip with its object: ``beam.left``), and whether it is the definition."""

    kind: SymbolKind
    key: str
    name: str
    span: Span
    definition: bool = False


@dataclass(frozen=True)
class Outline:
    """A declaration as an editor's outline shows it: the whole of it, its name, what it holds."""

    kind: SymbolKind
    name: str
    span: Span
    name_span: Span
    children: tuple[Outline, ...] = ()


@dataclass
class SymbolIndex:
    occurrences: list[Occurrence] = field(default_factory=list)
    outline: list[Outline] = field(default_factory=list)

    def at(self, line: int, column: int) -> Occurrence | None:
        """The name under the cursor (a cursor just after a name is on it)."""
        return next((o for o in self.occurrences if o.span.contains(line, column)), None)

    def definition(self, o: Occurrence) -> Occurrence | None:
        return next((d for d in self.occurrences if d.definition and _same(d, o)), None)

    def references(self, o: Occurrence, with_definition: bool = True) -> list[Occurrence]:
        return [r for r in self.occurrences if _same(r, o) and (with_definition or not r.definition)]

    def defined(self, kind: SymbolKind) -> list[Occurrence]:
        return [o for o in self.occurrences if o.definition and o.kind is kind]


def _same(a: Occurrence, b: Occurrence) -> bool:
    return a.kind is b.kind and a.key == b.key


def index(tree: Tree) -> SymbolIndex:
    """The names of a tree from `tasklang.parser.full_tree`."""
    walk = _Walk()
    for item in tree.children:
        walk.item(item)
    walk.resolve()
    return SymbolIndex(sorted(walk.found, key=lambda o: (o.span.line, o.span.column)), walk.outline)


def _names(node: Tree) -> list[Token]:
    return [c for c in node.children if isinstance(c, Token) and c.type == "NAME"]


def tokens(node: Tree) -> Iterator[Token]:
    """Every token of ``node``, in order."""
    for c in node.children:
        if isinstance(c, Token):
            yield c
        else:
            yield from tokens(c)


class _Walk:
    def __init__(self) -> None:
        self.found: list[Occurrence] = []
        self.outline: list[Outline] = []
        self.state_keys: set[str] = set()
        self.objects: set[str] = set()
        self.pending: list[tuple[str, Token, str]] = []  # (what, token, scope): resolved at the end

    def add(self, kind: SymbolKind, token: Token, key: str | None = None, definition: bool = False) -> None:
        self.found.append(Occurrence(kind, key or str(token), str(token), Span.of(token), definition))

    # -- declarations -------------------------------------------------------------
    def item(self, node: Tree) -> None:
        rule = node.data
        if rule in ("state_decl", "parallel_decl"):
            self.outline.append(self.state(node, ""))
        elif rule == "object_decl":
            self.outline.append(self.object(node))
        elif rule == "pose_decl":
            (name,) = _names(node)[:1]
            self.add(SymbolKind.POSE, name, definition=True)
            self.outline.append(Outline(SymbolKind.POSE, str(name), Span.of(node), Span.of(name)))
            self.parts(node, "")
        elif rule == "resource_decl":
            for name in _names(node):
                self.add(SymbolKind.RESOURCE, name, definition=True)
                self.outline.append(Outline(SymbolKind.RESOURCE, str(name), Span.of(name), Span.of(name)))
        elif rule == "cell_decl":
            names = _names(node)
            if names:
                self.add(SymbolKind.CELL, names[0])
            else:  # use cell "FILE.toml"
                text = next(t for t in node.children if isinstance(t, Token) and t.type == "STRING")
                self.add(SymbolKind.CELL, text, key=str(text)[1:-1])
        elif rule == "include_decl":
            text = next(t for t in node.children if isinstance(t, Token) and t.type == "STRING")
            self.add(SymbolKind.INCLUDE, text, key=str(text)[1:-1])
        else:
            self.parts(node, "")

    def object(self, node: Tree) -> Outline:
        name = _names(node)[0]
        self.objects.add(str(name))
        self.add(SymbolKind.OBJECT, name, definition=True)
        grips = []
        for part in node.children:
            if isinstance(part, Tree) and part.data == "grip_point":
                g = _names(part)[0]
                self.add(SymbolKind.GRIP, g, key=f"{name}.{g}", definition=True)
                grips.append(Outline(SymbolKind.GRIP, str(g), Span.of(part), Span.of(g)))
            if isinstance(part, Tree):
                self.parts(part, "")
        return Outline(SymbolKind.OBJECT, str(name), Span.of(node), Span.of(name), tuple(grips))

    def state(self, node: Tree, scope: str) -> Outline:
        name = _names(node)[0]
        key = f"{scope}{name}"
        self.state_keys.add(key)
        self.add(SymbolKind.STATE, name, key=key, definition=True)
        children = []
        for part in node.children:
            if isinstance(part, Tree) and part.data == "region":
                children.append(self.region(part, f"{key}/"))
            elif isinstance(part, Tree):
                self.parts(part, scope, key)
        return Outline(SymbolKind.STATE, str(name), Span.of(node), Span.of(name), tuple(children))

    def region(self, node: Tree, parallel: str) -> Outline:
        name = _names(node)[0]
        self.add(SymbolKind.REGION, name, key=f"{parallel}{name}", definition=True)
        scope = f"{parallel}{name}/"
        states = [self.state(s, scope) for s in node.children if isinstance(s, Tree)]
        return Outline(SymbolKind.REGION, str(name), Span.of(node), Span.of(name), tuple(states))

    # -- uses ---------------------------------------------------------------------
    def parts(self, node: Tree, scope: str, state: str = "") -> None:
        """The names used in a behaviour, transition, pose or condition (``scope``: the region
        the state is in, whose states its transitions name first; ``state``: the state's key,
        whose regions 'finished' names)."""
        rule, names = node.data, _names(node)
        if rule == "uses":
            for n in names:
                self.add(SymbolKind.RESOURCE, n)
        elif rule in ("actor", "release"):
            for n in names:
                self.add(SymbolKind.ROBOT, n)
        elif rule == "grip" and len(names) == 3:
            robot, obj, grip = names
            self.add(SymbolKind.ROBOT, robot)
            self.add(SymbolKind.OBJECT, obj)
            self.add(SymbolKind.GRIP, grip, key=f"{obj}.{grip}")
        elif rule == "coordinate":
            for n in names[:-1]:
                self.add(SymbolKind.ROBOT, n)
            self.add(SymbolKind.OBJECT, names[-1])
        elif rule == "carry":
            self.add(SymbolKind.OBJECT, names[0])
        elif rule == "place_ref":
            if len(names) == 2:
                self.add(SymbolKind.OBJECT, names[0])
                self.add(SymbolKind.GRIP, names[1], key=f"{names[0]}.{names[1]}")
            else:
                self.pending.append(("pose", names[0], scope))
        elif rule == "teleop":
            self.pending.append(("robot or object", names[0], scope))
        elif rule in ("when", "after", "confirm"):
            self.pending.append(("state", names[-1], scope))
        elif rule == "sensor":
            sensor = next(t for t in node.children if isinstance(t, Token) and t.type == "SENSOR")
            kind = SymbolKind.OBJECT if str(sensor) == "internal_force" else SymbolKind.ROBOT
            self.add(kind, names[0])
        elif rule == "happened":
            who = next((c for c in node.children if isinstance(c, Tree) and c.data == "who"), None)
            event = next(t for t in tokens(node) if t.type == "EVENT")
            for n in _names(who) if who is not None else ():
                if str(event) == "finished":
                    self.add(SymbolKind.REGION, n, key=f"{state}/{n}")
                else:
                    self.add(SymbolKind.ROBOT, n)
        elif rule == "quantity":
            text = " ".join(tokens(node))  # "2 s": the number, then its unit if it has one
            self.found.append(Occurrence(SymbolKind.QUANTITY, text, text, Span.of(node)))
            return
        for child in node.children:
            if isinstance(child, Tree):
                self.parts(child, scope, state)

    def resolve(self) -> None:
        for what, token, scope in self.pending:
            if what == "state":
                key = f"{scope}{token}"
                self.add(SymbolKind.STATE, token, key=key if key in self.state_keys else str(token))
            elif what == "pose":
                self.add(SymbolKind.POSE, token)
            else:
                self.add(SymbolKind.OBJECT if str(token) in self.objects else SymbolKind.ROBOT, token)
