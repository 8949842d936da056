"""The cell's robots, welds and held parts in one call a phase are the same run, to the bit, as
each on its own, faults and all."""

import numpy as np

from smart.events import EventKind
from smart.sim.lift import Lift, LiftPlan

TRIPLE = LiftPlan(("puma_a", "puma_b", "par_a"), ("left", "right", "middle"), duration_s=1.0)


def _carry(cell_calls: bool, fault) -> tuple[np.ndarray, np.ndarray, list[str]]:
    with Lift(TRIPLE, cell_calls=cell_calls) as lift:
        lift.build()
        net, w = lift.network, lift.world
        q, f, events = [], [], []
        for k in range(700):
            if k == 300:
                fault(w)
            net.step()
            w.step()
            q.append(np.concatenate([r.io.q for r in w.robots.values()]))
            f.append(w.internal_force_N("beam"))
            events += [f"{e.t_s:.3f} {e.kind.name} {e.message}" for e in w.drain_events()]
        return np.array(q), np.array(f), events


def _stall(w) -> None:
    w.robot("puma_b").effort_scale[1] = 0.05


def _frozen_encoder(w) -> None:
    r = w.robot("puma_a")
    r.frozen[2] = float(r.io.q[2])


def _bad_wrist(w) -> None:
    w.grasps["par_a"].sensor_fault = lambda raw: raw + 900.0


def test_one_call_a_phase_is_each_robot_weld_and_part_on_its_own_faults_and_all():
    for fault, kind in ((_stall, "stalled"), (_frozen_encoder, "read through"), (_bad_wrist, "wrist")):
        (q1, f1, e1), (q2, f2, e2) = _carry(True, fault), _carry(False, fault)
        assert np.abs(q1[-1] - q1[0]).max() > 0.02, "the robots moved"
        assert any(kind in e for e in e1), (kind, e1)
        np.testing.assert_array_equal(q1, q2)
        np.testing.assert_array_equal(f1, f2)
        assert e1 == e2
        assert any(EventKind.FAULT.name in e for e in e1)
