"""Two gantries on one runway, driven at each other, stop at their clearance."""

import numpy as np
import pinocchio as pin
import pytest

from smart.chains import Arm, arm_tail, autonomous
from smart.errors import ConstantsError
from smart.events import EventKind
from smart.modules import Runway, RunwayConstants
from smart.network import Network
from smart.sim import World, sandia


def test_gantries_driven_at_each_other_stop_at_the_clearance_without_pushing():
    with World(sandia().with_robots(["par_a", "par_b"])) as w:
        a, b = w.robot("par_a"), w.robot("par_b")
        tails = {r.name: arm_tail(Arm(r, r.X_W_B)) for r in (a, b)}
        net = Network(dt_s=w.dt_s)
        with net.edit() as e:
            for r, dx in ((a, 2.5), (b, -1.0)):  # they would end 1.5 m *past* each other's clearance
                X0 = r.tool_pose_W()
                target = pin.SE3(X0.rotation, X0.translation + [dx, 0.0, 0.0])
                autonomous(Arm(r, r.X_W_B), target_W=target, duration_s=4.0, tail=tails[r.name]).add_to(e)
            e.add(Runway("runway", tails["par_a"][1], tails["par_b"][1], a.X_W_B, b.X_W_B, RunwayConstants()))
        gaps, qb, events = [], [], []
        for _ in range(6000):
            events += net.step()
            w.step()
            gaps.append(b.measure().q[0] - a.measure().q[0])
            qb.append(b.measure().q[0])
        assert min(gaps) > 1.5 - 0.025, f"came {1.5 - min(gaps):.3f} m inside the clearance"
        assert abs(gaps[-1] - 1.5) < 0.01
        assert np.diff(qb).max() < 1e-4, "par_b was pushed back by par_a"
        clearance = [ev for ev in events if ev.kind is EventKind.CLEARANCE]
        assert clearance and clearance[0].source == "runway" and "par_a and par_b" in clearance[0].message


def test_gantries_on_different_rails_are_refused():
    with World(sandia().with_robots(["par_a", "puma_b"])) as w:
        a, b = w.robot("par_a"), w.robot("puma_b")
        ja, jb = arm_tail(Arm(a, a.X_W_B))[1], arm_tail(Arm(b, b.X_W_B))[1]
        with pytest.raises(ConstantsError, match="par_a and puma_b do not run along one rail"):
            Runway("runway", ja, jb, a.X_W_B, b.X_W_B, RunwayConstants())
