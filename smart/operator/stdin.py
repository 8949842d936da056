"""Typed commands in the terminal a run was started from: a word and Enter is an event
(``pause``, ``resume``, ``abort``, ``confirm``, or any name a task waits for)."""

from __future__ import annotations

import os
import select
from typing import TextIO

from smart.operator.sample import NO_INPUT, OperatorSample


class StdinCommands:
    """Reads whole lines from ``stream`` without ever waiting for one (POSIX ``select``)."""

    def __init__(self, stream: TextIO) -> None:
        self.fd = stream.fileno()  # read below Python's buffering, or select would miss lines
        self.rejected: list[str] = []  # lines that were not a name
        self._pending = ""
        self._open = True

    def poll(self, t_s: float) -> OperatorSample:
        while self._open and select.select([self.fd], [], [], 0.0)[0]:
            data = os.read(self.fd, 4096)
            if not data:  # the other end closed
                self._open = False
                break
            self._pending += data.decode("utf-8", errors="replace")
        *lines, self._pending = self._pending.split("\n")
        events = []
        for line in lines:
            word = line.strip()
            if word.isidentifier():
                events.append(word)
            elif word:
                self.rejected.append(word)
        return OperatorSample(None, tuple(events)) if events else NO_INPUT

    def close(self) -> None:
        pass
