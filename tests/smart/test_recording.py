"""The recording's writer: a Ctrl-C never leaves a file cut short of what was sent."""

import os
import signal
import threading

import numpy as np
import pytest
from rrd import column, read_rrd

from smart.recording import Recorder

TICKS = 20_000


def test_a_ctrl_c_while_the_file_is_finished_is_raised_once_every_tick_is_in_it(tmp_path):
    path = tmp_path / "signals.rrd"
    recorder = Recorder(path, flush_ticks=TICKS + 1)  # all of it sent at close
    for tick in range(TICKS):
        recorder.signal("/joints/q", np.full(6, float(tick)))
        recorder.end_tick(tick * 1e-3, tick)
    recorder.signal("/joints/q", np.zeros(6))  # a tick begun, never ended: not in the file
    ctrl_c = threading.Timer(0.05, os.kill, (os.getpid(), signal.SIGINT))
    ctrl_c.start()
    with pytest.raises(KeyboardInterrupt):
        recorder.close()  # the recording's process is still starting: 50 ms is well inside it
    ctrl_c.join()
    ticks = sorted(t for c in read_rrd(path)["/joints/q"] if "tick" in c for t in c["tick"])
    assert ticks == list(range(TICKS))


def test_a_ctrl_c_while_a_batch_is_made_up_sends_it_whole_then_is_raised(tmp_path, monkeypatch):
    """The Ctrl-C lands in the middle of making up the batch (before a byte of it is sent):
    the batch is still sent, once, and the Ctrl-C raised after."""
    import smart.recording as recording

    path = tmp_path / "signals.rrd"
    recorder = Recorder(path, flush_ticks=1000)
    for tick in range(200):
        recorder.signal("/joints/q", np.full(6, float(tick)))
        recorder.end_tick(tick * 1e-3, tick)
    real, fired = recording._Series.batch, []

    def batch(*args, **kw):
        if not fired:
            fired.append(True)
            os.kill(os.getpid(), signal.SIGINT)  # the handler runs before this returns
        return real(*args, **kw)

    monkeypatch.setattr(recording._Series, "batch", batch)
    with pytest.raises(KeyboardInterrupt):
        recorder.close()
    monkeypatch.undo()
    ticks = sorted(t for c in read_rrd(path)["/joints/q"] if "tick" in c for t in c["tick"])
    assert fired and ticks == list(range(200))


def test_tapped_arrays_are_recorded_as_they_are_at_each_tick_and_a_new_tap_takes_over(tmp_path):
    path = tmp_path / "taps.rrd"
    recorder = Recorder(path, flush_ticks=40)  # taps replaced mid-batch, and batches cut
    q, f = np.zeros(3), np.zeros(1)
    recorder.tap([("/joints/q", q), ("/force", f)])
    for tick in range(100):
        if tick == 55:
            q = np.zeros(3)  # the robot's joints bound to new arrays: tapped again
            recorder.tap([("/joints/q", q), ("/force", f)])
        q[:] = tick, -tick, 2 * tick
        f[0] = 0.5 * tick
        recorder.end_tick(tick * 1e-3, tick)
    q[:] = -1.0  # a tick begun, never ended: not in the file
    recorder.close()
    chunks = read_rrd(path)
    ticks = sorted(t for c in chunks["/joints/q"] if "tick" in c for t in c["tick"])
    assert ticks == list(range(100))
    assert [np.ravel(v)[0] for v in column(chunks["/force"], "Scalars:scalars")] == [
        0.5 * t for t in range(100)
    ]
    q = [np.ravel(v).tolist() for v in column(chunks["/joints/q"], "Scalars:scalars")]
    assert q == [[t, -t, 2 * t] for t in range(100)], "each tick's values, through the new tap too"
