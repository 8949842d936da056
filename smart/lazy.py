"""A package's public names, imported on first use: `import smart` (or ``smart.sim``) costs
nothing until a name is asked for, so `smart check` and `smart --help` load only what they use."""

from __future__ import annotations

import importlib
from collections.abc import Callable
from typing import Any


def lazy_names(package: str, where: dict[str, str]) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """``__getattr__`` and ``__dir__`` for ``package``, given each public name's module."""

    def attribute(name: str) -> Any:
        module = where.get(name)
        if module is None:
            raise AttributeError(f"module '{package}' has no attribute '{name}'")
        value = getattr(importlib.import_module(module), name)
        importlib.import_module(package).__dict__[name] = value  # found once
        return value

    def names() -> list[str]:
        return sorted(where)

    return attribute, names
