"""KEEP-OUT: a held part closing on an obstacle is slowed, then stopped, and the module is passive."""

import numpy as np
import pinocchio as pin

from smart.modules import KeepOut, KeepOutConstants, Obstacle
from smart.port import Reference

TABLE = Obstacle("table", pin.SE3(np.eye(3), np.array([0.0, 0.0, 0.4])), (0.3, 0.3, 0.4))


def _keep_out(height_above_table_m: float) -> KeepOut:
    keep = KeepOut("keep", KeepOutConstants(TABLE, (0.2, 0.05, 0.05)))
    X = pin.SE3(np.eye(3), np.array([0.0, 0.0, 0.8 + 0.05 + height_above_table_m]))
    keep.up.fwd.value = Reference(X, np.zeros(6))
    return keep


def _push_down(keep: KeepOut) -> float:
    """The normal velocity through the module when the head pushes down at 0.1 m/s."""
    v = np.array([0.0, 0.0, -0.1, 0.0, 0.0, 0.0])
    keep.up.a[:] = keep.up.W * v / np.sqrt(2.0)  # a matched head moving down
    keep.down.a[:] = 0.0  # a matched, free chain below
    keep.update(0.0, 1e-3)
    return float(keep.down.velocity()[2])


def test_far_above_it_passes_then_slows_then_stops_at_the_clearance():
    far, near, at = _push_down(_keep_out(0.2)), _push_down(_keep_out(0.03)), _push_down(_keep_out(0.004))
    assert far < near < at == 0.0
    assert np.isclose(far, _push_down(_keep_out(1.0))), "untouched far away"


def test_the_slowing_starts_5_cm_above_the_5_mm_clearance_and_stops_the_part_at_it():
    free = _push_down(_keep_out(1.0))
    assert _push_down(_keep_out(0.0551)) == free, "untouched above 55 mm"
    assert _push_down(_keep_out(0.0549)) > free, "slowed below it"  # (a downward velocity: negative)
    assert _push_down(_keep_out(0.0051)) < 0.0 and _push_down(_keep_out(0.0049)) == 0.0, "stopped at 5 mm"


def test_moving_away_is_never_held():
    keep = _keep_out(0.0)
    keep.up.a[:] = keep.up.W * np.array([0.0, 0.0, 0.1, 0, 0, 0]) / np.sqrt(2.0)
    keep.down.a[:] = 0.0
    keep.update(0.0, 1e-3)
    assert keep.down.velocity()[2] > 0.0


def test_it_never_gives_out_more_energy_than_comes_in():
    rng = np.random.default_rng(7)
    for h in np.linspace(-0.01, 0.08, 40):
        keep = _keep_out(float(h))
        for _ in range(20):
            keep.up.a[:] = rng.normal(size=6) * 5
            keep.down.a[:] = rng.normal(size=6) * 5
            keep.update(0.0, 1e-3)
            a2 = keep.up.a @ keep.up.a + keep.down.a @ keep.down.a
            b2 = keep.up.b @ keep.up.b + keep.down.b @ keep.down.b
            assert b2 <= a2 + 1e-9
