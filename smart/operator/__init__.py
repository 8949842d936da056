"""Operator input: what a person at the cell commands (a twist, named events), from a recorded
file, the keyboard of the pybullet window, or a 3D mouse, behind one interface."""

from smart.operator.errors import OperatorInputError
from smart.operator.keyboard import KeyboardInput, axes_from_keys
from smart.operator.recorded import RecordedInput
from smart.operator.sample import NO_INPUT, InputSource, OperatorSample
from smart.operator.spacemouse import SpaceMouseInput
from smart.operator.stdin import StdinCommands

__all__ = [
    "NO_INPUT",
    "InputSource",
    "KeyboardInput",
    "OperatorInputError",
    "OperatorSample",
    "RecordedInput",
    "SpaceMouseInput",
    "StdinCommands",
    "axes_from_keys",
]
