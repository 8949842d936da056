"""A simulated robot's own faults: a frozen encoder, a stalled drive, a faulty wrist sensor."""

import numpy as np
import pinocchio as pin
import pytest

from smart.chains import Arm, autonomous
from smart.events import EventKind
from smart.network import Network
from smart.sim import World, sandia
from smart.sim.ft_guard import FtGuard, FtLimits
from smart.sim.joint_watch import WatchLimits
from smart.sim.quiet_pybullet import pb


def _moving(w: World, robot: str = "puma_a"):
    r = w.robot(robot)
    X0 = r.tool_pose_W()
    net = Network(dt_s=w.dt_s)
    with net.edit() as e:
        target = pin.SE3(X0.rotation, X0.translation + [0.0, 0.3, 0.0])
        autonomous(Arm(r, r.X_W_B), target_W=target, duration_s=1.5).add_to(e)
    return r, net


def _tick(w, net, n=1):
    events = []
    for _ in range(n):
        events += net.step()
        w.step()
        events += w.drain_events()
    return [e for e in events if e.kind is EventKind.FAULT]


def _until_fault(w, net, limit: int):
    """Ticks until the first fault (that tick counted), and the faults raised in it."""
    for k in range(1, limit + 1):
        if faults := _tick(w, net):
            return k, faults
    return None, []


def _true_q(w, r):
    return np.array([s[0] for s in pb.getJointStates(r.body, r.joint_ids, physicsClientId=w.client)])


def test_a_frozen_encoder_is_found_within_its_tick_limit_and_the_brakes_hold_the_arm():
    with World(sandia().with_robots(["puma_a"])) as w:
        r, net = _moving(w)
        assert not _tick(w, net, 500)
        r.frozen[1] = float(r.measure().q[1])
        k, faults = _until_fault(w, net, 20)
        assert k == WatchLimits().frozen_ticks
        assert "puma_a: encoder of joint j2 frozen at" in faults[0].message
        assert faults[0].message.endswith("; brakes on")
        assert r.braked and not r.measuring
        q_braked = _true_q(w, r)
        _tick(w, net, 1000)  # a second more of commands: ignored, the brakes hold
        assert np.abs(_true_q(w, r) - q_braked).max() < 2e-3


def test_a_stalled_drive_is_found_after_its_tick_limit_and_its_brake_holds_the_joint_once_still():
    with World(sandia().with_robots(["puma_a"])) as w:
        r, net = _moving(w)
        _tick(w, net, 500)
        r.effort_scale[1] = 0.1  # the shoulder keeps 10 % of its torque: gravity wins
        k, faults = _until_fault(w, net, 60)
        assert k == WatchLimits().stall_ticks
        assert faults[0].message.startswith(
            "puma_a: joint j2 stalled: its drive has been at its torque limit"
        )
        assert faults[0].message.endswith(
            "; held there, its brake on once it is still (at once if it speeds up)"
        )
        assert np.abs(r.tau[1]) == pytest.approx(0.1 * r.model.effort[1])
        assert list(r.locked) == [1] and not r.braked, "the other joints keep servoing"
        _tick(w, net, WatchLimits().brake_within_ticks)
        assert r.tau[1] == 0.0, "its drive off: the brake holds it"
        q_braked = _true_q(w, r)
        _tick(w, net, 500)
        assert abs(_true_q(w, r)[1] - q_braked[1]) < 2e-3
        assert r.locked[1] == pytest.approx(q_braked[1], abs=1e-3), "held about where its brake caught it"


def test_a_drive_at_its_limit_that_gains_on_its_load_is_no_stall():
    """A drive slowing a heavy joint at its torque limit is winning, tick by tick."""
    from smart.kernels.servo import drives

    counts, prev, has = np.zeros(2), np.zeros(2), np.zeros(1)
    sat, tau = np.array([True, False]), np.array([-100.0, 5.0])
    found = [drives(sat, np.array([1.0 - 0.01 * k, 0.0]), tau, counts, prev, has, 10) for k in range(30)]
    assert found == [-1] * 30, "slowing the way it pushes"
    found = [drives(sat, np.array([0.01 * k, 0.0]), tau, counts, prev, has, 10) for k in range(30)]
    assert found.index(0) == 10 and found.count(0) == 1, "speeding up against it: found once, at 10"


def test_no_joint_fault_in_a_normal_move():
    with World(sandia().with_robots(["puma_a"])) as w:
        r, net = _moving(w)
        assert not _tick(w, net, 2500)
        assert not r.braked


def test_a_wrist_sensor_reading_nan_is_a_fault_at_once_and_never_used():
    guard = FtGuard(np.array([0, 0, 50.0, 0, 0, 0]))
    assert guard.check(np.array([0, 0, 52.0, 0, 0, 1.0])) == ""
    why = guard.check(np.full(6, np.nan))
    assert why.startswith("wrist force/torque reading is not finite (1 implausible in a row)")
    np.testing.assert_array_equal(guard.good, [0, 0, 52.0, 0, 0, 1.0])
    assert guard.check(np.full(6, np.inf)) == "", "raised once per episode"
    assert guard.check(np.array([0, 0, 53.0, 0, 0, 0])) == "" and not guard.faulty


def test_a_reading_is_implausible_when_it_jumps_more_than_500_N_in_a_tick():
    guard = FtGuard(np.zeros(6))
    assert guard.check(np.array([0, 499.0, 0, 0, 0, 0])) == "" and guard.good[1] == 499.0
    guard.check(np.array([0, 499.0 + 501.0, 0, 0, 0, 0]))
    assert guard.good[1] == 499.0, "a 501 N jump is held out"


def test_a_force_spike_is_held_out_and_a_fault_only_when_it_persists():
    limits = FtLimits()
    guard = FtGuard(np.zeros(6), limits)
    spike = np.array([2000.0, 0, 0, 0, 0, 0])
    assert guard.check(spike) == "" and not guard.good.any(), "one spike: held out, no fault"
    assert guard.check(np.array([1.0, 0, 0, 0, 0, 0])) == ""
    whys = [guard.check(spike) for _ in range(limits.persist_ticks)]
    assert whys[:-1] == [""] * (limits.persist_ticks - 1)
    assert whys[-1].startswith("wrist force/torque reading jumped 1999 N in one tick (3 implausible")
    assert guard.good[0] == 1.0


def test_a_brake_eased_for_its_group_holds_fully_again_once_the_part_is_let_go():
    """puma_a's shoulder drive fails under the beam two PUMAs hold, and its brake takes the
    joint; a group that cannot follow a full brake eases it (`GroupDrive`: here by hand, to a
    quarter of its holding torque, less than the shoulder needs).  Once puma_b lets go, no
    group is driven together any more, and the brake holds with its full torque: the shoulder
    stops.  Left eased, it would slip on under the whole beam."""
    from smart.sim.lift import Lift, LiftPlan

    with Lift(LiftPlan(("puma_a", "puma_b"), ("left", "right"))) as lift:
        w = lift.world
        r = w.robot("puma_a")
        for _ in range(200):
            w.step()
        r.effort_scale[1] = 0.02  # the shoulder's drive keeps 2 % of its torque: it stalls
        for _ in range(400):
            w.step()
            if r.drives_off[1]:
                break
        assert r.drives_off[1], "the stalled shoulder is under its brake"
        r.brake_with(0.25)
        w.release("puma_b")
        for _ in range(100):  # the brake stops what slipped meanwhile
            w.step()
        q = _true_q(w, r)[1]
        for _ in range(300):
            w.step()
        assert abs(_true_q(w, r)[1] - q) < 1e-4, "the brake holds the shoulder under the whole beam"
