"""Dependencies run one way, tasks → tasklang → smart, and the controller and the language talk
to a cell through `smart.workcell` and `smart.cells`, never to the simulator in `smart.sim`."""

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _imports(package: str) -> dict[str, set[str]]:
    """Each module of ``package`` → the modules it imports (at the top or inside a function)."""
    out = {}
    for path in sorted((ROOT / package).rglob("*.py")):
        names = set()
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                names.update(a.name for a in node.names)
            elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                names.add(node.module)
        out[str(path.relative_to(ROOT))] = names
    return out


@pytest.mark.parametrize(
    ("package", "forbidden"),
    [
        ("tasks", ("smart.sim",)),
        ("tasklang", ("tasks", "smart.sim")),
        ("smart", ("tasks", "tasklang")),
        ("smart/sim", ("smart.operator",)),  # the simulator reads no operator: the cell's keys go to one
        ("smart/operator", ("smart.sim",)),  # an operator's input knows no simulator
    ],
)
def test_a_package_imports_nothing_it_must_not(package, forbidden):
    wrong = {
        module: sorted(n for n in names if n.split(".")[0] in forbidden or n.startswith(forbidden))
        for module, names in _imports(package).items()
    }
    assert {m: n for m, n in wrong.items() if n} == {}


def _module_graph() -> dict[str, set[str]]:
    """Each module of the three packages → the modules of theirs it imports, at the top or in a
    function; an import for type hints only (under ``if TYPE_CHECKING:``) runs never and is not
    counted.  ``from a.b import c`` names ``a.b.c`` when that is a module, else ``a.b``."""
    files = {}
    for package in ("smart", "tasklang", "tasks"):
        for path in (ROOT / package).rglob("*.py"):
            parts = path.relative_to(ROOT).with_suffix("").parts
            files[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path

    def known(name: str) -> str | None:
        while name and name not in files:
            name = name.rpartition(".")[0]
        return name or None

    graph = {}
    for module, path in files.items():
        tree = ast.parse(path.read_text(), str(path))
        hints = {
            id(n)
            for node in ast.walk(tree)
            if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test)
            for n in ast.walk(node)
        }
        names = set()
        for node in ast.walk(tree):
            if id(node) in hints:
                continue
            if isinstance(node, ast.Import):
                names.update(known(a.name) for a in node.names)
            elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                names.update(known(f"{node.module}.{a.name}") for a in node.names)
        graph[module] = {n for n in names if n and n != module}
    return graph


def _circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The import circles: each set of modules that import one another, round (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            circle = []
            while not circle or circle[-1] != v:
                circle.append(stack.pop())
                on_stack.discard(circle[-1])
            if len(circle) > 1:
                found.append(sorted(circle))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def test_no_module_imports_one_that_imports_it_back():
    """Imports run one way inside the packages too: a module kind's module reads its kernel's
    layouts, never the other way round; no circle of any length."""
    assert _circles(_module_graph()) == []


def test_the_circle_finder_finds_a_circle():
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
    assert _circles(graph) == [["a", "b", "c"]]
