"""A wave link cut in two, its halves in two processes over Zenoh on loopback: in lockstep the
same run as one network, to the bit; free-running, the robot side finds the task side dead
when its budget runs out and comes to rest with no jolt, and no delay, jitter or loss gives
out energy."""

import json
import os
import socket
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from smart.links.shim import ImpairedWire, Impairment
from smart.links.wire import WireError
from smart.links.zenoh_wire import open_session

ROOT = Path(__file__).resolve().parents[3]
PEER = Path(__file__).with_name("wire_peer.py")
ENV = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _peer(role: str, *args: str) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, str(PEER), role, *args],
        env=ENV,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def _both(*args: str, robot: tuple[str, ...] = (), task: tuple[str, ...] = ()) -> tuple[dict, dict]:
    """The robot side (listening) and the task side (connecting) on a fresh loopback port, each
    stopped within a bounded time whatever happens."""
    endpoint = ("--endpoint", f"tcp/127.0.0.1:{_free_port()}")
    procs = [_peer("robot", *endpoint, *args, *robot), _peer("task", *endpoint, *args, *task)]
    out = []
    try:
        for p in procs:
            stdout, stderr = p.communicate(timeout=120)
            assert p.returncode == 0, stderr
            out.append(json.loads(stdout))
    finally:
        for p in procs:
            if p.poll() is None:
                p.kill()
                p.wait(timeout=10)
    return out[0], out[1]


def test_in_lockstep_the_two_halves_run_as_one_network_to_the_bit():
    robot, task = _both("--lockstep", "--ticks", "600")
    local = json.loads(
        subprocess.run(
            [sys.executable, str(PEER), "local", "--ticks", "600"],
            env=ENV,
            capture_output=True,
            text=True,
            timeout=120,
            check=True,
        ).stdout
    )
    assert robot["q"] == local["q"], "the robot's joints, every tick"
    for name in ("puma_a_path", "puma_a_kbi"):
        assert task["energy"][name] == local["energy"][name]
    for name in ("puma_a_frame", "puma_a_kin", "puma_a_joints"):
        assert robot["energy"][name] == local["energy"][name]
    sent_r, written_r = zip(*robot["trace"], strict=True)
    sent_t, written_t = zip(*task["trace"], strict=True)
    assert list(written_t) == list(sent_r), "each tick, the task side writes what the robot side sent"
    assert list(written_r) == list(sent_t), "and the robot side what the task side sent"
    assert np.ptp(np.array(robot["q"]), axis=0).max() > 0.1, "the robot moved"


def test_when_the_task_side_dies_the_robot_comes_to_rest_with_no_jolt():
    robot, _ = _both("--ticks", "1800", "--budget-s", "0.1", task=("--stop-after", "600"))
    q = np.array(robot["q"])
    assert np.isfinite(q).all(), "never NaN to a robot"
    faults = [f for f in robot["faults"] if f[1] == "fault" and f[2] == "wire"]
    # a machine loaded by other tests may stall the task side for a budget before it dies:
    # the wire then faults and recovers; the last fault is the death
    assert faults, robot["faults"]
    assert faults[-1][0] > 600, "raised after the task side died"
    tick, _, _, silent_ticks, _ = faults[-1]
    assert silent_ticks == 101, "raised as the 100 ms budget (100 ticks) runs out, not later"
    speed = np.abs(np.diff(q[tick + 500 :], axis=0)).max() / 1e-3
    assert speed < 1e-3, f"at rest 0.5 s after ({speed:.2e} rad/s)"
    accel = np.abs(np.diff(q, n=2, axis=0)).max(axis=1) / 1e-6  # rad/s², the largest joint's
    silent_from = tick - int(silent_ticks) + 1  # no sample came from here on: no jitter either
    moving, stopping = accel[50 : silent_from - 50].max(), accel[silent_from : tick + 300].max()
    assert stopping <= 1.5 * moving, (
        f"no jolt as the waves stop: {stopping:.0f} rad/s² for {moving:.0f} moving"
    )


def test_no_delay_jitter_or_loss_gives_out_energy():
    robot, task = _both(
        "--ticks", "1200", "--budget-s", "0.2",
        robot=("--delay-s", "0.02", "--jitter-s", "0.005", "--loss", "0.05"),
        task=("--delay-s", "0.02", "--jitter-s", "0.005", "--loss", "0.05"),
    )  # fmt: skip
    assert np.isfinite(np.array(robot["q"])).all()
    assert robot["energy"]["wire"] + task["energy"]["wire"] >= -1e-9, "the wire gave out energy"


def test_an_address_beyond_loopback_needs_tls_or_insecure():
    with pytest.raises(
        WireError, match=r"reachable beyond this machine: use tls/10\.1\.2\.3:PORT with certificates"
    ):
        open_session("tcp/10.1.2.3:7447", listen=True)
    with pytest.raises(WireError, match="is not PROTO/HOST:PORT"):
        open_session("127.0.0.1:7447", listen=True)


class _Loop:
    def __init__(self):
        self.inbox = []

    def send(self, message):
        self.inbox.append(message)

    def receive(self, timeout_s):
        return self.inbox.pop(0) if self.inbox else None


def test_the_shim_holds_each_message_for_its_delay_and_loses_its_share():
    import time

    loop = _Loop()
    shim = ImpairedWire(loop, Impairment(delay_s=0.05, loss=0.5, seed=1))
    for k in range(200):
        loop.send(np.array([1.0, float(k)]))
    start = time.monotonic()
    assert shim.receive(None) is None, "nothing before its delay"
    got = []
    while (m := shim.receive(0.2)) is not None:
        got.append(int(m[1]))
    assert time.monotonic() - start >= 0.05
    assert 60 < len(got) < 140 and got == sorted(got), "about half lost, the rest in order"
    with pytest.raises(WireError, match="a link's loss is a share"):
        Impairment(loss=1.5)
