import os
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))


FUZZED: dict[str, int] = {}  # counts sent back by xdist workers
ALONE = "alone"  # a test that keeps to the wall clock beside a process of its own


def pytest_configure(config):
    config.addinivalue_line(
        "markers",
        f"{ALONE}: keeps to the wall clock with a second process: run alone (pytest -m {ALONE} -p no:xdist), "
        "skipped beside other tests",
    )


def pytest_collection_modifyitems(config, items):
    """Tests marked `alone` hold a figure that real time decides (a squeeze behind a 100 ms
    link, a fault's detection time): beside other tests on a 2-core machine they measure the
    load, not the product.  Under xdist with more than one worker they are skipped; CI runs
    them on their own."""
    workers = int(os.environ.get("PYTEST_XDIST_WORKER_COUNT", "1"))  # set in each worker
    if workers <= 1:
        return
    skip = pytest.mark.skip(reason=f"keeps to the wall clock: run alone (pytest -m {ALONE} -p no:xdist)")
    for item in items:
        if ALONE in item.keywords:
            item.add_marker(skip)


@pytest.fixture
def ctrl_c_raises():
    """Ctrl-C raises KeyboardInterrupt in this test, as in a terminal, whatever a test before
    it in the same worker left SIGINT to (a worker that ignored it made the Ctrl-C tests pass
    or fail by the order xdist ran them in)."""
    import signal

    before = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, before)


def _fuzz_counts() -> dict[str, int] | None:
    fuzz = next((m for name, m in sys.modules.items() if name.endswith(("fuzz_examples", "test_fuzz"))), None)
    return getattr(fuzz, "TRIED", None)


def pytest_sessionfinish(session):
    """In an xdist worker: hand the fuzzer's counts to the controller."""
    if hasattr(session.config, "workeroutput") and (tried := _fuzz_counts()):
        session.config.workeroutput["fuzzed"] = dict(tried)


@pytest.hookimpl(optionalhook=True)
def pytest_testnodedown(node, error):
    for key, n in getattr(node, "workeroutput", {}).get("fuzzed", {}).items():
        FUZZED[key] = FUZZED.get(key, 0) + n


def pytest_terminal_summary(terminalreporter):
    """Say how many damaged task files the fuzzer tried (issue: report the count)."""
    tried = dict(FUZZED)
    for key, n in (_fuzz_counts() or {}).items():
        tried[key] = tried.get(key, 0) + n
    if tried.get("inputs"):
        terminalreporter.write_line(
            f"task-language fuzzing: {tried['inputs']} damaged files tried, {tried['valid']} checked "
            f"valid, {tried['errors']} gave located errors"
        )
