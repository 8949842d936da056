"""Typed commands: a line is an event, read without ever blocking the run."""

import os

from smart.operator import NO_INPUT, StdinCommands


def test_typed_lines_are_events_and_an_empty_stream_does_not_block():
    r, w = os.pipe()
    with os.fdopen(r) as reader, os.fdopen(w, "w") as writer:
        typed = StdinCommands(reader)
        assert typed.poll(0.0) == NO_INPUT, "nothing typed: no wait"
        writer.write("pause\n  resume \nnot a name!\n")
        writer.flush()
        assert typed.poll(0.1).events == ("pause", "resume")
        assert typed.rejected == ["not a name!"]
        assert typed.poll(0.2) == NO_INPUT
