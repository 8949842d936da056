"""The exceptions of the `tasklang` package: located diagnostics, printed like a compiler's."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Diagnostic:
    """One located problem: ``file:line:col: error: message``, the line, and a caret."""

    file: str
    line: int
    column: int
    message: str
    source_line: str = ""
    end_line: int = 0  # where the located text ends (the column after it); 0: unknown
    end_column: int = 0

    def __str__(self) -> str:
        head = f"{self.file}:{self.line}:{self.column}: error: {self.message}"
        if not self.source_line:
            return head
        text = self.source_line.expandtabs(4)
        caret = " " * (len(self.source_line[: self.column - 1].expandtabs(4))) + "^"
        return f"{head}\n    {text}\n    {caret}"


class TaskError(Exception):
    """Root of every error about a ``.task`` file; carries one or more diagnostics."""

    def __init__(self, diagnostics: list[Diagnostic]) -> None:
        self.diagnostics = diagnostics
        super().__init__("\n".join(str(d) for d in diagnostics))


class TaskSyntaxError(TaskError):
    """The file does not follow the grammar."""


class TaskCheckError(TaskError):
    """The file parses but means something impossible (unknown names, unreachable states, ...)."""


class TaskFileError(TaskError):
    """The file cannot be read (missing, unreadable, not text)."""
