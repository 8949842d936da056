"""A wire's robot-side end, fed by hand in one process (no transport, no clock): what it writes
through a gap in the samples, and how much energy it may give out ahead of what it received."""

from __future__ import annotations

from collections import deque

import numpy as np
import pytest

from smart.chains import autonomous
from smart.links import LinkSpec
from smart.links.wire import ANSWERS_NEW, Sample, WireConstants, WireEnd
from smart.network import Network
from smart.port import PortState, Role, slot_size
from smart.tools.scenes import beam_scene


class HandWire:
    """A `Wire` whose incoming samples a test puts in, and whose outgoing ones it ignores."""

    def __init__(self) -> None:
        self.inbox: deque[np.ndarray] = deque()

    def send(self, message: np.ndarray) -> None:
        pass

    def receive(self, timeout_s: float | None) -> np.ndarray | None:
        return self.inbox.popleft() if self.inbox else None


def _robot_side(budget_s: float = 0.1):
    """A PUMA's FRAME, ROBOT-KIN and ROBOT-JOINTS, fed by a paced wire's robot-side end."""
    scene = beam_scene(1)
    arm = scene.arms[0]
    chain = autonomous(arm, target_W=scene.tool_world(0), duration_s=1.0)
    _path, kbi, frame, kin, joints = chain.modules
    wire = HandWire()
    end = WireEnd(
        "wire", Role.DOWN, wire, WireConstants(tuple(kbi.down.B), budget_s=budget_s), announce=False
    )
    net = Network()
    net.build([end, frame, kin, joints], [LinkSpec("wire.end", f"{frame.name}.world"), *chain.links[2:]])
    return scene, net, end, wire


def _sample(end: WireEnd, stamp: int, w: np.ndarray) -> np.ndarray:
    return np.concatenate(
        [[Sample.TICK.value, float(stamp), 0.0], w, np.zeros(slot_size(end.end.spec.space, 6))]
    )


def test_a_gap_is_bridged_by_the_last_wave_fading_over_the_budget_never_cut_to_zero():
    scene, net, end, wire = _robot_side(budget_s=0.1)
    w = np.array([3.0, -1.0, 2.0, 0.5, 0.2, -0.4])  # a held part's weight, say: force-carrying
    written = []
    for tick in range(200):
        if tick < 100 or tick >= 140:  # a 40-tick gap from tick 100
            wire.inbox.append(_sample(end, tick, w))
        net.step()
        scene.step_robots(net.dt_s)
        written.append(end.end.b.copy())
    for age in range(1, 41):
        assert written[99 + age] == pytest.approx(w * (1.0 - age / 100), rel=1e-12), f"tick {age} of the gap"
    assert written[140] == pytest.approx(w, rel=1e-12), "the first sample after the gap, as it came"


def test_what_an_end_gives_out_ahead_of_what_it_received_is_one_fade_of_its_last_wave():
    """Gaps one after another, with nothing after them to pay back: the end's advance stops at
    one fade of the last wave over the budget (½·dt·|w|²·budget/3), and the waves it writes
    then shrink rather than go on giving out more."""
    scene, net, end, wire = _robot_side(budget_s=0.1)
    w = np.array([3.0, -1.0, 2.0, 0.5, 0.2, -0.4])
    received = given = 0.0
    half_dt = 0.5 * net.dt_s
    for tick in range(2000):
        if tick % 60 < 10:  # 10 samples, then 50 ticks of nothing, again and again
            wire.inbox.append(_sample(end, tick, w))
            received += half_dt * float(w @ w)
        net.step()
        scene.step_robots(net.dt_s)
        b = end.end.b
        given += half_dt * float(b @ b)
        assert given <= received + half_dt * float(w @ w) * 100 / 3 + 1e-12, f"tick {tick}"
    assert given > received, "the gaps were bridged (an advance was taken)"


def _task_side(lockstep: bool = False):
    """A PUMA's PATH and KBI, ending at a paced wire's task-side end, fed by hand."""
    scene = beam_scene(1)
    chain = autonomous(scene.arms[0], target_W=scene.tool_world(0), duration_s=1.0)
    path, kbi = chain.modules[:2]
    wire = HandWire()
    constants = WireConstants(tuple(kbi.down.B), budget_s=0.1, lockstep=lockstep)
    state = PortState(scene.tool_world(0), np.zeros(6), np.zeros(6))
    end = WireEnd("wire", Role.UP, wire, constants, far_state=lambda: state)
    net = Network().build([path, kbi, end], [chain.links[0], LinkSpec(f"{kbi.name}.down", "wire.end")])
    return net, end, wire


def _answer(end: WireEnd, stamp: int, w: np.ndarray, flags: float) -> np.ndarray:
    message = _sample(end, stamp, w)
    message[2] = flags
    return message


def test_after_a_rewire_the_task_side_writes_its_primed_wave_until_the_new_chain_answers():
    """The samples that come in the round trip after a rewire answer the chain before it: the
    end writes the wave the new chain was primed with until a sample says it answers the new
    chain; then what comes, as it comes."""
    net, end, wire = _task_side()
    old, new = np.full(6, 0.7), np.array([0.1, -0.2, 0.3, 0.0, 0.05, -0.1])
    for tick in range(20):
        wire.inbox.append(_answer(end, tick, old, 0.0))
        net.step()
    primed = np.array([0.3, 0.3, -0.1, 0.02, 0.0, 0.01])
    end.rewired()
    end.end.b[:] = primed  # what the network's priming leaves in the end's port
    written = []
    for tick in range(20, 80):
        wire.inbox.append(_answer(end, tick, new if tick >= 60 else old, ANSWERS_NEW if tick == 60 else 0.0))
        net.step()
        written.append(end.end.b.copy())
    assert all(np.array_equal(w, primed) for w in written[:40]), "stale answers are not written"
    assert written[40] == pytest.approx(new, rel=1e-12), "the new chain's first answer, as it came"


def test_in_lockstep_a_rewire_changes_nothing_and_paced_the_wait_is_bounded():
    net, end, wire = _task_side(lockstep=True)
    end.rewired()
    w = np.full(6, 0.4)
    wire.inbox.append(_answer(end, 0, w, 0.0))
    net.step()
    assert end.end.b == pytest.approx(w, rel=1e-12), "lockstep: each answer is this tick's"
    net, end, wire = _task_side()
    end.rewired()
    for tick in range(400):  # the answer to the new chain never comes
        wire.inbox.append(_answer(end, tick, w, 0.0))
        net.step()
    assert end.end.b == pytest.approx(w, rel=1e-12), "after three budgets, what comes is written"
