"""The README's measured figures, as test bounds.

Runs are bit-identical, so a figure is asserted at the README's value, within its rounding
and 3 %: enough for the floating-point differences of a faithful rewrite of the hot path, far
less than any change of behaviour.  A change beyond that changes the README too."""

import pytest


def readme(figure: float, rounding: float = 0.0):
    """``figure`` as the README states it, rounded to ``rounding`` (e.g. 0.5 for whole newtons)."""
    return pytest.approx(figure, rel=0.03, abs=rounding)
