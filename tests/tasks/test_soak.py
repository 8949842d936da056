"""The soak cycle, repeated: no drift of where the beam is picked or of the grasp points, no
growth of the energy the network holds, no growth of memory.  CI runs four cycles; the hour
is `python -c "from tasks.soak import soak; soak(3600)"` (see the README)."""

import numpy as np
import pytest
from figures import readme

from tasks.soak import soak


@pytest.mark.slow
def test_the_pick_carry_place_cycle_repeats_without_drift_energy_or_memory_growth():
    """Bounds from the README's figures: 9.43 s a cycle; the beam picked up 0.52–0.73 mm from its
    first pick-up; welds within 0.13 mm of their grasp points; 6.3e-6 J held by the network,
    not growing; memory growing by kilobytes a cycle, not more."""
    s, cycles = soak(38.0)
    assert s.outcome == "timeout" and s.final_state != "fault", "still cycling when time ran out"
    assert len(cycles) == 4
    assert np.diff([c.t_s for c in cycles]) == pytest.approx(9.43, abs=0.01)
    assert s.peak_internal_N["beam"] == readme(7.5, 0.05)
    later = cycles[1:]  # the first pick is the reference; the beam settles 0.6 mm on its first put-down
    assert all(0.50 <= c.beam_mm <= 0.75 for c in later), [c.beam_mm for c in later]
    assert max(c.beam_deg for c in cycles) < 0.1
    assert max(c.grasp_mm for c in cycles) <= 0.13, "each weld within 0.13 mm of its grasp point"
    settled = cycles[2:]  # what the network holds settles after the first put-down and pick-up
    assert all(c.stored_J == readme(6.3e-6, 0.05e-6) for c in settled), [c.stored_J for c in settled]
    assert cycles[-1].stored_J - cycles[2].stored_J < 1e-7, "what the network holds does not grow"
    assert cycles[-1].rss_MB - cycles[1].rss_MB < 0.3, "memory grows by kilobytes a cycle"
    after_release = [
        e for v, e in zip(s.visits, s.tracking_mm_by_visit, strict=True) if v.state == "approach"
    ]
    assert max(after_release[1:]) < 8.0, "letting go of the beam does not throw the arms"
