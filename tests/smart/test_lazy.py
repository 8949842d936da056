"""`smart` and `smart.sim` load their public names on first use: each is listed once and found."""

import importlib

import pytest


@pytest.mark.parametrize("package", ["smart", "smart.sim"])
def test_every_public_name_is_listed_where_it_is_found_and_resolves(package):
    pkg = importlib.import_module(package)
    assert sorted(pkg.__all__) == sorted(pkg._WHERE)
    for name in pkg.__all__:
        assert getattr(pkg, name) is getattr(importlib.import_module(pkg._WHERE[name]), name)
    with pytest.raises(AttributeError, match=f"module '{package}' has no attribute 'nothing_here'"):
        pkg.nothing_here  # noqa: B018
