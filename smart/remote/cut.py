"""The links a served cell cuts: each robot's task link, from the group's junction (or a lone
robot's head) down to its ROBOT-KIN.  Those links cross the wire between the task's process
and the cell's (`smart.remote`); here the same links are delayed inside one process, carried
as waves (as the wire carries them) or, to compare, as raw velocity forward and force back
(`smart.modules.RawDelay`): the only difference between the two is the coupling."""

from __future__ import annotations

from enum import Enum

from smart.chains import Chain
from smart.links import LinkSpec
from smart.modules.raw_delay import RawDelay, RawDelayConstants


class Coupling(Enum):
    """What a delayed link carries."""

    WAVES = "waves"  # wave variables: passive whatever the delay
    RAW = "raw"  # velocity forward, force back, each late: not passive


def robot_links(chain: Chain) -> list[LinkSpec]:
    """The chain's links into a robot's ROBOT-KIN task port from upstream."""
    kins = {m.name for m in chain.modules if m.KIND == "ROBOT-KIN"}
    return [link for link in chain.links if link.up.endswith(".task") and link.up.split(".")[0] in kins]


def delayed_at_robots(chain: Chain, ticks: int, coupling: Coupling = Coupling.WAVES) -> Chain:
    """``chain`` with each robot's task link delayed ``ticks`` each way, carried as ``coupling``
    says (RAW: a RAW-DELAY module in the link, named ``raw_`` and the robot's ROBOT-KIN)."""
    if ticks < 1:
        raise ValueError(f"a delay of {ticks} ticks: at least one is needed")
    cut = set(map(id, robot_links(chain)))
    modules, links = list(chain.modules), []
    for link in chain.links:
        if id(link) not in cut:
            links.append(link)
        elif coupling is Coupling.WAVES:
            links.append(LinkSpec(link.down, link.up, ticks, ticks))
        else:
            kin = link.up.split(".")[0]
            kin_module = next(m for m in chain.modules if m.name == kin)
            raw = RawDelay(f"raw_{kin}", RawDelayConstants(ticks, *_task_impedances(kin_module)))
            modules.append(raw)
            links += [LinkSpec(link.down, f"{raw.name}.up"), LinkSpec(f"{raw.name}.down", link.up)]
    return Chain(modules, links)


def _task_impedances(kin) -> tuple[float, float]:
    """A ROBOT-KIN's translational and rotational task impedances (N·s/m, N·m·s/rad)."""
    return float(kin.constants.B_t), float(kin.constants.B_r)
