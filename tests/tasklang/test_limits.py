"""`smart check` refuses what a robot cannot do: too fast, too heavy, past the other gantry."""

import pytest
from task_sources import BASE, mutate

import tasklang

GANTRY = """\
use cell sandia
pose over_table = (1.3, 0.19, 1.25)
initial state go { par_a move to over_table in 15 s  when done -> finished }
final state finished { all hold }
"""
HEAVY = """\
use cell sandia
object engine { box 0.3 x 0.3 x 0.3 m  mass 30 kg  at (1.15, 0.19, 0.95)  grip top at (0, 0, 0.15) }
initial state reach { puma_a move to engine.top in 2 s  when done -> grab }
state grab { puma_a grip engine.top  when grasped -> lift }
state lift { puma_a move to engine.top above 0.2 m in 2 s  when done -> finished }
final state finished { all hold }
"""

CASES = {  # name: (source, line, column, message)
    "a move too fast for a joint": (
        mutate("puma_a move to beam.left in 2 s", "puma_a move to beam.left in 0.1 s"),
        12,
        5,
        "puma_a cannot move to 'beam.left' in 0.1 s: joint j2 would need 323°/s at its peak, "
        "beyond its limit of 90°/s; give it at least 0.36 s",
    ),
    "a carry too fast": (
        mutate("carry beam to raised in 3 s", "carry beam to raised in 0.2 s"),
        24,
        5,
        "puma_a cannot carry beam to raised (its grip beam.left) in 0.2 s: joint j3 would need "
        "143°/s at its peak, beyond its limit of 90°/s; give it at least 0.32 s",
    ),
    "a gantry too fast": (
        GANTRY.replace("in 15 s", "in 3 s").replace("(1.3,", "(2.3,"),
        3,
        20,
        "par_a cannot move to 'over_table' in 3 s: joint x would need 0.62 m/s at its peak, "
        "beyond its limit of 0.50 m/s; give it at least 3.75 s",
    ),
    "a share beyond a payload": (
        mutate("mass 20 kg", "mass 50 kg"),
        24,
        5,
        "puma_a's share of 'beam' is 25.0 kg of its 50 kg, beyond its payload of 20 kg",
    ),
    "a part too heavy for one robot": (
        HEAVY,
        5,
        14,
        "puma_a cannot carry 'engine' (30 kg) alone: its payload is 20 kg",
    ),
    "a gantry sent past the other": (
        GANTRY.replace("(1.3,", "(3.8,"),
        3,
        20,
        "par_a at 3.80 m and par_b at 5.00 m along their runway are 1.20 m apart: gantries on one "
        "runway stay 1.5 m apart, par_a below par_b",
    ),
    "both gantries sent too close": (
        GANTRY.replace(
            "par_a move to over_table in 15 s",
            "par_a move to (2.5, 0.19, 1.25) in 15 s  par_b move to (3.5, 0.19, 1.25) in 15 s",
        ),
        3,
        20,
        "par_a at 2.50 m and par_b at 3.50 m along their runway are 1.00 m apart",
    ),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_a_limit_beyond_a_robot_is_a_located_error_naming_robot_limit_and_value(name):
    source, line, column, message = CASES[name]
    with pytest.raises(tasklang.TaskError) as info:
        tasklang.check(tasklang.parse(source, "job.task"))
    first = info.value.diagnostics[0]
    assert str(first).startswith(f"job.task:{line}:{column}: error: {message}"), str(info.value)


@pytest.mark.parametrize(
    "source",
    [BASE, GANTRY, HEAVY.replace("30 kg", "15 kg"), GANTRY.replace("(1.3,", "(3.4,")],
    ids=["base", "gantry", "light part", "gantry just clear"],
)
def test_what_a_robot_can_do_passes(source):
    tasklang.check(tasklang.parse(source, "job.task"))


def _in_a_region(top: str) -> str:
    """The same task with its states inside region 'a' of a parallel state."""
    head, _, states = top.partition("initial state ")
    body = "initial state " + states.replace("final state finished", "final state a_done")
    body = body.replace("-> finished", "-> a_done")
    inner = "\n".join("        " + line for line in body.strip().splitlines())
    return (
        f"{head}initial parallel state work {{\n    region a {{\n{inner}\n    }}\n"
        "    when all finished -> finished\n}\nfinal state finished { all hold }\n"
    )


FAST = """\
use cell sandia
pose up = (1.2, 0.19, 1.05)
initial state go { puma_a move to up in 0.1 s  when done -> finished }
final state finished { all hold }
"""


@pytest.mark.parametrize("source", [HEAVY, FAST], ids=["a part too heavy", "a move too fast"])
def test_a_limit_inside_a_parallel_region_gives_the_error_it_gives_at_top_level(source):
    def first(text: str):
        with pytest.raises(tasklang.TaskError) as info:
            tasklang.check(tasklang.parse(text, "job.task"))
        return info.value.diagnostics[0]

    top, region = first(source), first(_in_a_region(source))
    assert region.message == top.message
    assert region.source_line.strip() == top.source_line.strip().replace("-> finished", "-> a_done")
    assert region.column == top.column + 8, "at the same behaviour, two levels in"


def test_a_region_within_its_limits_passes():
    tasklang.check(tasklang.parse(_in_a_region(HEAVY.replace("30 kg", "15 kg")), "job.task"))
