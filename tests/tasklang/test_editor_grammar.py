"""The VS Code extension's TextMate grammar knows every word of the language, and colours them."""

import json
import re
from pathlib import Path

import pytest

from tasklang.lsp.complete import keywords
from tasklang.parser import full_tree

ROOT = Path(__file__).resolve().parents[2]
GRAMMAR = json.loads((ROOT / "editors/vscode/syntaxes/task.tmLanguage.json").read_text())
EXAMPLES = sorted((ROOT / "examples").glob("*.task"))


def _patterns(node: dict) -> list[dict]:
    """The grammar's match rules, includes expanded, in the order TextMate tries them."""
    out = []
    for p in node["patterns"]:
        if "include" in p:
            rule = GRAMMAR["repository"][p["include"].lstrip("#")]
            out += _patterns(rule) if "patterns" in rule else [rule]
        else:
            out += _patterns(p) if "patterns" in p else [p]
    return out


RULES = [(re.compile(r["match"]), r) for r in _patterns(GRAMMAR)]


def _scopes(line: str) -> dict[int, str]:
    """Column → the scope TextMate gives the text there (the earliest match wins, then the
    first rule)."""
    out, at = {}, 0
    while at < len(line):
        found = [(m.start(), i, m) for i, (rx, _) in enumerate(RULES) if (m := rx.search(line, at))]
        if not found:
            break
        _, i, m = min(found, key=lambda f: (f[0], f[1]))
        rule = RULES[i][1]
        groups = [
            (m.start(g), m.end(g), rule["captures"][str(g)]["name"])
            for g in range(1, (m.lastindex or 0) + 1)
            if "captures" in rule and m.start(g) >= 0
        ]
        for s, e, name in groups or [(m.start(), m.end(), rule["name"])]:
            for c in range(s, e):
                out[c] = name
        at = max(m.end(), at + 1)
    return out


def test_the_grammar_names_every_reserved_word_of_the_language_and_no_other():
    words = set()
    for rx, _ in RULES:
        for group in re.findall(r"\\b\(([\w|]+)\)", rx.pattern) + re.findall(
            r"\(\?:\\s\*\(([\w|]+)\)", rx.pattern
        ):
            words |= set(group.split("|"))
    assert words == keywords()


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_every_keyword_number_and_comment_of_the_examples_is_coloured(path):
    text = path.read_text()
    tree, comments = full_tree(text, str(path))
    lines = text.splitlines()
    scopes = {n: _scopes(line) for n, line in enumerate(lines, 1)}
    coloured = 0
    for t in [*tree.scan_values(lambda v: hasattr(v, "type")), *comments]:
        if t.type in ("NAME", "LBRACE", "RBRACE", "LPAR", "RPAR", "COMMA", "DOT", "EQUAL"):
            continue
        scope = scopes[t.line].get(t.column - 1)
        assert scope is not None, f"{path.name}:{t.line}:{t.column}: {t.type} {t!s} is not coloured"
        expected = {
            "COMMENT": "comment.",
            "NUMBER": "constant.numeric",
            "STRING": "string.",
            "UNIT": "keyword.other.unit",
        }
        assert scope.startswith(expected.get(t.type, "")), (t, scope)
        coloured += 1
    assert coloured > 50
