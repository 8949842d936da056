"""A move is `done` when its path has ended and its tool is within 2 mm and 0.5° of the target, or
1 s after its path ended; a robot held off is done only on arriving."""

import numpy as np
import pinocchio as pin
import pytest

from smart.events import Event, EventKind
from tasklang import program as prog
from tasks.scope import Scope

TARGET = pin.SE3(np.eye(3), np.array([1.0, 0.2, 1.1]))
PATH_END_S = 2.0


def _moving() -> Scope:
    """A scope whose robot's path has just ended, at PATH_END_S."""
    scope = Scope("", {"go": prog.State("go", (), (), None)}, "go", ("puma_a",), None)
    scope.heads.targets["puma_a"] = TARGET
    scope.start_situation(0.0)
    scope.record(Event(EventKind.MOTION_DONE, "puma_a_path", PATH_END_S, "trajectory finished"), ("puma_a",))
    return scope


def _tool(offset_mm: float = 0.0, turn_deg: float = 0.0):
    X = TARGET * pin.SE3(pin.exp3(np.radians([0.0, 0.0, turn_deg])), np.array([offset_mm * 1e-3, 0, 0]))
    return lambda robot: X


def _done_at(tool, held_off=lambda robot: False, until_s: float = PATH_END_S + 3.0) -> float | None:
    scope = _moving()
    for tick in range(round(PATH_END_S * 1e3), round(until_s * 1e3)):
        t = tick * 1e-3  # as the world counts its time
        scope.arrivals(t, tool, held_off)
        if "puma_a" in scope.situation.happened["done"]:
            return t
    return None


@pytest.mark.parametrize(("offset_mm", "turn_deg"), [(1.9, 0.0), (0.0, 0.49), (1.9, 0.49)])
def test_a_tool_within_2_mm_and_half_a_degree_is_done_when_its_path_ends(offset_mm, turn_deg):
    assert _done_at(_tool(offset_mm, turn_deg)) == PATH_END_S


@pytest.mark.parametrize(("offset_mm", "turn_deg"), [(2.1, 0.0), (0.0, 0.51), (50.0, 10.0)])
def test_a_tool_that_has_not_arrived_is_done_1_s_after_its_path(offset_mm, turn_deg):
    assert _done_at(_tool(offset_mm, turn_deg)) == pytest.approx(PATH_END_S + 1.0, abs=1e-9)


def test_a_robot_held_off_is_done_only_once_it_arrives():
    arrive_s = PATH_END_S + 2.5
    state = {"t": 0.0}

    def tool(robot):
        return (_tool(0.0) if state["t"] >= arrive_s else _tool(20.0))(robot)

    scope = _moving()
    done = None
    for tick in range(round(PATH_END_S * 1e3), round((PATH_END_S + 4.0) * 1e3)):
        t = state["t"] = tick * 1e-3
        scope.arrivals(t, tool, lambda robot: state["t"] < arrive_s)
        if done is None and "puma_a" in scope.situation.happened["done"]:
            done = t
    assert done == pytest.approx(arrive_s, abs=1e-9), "not at 1 s after the path: it was held off"
