"""The exceptions of the `smart` package: one root, typed subclasses."""

from __future__ import annotations

from collections.abc import Iterable


class SmartError(Exception):
    """Root of every error raised by the SMART network."""


class PortConnectionError(SmartError):
    """Two ports cannot be connected (size, impedance, direction, or already in use)."""


class UnknownNameError(SmartError, KeyError):
    """A module or port name does not exist; the message lists the valid choices."""

    def __init__(self, what: str, name: str, choices: Iterable[str]) -> None:
        valid = ", ".join(sorted(choices)) or "(none)"
        super().__init__(f"unknown {what} '{name}'; valid choices: {valid}")

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0])


class TopologyError(SmartError):
    """The network's graph is invalid (cycle of zero-delay links, dangling port, duplicate)."""


class ConstantsError(SmartError, ValueError):
    """A module's filter constants are out of range or inconsistent."""


class RobotModelError(SmartError):
    """A robot model cannot be built or does not fit the module it is given to."""


class SimError(SmartError):
    """The simulated work cell cannot be built or stepped as asked."""


class GraspError(SimError):
    """A grasp cannot be made: the tool is too far from the grasp point, or it is taken."""


class FaultSpecError(SmartError, ValueError):
    """A fault to inject is malformed or names something the cell does not have."""


class CellFileError(SmartError):
    """A cell file is wrong: ``file:line:col: error: message``, at the key that is wrong."""

    def __init__(self, path: str, line: int, column: int, message: str) -> None:
        self.path, self.line, self.column, self.message = path, line, column, message
        super().__init__(f"{path}:{line}:{column}: error: {message}")

    def source_line(self) -> str:
        """The line of the file the error is on ('' if it cannot be read)."""
        try:
            with open(self.path, encoding="utf-8", errors="replace") as f:
                text = f.read().splitlines()
        except OSError:
            return ""
        return text[self.line - 1] if 0 < self.line <= len(text) else ""

    def located(self) -> str:
        """The error, the line of the file it is on, and a caret under the key."""
        line = self.source_line()
        return f"{self}\n    {line}\n    {' ' * (self.column - 1)}^" if line else str(self)
