"""The served cut's links delayed 50 ms each way inside one process, the same two-robot carry
of a 20 kg beam: carried as waves it lifts within the examples' bounds; carried as raw
velocity forward and force back (RAW-DELAY), the same delay tears the grasp."""

import numpy as np
import pytest

from smart.chains import Chain
from smart.remote import Coupling, delayed_at_robots, robot_links
from smart.sim.lift import Lift, LiftPlan

DELAY_TICKS = 50  # 50 ms each way at 1 kHz


def _carry(coupling: Coupling):
    plan = LiftPlan(("puma_a", "puma_b"), ("left", "right"))
    with Lift(plan) as lift:
        edit = lift.network.edit()
        delayed_at_robots(lift.chain(), DELAY_TICKS, coupling).add_to(edit)
        edit.commit()
        return lift.run(seconds=4.0)


def test_the_cut_is_each_robots_task_link():
    with Lift(LiftPlan(("puma_a", "puma_b"), ("left", "right"))) as lift:
        chain = lift.chain()
        assert sorted(f"{s.down} -> {s.up}" for s in robot_links(chain)) == [
            "beam_dual1.n -> puma_a_kin.task",
            "beam_dual1.t -> puma_b_kin.task",
        ]
        raw = delayed_at_robots(chain, 3, Coupling.RAW)
        assert sorted(m.name for m in raw.modules if m.KIND == "RAW-DELAY") == [
            "raw_puma_a_kin",
            "raw_puma_b_kin",
        ]
        with pytest.raises(ValueError, match="a delay of 0 ticks: at least one is needed"):
            delayed_at_robots(Chain(chain.modules, chain.links), 0)


def test_waves_carry_the_beam_over_50_ms_each_way_where_raw_coupling_tears_the_grasp():
    waves, raw = _carry(Coupling.WAVES), _carry(Coupling.RAW)
    weight = waves.weight_N
    assert not waves.slipped
    assert waves.peak_internal_N <= 0.15 * weight, waves.peak_internal_N
    assert waves.rms_internal_N <= 0.05 * weight, waves.rms_internal_N
    assert waves.grasp_error_mm.max() < 1.0
    assert raw.slipped, "the raw loop's grasps hold"
    assert raw.peak_internal_N > weight, raw.peak_internal_N
    assert np.nanmax(raw.tracking_mm) > 10 * np.nanmax(waves.tracking_mm)
