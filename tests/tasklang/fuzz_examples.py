"""Random damage to the examples gives a valid program or a located error, never a traceback or
a hang, in `smart check` as in an editor (formatting, the language server's analysis, hover,
completion).  How many inputs were tried is printed at the end of the test run.  Not collected by the
suite itself: `test_fuzz.py` runs it in a pytest of its own and checks that count."""

import re
import signal
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from task_sources import BASE

import tasklang
from tasklang.format import format_source
from tasklang.lsp.complete import completions
from tasklang.lsp.document import analyse
from tasklang.lsp.hover import hover_text
from tasklang.parser import full_tree
from tasklang.reach import ReachCache

HERE = Path(__file__).parents[2] / "examples"
EXAMPLES = {p.name: p.read_text() for p in sorted(HERE.glob("*.task"))}
FUZZ = str(HERE / "fuzz.task")  # where the damaged files say they are: their cell files are found
SOURCES = {"base": BASE, **EXAMPLES}
UNITS = ["s", "ms", "m", "mm", "kg", "g", "N", "deg", "rad", "m/s", "furlong"]
HUGE = ["1e308", "1e400", "-1e18", "0", "-0.0", "nan", "inf", "123456789012345678901234567890"]
PER_INPUT_S = 10  # a hang fails the test instead of stalling the run
TRIED = {"inputs": 0, "valid": 0, "errors": 0}


def _tokens(text: str) -> list[str]:
    return re.findall(r"\s+|[A-Za-z_][\w.]*|-?\d+(?:\.\d+)?|\S", text)


@st.composite
def damaged(draw) -> str:
    """One example with 1–4 of: a deleted token, two tokens swapped, one name replaced by another
    name of the file, a unit replaced, a number made huge, unicode or binary junk; or nothing."""
    kind = draw(st.sampled_from(["mutate"] * 8 + ["empty", "binary"]))
    if kind == "empty":
        return draw(st.sampled_from(["", " ", "\n\n", "\ufeff"]))
    if kind == "binary":
        return draw(st.binary(min_size=1, max_size=200)).decode("latin-1")
    words = _tokens(SOURCES[draw(st.sampled_from(sorted(SOURCES)))])
    names = sorted({w for w in words if w[:1].isalpha()})
    for _ in range(draw(st.integers(1, 4))):
        i = draw(st.integers(0, len(words) - 1))
        action = draw(st.sampled_from(["delete", "swap", "name", "unit", "number", "unicode"]))
        if action == "delete":
            del words[i]
        elif action == "swap":
            j = draw(st.integers(0, len(words) - 1))
            words[i], words[j] = words[j], words[i]
        elif action == "name":
            words[i] = draw(st.sampled_from(names))
        elif action == "unit":
            words[i] = draw(st.sampled_from(UNITS))
        elif action == "number":
            words[i] = draw(st.sampled_from(HUGE))
        else:
            words[i] = draw(st.text(min_size=1, max_size=6))
    return "".join(words)


REACHES = ReachCache()


def _in_an_editor(source: str) -> None:
    """What an editor asks of the same text: formatting (the same program, or the syntax error),
    the language server's analysis, hover on every name, completion at the end."""
    try:
        once = format_source(source, FUZZ)
        assert format_source(once, FUZZ) == once
    except tasklang.TaskError:
        pass
    try:  # the tools' tree gives the check's syntax tree
        expected = tasklang.parse(source, FUZZ)
    except tasklang.TaskError:
        pass
    else:
        assert tasklang.parse(source, FUZZ, tree=full_tree(source, FUZZ)[0]) == expected
    a = analyse(FUZZ, source, REACHES)
    assert all(span.line >= 1 and message for span, message in a.diagnostics)
    for o in a.symbols.occurrences:
        hover_text(a, o)
    lines = source.splitlines() or [""]
    completions(a, len(lines), len(lines[-1]) + 1)


def _alarm(signum, frame):
    raise TimeoutError(f"parse + check took more than {PER_INPUT_S} s")


@settings(
    max_examples=300,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow],
)
@given(damaged())
def test_damaged_files_give_located_errors_not_tracebacks(source):
    TRIED["inputs"] += 1
    old = signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(PER_INPUT_S)
    try:
        try:
            tasklang.check(tasklang.parse(source, FUZZ))
            TRIED["valid"] += 1
        except tasklang.TaskError as err:
            TRIED["errors"] += 1
            assert err.diagnostics
            for d in err.diagnostics:
                assert str(d).startswith(f"{FUZZ}:{d.line}:{d.column}: error: ")
                assert d.line >= 1 and d.column >= 1 and d.message
        _in_an_editor(source)
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)
