"""Helpers for tests that start `smart` commands as processes of their own, on loopback."""

from __future__ import annotations

import os
import socket
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
ENV = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}


def free_port() -> int:
    """A loopback TCP port free now."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def smart(*args: str) -> list[str]:
    """The command line of ``smart ARGS`` with this Python."""
    return [sys.executable, "-m", "tasks.cli", *args]


def stop(p: subprocess.Popen, timeout_s: float = 20.0) -> tuple[str, str]:
    """``p``'s output, once it has ended (killed if it has not within ``timeout_s``)."""
    try:
        return p.communicate(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        p.kill()
        return p.communicate(timeout=10)
