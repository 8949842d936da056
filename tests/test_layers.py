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
