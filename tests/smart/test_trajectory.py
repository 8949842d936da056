"""A trajectory's turn is chosen by a rule, not by rounding: a half turn goes one way whatever
the last bits of its start and end."""

import numpy as np
import pinocchio as pin
import pytest

from smart.geometry.frames import DOWN, rotz
from smart.trajectory import HALF_TURN_TIE_RAD, PoseTrajectory, turn

AXES = [(0, 0, 1), (0, 0, -1), (1, 0, 0), (0, 1, 0), (1, 1, 0), (1, -1, 0), (0.3, -0.2, 0.9)]


@pytest.mark.parametrize("axis", AXES)
def test_a_half_turn_goes_the_same_way_nudged_either_side_of_half(axis):
    a = np.array(axis, dtype=float) / np.linalg.norm(axis)
    ways = []
    for nudge in (0.0, 1e-9, -1e-9, 0.5 * HALF_TURN_TIE_RAD):
        R = pin.exp3(a * (np.pi - nudge))
        w = turn(R)
        assert np.allclose(pin.exp3(w), R, atol=1e-12), "the same rotation"
        ways.append(w / np.linalg.norm(w))
    assert np.allclose(ways, ways[0], atol=1e-6), f"the way flips: {np.round(ways, 6)}"


def test_a_turn_short_of_half_goes_the_short_way():
    for angle in (0.1, 2.0, np.pi - 10 * HALF_TURN_TIE_RAD):
        for sign in (1.0, -1.0):
            w = turn(rotz(sign * angle))
            assert w == pytest.approx([0.0, 0.0, sign * angle], abs=1e-9)


def test_a_path_turning_a_tool_half_round_about_the_vertical_goes_clockwise_seen_from_above():
    """A PUMA facing another across a part turns its tool a half turn about the vertical to
    grip it: both ways were once taken, by a 1e-9 rad nudge of the start."""
    X0 = pin.SE3(DOWN, np.array([1.0, 0.2, 0.9]))
    for nudge in (0.0, 1e-9, -1e-9):
        X1 = pin.SE3(rotz(np.pi + nudge) @ DOWN, np.array([1.2, 0.2, 0.9]))
        X_mid, _ = PoseTrajectory(X0, X1, 2.0).sample(1.0)
        yaw = pin.log3(X_mid.rotation @ X0.rotation.T)
        assert yaw == pytest.approx([0.0, 0.0, -np.pi / 2], abs=1e-6)
