"""What a valid file compiles to: SI units, world poses, groups, conditions."""

import numpy as np
import pinocchio as pin
import pytest
from task_sources import BASE, mutate

import tasklang
from tasklang import program as prog


def _load(source: str) -> prog.Program:
    return tasklang.check(tasklang.parse(source, "job.task"))


def test_the_base_task_compiles_to_states_behaviours_and_a_smaller_cell():
    p = _load(BASE)
    assert p.name == "demo" and p.title == "a valid task" and p.initial == "reach"
    assert p.robots == ("puma_a", "puma_b")
    assert [r.name for r in p.cell.robots] == ["puma_a", "puma_b"]
    beam = p.objects["beam"]
    assert beam.size_m == (1.2, 0.1, 0.1) and beam.mass_kg == 20.0
    np.testing.assert_allclose(beam.grips["left"].translation, [-0.45, 0, 0.05])
    np.testing.assert_allclose(beam.grips["left"].rotation, np.diag([1.0, -1.0, -1.0]))
    lift = p.states["lift"].behaviours[0]
    assert isinstance(lift, prog.Coordinated) and lift.grips == ("left", "right")
    np.testing.assert_allclose(lift.X_W.translation, [1.3, 0.45, 1.15])
    assert np.degrees(pin.log3(lift.X_W.rotation))[2] == pytest.approx(20.0)
    assert p.states["finished"].final == "success" and p.states["failed"].final == "failure"


def test_units_are_converted_to_si():
    src = mutate("at (1.3, 0.19, 0.85)", "at (1300, 190, 850) mm").replace("in 2 s", "in 1500 ms", 1)
    src = (
        src.replace("> 80 N", "> 0.08 kN")
        .replace("after 10 s", "after 0.5 min")
        .replace("20 deg", "0.349 rad")
    )
    p = _load(src)
    np.testing.assert_allclose(p.objects["beam"].X_W.translation, [1.3, 0.19, 0.85])
    reach = p.states["reach"]
    assert reach.behaviours[0].duration_s == pytest.approx(1.5)
    assert reach.transitions[1].after_s == pytest.approx(30.0)
    sensor = p.states["lift"].transitions[1].condition.left
    assert sensor.threshold == pytest.approx(80.0)


def test_relative_poses_follow_their_object_and_rise_above_it():
    src = mutate("puma_a move to beam.left in 2 s", "puma_a move to beam.left above 150 mm in 2 s")
    target = _load(src).states["reach"].behaviours[0].target
    assert (target.obj, target.grip, target.above_m) == ("beam", "left", pytest.approx(0.15))
    src = mutate("pose raised", "pose over = beam.right above 0.1 m\npose raised").replace(
        "puma_b move to beam.right in 2 s", "puma_b move to over above 0.05 m in 2 s"
    )
    target = _load(src).states["reach"].behaviours[1].target
    assert (target.obj, target.grip, target.above_m) == ("beam", "right", pytest.approx(0.15))


def test_a_world_pose_faces_down_by_default_and_up_when_asked():
    down = _load(mutate("puma_a move to beam.left", "puma_a move to (1.0, 0.2, 1.1)"))
    up = _load(
        mutate(
            "puma_a move to beam.left in 2 s", "puma_a move to (0.5, 0.19, 1.8) facing up yaw 90 deg in 4 s"
        )
    )
    R_down = down.states["reach"].behaviours[0].target.X_W.rotation
    R_up = up.states["reach"].behaviours[0].target.X_W.rotation
    np.testing.assert_allclose(R_down @ [0, 0, 1], [0, 0, -1], atol=1e-12)
    np.testing.assert_allclose(R_up @ [1, 0, 0], [0, 1, 0], atol=1e-12)


def test_and_binds_tighter_than_or_and_who_is_resolved():
    src = mutate("when fault -> failed", "when fault or puma_a grasped and any grasped -> failed")
    cond = _load(src).states["close"].transitions[1].condition
    assert isinstance(cond, prog.Either) and isinstance(cond.right, prog.Both)
    assert cond.left == prog.Happened("fault", prog.Who.STATE)
    assert cond.right.left == prog.Happened("grasped", prog.Who.ROBOT, "puma_a")
    assert cond.right.right == prog.Happened("grasped", prog.Who.ANY)


def test_comments_and_operator_events_and_a_generated_1000_state_file():
    src = mutate("when fault -> failed", "when event abort -> failed  # the operator stops it")
    assert _load(src).states["close"].transitions[1].condition == prog.OperatorEvent("abort")
    states = ["initial state s0 { puma_a hold  after 1 s -> s1 }"]
    states += [f"state s{i} {{ puma_a hold  after 1 s -> s{i + 1} }}" for i in range(1, 999)]
    states.append("final state s999 { all hold }")
    p = _load("use cell sandia\n" + "\n".join(states))
    assert len(p.states) == 1000 and p.states["s999"].final == "success"


REGIONS_GRIP = """\
use cell sandia
object beam {
    box 1.2 x 0.1 x 0.1 m  mass 20 kg  at (1.3, 0.19, 0.85)
    grip left at (-0.45, 0, 0.05) facing down
    grip right at (0.45, 0, 0.05) facing down
}
pose raised = (1.3, 0.19, 1.0)
initial parallel state grab {
    region a {
        initial state a_reach { puma_a move to beam.left in 2 s  when done -> a_grip }
        state a_grip { puma_a grip beam.left  when grasped -> a_done }
        final state a_done { puma_a hold }
    }
    region b {
        initial state b_reach { puma_b move to beam.right in 2 s  when done -> b_grip }
        state b_grip { puma_b grip beam.right  when grasped -> b_done }
        final state b_done { puma_b hold }
    }
    when all finished -> lift
    after 20 s -> failed
}
state lift {
    coordinate puma_a, puma_b holding beam
    carry beam to raised in 2 s
    when done -> finished
}
final success state finished { all hold }
final failure state failed { all hold }
"""


def test_what_regions_grip_is_held_after_they_join():
    program = tasklang.check(tasklang.parse(REGIONS_GRIP, "join.task"))
    (group,) = program.states["lift"].behaviours
    assert group.robots == ("puma_a", "puma_b") and group.grips == ("left", "right")


def test_a_region_that_may_finish_without_gripping_is_caught_at_the_group():
    # Region a may time out of its reach straight to its final state, never gripping.
    text = mutate("when done -> a_grip }", "when done -> a_grip  after 5 s -> a_done }", REGIONS_GRIP)
    with pytest.raises(tasklang.TaskError) as err:
        tasklang.check(tasklang.parse(text, "join.task"))
    assert "puma_a does not hold 'beam' on entering state 'lift'" in str(err.value)


def test_a_region_checks_releases_against_what_its_robot_held_on_entry():
    released = REGIONS_GRIP.replace(
        "final state a_done { puma_a hold }", "final state a_done { puma_a release }"
    )
    text = released.replace(
        "state a_grip { puma_a grip beam.left  when grasped -> a_done }",
        "state a_grip { puma_a release  when released -> a_done }",
    )
    with pytest.raises(tasklang.TaskError) as err:
        tasklang.check(tasklang.parse(text, "join.task"))
    message = str(err.value)
    assert "join.task:11:" in message and "puma_a holds nothing to release in state 'a_grip'" in message
