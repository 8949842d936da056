"""Where the network earns its keep: a robot that cannot follow, robots that disagree.

The baseline is each robot on its own precomputed IK path with the same servo.
"""

import numpy as np
import pinocchio as pin
import pytest

from smart.events import EventKind
from smart.sim.lift import Lift, LiftPlan

PAIR = LiftPlan(("puma_a", "puma_b"), ("left", "right"))


def _limited(naive: bool):
    with Lift(PAIR) as lift:
        # puma_b's base joint turns 0 → −26° during the lift: stop it at −12°, mid-lift.
        lift.world.limit_joint("puma_b", "j1", lower=np.radians(-12.0))
        report = lift.run(naive=lift.naive()) if naive else lift.build().run()
        q1 = lift.world.robot("puma_b").measure().q[0]
    return report, q1


@pytest.mark.slow
def test_at_a_joint_limit_the_network_stops_the_object_where_naive_paths_tear_at_it():
    net, q1 = _limited(naive=False)
    naive, _ = _limited(naive=True)
    W = net.weight_N
    assert abs(np.degrees(q1) + 12.0) < 0.2, "puma_b stops at its limit"
    assert not net.slipped
    assert net.peak_internal_N <= 0.25 * W, f"network peak {net.peak_internal_N:.1f} N"
    kinds = [e.kind for e in net.events]
    assert EventKind.JOINT_LIMIT in kinds and EventKind.FORCE_SATURATED in kinds
    limit = next(e for e in net.events if e.kind is EventKind.JOINT_LIMIT)
    assert limit.source == "puma_b_joints" and "j1" in limit.message
    assert naive.peak_internal_N > 10 * net.peak_internal_N, (
        f"naive {naive.peak_internal_N:.0f} N vs network {net.peak_internal_N:.0f} N"
    )


def _miscalibrated(naive: bool):
    error = pin.SE3(pin.exp3(np.array([0.0, 0.0, np.radians(0.5)])), np.array([0.003, 0.0, 0.0]))
    with Lift(PAIR, base_errors={"puma_b": error}) as lift:
        return lift.run(naive=lift.naive()) if naive else lift.build().run()


@pytest.mark.slow
def test_a_base_calibration_error_is_absorbed_by_yielding_to_the_squeeze():
    """3 mm and 0.5° off in puma_b's base: the robots disagree by up to 6 mm along the lift."""
    net = _miscalibrated(naive=False)
    naive = _miscalibrated(naive=True)
    W = net.weight_N
    assert not net.slipped
    assert net.peak_internal_N <= 0.10 * W, f"network peak {net.peak_internal_N:.1f} N"
    assert naive.peak_internal_N > 5 * 0.10 * W, f"naive peak only {naive.peak_internal_N:.1f} N"
