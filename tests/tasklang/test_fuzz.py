"""Random damage to a valid file gives a located error or a valid program, never a crash."""

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from task_sources import BASE

import tasklang

TOKENS = BASE.split()


@st.composite
def damaged(draw) -> str:
    words = list(TOKENS)
    for _ in range(draw(st.integers(1, 4))):
        i = draw(st.integers(0, len(words) - 1))
        action = draw(st.sampled_from(["delete", "swap", "junk", "number"]))
        if action == "delete":
            del words[i]
        elif action == "swap":
            j = draw(st.integers(0, len(words) - 1))
            words[i], words[j] = words[j], words[i]
        elif action == "junk":
            words[i] = draw(st.text(min_size=1, max_size=6))
        else:
            words[i] = str(draw(st.floats(allow_nan=True, allow_infinity=True)))
    return " ".join(words)


@settings(max_examples=150, deadline=2000, suppress_health_check=[HealthCheck.too_slow])
@given(damaged())
def test_damaged_files_give_located_errors_not_tracebacks(source):
    try:
        tasklang.check(tasklang.parse(source, "fuzz.task"))
    except tasklang.TaskError as err:
        for d in err.diagnostics:
            assert str(d).startswith(f"fuzz.task:{d.line}:{d.column}: error: ")
            assert d.line >= 1 and d.column >= 1 and d.message
