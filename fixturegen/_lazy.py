"""Public names of a package imported on first use (a module ``__getattr__``,
PEP 562), so that importing the package costs nothing until a name is used:
``fixturegen --version`` must not pay for numpy, nor ``solve`` for pydantic."""

from __future__ import annotations

import sys
from importlib import import_module


def lazy_names(package: str, table: dict[str, str]):
    """The ``__getattr__`` of ``package``: ``name`` comes from its submodule
    ``table[name]``, imported when first asked for and then kept as a plain
    attribute."""

    def __getattr__(name: str):
        if name in table:
            value = getattr(import_module(f".{table[name]}", package), name)
            setattr(sys.modules[package], name, value)
            return value
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    return __getattr__
