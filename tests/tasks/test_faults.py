"""Faults injected into a coordinated carry: each is detected within its stated number of
ticks, raised as an event the task handles, the robots are held, and no NaN reaches pybullet."""

import numpy as np
import pytest
from rrd import column, read_rrd
from task_sources import gripping_the_beam

import tasklang
from smart.faults import parse_fault
from smart.sim.quiet_pybullet import pb
from tasks.runner import RunOptions, format_summary, run

CARRY = (
    "task carry \"two PUMAs carry a beam; faults go to 'stopped', a slip to 'dropped'\"\n"
    + gripping_the_beam("lift", "stopped")
    + """\
pose raised = (1.3, 0.45, 1.15) yaw 20 deg
state lift {
    coordinate puma_a, puma_b holding beam
    carry beam to raised in 3 s
    when done -> finished
    when slip -> dropped
    when fault -> stopped
}
final success state finished { all hold }
final failure state stopped { all hold }
final failure state dropped { all hold }
"""
)
AT = 3.0  # s: the carry is under way (it starts near 2.2 s)

# fault → (final state, the most ticks it may take to be detected, the most squeeze of the run, N);
# measured (``python -m pytest tests/tasks/test_faults.py``, see the summary): 7 ticks / 24 N,
# 30 / 290, 1 / 12, 3 / 11, 3 / 156, 11 / 70, 11 / 73, 1 / 13, 1 / 67; the carry alone: 4 N
CASES = {
    f"slip:puma_a@{AT}": ("dropped", 10, 40.0),  # the grip at its force limit at 2 checks, 5 ticks apart
    f"stall:puma_a.j2@{AT}": ("stopped", 31, 400.0),  # 30 ticks at the torque limit, losing ground
    f"ft-nan:puma_a@{AT}": ("stopped", 1, 30.0),
    f"ft-spike:puma_a@{AT}": ("stopped", 3, 30.0),  # 3 implausible readings in a row
    f"encoder:puma_a.j2@{AT}": ("stopped", 3, 250.0),  # 3 ticks unchanged while asked to move
    f"link-drop:puma_a@{AT}": ("stopped", 11, 100.0),  # no new wave for more than 10 ticks
    f"link-delay:puma_a@{AT}+1=0.2": ("stopped", 11, 100.0),
    f"raise:KBI@{AT}": ("stopped", 1, 30.0),
    f"nan:puma_a@{AT}": ("stopped", 1, 80.0),
}


@pytest.fixture
def torques(monkeypatch):
    """Every torque sent to pybullet, checked as it goes (a spy: the real call is made)."""
    sent = {"n": 0, "bad": 0}
    real = pb.setJointMotorControlArray

    def spy(*args, **kw):
        forces = kw.get("forces", ())
        sent["n"] += 1
        sent["bad"] += not np.isfinite(np.asarray(forces, dtype=float)).all()
        return real(*args, **kw)

    monkeypatch.setattr(pb, "setJointMotorControlArray", spy)
    return sent


def _run(*faults: str, rerun: str | None = None):
    program = tasklang.check(tasklang.parse(CARRY, "carry.task"))
    options = RunOptions(faults=tuple(parse_fault(f) for f in faults), max_seconds=10.0, rerun=rerun)
    return run(program, options)


def test_the_carry_succeeds_without_faults():
    s = _run()
    assert s.outcome == "success" and s.faults == []
    assert s.peak_internal_N["beam"] < 15.0
    assert not [line for line in s.log if "fault" in line]


@pytest.mark.parametrize("fault", sorted(CASES))
def test_a_fault_is_detected_handled_and_the_robots_held(fault, torques):
    state, ticks, squeeze_N = CASES[fault]
    s = _run(fault)
    (report,) = s.faults
    assert report.injected_s == pytest.approx(AT)
    assert report.detected_ticks is not None and report.detected_ticks <= ticks, report
    assert s.final_state == state and s.outcome == "failure"
    assert [v.state for v in s.visits][-2:] == ["lift", state]
    assert s.visits[-2].left_s <= report.detected_s + 2e-3, "handled within a tick or two"
    assert torques["n"] > 1000 and torques["bad"] == 0, "no NaN or Inf ever reaches pybullet"
    assert s.peak_internal_N["beam"] <= squeeze_N
    text = "\n".join(s.log)
    assert f"fault injected: {parse_fault(fault)}" in text
    assert f"fault {parse_fault(fault)} detected in {report.detected_ticks} tick" in text
    summary = format_summary(s)
    assert (
        f"fault {parse_fault(fault)} injected at {AT:.3f} s: detected at {report.detected_s:.3f} s" in summary
    )
    assert s.as_dict()["faults"][0]["detected_ticks"] == report.detected_ticks


def test_a_short_link_delay_is_no_fault_the_waves_keep_it_stable():
    s = _run(f"link-delay:puma_a@{AT}+1=0.005")
    assert s.outcome == "success"
    assert s.faults[0].detected_s is None
    assert s.peak_internal_N["beam"] < 80.0


def test_the_recording_says_what_fault_was_injected_and_when_it_was_found(tmp_path):
    path = tmp_path / "fault.rrd"
    s = _run(f"link-drop:puma_a@{AT}", rerun=str(path))
    events = read_rrd(path)["/events"]
    texts = [x[0] for x in column(events, "TextLog:text")]
    levels = [x[0] for x in column(events, "TextLog:level")]
    lines = list(zip(column(events, "tick"), texts, levels, strict=True))
    injected = next(x for x in lines if "fault injected: link-drop:puma_a@3+0.2" in x[1])
    found = next(x for x in lines if "fault link-drop:puma_a@3+0.2 detected in 11 ticks" in x[1])
    assert injected[0] == round(AT / 1e-3) + 1 and injected[2] == "WARN", "logged at the end of its tick"
    assert found[0] == round(s.faults[0].detected_s / 1e-3) + 1 and found[2] == "WARN"
    states = read_rrd(path)["/task/state"]
    assert column(states, "StateChange:state")[-1] == ["stopped"]


def test_a_state_that_handles_slips_does_not_swallow_other_faults():
    only_slip = CARRY.replace("when fault -> stopped", "when event halt -> stopped")
    program = tasklang.check(tasklang.parse(only_slip, "carry.task"))
    s = run(program, RunOptions(faults=(parse_fault(f"ft-nan:puma_a@{AT}"),), max_seconds=10.0))
    assert s.final_state == "stopped" and s.outcome == "failure"
    assert any("unhandled fault: puma_a: wrist force/torque reading is not finite" in line for line in s.log)
