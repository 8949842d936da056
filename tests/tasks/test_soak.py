"""The soak cycle, repeated: no drift of where the beam is picked or of the grasp points, no
growth of the energy the network holds, no growth of memory.  CI runs four cycles; the hour
is `python -c "from tasks.soak import soak; soak(3600)"` (see the README)."""

import pytest

from tasks.soak import soak


@pytest.mark.slow
def test_the_pick_carry_place_cycle_repeats_without_drift_energy_or_memory_growth():
    s, cycles = soak(38.0)
    assert s.outcome == "timeout" and s.final_state != "fault", "still cycling when time ran out"
    assert len(cycles) >= 4
    assert s.peak_internal_N["beam"] < 30.0
    later = cycles[1:]  # the first pick is the reference; the beam settles 0.6 mm on its first put-down
    assert max(c.beam_mm for c in later) - min(c.beam_mm for c in later) < 0.5, "no drift cycle to cycle"
    assert max(c.beam_deg for c in cycles) < 0.5
    assert max(c.grasp_mm for c in cycles) < 1.0, "each weld within 1 mm of its grasp point"
    assert max(c.stored_J for c in cycles) < 0.1 and cycles[-1].stored_J <= cycles[1].stored_J + 0.01
    assert cycles[-1].rss_MB - cycles[1].rss_MB < 5.0
    after_release = [
        e for v, e in zip(s.visits, s.tracking_mm_by_visit, strict=True) if v.state == "approach"
    ]
    assert max(after_release[1:]) < 15.0, "letting go of the beam does not throw the arms"
