"""The operator in the loop: teleoperation with force feedback, confirmations, pause, abort."""

from pathlib import Path

import numpy as np
import pytest
from figures import readme
from rrd import column, read_rrd
from task_sources import OPERATED

import tasklang
from tasks.runner import RunOptions, run


def _teleop_run(tmp_path: Path, recorded: str, clearance: bool = False):
    (tmp_path / "op.input").write_text(recorded)
    task = tmp_path / "op.task"
    header = 'use cell sandia\nuse input "op.input"' + ("\nclearance 0.1 m" if clearance else "")
    task.write_text(OPERATED.replace("use cell sandia", header))
    rrd = tmp_path / "op.rrd"
    summary = run(tasklang.load(task), RunOptions(rerun=str(rrd)))
    entities = read_rrd(rrd)
    beam = [np.array(t[0]) for t in column(entities["/tf/objects/beam"], "Transform3D:translation")]
    feedback = [np.array(v) for v in column(entities["/operator/beam/feedback"], "Scalars:scalars")]
    return summary, beam, feedback


def test_a_recorded_operator_lifts_and_slides_a_beam_two_robots_hold(tmp_path):
    summary, beam, feedback = _teleop_run(
        tmp_path,
        """# up for 2 s, then along +y for 2 s, at full speed (0.1 m/s)
        0.0  0 0 0 0 0 0
        3.5  0 0 1 0 0 0
        5.5  0 1 0 0 0 0
        7.5  0 0 0 0 0 0
        8.0  event placed
        8.1  end
        """,
    )
    assert summary.outcome == "success", summary.log
    moved = beam[-1] - beam[0]
    # 2 s at 0.1 m/s each (the 0.2 s ramps at 0.5 m/s² cancel out): 0.2 m up, then 0.2 m along y
    assert moved == pytest.approx([0.0, 0.2, 0.2], abs=0.01)
    assert summary.peak_internal_N["beam"] < 0.2 * 9.81 * 20
    assert feedback, "the force fed back to the operator is recorded"


def test_driving_the_beam_past_the_robots_reach_stops_it_short_and_the_push_back_rises(tmp_path):
    summary, beam, feedback = _teleop_run(
        tmp_path,
        """0.0  0 0 0 0 0 0
        3.0  0 0 1 0 0 0
        4.5  0 -1 0 0 0 0
        16.0 0 0 0 0 0 0
        16.5 event placed
        """,
    )
    assert summary.outcome == "success", summary.log
    assert not any("slip" in line for line in summary.log), "nothing slips"
    y = np.array([b[1] for b in beam]) - beam[0][1]  # one pose every 10 ticks
    # Asked to go 1.15 m along -y (11.5 s at 0.1 m/s), the beam stops after 0.76 m.
    assert y.min() == readme(-0.76, 0.005), "stopped short of where it was pushed"
    assert abs(y[1600] - y[1650]) < 1e-3, "and stands still while the operator still pushes"
    pushed = max(np.linalg.norm(f[:3]) for f in feedback)
    assert pushed == readme(261, 0.5), "the operator feels the robots push back"
    assert summary.peak_internal_N["beam"] == readme(12, 0.5)


def test_driving_the_held_beam_into_the_table_eases_it_to_a_stop_just_above(tmp_path):
    summary, beam, feedback = _teleop_run(
        tmp_path,
        """0.0  0 0 0 0 0 0
        3.0  0 0 1 0 0 0
        4.0  0 0 -1 0 0 0
        7.0  0 0 0 0 0 0
        7.5  event placed
        """,
        clearance=True,
    )
    assert summary.outcome == "success", summary.log
    resting = 0.8 + 0.05  # the beam's centre when it lies on the table
    lowest = min(b[2] for b in beam[len(beam) // 2 :])  # after the lift
    assert lowest - resting == readme(4.8e-3, 0.05e-3), "stopped 4.8 mm above it, inside its 5 mm clearance"
    assert max(np.linalg.norm(f[:3]) for f in feedback) == readme(200, 0.5), "the operator feels the table"
    assert not any("slip" in line for line in summary.log)
    assert summary.peak_internal_N["beam"] == readme(12, 0.5), "eased, not jolted"


WAIT = """\
use cell sandia
pose over = (1.1, 0.19, 1.15)
initial state ask {
    puma_a hold
    confirm "move puma_a over the table?" -> go
    after 3 s -> gave_up
}
state go { puma_a move to over in 2 s  when done -> finished  when event abort -> gave_up }
final success state finished { all hold }
final failure state gave_up { all hold }
"""


def _wait(**options):
    return run(tasklang.check(tasklang.parse(WAIT, "wait.task")), RunOptions(**options))


def test_a_confirmation_waits_proceeds_on_the_event_and_times_out_without_it():
    s = _wait(events=(("confirm", 1.0),))
    assert [v.state for v in s.visits] == ["ask", "go", "finished"]
    assert s.visits[0].left_s == pytest.approx(1.001, abs=2e-3)
    assert any("ask: waiting for the operator to confirm: move puma_a over the table?" in x for x in s.log)
    s = _wait()
    assert s.outcome == "failure" and [v.state for v in s.visits] == ["ask", "gave_up"]
    assert s.visits[0].left_s == pytest.approx(3.0, abs=2e-3)


def test_pause_stops_the_motion_and_the_clock_and_resume_goes_on():
    plain = _wait(events=(("confirm", 0.1),))
    paused = _wait(events=(("confirm", 0.1), ("pause", 1.0), ("resume", 2.5)))
    assert paused.outcome == "success"
    go_plain, go_paused = plain.visits[1], paused.visits[1]
    took = go_paused.left_s - go_paused.entered_s
    assert took == pytest.approx(go_plain.left_s - go_plain.entered_s + 1.5, abs=0.05)
    assert any("paused by the operator" in x for x in paused.log) and any("resumed" in x for x in paused.log)
    # Paused in 'ask' (before confirming), its timeout stands still too.
    s = _wait(events=(("pause", 0.5), ("resume", 2.5)))
    assert s.final_state == "gave_up" and s.visits[0].left_s == pytest.approx(5.0, abs=2e-3)


def test_abort_during_a_coordinated_move_holds_every_robot_without_a_slip(tmp_path):
    task = OPERATED.replace("    teleop beam\n", "    carry beam to (1.3, 0.4, 1.1) in 3 s\n").replace(
        "when event placed -> finished", "when done -> finished"
    )
    s = run(tasklang.check(tasklang.parse(task, "abort.task")), RunOptions(events=(("abort", 3.5),)))
    assert s.outcome == "failure" and s.final_state == "failed"
    assert any("aborted by the operator; to failed" in x for x in s.log)
    assert not any("slip" in x for x in s.log)
    assert s.internal_by_visit[-1]["beam"][0] < 0.25 * 9.81 * 20
