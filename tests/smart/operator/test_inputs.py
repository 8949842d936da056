"""Operator input sources: the recorded format, the keyboard's keys, a 3D mouse that is absent."""

import pytest

from smart.operator import NO_INPUT, OperatorInputError, RecordedInput, SpaceMouseInput, axes_from_keys
from smart.sim.quiet_pybullet import pb

RECORDED = """\
# a comment line
0.5   1 0 0 0 0 0      # full +x
1.0   event nudged
1.0   0 0 -0.5 0 0 0.25
2.0   end
"""


def test_a_recorded_file_plays_back_holding_each_line_until_the_next():
    rec = RecordedInput.parse(RECORDED, "op.input")
    assert rec.poll(0.0) == NO_INPUT
    assert rec.poll(0.5).axes == (1.0, 0, 0, 0, 0, 0)
    assert rec.poll(0.9).axes == (1.0, 0, 0, 0, 0, 0) and rec.poll(0.9).events == ()
    at_1 = rec.poll(1.0)
    assert at_1.axes == (0, 0, -0.5, 0, 0, 0.25) and at_1.events == ("nudged",)
    assert rec.poll(1.5).events == (), "an event fires once"
    assert rec.poll(2.0) == NO_INPUT, "after 'end' there is no motion input"
    assert rec.end_s == 2.0


@pytest.mark.parametrize(
    ("text", "where", "message"),
    [
        ("1.0 1 0 0\n", "op.input:1:1", "expected six numbers (x y z rx ry rz), 'event NAME' or 'end'"),
        ("1.0 0 0 0 0 0 0\n0.5 end\n", "op.input:2:1", "times must not go back: 0.5 s comes after 1 s"),
        ("0 2 0 0 0 0 0\n", "op.input:1:1", "each axis is in [-1, 1]"),
        ("soon 0 0 0 0 0 0\n", "op.input:1:1", "expected a time in seconds (≥ 0), found 'soon'"),
        ("1.0 event\n", "op.input:1:5", "expected 'event NAME' after the time"),
        ("1.0 0 0 nan 0 0 0\n", "op.input:1:1", "expected six numbers"),
    ],
)
def test_a_bad_recorded_line_is_a_located_error(text, where, message):
    with pytest.raises(OperatorInputError) as err:
        RecordedInput.parse(text, "op.input")
    assert str(err.value).startswith(f"{where}: error: ") and message in str(err.value)


def test_keys_held_move_and_keys_pressed_are_events():
    down, pressed = pb.KEY_IS_DOWN, pb.KEY_WAS_TRIGGERED | pb.KEY_IS_DOWN
    s = axes_from_keys({pb.B3G_UP_ARROW: down, pb.B3G_PAGE_DOWN: down, ord("j"): down})
    assert s.axes == (1.0, 0.0, -1.0, 0.0, 0.0, 1.0) and s.events == ()
    s = axes_from_keys({ord("p"): pressed, ord("c"): down})
    assert s.axes is None and s.events == ("pause",), "held, not newly pressed, is no event"
    assert axes_from_keys({}) == NO_INPUT


def test_a_missing_3d_mouse_is_a_clear_error():
    try:
        import pyspacemouse  # noqa: F401
    except ImportError:
        with pytest.raises(OperatorInputError, match="needs the optional package pyspacemouse"):
            SpaceMouseInput.open()
    else:  # the package is there: without a device it still says so
        with pytest.raises(OperatorInputError, match="3D mouse"):
            SpaceMouseInput.open()
