"""Counts in messages: "1 entity", "2 entities"."""

from __future__ import annotations

__all__ = ["plural"]

_IRREGULAR = {"entity": "entities", "is": "are"}


def plural(n: int, noun: str) -> str:
    """``n`` and ``noun``, in the plural unless n is 1 (``plural(1, "link")`` ->
    ``"1 link"``)."""
    if n == 1:
        return f"{n} {noun}"
    return f"{n} {_IRREGULAR.get(noun, noun + 's')}"
