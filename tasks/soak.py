"""The soak run: a pick–carry–place cycle over and over, watched for drift, energy and memory.

Each cycle is measured when the robots have closed their grippers (``close`` is left):
where the beam lay when picked up, how far each weld sits from its declared grasp
point, the energy the network holds (KBI springs and masses, waves in flight), and
the process's resident memory.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pinocchio as pin

import tasklang
from smart.modules import Kbi
from tasks.controller import TaskController
from tasks.runner import RunOptions, RunSummary, run

SOAK_TASK = Path(__file__).resolve().parents[1] / "examples" / "soak_cycle.task"


@dataclass(frozen=True)
class Cycle:
    t_s: float
    beam_mm: float  # where the beam lay when picked, from where it lay the first time
    beam_deg: float
    grasp_mm: float  # the worst weld offset from its declared grasp point
    stored_J: float  # held by the network: its KBIs and its links
    rss_MB: float  # the process's resident memory


@dataclass
class SoakWatch:
    """A `RunOptions.probe`: one `Cycle` each time the task leaves ``close`` for ``lift``."""

    cycles: list[Cycle] = field(default_factory=list)
    _first: pin.SE3 | None = None
    _seen: int = 0  # visits looked at so far

    def __call__(self, tick: int, ctl: TaskController) -> None:
        new = ctl.visits[self._seen :]  # the probe runs every tick: look at new visits only
        self._seen = len(ctl.visits)
        if not any(v.state == "lift" for v in new):
            return
        cell = ctl.cell
        X = cell.object("beam").pose_W()
        if self._first is None:
            self._first = X
        d = self._first.actInv(X)
        worst = 0.0
        for g in cell.grasps.values():
            declared = g.obj.spec.grasps[g.grasp]
            worst = max(worst, float(np.linalg.norm((declared.actInv(g.X_obj_tool)).translation)))
        net = ctl.network
        stored = sum(m.stored_energy() for m in net.modules.values() if isinstance(m, Kbi))
        stored += sum(net.link_energy().values())
        self.cycles.append(
            Cycle(
                cell.t_s,
                float(np.linalg.norm(d.translation)) * 1e3,
                float(np.degrees(np.linalg.norm(pin.log3(d.rotation)))),
                worst * 1e3,
                float(stored),
                _rss_MB(),
            )
        )


def _rss_MB() -> float:
    with open(f"/proc/{os.getpid()}/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 1e6


def soak(seconds: float) -> tuple[RunSummary, list[Cycle]]:
    """Run the soak cycle for ``seconds`` of simulated time."""
    watch = SoakWatch()
    summary = run(tasklang.load(SOAK_TASK), RunOptions(max_seconds=seconds, probe=watch))
    return summary, watch.cycles
