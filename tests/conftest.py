import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))


def pytest_terminal_summary(terminalreporter):
    """Say how many damaged task files the fuzzer tried (issue: report the count)."""
    fuzz = sys.modules.get("test_fuzz") or next(
        (m for name, m in sys.modules.items() if name.endswith("test_fuzz")), None
    )
    tried = getattr(fuzz, "TRIED", None)
    if tried and tried["inputs"]:
        terminalreporter.write_line(
            f"task-language fuzzing: {tried['inputs']} damaged files tried, {tried['valid']} checked "
            f"valid, {tried['errors']} gave located errors"
        )
