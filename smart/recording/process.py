"""The recording's own process: ``python -m smart.recording.process`` reads the messages a
`smart.recording.Recorder` pickles to its standard input and carries them out on a
`smart.recording.sink.RerunSink`, in order.

It runs in its own session, so a Ctrl-C at the terminal reaches only the run, which then
sends what it still holds and closes the pipe; at the end of its input (the run closed it,
or died) the file is finished.  An error goes to standard error and the exit status.
"""

from __future__ import annotations

import contextlib
import os
import pickle
import queue
import sys
import threading

import numpy  # noqa: F401 - the messages hold arrays: imported here, not by both threads at once

from smart.recording.cadence import OPEN

_END = ("", ())


def _read(stream, into: queue.SimpleQueue) -> None:
    """Take every message off the pipe as it comes (while Rerun is still being imported, say),
    so that the run never waits for room in it."""
    try:
        while True:
            into.put(pickle.load(stream))
    except Exception:  # the end (EOFError), or a run cut off mid-message
        pass
    finally:
        into.put(_END)


def serve(stream) -> None:
    """Carry out every message on ``stream``: ``(OPEN, kwargs)`` first, then ``(method, args)``."""
    messages: queue.SimpleQueue = queue.SimpleQueue()
    threading.Thread(target=_read, args=(stream, messages), daemon=True).start()
    from smart.recording.sink import RerunSink

    sink = None
    try:
        while (message := messages.get()) is not _END:
            name, args = message
            if name == OPEN:
                sink = RerunSink(**args)
            else:
                getattr(sink, name)(*args)
    finally:
        if sink is not None:
            sink.close()


NICENESS = 5  # below the run's priority: where the two want one core, the run's ticks go first


def main() -> int:
    with contextlib.suppress(OSError):
        os.nice(NICENESS)
    try:
        serve(sys.stdin.buffer)
    except Exception as err:  # told to the run, which raises it as a RecordingError
        print(f"{type(err).__name__}: {err}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    status = main()
    sys.stderr.flush()
    os._exit(status)  # the file is finished: no interpreter teardown for the run to wait on
