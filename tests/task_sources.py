"""A small valid task that the malformed-file tests mutate."""

BASE = """\
task demo "a valid task"
use cell sandia
object beam {
    box 1.2 x 0.1 x 0.1 m
    mass 20 kg
    at (1.3, 0.19, 0.85)
    grip left at (-0.45, 0, 0.05) facing down
    grip right at (0.45, 0, 0.05) facing down
}
pose raised = (1.3, 0.45, 1.15) yaw 20 deg
initial state reach {
    puma_a move to beam.left in 2 s
    puma_b move to beam.right in 2 s
    when all done -> close
    after 10 s -> failed
}
state close {
    puma_a grip beam.left
    puma_b grip beam.right
    when all grasped -> lift
    when fault -> failed
}
state lift {
    coordinate puma_a, puma_b holding beam
    carry beam to raised in 3 s
    when done -> finished
    when internal_force(beam) > 80 N or slip -> failed
}
final success state finished { all hold }
final failure state failed { all hold }
"""


def mutate(old: str, new: str, text: str = BASE) -> str:
    assert old in text, old
    return text.replace(old, new, 1)


PARALLEL = """\
use cell sandia
resource bin
pose over_a = (1.2, 0.19, 1.05)
pose over_b = (1.4, 0.19, 1.05)
initial parallel state fetch {
    region a {
        initial state a_pick { uses bin  puma_a move to over_a in 2 s  when done -> a_done }
        final state a_done { puma_a hold }
    }
    region b {
        initial state b_pick { uses bin  puma_b move to over_b in 2 s  when done -> b_done }
        final state b_done { puma_b hold }
    }
    when all finished -> finished
    after 30 s -> failed
}
final success state finished { all hold }
final failure state failed { all hold }
"""


def gripping_the_beam(then: str, on_fault: str) -> str:
    """A task's start: puma_a and puma_b reach the 20 kg beam on the table and grip it, then
    go to state ``then`` (a fault while gripping goes to ``on_fault``)."""
    return f"""\
use cell sandia
object beam {{
    box 1.2 x 0.1 x 0.1 m  mass 20 kg  at (1.3, 0.19, 0.85)
    grip left at (-0.45, 0, 0.05) facing down
    grip right at (0.45, 0, 0.05) facing down
}}
initial state reach {{
    puma_a move to beam.left in 2 s
    puma_b move to beam.right in 2 s
    when all done -> close
}}
state close {{
    puma_a grip beam.left
    puma_b grip beam.right
    when all grasped -> {then}
    when fault -> {on_fault}
}}
"""


OPERATED = (
    'task operated "the operator moves the beam the two PUMAs hold"\n'
    + gripping_the_beam("operate", "failed")
    + """\
state operate {
    coordinate puma_a, puma_b holding beam
    teleop beam
    when event placed -> finished
    when slip or internal_force(beam) > 80 N -> failed
    after 40 s -> failed
}
final success state finished { all hold }
final failure state failed { all hold }
"""
)
