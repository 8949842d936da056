"""CLEARANCE keeps robots apart and off the table: they slow and stop short, nothing touches."""

import numpy as np
import pinocchio as pin
import pytest

from smart.chains import Arm, arm_tail, autonomous
from smart.errors import ConstantsError
from smart.events import EventKind
from smart.modules import Clearance, ClearanceConstants, Obstacle
from smart.network import Network
from smart.sim import World, sandia
from smart.sim.quiet_pybullet import pb


def _drive(targets: dict[str, np.ndarray], clearance: bool, seconds: float = 4.0):
    """Each robot's tool to a world point in 3 s: each tick's gaps, the contacts, the events,
    and how far each tool moved from its start."""
    with World(sandia().with_robots(list(targets))) as w:
        robots = [w.robot(n) for n in targets]
        start = {r.name: r.tool_pose_W().translation for r in robots}
        tails = {r.name: arm_tail(Arm(r, r.X_W_B)) for r in robots}
        net = Network(dt_s=w.dt_s)
        with net.edit() as e:
            for r in robots:
                goal = pin.SE3(r.tool_pose_W().rotation, targets[r.name])
                autonomous(Arm(r, r.X_W_B), target_W=goal, duration_s=3.0, tail=tails[r.name]).add_to(e)
            obstacles = [Obstacle.of_box(w.objects["table"].spec)]
            constants = ClearanceConstants(enforce=clearance)  # off: it only measures the gaps
            keeper = Clearance(
                "clearance", [(tails[r.name][1], r.X_W_B) for r in robots], obstacles, constants
            )
            e.add(keeper)
        gaps: dict[str, list[float]] = {}
        events, touching = [], 0
        for _ in range(round(seconds / w.dt_s)):
            events += net.step()
            w.step()
            for pair, g in keeper.gaps_m.items():
                gaps.setdefault(pair, []).append(g)
            a, b = robots[0].body, robots[-1].body
            touching += len(pb.getContactPoints(a, b, physicsClientId=w.client)) if len(robots) > 1 else 0
            touching += sum(
                len(pb.getContactPoints(r.body, w.objects["table"].body, physicsClientId=w.client))
                for r in robots
            )
        moved = {r.name: float(np.linalg.norm(r.tool_pose_W().translation - start[r.name])) for r in robots}
        return {p: np.array(g) for p, g in gaps.items()}, touching, events, moved


# The README: robots 0.10 m apart (the default), stopped 10 mm outside it; each of two robots may
# close their gap no faster than half of 5 s⁻¹ times what is left to that stop; gaps every 5 ms.
CLEARANCE_M, MARGIN_M, GAIN_PER_S, TABLE_M = 0.10, 0.010, 5.0, 0.03

# The gantry's tool is driven to just beside the PUMA's, which holds still.
AT_THE_PUMA = {"puma_a": np.array([0.85, 0.19, 1.25]), "par_a": np.array([0.9, 0.19, 1.25])}


def test_a_gantry_driven_at_an_arm_slows_as_the_rate_law_says_and_stays_110_mm_from_it():
    kept, touching, events, moved = _drive(AT_THE_PUMA, clearance=True, seconds=8.0)
    free, touching_free, _, _ = _drive(AT_THE_PUMA, clearance=False)
    gap, gap_free = kept["puma_a/par_a"], free["puma_a/par_a"]
    assert gap_free.min() < 0.0 and touching_free > 0, "without it the same motion collides"
    assert touching == 0
    assert CLEARANCE_M < gap.min() <= CLEARANCE_M + MARGIN_M, "stopped between the clearance and its margin"
    held = gap[4000:]  # from a second after its path ended: the gantry is held, still pushed on
    assert held.min() > CLEARANCE_M + MARGIN_M - 1e-3 and held.max() < CLEARANCE_M + MARGIN_M + 1e-3, (
        "it stays 110 mm apart: it does not creep in"
    )
    assert moved["puma_a"] < 1e-4, "the arm was not pushed"
    # The gantry alone closes the gap, at most at half the gain: it is slowed from the gap where
    # its free speed first exceeds that.
    g = gap_free[4::5]  # one sample a measurement
    closing = -np.diff(g) / 5e-3
    onset = int(np.argmax(closing > 0.5 * GAIN_PER_S * (g[1:] - CLEARANCE_M - MARGIN_M)))
    slowed = int(np.argmax(gap[4::5][: len(g)] - g > 1e-4)) - 1
    assert 0 <= slowed - onset <= 8, (onset, slowed)  # 30 ms measured: the servos' lag
    assert g[onset] == pytest.approx(0.19, abs=0.01)
    changes = np.flatnonzero(np.diff(gap)) + 1
    assert set(changes % 5) == {0}, "measured every 5 ms"
    held = [e for e in events if e.kind is EventKind.CLEARANCE]
    assert held and "puma_a and par_a held" in held[0].message


# Both move: the arm's tool and the gantry's swap sides, on paths 25 cm apart in y.
CROSSING = {"puma_a": np.array([1.15, 0.30, 1.25]), "par_a": np.array([0.85, 0.05, 1.25])}


def test_two_robots_on_crossing_paths_stop_short_of_each_other_and_never_touch():
    gaps, touching, _, _ = _drive(CROSSING, clearance=True, seconds=5.0)
    assert CLEARANCE_M < gaps["puma_a/par_a"].min() <= CLEARANCE_M + MARGIN_M and touching == 0
    gaps, touching, _, _ = _drive(CROSSING, clearance=False, seconds=5.0)
    assert gaps["puma_a/par_a"].min() < 0.0 and touching > 0, "without it they collide"


def test_an_arm_driven_into_the_table_stops_above_it():
    down = {"puma_a": np.array([1.1, 0.19, 0.6])}  # 20 cm into the table top (z = 0.8)
    gaps, touching, _, _ = _drive(down, clearance=True)
    gap = gaps["puma_a/table"]
    assert TABLE_M < gap.min() <= TABLE_M + MARGIN_M and touching == 0, "the tool within 30 mm, no nearer"
    assert gap[-1] == pytest.approx(TABLE_M + MARGIN_M, abs=1e-3), "at rest 10 mm outside it"


def test_constants_are_checked():
    with pytest.raises(ConstantsError, match="at least 2 samples"):
        ClearanceConstants(samples_per_link=1)
