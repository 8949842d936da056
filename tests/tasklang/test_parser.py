"""The parser's two trees (the check's, and the tools' one with every token) give one syntax tree."""

from pathlib import Path

import pytest
from task_sources import BASE, PARALLEL

import tasklang
from tasklang.bench import generated_task
from tasklang.parser import full_tree

EXAMPLES = sorted((Path(__file__).resolve().parents[2] / "examples").glob("*.task"))
SOURCES = {
    **{p.name: (p.read_text(), str(p)) for p in EXAMPLES},
    "base": (BASE, "base.task"),
    "regions": (PARALLEL, "bin.task"),
    "parentheses": (BASE.replace("when all grasped", "when (all grasped or fault) and event go"), "p.task"),
    "generated": (generated_task(50, busy=True), "g.task"),
}


@pytest.mark.parametrize("name", sorted(SOURCES))
def test_the_syntax_tree_from_the_full_tree_is_the_checks_own(name):
    text, path = SOURCES[name]
    assert tasklang.parse(text, path, tree=full_tree(text, path)[0]) == tasklang.parse(text, path)
