"""The task controller on the simulated cell: transitions, faults, operator events, determinism."""

from pathlib import Path

import numpy as np
import pytest
from figures import readme

import tasklang
from tasks.runner import RunOptions, run

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"

BOX = """
use cell sandia
object box {
    box 0.12 x 0.12 x 0.1 m  mass 2 kg  at (1.15, 0.19, 0.85)
    grip top at (0, 0, 0.05) facing down
}
"""


def _run(source: str, **options):
    return run(tasklang.check(tasklang.parse(BOX + source, "job.task")), RunOptions(**options))


def test_a_move_then_a_timeout_visit_the_states_in_order():
    s = _run("""
        initial state go { puma_a move to box.top above 0.25 m in 2 s  when done -> wait }
        state wait { after 0.2 s -> finished }
        final state finished { all hold }
    """)
    assert s.outcome == "success" and [v.state for v in s.visits] == ["go", "wait", "finished"]
    go, wait, _ = s.visits
    assert 2.0 <= go.left_s < 2.5 and go.reason == "when done -> wait"
    assert wait.left_s - wait.entered_s == pytest.approx(0.2, abs=2e-3)


def test_a_failed_grip_is_a_fault_the_task_handles():
    s = _run("""
        initial state grab { puma_a grip box.top  when grasped -> finished  when fault -> failed }
        final state finished { all hold }
        final failure state failed { all hold }
    """)
    assert s.outcome == "failure" and s.final_state == "failed"
    assert "puma_a cannot grasp 'box' at 'top': tool is" in "\n".join(s.log)
    assert s.visits[0].reason == "when fault -> failed"


def test_an_unhandled_fault_goes_to_the_failure_state_or_to_a_safe_hold():
    handled = _run("""
        initial state grab { puma_a grip box.top  when grasped -> finished  after 5 s -> failed }
        final state finished { all hold }
        final failure state failed { all hold }
    """)
    assert handled.final_state == "failed" and handled.visits[0].reason.startswith(
        "unhandled fault: puma_a cannot"
    )
    unhandled = _run("""
        initial state grab { puma_a grip box.top  when grasped -> finished  after 5 s -> finished }
        final state finished { all hold }
    """)
    assert unhandled.outcome == "failure" and unhandled.final_state == "_safe_hold"
    assert unhandled.sim_s < 1.0, "it stops at once, holding"


def test_a_sensor_transition_logs_the_value_that_fired_it():
    s = _run("""
        initial state reach { puma_a move to box.top in 1.5 s  when done -> grab }
        state grab { puma_a grip box.top  when grasped -> lift  when fault -> failed }
        state lift {
            puma_a move to box.top above 0.1 m in 1 s
            when wrench(puma_a) > 15 N -> finished
            after 3 s -> failed
        }
        final state finished { all hold }
        final failure state failed { all hold }
    """)
    assert s.outcome == "success", s.log
    (line,) = [x for x in s.log if "lift: when wrench(puma_a) > 15 N -> finished" in x]
    value = float(line.split("(wrench(puma_a) = ")[1].split(" N")[0])
    assert 15.0 < value < 2 * 9.81 * 2  # just past the threshold, well short of twice the weight
    assert any("grab: when grasped -> lift (grasped: puma_a)" in x for x in s.log)


def test_with_a_clearance_a_gantry_sent_at_an_arm_is_held_off_and_the_fallback_runs():
    task = """
        use cell sandia
        clearance 0.1 m
        pose by_puma = (0.9, 0.19, 1.25)
        initial state go {
            puma_a hold
            par_a move to by_puma in 3 s
            when par_a done -> finished
            after 6 s -> gave_way
        }
        final state finished { all hold }
        final state gave_way { all hold }
    """
    gaps = []
    s = run(
        tasklang.check(tasklang.parse(task, "keep.task")),
        RunOptions(probe=lambda tick, ctl: gaps.append(ctl.tails.clearance.gaps_m.get("puma_a/par_a", 1.0))),
    )
    held = [x for x in s.log if "clearance: puma_a and par_a held" in x]
    assert held, s.log
    assert 0.1 < min(gaps) <= 0.1 + 0.01, "stopped between the clearance and 10 mm outside it"
    # Held off, par_a never arrives, so it is not 'done': the task's fallback runs.
    assert [v.state for v in s.visits] == ["go", "gave_way"] and s.visits[0].left_s == pytest.approx(
        6.0, abs=2e-3
    )


def test_a_task_with_both_gantries_keeps_them_apart_on_their_runway(tmp_path):
    """par_a is sent at par_b faster than par_b moves out of its way: each move ends 1.5 m from
    the other (so `smart check` accepts it), but par_a would pass inside the clearance midway."""
    from smart.cells import CELLS, sandia
    from smart.robot_side import RobotSide as Tails
    from smart.sim import World

    with World(sandia()) as world:
        assert Tails(world, ("par_a", "puma_a")).keepers == [], "no RUNWAY with one gantry, no clearance"
        assert not Tails(world, ("par_a", "puma_a"), clearance_m=0.1).keepers[0].exempt
    sandia_text = CELLS["sandia"].read_text()  # the same cell, par_a 1.7 m from par_b
    (tmp_path / "near.toml").write_text(sandia_text.replace("start = [3.3,", "start = [5.3,"))
    task = """
        use cell "near.toml"
        initial state go {
            par_a move to (4.0, 0.19, 1.25) in 3 s
            par_b move to (5.5, 0.19, 1.65) in 6 s
            when all done -> finished
            after 10 s -> failed
        }
        final state finished { all hold }
        final failure state failed { all hold }
    """
    rail = []

    def probe(tick, ctl):
        rail.append([ctl.cell.robot(r).measure().q[0] for r in ("par_a", "par_b")])

    s = run(tasklang.check(tasklang.parse(task, str(tmp_path / "runway.task"))), RunOptions(probe=probe))
    assert s.outcome == "success"
    rail = np.array(rail)
    gap = rail[:, 1] - rail[:, 0]
    assert gap.min() > 1.5 - 0.005, f"came {1.5 - gap.min():.4f} m inside the clearance"
    assert gap[3000] == pytest.approx(1.5, abs=2e-3), "par_a waits behind par_b, at the clearance"
    assert np.diff(rail[:, 1]).min() > -1e-5, "par_b is never pushed back"
    assert any("par_a and par_b held 1.5" in line for line in s.log)


def test_operator_events_and_the_time_limit():
    waiting = """
        initial state wait { puma_a hold  when event go -> finished  after 5 s -> failed }
        final state finished { all hold }
        final failure state failed { all hold }
    """
    s = _run(waiting, events=(("go", 0.3),))
    assert s.outcome == "success" and s.visits[0].left_s == pytest.approx(0.301, abs=2e-3)
    s = _run(waiting, max_seconds=1.0)
    assert s.outcome == "timeout" and s.final_state == "wait"


def test_parallel_regions_take_turns_at_a_shared_resource_and_join():
    from task_sources import PARALLEL

    s = run(tasklang.check(tasklang.parse(PARALLEL, "bin.task")))
    assert s.outcome == "success"
    v = {x.state: x for x in s.visits}
    assert v["a_pick"].entered_s == 0.0, "region a takes the bin first"
    assert v["b_pick"].entered_s == pytest.approx(v["a_pick"].left_s), "b waits until a leaves the bin"
    assert v["fetch"].left_s == pytest.approx(max(v["a_done"].entered_s, v["b_done"].entered_s))
    assert v["fetch"].reason == "when all finished -> finished"


def test_a_fault_a_region_handles_stays_in_that_region():
    s = _run("""
        initial parallel state work {
            region a {
                initial state a_grab { puma_a grip box.top  when grasped -> a_done  when fault -> a_recover }
                state a_recover { puma_a hold  after 0.3 s -> a_done }
                final state a_done { puma_a hold }
            }
            region b {
                initial state b_wait { puma_b hold  after 0.5 s -> b_done }
                final state b_done { puma_b hold }
            }
            when all finished -> finished
            after 10 s -> failed
        }
        final state finished { all hold }
        final failure state failed { all hold }
    """)
    assert s.outcome == "success"
    assert [v.state for v in s.visits if v.state.startswith("a_")] == ["a_grab", "a_recover", "a_done"]


def test_a_module_that_raises_is_a_fault_that_no_state_handles_and_the_robots_hold(monkeypatch):
    from smart.modules.robot_kin import RobotKin

    calls = {"n": 0}
    update = RobotKin.update

    def flaky(self, t_s, dt_s):
        calls["n"] += 1
        if calls["n"] > 300:
            raise FloatingPointError("singular matrix in the test")
        update(self, t_s, dt_s)

    monkeypatch.setattr(RobotKin, "update", flaky)
    s = _run("""
        initial state go { puma_a move to box.top above 0.2 m in 2 s  when done -> finished }
        final state finished { all hold }
    """)
    assert s.outcome == "failure" and s.final_state == "_safe_hold"
    line = (
        "unhandled fault: ROBOT-KIN 'puma_a_kin' raised FloatingPointError: singular matrix in the "
        "test; it no longer runs, its waves fade to zero; to a safe hold"
    )
    assert any(line in x for x in s.log), s.log
    assert s.sim_s == pytest.approx(0.301 + 0.5, abs=2e-3), "held at once, for the settle time"


def test_the_same_file_gives_the_same_run():
    task = """
        initial state go { puma_a move to box.top above 0.1 m in 1 s  when done -> finished }
        final state finished { all hold }
    """
    assert _run(task).as_dict() == _run(task).as_dict()


CYCLING = {"soak_cycle"}  # runs until stopped: tests/tasks/test_soak.py


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(p.stem for p in EXAMPLES.glob("*.task") if p.stem not in CYCLING))
def test_every_example_reaches_success_within_the_internal_force_goal(name):
    """The work cell's goal holds in every state of every example, wherever two or more robots
    hold a part: carries, teleoperated groups, joins, hand-overs, holds, let-gos: peak ≤ 15 % of
    its weight (≤ 5 N for a part under 3.4 kg) and RMS ≤ 5 %."""
    program = tasklang.load(EXAMPLES / f"{name}.task")
    s = run(program)
    assert s.outcome == "success", "\n".join(s.log)
    assert not any("slip" in line for line in s.log)
    assert len(s.internal_by_visit) == len(s.visits), "a force figure for every state visited"
    for visit, forces in zip(s.visits, s.internal_by_visit, strict=True):
        for obj, (peak, rms) in forces.items():
            kg = program.objects[obj].mass_kg
            weight = 9.81 * kg
            assert peak <= max(0.15 * weight, 5.0 if kg < 3.4 else 0.0), (
                f"{visit.state}: peak {peak:.1f} N of {weight:.0f} N"
            )
            assert rms <= 0.05 * weight, f"{visit.state}: RMS {rms:.1f} N of {weight:.0f} N"


def test_a_hold_entered_mid_carry_eases_the_motion_to_rest_in_a_quarter_second():
    """Not stopped dead: the group's commanded motion falls off smoothly to nothing over 0.25 s,
    the squeeze stays at 11 N, and the beam is at rest half a second after."""
    from task_sources import gripping_the_beam

    from smart.sim.quiet_pybullet import pb

    task = (
        gripping_the_beam("lift", "failed")
        + """
        state lift {
            coordinate puma_a, puma_b holding beam
            carry beam to (1.3, 0.45, 1.15) yaw 20 deg in 3 s
            when event halt -> halted
            when done or fault -> failed
        }
        state halted { all hold  after 1 s -> finished }
        final state finished { all hold }
        final failure state failed { all hold }
    """
    )
    rows = []

    def probe(tick, ctl):
        path = next(m for m in ctl.network.modules.values() if m.KIND == "PATH")
        lin, ang = pb.getBaseVelocity(ctl.cell.objects["beam"].body, physicsClientId=ctl.cell.client)
        rows.append(
            (
                ctl.cell.t_s,
                np.linalg.norm(path.out.fwd.value.v[:3]),
                np.linalg.norm(lin),
                np.linalg.norm(ang),
            )
        )

    s = run(
        tasklang.check(tasklang.parse(task, "halt.task")), RunOptions(events=(("halt", 3.0),), probe=probe)
    )
    assert [v.state for v in s.visits][-3:] == ["lift", "halted", "finished"]
    entered = s.visits[-2].entered_s
    t, commanded, beam_v, beam_w = (np.array(c) for c in zip(*rows, strict=True))
    easing = commanded[(t >= entered) & (t < entered + 0.25)]
    assert easing[0] > 0.17 and (np.diff(easing) <= 1e-12).all(), "from the carry's speed, never faster"
    assert commanded[int(np.searchsorted(t, entered + 0.1))] > 0.6 * easing[0], "not stopped dead"
    halted_after = (t > entered + 0.25 + 1e-9) & (t < s.visits[-2].left_s)
    assert not commanded[halted_after].any(), "at rest after 0.25 s"
    rest = t >= entered + 0.5
    assert beam_v[rest].max() < 0.02 and beam_w[rest].max() < 0.06, "the beam at rest half a second after"
    assert s.internal_by_visit[-2]["beam"][0] == readme(11, 0.5)


@pytest.mark.slow
def test_two_iiwas_from_pybullets_urdf_carry_their_box_with_the_readme_figures():
    """Robots no one here wrote (7 joints each, redundant) in DUAL-KIN: the README's squeeze."""
    from figures import readme

    program = tasklang.load(EXAMPLES / "iiwa_carry.task")
    assert {program.cell.robot(r).model for r in program.robots} == {"kuka_iiwa/model.urdf"}
    s = run(program)
    assert s.outcome == "success"
    (lift,) = [f for v, f in zip(s.visits, s.internal_by_visit, strict=True) if v.state == "lift"]
    peak, rms = lift["box"]
    assert peak == readme(3.0, 0.05) and rms == readme(0.64, 0.005)
    assert peak <= 0.05 * 9.81 * 8


@pytest.mark.slow
@pytest.mark.parametrize("seed", [3, 8])
def test_two_iiwas_carry_their_box_the_same_whatever_the_last_bits_of_their_start(seed):
    """Starts moved by 1e-9 rad that once turned a redundant arm along its self-motion until
    its drift correction saturated and squeezed the box with 9.4 N (4.2 N RMS, over the 5 %
    goal) for 3.2 (1.0): the same squeeze now as from the exact start."""
    from figures import readme

    from smart.perturbation import Perturbation

    program = tasklang.load(EXAMPLES / "iiwa_carry.task")
    s = run(program, RunOptions(perturbation=Perturbation(joints_rad=1e-9, seed=seed)))
    (lift,) = [f for v, f in zip(s.visits, s.internal_by_visit, strict=True) if v.state == "lift"]
    peak, rms = lift["box"]
    assert peak == readme(3.0, 0.05) and rms == readme(0.64, 0.005)
