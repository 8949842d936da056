"""How long `smart check` takes on a large file: generated tasks of many states."""

from __future__ import annotations

import statistics
import time
from dataclasses import dataclass

from tasklang.check import check
from tasklang.parser import grammar_parser, parse

_HEAD = """use cell sandia
object box { box 0.12 x 0.12 x 0.1 m  mass 2 kg  at (1.15, 0.19, 0.85)
    grip top at (0, 0, 0.05) facing down }
pose p0 = (1.0, 0.19, 1.1)
pose p1 = (1.1, 0.3, 1.0)
"""


def generated_task(n_states: int, busy: bool = False) -> str:
    """A chain of ``n_states`` states: each holds and times out, or (``busy``) moves one robot to
    one of two poses with three transitions (done, a timeout, a fault)."""
    states = ["initial state s0 { puma_a hold  after 1 s -> s1 }"]
    for i in range(1, n_states - 1):
        if busy:
            states.append(
                f"state s{i} {{ puma_a move to p{i % 2} in 1 s  puma_b hold  when all done -> s{i + 1}"
                "  after 5 s -> failed  when fault or slip -> failed }"
            )
        else:
            states.append(f"state s{i} {{ puma_a hold  after 1 s -> s{i + 1} }}")
    states.append(f"final state s{n_states - 1} {{ all hold }}")
    if busy:
        states.append("final failure state failed { all hold }")
    return _HEAD + "\n".join(states) + "\n"


@dataclass(frozen=True)
class ParseTiming:
    """Parse + check of a generated task (ms), and Lark's own parse of the same text alone
    (``lark_ms``, its median): what a machine's speed does to both, their ratio does not."""

    kind: str
    states: int
    lines: int
    median_ms: float
    min_ms: float
    max_ms: float
    lark_ms: float

    @property
    def spread_ms(self) -> float:
        return self.max_ms - self.min_ms

    @property
    def over_lark(self) -> float:
        return self.median_ms / self.lark_ms


def time_parse(n_states: int = 1000, busy: bool = False, repeats: int = 5) -> ParseTiming:
    """Median parse+check time of a generated task (ms), the first run included, and Lark's
    parse of it into a tree (the grammar's LALR parser, nothing of ours), taken in turn."""
    src = generated_task(n_states, busy)
    times, lark = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        check(parse(src, "generated.task"))
        t1 = time.perf_counter()
        grammar_parser().parse(src)
        t2 = time.perf_counter()
        times.append((t1 - t0) * 1e3)
        lark.append((t2 - t1) * 1e3)
    kind = "move, 3 transitions" if busy else "hold, 1 timeout"
    lines = src.count("\n")
    return ParseTiming(
        kind, n_states, lines, statistics.median(times), min(times), max(times), statistics.median(lark)
    )


def format_parse(results: list[ParseTiming]) -> str:
    rows = [
        f"{'parse + check of a generated task':36s} {'states':>7s} {'lines':>6s} "
        f"{'median ms':>10s} {'spread':>8s}"
    ]
    for r in results:
        rows.append(f"  {r.kind:34s} {r.states:7d} {r.lines:6d} {r.median_ms:10.1f} {r.spread_ms:8.1f}")
    return "\n".join(rows)
