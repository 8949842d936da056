"""The recording's writer: a Ctrl-C never leaves a file cut short of what was sent."""

import os
import signal

import numpy as np
import pytest
from rrd import column, read_rrd

from smart.recording import SLOW_EVERY, Recorder

TICKS = 20_000


def test_a_ctrl_c_while_the_file_is_finished_is_raised_once_every_tick_is_in_it(
    tmp_path, monkeypatch, ctrl_c_raises
):
    path = tmp_path / "signals.rrd"
    recorder = Recorder(path, flush_ticks=TICKS + 1)  # all of it sent at close
    for tick in range(TICKS):
        recorder.signal("/joints/q", np.full(6, float(tick)))
        recorder.end_tick(tick * 1e-3, tick)
    recorder.signal("/joints/q", np.zeros(6))  # a tick begun, never ended: not in the file
    child = recorder._child
    real_wait = child.wait

    def wait(*args, **kw):  # the Ctrl-C lands while the file is being finished
        os.kill(os.getpid(), signal.SIGINT)
        return real_wait(*args, **kw)

    monkeypatch.setattr(child, "wait", wait)
    with pytest.raises(KeyboardInterrupt):
        recorder.close()
    monkeypatch.undo()
    ticks = sorted(t for c in read_rrd(path)["/joints/q"] if "tick" in c for t in c["tick"])
    assert ticks == list(range(TICKS))


def test_a_second_ctrl_c_while_the_file_is_finished_stops_waiting_and_the_recording_finishes_it_alone(
    tmp_path, monkeypatch, ctrl_c_raises
):
    path = tmp_path / "signals.rrd"
    recorder = Recorder(path, flush_ticks=1000)
    for tick in range(200):
        recorder.signal("/joints/q", np.full(6, float(tick)))
        recorder.end_tick(tick * 1e-3, tick)
    child, waited = recorder._child, []
    real_wait = child.wait

    def wait(*args, **kw):
        os.kill(os.getpid(), signal.SIGINT)  # held: the file is waited for
        os.kill(os.getpid(), signal.SIGINT)  # raised at once: not waited for
        waited.append(True)
        return real_wait(*args, **kw)

    monkeypatch.setattr(child, "wait", wait)
    with pytest.raises(KeyboardInterrupt):
        recorder.close()
    assert not waited, "the second Ctrl-C is raised before the wait"
    monkeypatch.undo()
    assert child.wait(timeout=30) == 0, "the recording's process finishes the file alone"
    ticks = sorted(t for c in read_rrd(path)["/joints/q"] if "tick" in c for t in c["tick"])
    assert ticks == list(range(200))


def test_a_ctrl_c_while_a_batch_is_made_up_sends_it_whole_then_is_raised(
    tmp_path, monkeypatch, ctrl_c_raises
):
    """The Ctrl-C lands in the middle of making up the batch (before a byte of it is sent):
    the batch is still sent, once, and the Ctrl-C raised after."""
    import smart.recording.recorder as recording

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


def test_slow_taps_read_every_fifth_tick_kept_and_post_turns_an_arrays_rows_into_the_entitys(tmp_path):
    """A diagnostic tapped at the slow cadence (`SLOW_EVERY` ticks kept, here with every second
    tick kept) is read at those ticks only; ``post`` turns the rows read into the entity's (a
    norm here, a sum of two of its values there), over the whole batch at once; a slow tap
    replaced mid-batch leaves the fast ones alone."""
    path = tmp_path / "slow.rrd"
    recorder = Recorder(path, flush_ticks=40, every=2)
    b, q = np.zeros(2), np.zeros(1)
    recorder.tap([("/joints/q", q)])
    norm = lambda rows: np.linalg.norm(rows, axis=1)  # noqa: E731
    recorder.tap([("/waves", b, norm), ("/sum", b, lambda rows: rows[:, 0] + rows[:, 1])], slow=True)
    for tick in range(120):
        if tick == 61:
            b = np.zeros(2)  # the network laid out again: its waves elsewhere
            recorder.tap([("/waves", b, norm), ("/sum", b, lambda rows: rows[:, 0] + rows[:, 1])], slow=True)
        b[:] = 3.0 * tick, 4.0 * tick
        q[0] = tick
        recorder.end_tick(tick * 1e-3, tick)
    recorder.close()
    chunks = read_rrd(path)
    slow = list(range(0, 120, 2 * SLOW_EVERY))
    for entity in ("/waves", "/sum"):
        assert sorted(t for c in chunks[entity] if "tick" in c for t in c["tick"]) == slow, entity
    assert [np.ravel(v)[0] for v in column(chunks["/waves"], "Scalars:scalars")] == [5.0 * t for t in slow]
    assert [np.ravel(v)[0] for v in column(chunks["/sum"], "Scalars:scalars")] == [7.0 * t for t in slow]
    kept = sorted(t for c in chunks["/joints/q"] if "tick" in c for t in c["tick"])
    assert kept == list(range(0, 120, 2))
