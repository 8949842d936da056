"""A network under faults: a module that raises or writes NaN, a link that drops or delays."""

import numpy as np
import pinocchio as pin
import pytest
from scenes import beam_scene

from smart.chains import arm_tail, autonomous
from smart.events import EventKind
from smart.kernels.layout import FAULT_NAN, FAULT_RAISE
from smart.links import LinkMode
from smart.network import Network

FADE_TICKS = 50  # the README: a failed module's waves fade to zero over 50 ticks
STALE_TICKS = 10  # and a link that brings no new wave for more than 10 ticks is a fault


def _moving_arm(duration_s: float = 1.0):
    """One ideal PUMA driven 0.2 m sideways: PATH, KBI, FRAME, ROBOT-KIN, ROBOT-JOINTS."""
    scene = beam_scene(1)
    arm = scene.arms[0]
    X = scene.tool_world(0)
    tail = arm_tail(arm)
    chain = autonomous(
        arm, target_W=pin.SE3(X.rotation, X.translation + [0, 0.2, 0]), duration_s=duration_s, tail=tail
    )
    net = Network()
    with net.edit() as e:
        chain.add_to(e)
    return net, arm, chain, tail


def _run(net, arm, n):
    events = []
    for _ in range(n):
        events += net.step()
        arm.robot.step(net.dt_s)
    return events


def test_a_module_that_raises_is_a_fault_event_and_its_waves_fade_to_zero():
    net, arm, chain, _tail = _moving_arm()
    _run(net, arm, 300)
    kbi = next(m for m in chain.modules if m.KIND == "KBI")
    net.inject(kbi.name, FAULT_RAISE, "ZeroDivisionError: in the test")
    before = kbi.down.b.copy()
    events = net.step()
    arm.robot.step(net.dt_s)
    faults = [e for e in events if e.kind is EventKind.FAULT]
    assert len(faults) == 1 and faults[0].source == kbi.name
    assert (
        faults[0].message
        == "KBI 'puma_a_kbi' raised ZeroDivisionError: in the test; it no longer runs, its waves fade to zero"
    )
    assert faults[0].t_s == pytest.approx(0.3)
    assert net.failed == {kbi.name: "raised ZeroDivisionError: in the test"}
    assert np.linalg.norm(kbi.down.b) <= np.linalg.norm(before) + 1e-12  # its last wave, not a jump
    E0 = net.port_energy()[f"{kbi.name}.down"]
    seen = []
    for _ in range(FADE_TICKS + 5):
        _run(net, arm, 1)
        seen.append(float(np.linalg.norm(kbi.down.b)))
    # from its last wave, linearly to nothing: the k-th tick after the fault sends (1 − k/50) of it
    np.testing.assert_allclose(
        seen[:FADE_TICKS], np.linalg.norm(before) * (1 - np.arange(1, 51) / 50), atol=1e-9
    )
    assert seen[FADE_TICKS - 2] > 0.0 and not any(seen[FADE_TICKS - 1 :])
    assert not kbi.down.b.any() and not kbi.up.b.any(), "after the fade: a matched termination"
    given = E0 - net.port_energy()[f"{kbi.name}.down"]  # energy the fade sent down
    assert given <= 0.5 * net.dt_s * float(before @ before) * FADE_TICKS / 3 + 1e-9
    assert np.isfinite(arm.robot.measure().q).all()
    speed = np.abs(arm.robot.measure().qd).max()
    _run(net, arm, 300)
    assert np.abs(arm.robot.measure().qd).max() < speed, "the robot comes to rest"


def test_the_first_module_to_write_nan_is_the_fault_and_nothing_downstream_keeps_it():
    net, arm, chain, tail = _moving_arm()
    _run(net, arm, 200)
    kbi = next(m for m in chain.modules if m.KIND == "KBI")
    net.inject(kbi.name, FAULT_NAN)
    events = net.step()
    faults = {e.source: e.message for e in events if e.kind is EventKind.FAULT}
    assert "wrote a non-finite wave" in faults[kbi.name]
    assert "non-finite wave or reference; holding" in faults[tail[1].name]  # what reached it
    assert set(net.failed) == {kbi.name}, "the readers of its NaN are victims, not faults"
    for m in net.modules.values():
        for p in m.ports.values():
            assert np.isfinite(p.b).all(), p.path
    _run(net, arm, 100)
    assert np.isfinite(arm.robot.measure().q).all()
    assert set(net.failed) == {kbi.name}


def test_a_failed_module_leaves_with_the_next_edit_and_the_new_one_starts_from_the_measurement():
    net, arm, chain, tail = _moving_arm()
    _run(net, arm, 200)
    path = chain.modules[0]
    net.inject(path.name, FAULT_RAISE, "RuntimeError: x")
    _run(net, arm, 1)
    with net.edit() as e:
        e.remove(*[m.name for m in chain.modules if m not in tail])
        X = arm.X_W_B * arm.robot.model.fk(arm.robot.measure().q)
        again = autonomous(arm, target_W=X, duration_s=0.3, tail=tail, name="again")
        e.add(*again.modules[:3])
        e.links.extend(again.links[:3])
    assert net.failed == {}
    assert not [e for e in _run(net, arm, 400) if e.kind is EventKind.FAULT]


def _tail_link(tail):
    kin, joints = tail
    return kin.name + ".joint", joints.name + ".joint"


def test_a_dropped_link_fades_the_last_wave_out_and_its_watchdog_fires_after_the_stale_limit():
    net, arm, _chain, tail = _moving_arm()
    _run(net, arm, 300)
    imp = net.impair(*_tail_link(tail))
    assert not [e for e in _run(net, arm, 50) if e.kind is EventKind.FAULT], "healthy: one tick late"
    imp.mode = LinkMode.DROP
    reader = tail[1].joint
    _run(net, arm, 1)  # the last wave sent before the drop still arrives
    last = reader.a.copy()
    ticks = None
    for k in range(1, 40):
        events = _run(net, arm, 1)
        if k < STALE_TICKS:  # nothing new: the last wave again, fading linearly (a passive bridge)
            np.testing.assert_allclose(reader.a, max(0.0, 1 - k / STALE_TICKS) * last, atol=1e-12)
        else:
            assert not reader.a.any(), "a dead link ends as a matched termination"
        if any(e.kind is EventKind.FAULT for e in events):
            ticks = k + 1
            fault = next(e for e in events if e.kind is EventKind.FAULT)
            break
    assert ticks == STALE_TICKS + 1
    assert fault.message.startswith("link ") and f"no new wave for {STALE_TICKS + 1} ticks" in fault.message
    imp.mode = LinkMode.HEALTHY
    _run(net, arm, 200)
    assert min(net.link_energy().values()) >= -1e-6, "losing waves never makes energy"


def test_a_delayed_link_delivers_each_wave_once_in_order_and_late():
    net, arm, _chain, tail = _moving_arm(duration_s=2.0)
    _run(net, arm, 300)
    imp = net.impair(*_tail_link(tail))
    kin, joints = tail
    imp.mode, imp.delay_ticks, imp.stale_ticks = LinkMode.DELAY, 5, 50
    sent, got = [], []
    for _ in range(60):
        sent.append(kin.joint.b.copy())
        _run(net, arm, 1)
        got.append(joints.joint.a.copy())
    # the wave written in tick k arrives at the start of tick k + 5 (scaled down only if it would
    # deliver more energy than the link has taken in: the bridge of the first ticks spent some)
    for k in range(10, 60):
        scale = float(got[k] @ sent[k - 4]) / float(sent[k - 4] @ sent[k - 4])
        np.testing.assert_allclose(got[k], scale * sent[k - 4], atol=1e-12)
        assert 0.0 < scale <= 1.0 + 1e-12
    assert np.mean([float(np.linalg.norm(got[k]) / np.linalg.norm(sent[k - 4])) for k in range(30, 60)]) > 0.9
    imp.mode = LinkMode.HEALTHY  # the waves still in flight are dropped, not bunched up
    newest = kin.joint.b.copy()
    _run(net, arm, 1)
    scale = float(joints.joint.a @ newest) / float(newest @ newest)
    np.testing.assert_allclose(joints.joint.a, scale * newest, atol=1e-12)  # the newest, not a backlog
    assert 0.0 <= scale <= 1.0 + 1e-12
    assert min(net.link_energy().values()) >= -1e-6
