"""A Rerun recording of a run, off the control path: per-tick signals buffered in numpy and
sent in batches, events and state changes as they happen, all to the recording's own process
(`smart.recording.process`), which does every Rerun call on the other core.  Timelines
``sim_time`` and ``tick`` only (no wall clock): the same run gives the same file contents."""

from __future__ import annotations

import contextlib
import fcntl
import os
import pickle
import signal
import subprocess
import sys
import tempfile
import threading
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pinocchio as pin

from smart.errors import SmartError
from smart.recording.cadence import ANIMATE_EVERY, OPEN, SLOW_EVERY
from smart.recording.taps import Tap, Taps

FLUSH_TICKS = 1000  # recorded ticks per batch sent
PIPE_BYTES = 1 << 20  # room in the pipe for a batch: the loop seldom waits for the writer


class RecordingError(SmartError):
    """The recording file cannot be written."""


def viewer_unavailable() -> str | None:
    """Why no Rerun viewer can be opened here (None: one can)."""
    import shutil

    if shutil.which("rerun") is None and not (Path(sys.executable).parent / "rerun").exists():
        return "the 'rerun' viewer is not installed (pip install rerun-sdk)"
    if sys.platform.startswith("linux") and not (
        os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
    ):
        return "no display (DISPLAY and WAYLAND_DISPLAY are unset)"
    return None


@contextlib.contextmanager
def _interrupts_held(second_raises: bool = False) -> Iterator[None]:
    """A Ctrl-C held back until the block is done, then raised: a message half-written would
    end the file there, and everything sent after it would be lost.  With ``second_raises``,
    a second Ctrl-C is raised at once (the user will not wait)."""
    if threading.current_thread() is not threading.main_thread():  # signals reach the main thread only
        yield
        return
    held: list[tuple] = []

    def hold(*sig) -> None:
        if held and second_raises:
            raise KeyboardInterrupt
        held.append(sig)

    before = signal.signal(signal.SIGINT, hold)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, before)
        if held and callable(before):
            before(*held[0])
        elif held and before == signal.SIG_DFL:
            raise KeyboardInterrupt


def time_us(t_s: float) -> int:
    """A simulated time in whole microseconds: exact in the file, however the seconds were summed."""
    return int(np.round(t_s * 1e6))


class _Series:
    """One entity's rows of the batch under way, with the batch's indexes of the ticks they
    belong to: as signalled (copies, as they came: one list append a tick costs a third of a
    write into a preallocated table), and as blocks tapped (`Recorder.tap`)."""

    __slots__ = ("at", "blocks", "rows", "width")

    def __init__(self, width: int) -> None:
        self.rows: list = []
        self.at: list[int] = []
        self.blocks: list[tuple[np.ndarray, np.ndarray]] = []
        self.width = width

    def batch(self, ended: int) -> tuple[np.ndarray, np.ndarray]:
        """The rows of the ticks before ``ended`` and their tick indexes, in tick order."""
        at = [a for a, _ in self.blocks] + [np.array(self.at, dtype=np.intp)]
        rows = [r for _, r in self.blocks] + [np.array(self.rows, dtype=float).reshape(-1, self.width)]
        at_all, rows_all = np.concatenate(at), np.concatenate(rows)
        keep = np.flatnonzero(at_all < ended)
        keep = keep[np.argsort(at_all[keep], kind="stable")]
        return at_all[keep], rows_all[keep]

    def clear(self) -> None:
        self.rows, self.at, self.blocks = [], [], []


class Recorder:
    """Call `signal` for each entity every tick, then `end_tick`;
    `close` sends everything and waits for the file to be finished.

    Signals are copied into per-entity buffers as they come and sent every ``flush_ticks``
    ticks; ``every`` keeps one tick in ``every`` for bulky signals.  An entity may come and
    go (a link that exists in some states): it is sent at the ticks it was given.
    """

    def __init__(
        self,
        path: str | Path | None,
        *,
        recording_id: str = "run",
        flush_ticks: int = FLUSH_TICKS,
        every: int = 1,
        spawn: bool = False,
        look_at_W: np.ndarray | None = None,
    ):
        self.path = Path(path) if path is not None else None
        self._check_sinks(spawn)
        self.flush_ticks, self.every = flush_ticks, max(1, every)
        self._series: dict[str, _Series] = {}
        self._taps = Taps(flush_ticks + 1)  # entities read where they are kept, every tick kept
        self._slow_taps = Taps(flush_ticks // SLOW_EVERY + 1)  # and every `SLOW_EVERY`
        self._times: list[float] = []
        self._ticks: list[int] = []
        self._closed = False
        self._entity: dict[str, str] = {}  # a robot's or object's animated entity, named once
        self._errors = tempfile.TemporaryFile()  # noqa: SIM115 - open while the child runs
        self._child = subprocess.Popen(
            [sys.executable, "-m", "smart.recording.process"],
            stdin=subprocess.PIPE,
            bufsize=0,  # each message on its way at once: a run that dies loses none it sent
            stdout=subprocess.DEVNULL,
            stderr=self._errors,
            start_new_session=True,  # a Ctrl-C is for the run, which then closes the recording
        )
        with contextlib.suppress(OSError):  # a smaller pipe: the loop waits for the writer at times
            fcntl.fcntl(self._child.stdin.fileno(), fcntl.F_SETPIPE_SZ, PIPE_BYTES)
        path_text = None if self.path is None else str(self.path)
        look = None if look_at_W is None else np.asarray(look_at_W, dtype=float)
        args = {"path": path_text, "recording_id": recording_id, "every": self.every, "spawn": spawn}
        self._send(OPEN, dict(args, look_at_W=look))

    def _check_sinks(self, spawn: bool) -> None:
        if self.path is not None:
            try:
                self.path.parent.mkdir(parents=True, exist_ok=True)
                self.path.touch()
            except OSError as err:
                raise RecordingError(f"cannot write {self.path}: {err.strerror}") from err
        if spawn and (why := viewer_unavailable()) is not None:
            raise RecordingError(f"cannot open a Rerun viewer: {why}")
        if self.path is None and not spawn:
            raise RecordingError("a recording needs a file, a viewer, or both")

    def _send(self, name: str, *args) -> None:
        message = memoryview(pickle.dumps((name, args[0] if name == OPEN else args), protocol=5))
        try:
            with _interrupts_held():
                while message:
                    message = message[os.write(self._child.stdin.fileno(), message) :]
        except (BrokenPipeError, OSError):
            self._closed = True
            raise RecordingError(f"the recording stopped: {self._child_error()}") from None

    def _child_error(self) -> str:
        self._child.wait()
        self._errors.seek(0)
        text = self._errors.read().decode(errors="replace").strip()
        return text.splitlines()[-1] if text else f"its process exited with status {self._child.returncode}"

    # -- the cell -------------------------------------------------------------------
    def robot(self, name: str, urdf: str, X_W_B: pin.SE3, joint_names: list[str]) -> None:
        """A robot of the cell in 3D, from its URDF, on its base; animated by its `entity`'s signal."""
        entity = self._entity[name] = f"joints/{name}/q"
        self._send("robot", name, urdf, X_W_B.homogeneous, list(joint_names), entity)

    def box(self, name, size_m, rgba, X_W: pin.SE3, grips: dict[str, pin.SE3], fixed: bool = False) -> None:
        """An object of the cell: a ``fixed`` obstacle at ``X_W``, or a part placed by its `entity`'s
        signal."""
        self._entity[name] = f"/tf/objects/{name}"
        H_grips = {g: X.homogeneous for g, X in grips.items()}
        self._send("box", name, tuple(size_m), tuple(rgba), X_W.homogeneous, H_grips, fixed)

    def entity(self, name: str) -> str:
        """The animated entity of a robot or an object added with `robot` or `box`: `signal` it
        the robot's joint values, or the object's centre and rotation as a quaternion
        ``[x, y, z, qx, qy, qz, qw]``, each tick."""
        return self._entity[name]

    def holders(self, t_s: float, tick: int, obj: str, held_by: dict[str, str]) -> None:
        """Who holds which grasp point of ``obj`` from now on."""
        self._send("holders", time_us(t_s), tick, obj, held_by)

    def plan(self, t_s: float, tick: int, key: str, points_W: np.ndarray | None) -> None:
        """The path ``key`` follows from now on (None: no path)."""
        self._send("plan", time_us(t_s), tick, key, points_W)

    # -- signals --------------------------------------------------------------------
    def signal(self, entity: str, values: float | np.ndarray) -> None:
        """This tick's value(s) of ``entity`` (copied), the same number of values every time;
        a tick that `keeps` nothing records nothing."""
        s = self._series_of(entity, int(np.size(values)))
        s.rows.append(values.copy() if values.__class__ is np.ndarray else float(values))
        s.at.append(len(self._ticks))

    def tap(self, taps: list[Tap], slow: bool = False) -> None:
        """From this tick on, read each entity from its array (a `smart.recording.taps.Tap`) at
        every tick kept (``slow``: every `SLOW_EVERY`), instead of a `signal` a tick: one
        compiled copy a tick for them all.  The arrays (float64) must keep their place until
        the next call, which replaces all those of the cadence."""
        taps_now = self._slow_taps if slow else self._taps
        taps_now.close(self._series_of)
        taps_now.set(taps)

    def _series_of(self, entity: str, width: int) -> _Series:
        s = self._series.get(entity)
        if s is None:
            s = self._series[entity] = _Series(width)
        return s

    def keeps(self, tick: int, slow: bool = False) -> bool:
        """Whether this tick's signals are kept (one tick in ``every``, or in ``every·SLOW_EVERY``
        for the ``slow`` ones): skip computing them if not."""
        return tick % (self.every * SLOW_EVERY if slow else self.every) == 0

    def animates(self, tick: int) -> bool:
        """Whether this tick is a frame of the 3D cell (object poses are sent only then)."""
        return tick % (self.every * ANIMATE_EVERY) == 0

    def names(self, entity: str, names: list[str]) -> None:
        """Name the series of a multi-valued signal (its plot's legend)."""
        self._send("names", entity, list(names))

    def end_tick(self, t_s: float, tick: int) -> None:
        if tick % self.every == 0:
            at = len(self._ticks)
            self._taps.read(at)
            if tick % (self.every * SLOW_EVERY) == 0:
                self._slow_taps.read(at)
            self._times.append(t_s)
            self._ticks.append(tick)
        if len(self._ticks) >= self.flush_ticks:
            self.flush()

    def flush(self) -> None:
        """Send the batch under way, whole: a Ctrl-C meanwhile is raised once it is sent and
        the next one begun (cut in the middle, the batch would be lost, or sent twice)."""
        if not self._ticks:
            return
        with _interrupts_held():
            times = np.round(np.array(self._times) * 1e6).astype(np.int64)
            ended = len(self._ticks)  # a run stopped mid-tick sends the ticks it ended
            self._taps.close(self._series_of)
            self._slow_taps.close(self._series_of)
            batches = [(e, *s.batch(ended)) for e, s in self._series.items()]
            series = [(e, at, rows) for e, at, rows in batches if len(at)]
            self._send("batch", times, np.array(self._ticks), series)
            for s in self._series.values():
                s.clear()
            self._times, self._ticks = [], []

    # -- what happens ---------------------------------------------------------------
    def event(self, t_s: float, tick: int, text: str, warning: bool = False) -> None:
        self._send("event", time_us(t_s), tick, text, warning)

    def lane(self, lane: str, states: list[str], colors: list[int]) -> None:
        """A state timeline lane and how its states look (logged once, static)."""
        self._send("lane", lane, list(states), list(colors))

    def state(self, t_s: float, tick: int, lane: str, state: str) -> None:
        self._send("state", time_us(t_s), tick, lane, state)

    def graph(
        self, t_s: float, tick: int, nodes: list[tuple[str, str]], edges: list[tuple[str, str]]
    ) -> None:
        """The network's modules (id, label) and links, as they are from this tick on."""
        self._send("graph", time_us(t_s), tick, nodes, edges)

    def close(self) -> None:
        """Send what is buffered and wait for the file to be finished (safe to call twice, and
        after a crash); a `RecordingError` if it could not be.  A Ctrl-C meanwhile is raised once
        the file is finished; a second one leaves the recording's process to finish it alone."""
        if self._closed:
            return
        self._closed = True
        with _interrupts_held(second_raises=True):  # the pipe closed and the file waited for, whole
            try:
                self.flush()
            finally:
                with contextlib.suppress(OSError):
                    self._child.stdin.close()
                status = self._child.wait()
        if status != 0:
            raise RecordingError(f"the recording could not be finished: {self._child_error()}")
