"""Quantities as a user types them, in a task file or on the command line: a number and a unit
of its kind, in SI units, or an error that says what is wrong and what would do."""

import pytest

from smart.units import Kind, QuantityError, parse_quantity


@pytest.mark.parametrize(
    ("text", "kind", "default", "si"),
    [
        ("50ms", Kind.DURATION, "s", 0.05),
        ("2.5 s", Kind.DURATION, None, 2.5),
        ("0.25", Kind.DURATION, "s", 0.25),
        ("1min", Kind.DURATION, "s", 60.0),
        ("-1e-3s", Kind.DURATION, None, -0.001),
        ("30N", Kind.FORCE, "N", 30.0),
        ("12 mm", Kind.LENGTH, None, 0.012),
    ],
)
def test_a_number_with_a_unit_of_its_kind_is_read_in_si(text, kind, default, si):
    assert parse_quantity(text, kind, default) == pytest.approx(si, rel=1e-15)


@pytest.mark.parametrize(
    ("text", "kind", "message"),
    [
        ("5kg", Kind.DURATION, "'5kg': 'kg' is not a duration; use s, ms, min"),
        ("5", Kind.DURATION, "'5': a duration needs a unit (s, ms, min)"),
        ("soon", Kind.DURATION, "'soon' is not a number with a unit (s, ms, min)"),
        ("1e999s", Kind.DURATION, "'1e999s' is not finite"),
    ],
)
def test_anything_else_says_what_is_wrong(text, kind, message):
    with pytest.raises(QuantityError) as err:
        parse_quantity(text, kind)
    assert str(err.value) == message
