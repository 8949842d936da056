"""Fault specs as a user types them: what they mean, and errors that say what is wrong."""

import pytest

from smart.errors import FaultSpecError
from smart.faults import FaultKind, FaultSpec, parse_fault


def test_a_spec_gives_kind_target_start_duration_and_value():
    assert parse_fault("stall:puma_a.j2@4+1.5=0.2") == FaultSpec(FaultKind.STALL, "puma_a.j2", 4.0, 1.5, 0.2)
    f = parse_fault("link-drop:puma_b@3s")
    assert (f.kind, f.robot, f.at_s, f.for_s, f.amount) == (FaultKind.LINK_DROP, "puma_b", 3.0, 0.2, 0.0)
    assert parse_fault("slip:puma_a@4.5").amount == 50.0, "default: the grip keeps 50 N"
    assert parse_fault("encoder:par_a.z@1").for_s is None, "to the end of the run"
    assert str(parse_fault("link-delay:puma_a@2+1=0.1")) == "link-delay:puma_a@2+1=0.1"


def test_times_and_values_take_units():
    f = parse_fault("link-delay:puma_a@3s+1500ms=50ms")
    assert (f.at_s, f.for_s, f.value) == (3.0, 1.5, 0.05)
    assert parse_fault("slip:puma_a@4.5=0.03kN").value == 30.0
    with pytest.raises(FaultSpecError, match="value '5kg': 'kg' is not a force; use N, kN"):
        parse_fault("slip:puma_a@1=5kg")


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("wobble:puma_a@1", "fault 'wobble:puma_a@1': kind must be one of slip, stall, ft-nan, ft-spike"),
        ("slip:puma_a", "fault 'slip:puma_a': expected KIND:TARGET@T[+DURATION][=VALUE]"),
        ("stall:puma_a@1", "stall needs ROBOT.JOINT, e.g. puma_a.j2"),
        ("slip:puma_a@soon", "start time (s) 'soon' is not a number"),
        ("link-drop:puma_a@1+0", "the start must be ≥ 0 s and a duration > 0 s"),
        ("stall:puma_a.j2@1=1.5", "a stalled drive keeps a fraction of its torque in [0, 1)"),
        ("slip:puma_a@1=nan", "value must be finite"),
        ("link-delay:puma_a@1+2=1.5", "a link delays waves by at most 1 s"),
    ],
)
def test_malformed_specs_say_what_is_wrong(text, message):
    with pytest.raises(
        FaultSpecError,
        match=message.replace("(", r"\(").replace(")", r"\)").replace("[", r"\[").replace("+", r"\+"),
    ):
        parse_fault(text)
