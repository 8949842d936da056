"""The recording's writer: a Ctrl-C never leaves a file cut short of what was sent."""

import os
import signal
import threading

import numpy as np
import pytest
from rrd import read_rrd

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
