"""Coordinated lifts of a 20 kg beam in the simulated cell, pairs and the triple."""

import numpy as np
import pinocchio as pin
import pytest

from smart.events import EventKind
from smart.sim import sandia, with_model
from smart.sim.lift import Lift, LiftPlan

PAIRS = {
    "puma_a+puma_b": (("puma_a", "puma_b"), ("left", "right")),
    "puma_a+par_a": (("puma_a", "par_a"), ("left", "right")),
    "puma_b+par_a": (("par_a", "puma_b"), ("left", "right")),
    "triple": (("puma_a", "puma_b", "par_a"), ("left", "right", "middle")),
}


@pytest.mark.slow
@pytest.mark.parametrize("group", sorted(PAIRS))
def test_lift_moves_the_beam_with_little_internal_force_and_no_slip(group):
    robots, grasps = PAIRS[group]
    with Lift(LiftPlan(robots, grasps)) as lift:
        report = lift.build().run()
    W = report.weight_N
    assert not report.slipped
    assert report.rms_internal_N <= 0.05 * W, f"RMS internal {report.rms_internal_N:.1f} N"
    assert report.peak_internal_N <= 0.15 * W, f"peak internal {report.peak_internal_N:.1f} N"
    assert report.tracking_mm.max() < 5.0, "the beam follows its path within 5 mm"
    assert report.tracking_mm[-1] < 2.5, "and ends close to it"
    assert report.grasp_error_mm.max() < 0.1, "the grasps stay welded"
    assert any(e.kind is EventKind.MOTION_DONE for e in report.events)


@pytest.mark.slow
def test_payload_feedforward_takes_the_weight_off_the_integrators():
    """Without the weight shares, the servos' integrators split the weight arbitrarily."""
    plan = LiftPlan(("puma_a", "puma_b"), ("left", "right"), admittance_rate_per_s=0.0)
    results = {}
    for ff in (True, False):
        with Lift(plan, payload_feedforward=ff) as lift:
            results[ff] = lift.build().run()
    assert results[True].rms_internal_N < 0.05 * results[True].weight_N
    assert results[False].rms_internal_N > 5 * results[True].rms_internal_N


def test_a_four_axis_gantry_cannot_be_made_to_roll_or_pitch_the_object():
    cell = with_model(sandia(), "par_a", "par4", (3.3, 2.0, 1.3, 0.0))
    with Lift(LiftPlan(("puma_a", "par_a"), ("left", "right")), cell) as lift:
        lift.target = pin.SE3(pin.exp3(np.radians([10.0, 8.0, 20.0])), lift.target.translation)
        report = lift.build().run()
        roll, pitch, yaw = np.degrees(pin.rpy.matrixToRpy(lift.world.object("beam").pose_W().rotation))
    assert abs(roll) < 0.1 and abs(pitch) < 0.1, f"roll {roll:.3f}°, pitch {pitch:.3f}°"
    assert 15.0 < yaw < 21.0, "the yaw it can give, it gives"
    assert not report.slipped
    assert report.peak_internal_N < 0.3 * report.weight_N, "nothing is torn"
