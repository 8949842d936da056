"""One task's link to a served cell over Zenoh: two key expressions (one a direction), on which
travel control messages (JSON: requests, replies, each tick's cell state) and each robot's wave
samples (float64 arrays, a channel per robot), in the order they were sent.

What is sent waits in an outbox until the side next waits for something, or `flush`es: then
it goes as one Zenoh message.  So each tick's waves of every robot travel together, and the
cell never steps one robot on a newer tick's wave than another.  A message holds records, each
one byte saying what it is, four its length, then its body: ``J`` + UTF-8 JSON, or ``W`` + the
channel (two bytes) + the floats.  `channel` gives the `smart.links.wire.Wire` of one robot's
waves; `receive_control` the next control message.  An `Impairment` holds what comes in for its
delay (± its jitter) and loses its share of the waves (tests: a link made worse on purpose).
"""

from __future__ import annotations

import json
import queue
import time
from collections import deque
from collections.abc import Callable

import numpy as np

from smart.links.shim import HeldBack, Impairment

ROOT = "smart/cell"
HELLO = f"{ROOT}/hello"  # where a task asks for the cell: {"task": key, ...}


def task_keys(client: str) -> tuple[str, str]:
    """The two keys of one task's link: toward the cell, toward the task."""
    return f"{ROOT}/{client}/to-cell", f"{ROOT}/{client}/to-task"


class Link:
    """One side of a task's link: it publishes on ``send_key`` and reads ``receive_key``."""

    def __init__(
        self, session, send_key: str, receive_key: str, impairment: Impairment | None = None
    ) -> None:
        self.impairment = impairment or Impairment()
        self._held = HeldBack(self.impairment)  # what has come, held back by the impairment
        self._inbox: queue.SimpleQueue[bytes] = queue.SimpleQueue()
        self._control: deque[dict] = deque()
        self._waves: dict[int, deque[np.ndarray]] = {}
        self._pub = session.declare_publisher(send_key)
        self._sub = session.declare_subscriber(receive_key, lambda s: self._inbox.put(s.payload.to_bytes()))
        self._outbox: list[bytes] = []
        self.gone = False  # the other side is gone: a receive waits for nothing
        self.sent = self.received = 0  # messages, each way

    # -- sending ------------------------------------------------------------------------------
    def send_control(self, message: dict) -> None:
        self._add(b"J", json.dumps(message, separators=(",", ":")).encode())

    def send_wave(self, channel: int, floats: np.ndarray) -> None:
        self._add(
            b"W", channel.to_bytes(2, "little") + np.ascontiguousarray(floats, dtype=np.float64).tobytes()
        )

    def _add(self, kind: bytes, body: bytes) -> None:
        self._outbox += [kind, len(body).to_bytes(4, "little"), body]

    def flush(self) -> None:
        """Send what waits in the outbox, as one message."""
        if self._outbox:
            self._pub.put(b"".join(self._outbox))
            self._outbox.clear()
            self.sent += 1

    # -- receiving ----------------------------------------------------------------------------
    def receive_control(self, timeout_s: float | None) -> dict | None:
        """The next control message, waiting up to ``timeout_s`` (None: only one already here)."""
        return self._wait(lambda: self._control.popleft() if self._control else None, timeout_s)

    def receive_wave(self, channel: int, timeout_s: float | None) -> np.ndarray | None:
        inbox = self._waves.setdefault(channel, deque())
        return self._wait(lambda: inbox.popleft() if inbox else None, timeout_s)

    def _wait(self, take: Callable, timeout_s: float | None):
        self.flush()
        self._release()
        got = take()
        end = time.monotonic() + (0.0 if self.gone else timeout_s or 0.0)
        while got is None:
            now = time.monotonic()
            left = end - now
            later = self._held.next_due_s()
            wait = left if later is None else min(left, later)
            try:
                data = self._inbox.get(timeout=wait) if wait > 0 else self._inbox.get_nowait()
            except queue.Empty:
                if left <= 0:
                    return None
                data = None
            if data is not None:
                self._arrive(data)
                while True:  # everything else already here, in order
                    try:
                        self._arrive(self._inbox.get_nowait())
                    except queue.Empty:
                        break
            self._release()
            got = take()
        return got

    def _arrive(self, data: bytes) -> None:
        """A message has come: read now, or held as the impairment says."""
        if not self.impairment.delay_s:
            self._sort(data)
            return
        self._held.hold(data)
        self.received += 1

    def _release(self) -> None:
        while (data := self._held.pop_due()) is not None:
            self._sort(data)

    def _sort(self, data: bytes) -> None:
        self.received += 1
        at = 0
        while at + 5 <= len(data):
            kind, n = data[at : at + 1], int.from_bytes(data[at + 1 : at + 5], "little")
            body = data[at + 5 : at + 5 + n]
            at += 5 + n
            if kind == b"J":
                self._control.append(json.loads(body))
            elif kind == b"W":
                if self._held.lost():
                    continue  # a wave lost on the way (control messages are delivered, as Zenoh's are)
                channel = int.from_bytes(body[:2], "little")
                self._waves.setdefault(channel, deque()).append(np.frombuffer(body[2:], dtype=np.float64))

    def channel(self, index: int, before_send: Callable[[np.ndarray], None] | None = None) -> ChannelWire:
        return ChannelWire(self, index, before_send)

    def close(self) -> None:
        self.flush()
        self._sub.undeclare()
        self._pub.undeclare()


def send_once(session, key: str, message: dict) -> None:
    """One control message to whoever reads ``key`` (a link's receiving key), on a link opened
    for it alone: a refusal to a second task or station."""
    link = Link(session, key, f"{key}/unused")
    link.send_control(message)
    link.flush()
    time.sleep(0.01)  # Zenoh sends in the background: let it go before the publisher does
    link.close()


class ChannelWire:
    """One robot's waves on a `Link`: a `smart.links.wire.Wire`.  ``before_send`` runs before
    each message goes (the task side says there that a tick begins)."""

    def __init__(self, link: Link, index: int, before_send: Callable[[np.ndarray], None] | None) -> None:
        self.link, self.index, self._before = link, index, before_send

    def send(self, message: np.ndarray) -> None:
        if self._before is not None:
            self._before(message)
        self.link.send_wave(self.index, message)

    def receive(self, timeout_s: float | None) -> np.ndarray | None:
        return self.link.receive_wave(self.index, timeout_s)
