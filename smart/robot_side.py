"""What stays with the robots for a whole run: each robot's ROBOT-KIN and ROBOT-JOINTS, and the
modules that keep robots apart (a RUNWAY per shared runway, a CLEARANCE from the obstacles).

A task's states add heads that drive these tails (`smart.chains`); the tails keep their state
across every switch.  In a served cell (`smart.remote`) they run in the cell's process, beside
the drives, and the task side holds stand-ins of the same names."""

from __future__ import annotations

import dataclasses
import math
from typing import Protocol

import pinocchio as pin

from smart.chains import Arm, arm_tail, group_yield_rate_per_s
from smart.links import LinkSpec
from smart.module import Module
from smart.modules import (
    Clearance,
    ClearanceConstants,
    Obstacle,
    RobotJoints,
    RobotKin,
    Runway,
    RunwayConstants,
)

ALONE_YIELD_PER_S = group_yield_rate_per_s(2)  # a robot not in a group yields as in a pair


class TailCell(Protocol):
    """What building the tails needs of a cell (`smart.workcell.Cell` has it)."""

    spec: object

    def robot(self, name: str): ...


class Tails(Protocol):
    """What the task controller asks of the robots' tails, here or in a served cell: their
    names (``pairs``: each robot's ROBOT-KIN and ROBOT-JOINTS, or stand-ins of those names, that
    a state's heads link to), the tool poses, tracking and yield, and the clearance."""

    arms: dict[str, Arm]
    pairs: dict
    names: set[str]
    unable: set[str]
    delayed: bool  # the links to the robots have a delay (a served cell, paced)

    def robot_of_tail(self, module: str) -> str | None: ...

    def modules(self) -> list[Module]: ...

    def links(self) -> list[LinkSpec]: ...

    def tool_W(self, robot: str) -> pin.SE3: ...

    def tracking(self, robot: str) -> tuple[float, float] | None: ...

    def yield_rate(self, robot: str, rate: float) -> None: ...

    def set_exempt(self, pairs: set[frozenset[str]]) -> None: ...

    def held_off(self, robot: str) -> bool: ...


class TailsBase:
    """What every kind of tails answers the same way, from ``arms`` and ``pairs``."""

    arms: dict[str, Arm]
    pairs: dict

    def robot_of_tail(self, module: str) -> str | None:
        """The robot whose ROBOT-KIN or ROBOT-JOINTS is named ``module``."""
        return next((r for r, pair in self.pairs.items() if module in (m.name for m in pair)), None)

    def tool_W(self, robot: str) -> pin.SE3:
        arm = self.arms[robot]
        return arm.X_W_B * arm.robot.model.fk(arm.robot.measure().q)


def gap_mm_deg(gap: tuple[float, float] | None) -> tuple[float, float] | None:
    """A tracking gap (m, rad), as the summary gives it (mm, degrees)."""
    return None if gap is None else (1e3 * gap[0], math.degrees(gap[1]))


class RobotSide(TailsBase):
    """Every robot's ROBOT-KIN and ROBOT-JOINTS, built once from the start pose, and the keepers."""

    def __init__(self, cell: TailCell, robots: tuple[str, ...], clearance_m: float | None = None) -> None:
        self.arms = {r: Arm(cell.robot(r), cell.robot(r).X_W_B) for r in robots}
        self.pairs: dict[str, tuple[RobotKin, RobotJoints]] = {
            r: arm_tail(a, admittance_rate_per_s=ALONE_YIELD_PER_S) for r, a in self.arms.items()
        }
        self.keepers: list[Module] = [*_runways(cell, self), *_clearance(cell, self, clearance_m)]
        self.names = {m.name for pair in self.pairs.values() for m in pair} | {m.name for m in self.keepers}
        self.unable: set[str] = set()  # robots that can no longer follow a motion (a fault)
        self.delayed = False  # in this process: no link to a robot is delayed

    @property
    def clearance(self) -> Clearance | None:
        return next((m for m in self.keepers if isinstance(m, Clearance)), None)

    def modules(self) -> list[Module]:
        return [m for pair in self.pairs.values() for m in pair] + self.keepers

    def links(self) -> list[LinkSpec]:
        return [LinkSpec(k.name + ".joint", j.name + ".joint") for k, j in self.pairs.values()]

    def tracking(self, robot: str) -> tuple[float, float] | None:
        """How far the robot's tool is from where its chain commands it (mm, degrees)."""
        return gap_mm_deg(self.pairs[robot][0].tracking())

    def yield_rate(self, robot: str, rate: float) -> None:
        joints = self.pairs[robot][1]
        if joints.constants.admittance_rate_per_s != rate:
            joints.set_constants(dataclasses.replace(joints.constants, admittance_rate_per_s=rate))

    def set_exempt(self, pairs: set[frozenset[str]]) -> None:
        """Pairs of robots the clearance does not keep apart (they work together)."""
        if (c := self.clearance) is not None:
            c.exempt = pairs

    def held_off(self, robot: str) -> bool:
        """The clearance holds ``robot`` back from an obstacle or another robot."""
        c = self.clearance
        return c is not None and c.held_off(robot)


def _runways(cell: TailCell, tails: RobotSide) -> list[Module]:
    """The cell's runways whose two gantries the task uses."""
    out = []
    for rw in cell.spec.runways:
        if rw.a in tails.pairs and rw.b in tails.pairs:
            a, b = tails.arms[rw.a], tails.arms[rw.b]
            c = RunwayConstants(clearance_m=rw.clearance_m, axis=rw.axis)
            out.append(
                Runway(
                    f"runway_{rw.a}_{rw.b}", tails.pairs[rw.a][1], tails.pairs[rw.b][1], a.X_W_B, b.X_W_B, c
                )
            )
    return out


def _clearance(cell: TailCell, tails: RobotSide, clearance_m: float | None) -> list[Module]:
    """With a ``clearance``: one CLEARANCE over every robot of the task and the cell's obstacles."""
    if clearance_m is None:
        return []
    obstacles = [Obstacle.of_box(o) for o in cell.spec.obstacles]
    robots = [(tails.pairs[r][1], a.X_W_B) for r, a in tails.arms.items()]
    return [Clearance("clearance", robots, obstacles, ClearanceConstants(clearance_m=clearance_m))]
