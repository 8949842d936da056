"""Faults injected into a coordinated carry: each is found by its own detector in the number of
ticks the README states, raised as an event the task handles, and what follows is what the README
says (the robots held and coming to rest, a stalled joint's brake on once it is still); no NaN
ever reaches pybullet.

Runs are bit-identical, so every figure is asserted at the README's value (`figures.readme`):
detection ticks exactly, the peak squeeze within its rounding and 3 %."""

import os

import numpy as np
import pytest
from figures import readme
from rrd import column, read_rrd
from task_sources import gripping_the_beam

import tasklang
from smart.faults import parse_fault
from smart.geometry.grasp_matrix import internal_into
from smart.sim.quiet_pybullet import pb
from smart.sim.world import World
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
C_API = os.environ.get("SMART_BULLET_IO", "capi") != "python"  # CI runs the suite both ways
AT = 3.0  # s: the carry is under way (it starts near 2.1 s)
SETTLE_S = 1.0  # the run goes on this long in its final state: long enough to see the robots rest


def squeeze(figure_N: float):
    """A README squeeze figure: whole newtons."""
    return readme(figure_N, 0.5)


# fault → (final state, detected in (ticks), what the detector says, README squeeze (N),
#          the fastest any joint of the held robots may still move from 0.5 s after detection (rad/s))
CASES = {
    "slip:puma_a": (
        "dropped",
        7,
        "puma_a slipped off beam: the grip at its force limit (50 of 50 N) at two checks",
        24,
        0.02,  # the robot that lost the beam; its partner still holds one end of it
    ),
    "stall:puma_a.j2": (  # the group driven with it from its first tick; held, then its brake
        "stopped",
        11,
        "puma_a: joint j2 stalled: its drive has been at its torque limit (150.0) for 10 ticks; "
        "held there, its brake on once it is still (at once if it speeds up)",
        4,
        0.12,  # the wrists roll the beam back and forth as the hold ends (6.5°/s, 0.5 s after)
    ),
    "stall:puma_a.j2=0": (  # a drive that gives nothing is watched too (one braked is not)
        "stopped",
        10,
        "puma_a: joint j2 stalled: its drive has been at its torque limit (0.0) for 10 ticks; "
        "held there, its brake on once it is still (at once if it speeds up)",
        5,
        0.12,
    ),
    "ft-nan:puma_a": (
        "stopped",
        1,
        "puma_a: wrist force/torque reading is not finite (1 implausible in a row); using the last plausible one",
        12,
        0.085,
    ),
    "ft-spike:puma_a": (
        "stopped",
        3,
        "puma_a: wrist force/torque reading jumped 2000 N in one tick (3 implausible in a row); using the last",
        11,
        0.085,
    ),
    "encoder:puma_a.j2": (  # no brakes: the joint is read through puma_b and the beam
        "stopped",
        1,
        "puma_a: encoder of joint j2 frozen at -0.8646 for 1 tick while asked to move at -0.1259/s; "
        "read through puma_b and beam from now on",
        11,
        0.07,
    ),
    "link-drop:puma_a": (
        "stopped",
        11,
        "link puma_a_joints.joint -> puma_a_kin.joint: no new wave for 11 ticks",
        70,
        0.12,
    ),
    "link-delay:puma_a+1=0.2": (
        "stopped",
        11,
        "link puma_a_joints.joint -> puma_a_kin.joint: no new wave for 11 ticks",
        73,
        0.07,
    ),
    "raise:KBI": (
        "stopped",
        1,
        "KBI 'beam3_kbi' raised RuntimeError: injected fault raise:KBI@3; it no longer runs, its waves fade",
        13,
        0.11,
    ),
    "raise:beam3_kbi": (  # a module by its name
        "stopped",
        1,
        "KBI 'beam3_kbi' raised RuntimeError: injected fault raise:beam3_kbi@3; it no longer runs",
        13,
        0.11,
    ),
    "raise:puma_a": (  # a robot: its ROBOT-KIN
        "stopped",
        1,
        "ROBOT-KIN 'puma_a_kin' raised RuntimeError: injected fault raise:puma_a@3; it no longer runs",
        67,
        0.1,
    ),
    "nan:puma_a": (
        "stopped",
        1,
        "ROBOT-KIN 'puma_a_kin' wrote a non-finite wave; it no longer runs, its waves fade to zero",
        67,
        0.1,
    ),
}
LOCKED = {
    "stall:puma_a.j2": ("puma_a", 1),
    "stall:puma_a.j2=0": ("puma_a", 1),
}  # the robot and joint a fault leaves to its brake
LOCKED_REST_RAD_S = 1e-4  # that joint, from 0.1 s after detection


def _at(fault: str) -> str:
    """``KIND:TARGET[+S][=V]`` at AT: ``link-delay:puma_a+1=0.2`` → ``link-delay:puma_a@3+1=0.2``."""
    head, plus, tail = fault.partition("+")
    head, eq, value = head.partition("=")
    return f"{head}@{AT:g}" + (f"+{tail}" if plus else "") + (f"={value}" if eq else "")


@pytest.fixture
def torques(monkeypatch):
    """Every torque a servoing robot sends to pybullet (through its C API: the torque the
    servo leaves in ``tau`` is the one sent), checked as it goes (a spy on the cell's step,
    whether it drives the robots in the one call of the step, one call a phase or one by
    one: the real step is made)."""
    sent = {"n": 0, "bad": 0}
    real = World.step

    def spy(world):
        servoing = [r for r in world.robots.values() if not r.braked]
        real(world)
        for robot in servoing:
            assert robot.compiled_io == C_API, "the robots send their torques as the run asks"
            sent["n"] += 1
            sent["bad"] += not np.isfinite(robot.tau).all()

    monkeypatch.setattr(World, "step", spy)
    return sent


class Watch:
    """A run's probe: each tick's time, true joint speeds (rad/s, from pybullet: a frozen encoder
    reads zero), squeeze; at the end, what the network and the cell were left in."""

    def __init__(self) -> None:
        self.t_s: list[float] = []
        self.speed: dict[str, list[np.ndarray]] = {}
        self.internal_N: list[float] = []
        self.weld_N: list[float] = []  # the squeeze the welds put on the beam, read from pybullet

    def __call__(self, tick, ctl) -> None:
        w = ctl.cell
        self.t_s.append(w.t_s)
        for name, r in w.robots.items():
            qd = [s[1] for s in pb.getJointStates(r.body, r.joint_ids, physicsClientId=w.client)]
            self.speed.setdefault(name, []).append(np.abs(qd))
        self.internal_N.append(w.internal_force_N("beam"))
        self.weld_N.append(_weld_squeeze_N(w, "beam"))
        self.failed = dict(ctl.network.failed)
        self.waves_finite = all(
            np.isfinite(p.b).all() for m in ctl.network.modules.values() for p in m.ports.values()
        )
        self.held = {r: g.obj.name for r, g in w.grasps.items()}
        self.braked = {r: x.braked for r, x in w.robots.items() if x.braked}
        self.locked = {r: sorted(x.locked) for r, x in w.robots.items() if x.locked}

    def fastest(self, robot: str, from_s: float, joint: int | None = None) -> float:
        """The fastest any joint of ``robot`` (or ``joint``) moved from ``from_s`` (rad/s)."""
        at = slice(None) if joint is None else joint
        return max(
            float(np.max(v[at])) for t, v in zip(self.t_s, self.speed[robot], strict=True) if t >= from_s
        )


def _weld_squeeze_N(w, obj: str) -> float:
    """The largest internal force at any grasp of ``obj``, from what its welds apply (pybullet's
    constraint forces, not the wrists' guarded readings: a sensor fault does not hide it)."""
    grasps = [g for g in w.grasps.values() if g.obj.name == obj]
    if len(grasps) < 2:
        return 0.0
    wrenches = np.array([-np.array(pb.getConstraintState(g.cid, physicsClientId=w.client)) for g in grasps])
    points = np.array([g.robot.tool_pose_W().translation for g in grasps])
    out = np.empty_like(wrenches)
    internal_into(points, wrenches, out)
    return float(np.linalg.norm(out[:, :3], axis=1).max())


def _run(*faults: str, rerun: str | None = None, probe=None):
    program = tasklang.check(tasklang.parse(CARRY, "carry.task"))
    options = RunOptions(
        faults=tuple(parse_fault(f) for f in faults),
        max_seconds=10.0,
        rerun=rerun,
        probe=probe,
        settle_s=SETTLE_S,
    )
    return run(program, options)


def test_the_carry_succeeds_without_faults():
    s = _run()
    assert s.outcome == "success" and s.faults == []
    assert s.peak_internal_N["beam"] < 15.0
    assert not [line for line in s.log if "fault" in line]


@pytest.mark.parametrize("fault", sorted(CASES))
def test_a_fault_is_found_by_its_detector_handled_and_the_robots_held(fault, torques):
    state, ticks, detector, squeeze_N, rest_rad_s = CASES[fault]
    spec = parse_fault(_at(fault))
    watch = Watch()
    s = _run(str(spec), probe=watch)
    (report,) = s.faults
    assert report.injected_s == pytest.approx(AT)
    assert report.detected_ticks == ticks, report
    assert report.event.startswith(detector), report.event
    assert s.final_state == state and s.outcome == "failure"
    assert [v.state for v in s.visits][-2:] == ["lift", state]
    assert s.visits[-2].left_s <= report.detected_s + 2e-3, "handled within a tick or two"
    assert torques["n"] > 1000 and torques["bad"] == 0, "no NaN or Inf ever reaches pybullet"
    assert s.peak_internal_N["beam"] == squeeze(squeeze_N)
    assert np.isfinite(watch.internal_N).all(), "the squeeze is always known: the last plausible reading"
    # The welds' own squeeze, unguarded: the wrists' figure is what the beam bore, a faulty
    # wrist hiding none of it (within 1 N and 5 %: a reading lags its weld by a step).
    assert max(watch.weld_N) == pytest.approx(squeeze_N, rel=0.05, abs=1.0)
    # What follows: the robots come to rest (the braked ones at once).
    holders = ("puma_a",) if spec.kind.value == "slip" else ("puma_a", "puma_b")
    for robot in holders:
        assert watch.fastest(robot, report.detected_s + 0.5) <= rest_rad_s, robot
    assert watch.braked == {}, "no arm braked whole: it would stop dead under the part"
    if fault in LOCKED:
        robot, joint = LOCKED[fault]
        assert watch.locked == {robot: [joint]}
        assert watch.fastest(robot, report.detected_s + 0.1, joint) <= LOCKED_REST_RAD_S, "its brake holds it"
    else:
        assert watch.locked == {}
    if spec.kind.value == "slip":
        assert watch.held == {"puma_b": "beam"}, "the slipped grip is let go; the other holds on"
    if spec.kind.value in ("raise", "nan"):
        assert watch.waves_finite, "the NaN its readers saw is zeroed"
        if spec.target != "puma_a":  # a head: it leaves with the state; a robot's tail stays, faded
            assert watch.failed == {}
    text = "\n".join(s.log)
    assert f"fault injected: {spec}" in text
    assert f"fault {spec} detected in {report.detected_ticks} tick" in text
    summary = format_summary(s)
    assert f"fault {spec} injected at {AT:.3f} s: detected at {report.detected_s:.3f} s" in summary
    assert s.as_dict()["faults"][0]["detected_ticks"] == report.detected_ticks


LIFT_AND_LOWER = CARRY.replace(
    """    when done -> finished
    when slip -> dropped
    when fault -> stopped
}""",
    """    when done -> lower
    when slip -> dropped
    when fault -> stopped
}
pose low = (1.25, 0.4, 0.98) yaw 0 deg
state lower {
    coordinate puma_a, puma_b holding beam
    carry beam to low in 3 s
    when done -> finished
    when slip -> dropped
    when fault -> stopped
}""",
)
WEIGHT_N = 20.0 * 9.81


# The README's stall table (N): lifting at 3 s, lowering at 6.6 s; each under a quarter of the
# beam's weight, the goal, and asserted at its figure, so that a change is seen.
STALLS_N = {
    ("puma_a.j2", AT): 3.6,
    ("puma_b.j2", AT): 3.6,
    ("puma_a.j3", AT): 23.1,
    ("puma_b.j3", AT): 37.6,
    ("puma_a.j2", 6.6): 15.3,
    ("puma_b.j2", 6.6): 24.3,
    ("puma_a.j3", 6.6): 32.8,
    ("puma_b.j3", 6.6): 32.4,
}


@pytest.mark.parametrize("at_s", [AT, 6.6], ids=["lifting", "lowering"])
@pytest.mark.parametrize("joint", ["puma_a.j2", "puma_b.j2", "puma_a.j3", "puma_b.j3"])
def test_a_stalled_shoulder_or_elbow_of_either_arm_squeezes_the_beam_under_a_quarter_of_its_weight(
    joint, at_s
):
    """Lifting, the stalled joint slows with its group to rest; lowering, its load overpowers
    it and its brake takes it at once, slipping: either way the group moves with it, together."""
    watch = Watch()
    program = tasklang.check(tasklang.parse(LIFT_AND_LOWER, "carry.task"))
    options = RunOptions(
        faults=(parse_fault(f"stall:{joint}@{at_s}"),), max_seconds=12.0, probe=watch, settle_s=SETTLE_S
    )
    s = run(program, options)
    (report,) = s.faults
    assert report.event.startswith(f"{joint.split('.')[0]}: joint {joint.split('.')[1]} stalled")
    assert s.final_state == "stopped"
    assert s.peak_internal_N["beam"] <= 0.25 * WEIGHT_N
    assert s.peak_internal_N["beam"] == readme(STALLS_N[joint, at_s], 0.05)
    assert watch.held == {"puma_a": "beam", "puma_b": "beam"}, "no slip"
    robot, j = joint.split(".")
    assert watch.locked == {robot: [int(j[1:]) - 1]}
    for r in ("puma_a", "puma_b"):
        assert watch.fastest(r, report.detected_s + 0.8) <= 0.12, r


def test_a_short_link_delay_is_no_fault_the_waves_keep_it_stable():
    s = _run(f"link-delay:puma_a@{AT}+1=0.005")
    assert s.outcome == "success"
    assert s.faults[0].detected_s is None
    assert s.peak_internal_N["beam"] == squeeze(27)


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


@pytest.mark.parametrize(("at_s", "ticks"), [(2.9, 98), (3.1, 5)])
def test_an_encoder_of_a_joint_barely_asked_to_move_takes_longer_to_find(at_s, ticks):
    """In pick_place puma_a's j1 is asked for about 1 mrad/s, at the edge of what counts as
    moving: the ticks it is not asked to move do not count.  Alone, it brakes."""
    from pathlib import Path

    program = tasklang.load(Path(__file__).resolve().parents[2] / "examples" / "pick_place.task")
    s = run(program, RunOptions(faults=(parse_fault(f"encoder:puma_a.j1@{at_s}"),)))
    (report,) = s.faults
    assert report.detected_ticks == ticks
    assert report.event.startswith("puma_a: encoder of joint j1 frozen at -0.0001 for 1 tick while")
    assert report.event.endswith("; brakes on"), "no partner to read it through"
    assert s.final_state == "failed"


def test_a_frozen_encoder_held_with_a_partner_is_read_through_it_and_the_part():
    """What puma_a's servo is given for its frozen j2, from puma_b's joints, the beam and the
    welds, against the joint's true angle (pybullet): within 10 µrad the whole time."""
    gaps = []

    def probe(tick, ctl):
        w = ctl.cell
        r = w.robot("puma_a")
        if w.t_s > AT + 0.002:
            true = pb.getJointState(r.body, r.joint_ids[1], physicsClientId=w.client)[0]
            gaps.append(abs(true - r.measure().q[1]))

    s = _run(_at("encoder:puma_a.j2"), probe=probe)
    assert s.faults[0].event.endswith("read through puma_b and beam from now on")
    assert len(gaps) >= 900 and max(gaps) < 1e-5, max(gaps)


def test_a_gantry_stalling_in_the_paper_demos_triple_carry_is_braked_no_harder_than_its_partners_follow(
    monkeypatch,
):
    """par_a's vertical drive keeps a tenth of its force mid carry_all: the gantry falls, is
    found, and its brake takes it at once; braking at its full holding force stopped it faster
    than the PUMAs could follow and wrenched the beam from its grip (360 N).  Its brake slips
    at 0.70 of its holding force for the few ticks the PUMAs could not follow more, then holds
    fully again."""
    from itertools import groupby
    from pathlib import Path

    from smart.sim.sim_robot import SimRobot

    shares = []
    real = SimRobot.brake_with

    def spy(robot, share):
        if robot.drives_off.any():
            shares.append((robot.name, share))
        real(robot, share)

    monkeypatch.setattr(SimRobot, "brake_with", spy)
    program = tasklang.load(Path(__file__).resolve().parents[2] / "examples" / "paper_demo.task")
    s = run(program, RunOptions(faults=(parse_fault("stall:par_a.z@27"),)))
    assert s.faults[0].event.startswith("par_a: joint z stalled")
    assert s.final_state == "fault"
    assert not [line for line in s.log if "slipped" in line], "every grip holds"
    assert s.peak_internal_N["beam"] == readme(49.1, 0.05), "under the demo's own guard (60 N)"
    runs = [(name, share, len(list(ticks))) for (name, share), ticks in groupby(shares)]
    eased = [r for r in runs if r[1] < 1.0]
    assert {r[0] for r in runs} == {"par_a"}
    assert len(eased) == 1 and eased[0][1] == pytest.approx(0.70, abs=0.01) and 1 <= eased[0][2] <= 20, runs
    assert runs[-1][1] == 1.0 and runs[-1][2] > 100, "then its brake holds fully to the end"


IIWA_STALLS_N = {"left.lbr_iiwa_joint_2": 3.7, "left.lbr_iiwa_joint_4": 1.9, "right.lbr_iiwa_joint_2": 5.5}


@pytest.mark.parametrize("joint", sorted(IIWA_STALLS_N))
def test_a_stalled_iiwa_joint_mid_carry_squeezes_the_box_under_a_quarter_of_its_weight(joint):
    """Seven joints an arm (redundant): the group's torques are found with each arm's
    self-motion free (88-91 N for a shoulder before; 30 N for an elbow, whose drive gains at
    its limit for 140 ticks before it is found)."""
    from pathlib import Path

    program = tasklang.load(Path(__file__).resolve().parents[2] / "examples" / "iiwa_carry.task")
    s = run(program, RunOptions(faults=(parse_fault(f"stall:{joint}@5.5"),)))
    assert s.faults[0].event.startswith(f"{joint.split('.')[0]}: joint {joint.split('.')[1]} stalled")
    assert s.final_state == "fault"
    assert not [line for line in s.log if "slipped" in line]
    assert s.peak_internal_N["box"] <= 0.25 * 8.0 * 9.81
    assert s.peak_internal_N["box"] == readme(IIWA_STALLS_N[joint], 0.05)
