"""SIGINT for a subprocess as a terminal gives it: a worker that ignores it would pass the
ignoring on to every process it starts."""

import signal


def default_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_DFL)
