"""The ``.task`` language: a Lark grammar, a syntax tree, checks, and the compiled `Program`.

program = load("job.task")   # parse + check; raises TaskError with located diagnostics
text = format_source(source)  # the canonical layout (`smart fmt`)
"""

from pathlib import Path

from tasklang.check import check
from tasklang.errors import Diagnostic, TaskCheckError, TaskError, TaskFileError, TaskSyntaxError
from tasklang.format import TaskFormatError, format_source
from tasklang.parser import parse, read_source
from tasklang.program import Program


def load(path: str | Path) -> Program:
    """Read, parse and check a ``.task`` file."""
    return check(parse(read_source(path), str(path)))


__all__ = [
    "Diagnostic",
    "Program",
    "TaskCheckError",
    "TaskError",
    "TaskFileError",
    "TaskFormatError",
    "TaskSyntaxError",
    "check",
    "format_source",
    "load",
    "parse",
    "read_source",
]
