"""What the summaries show of a part beyond its quality, read from its
``result.json`` document: warnings, the plate's verdict, the smallest hole
zone and the clamp force; for a grid fixture its Q1 or why there is none.
The worker and resume both read them here (no config or YAML behind it:
``fixturegen solve`` without a config imports it).
"""

from __future__ import annotations

import math
from typing import Any

from ..config.inputs import printable

__all__ = ["part_facts", "facts_fields"]


def _finite(v: Any) -> float | None:
    ok = isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)
    return float(v) if ok else None


def _strings(v: Any) -> list[str]:
    return [printable(str(w)) for w in v] if isinstance(v, list) else []


def _dict(v: Any) -> dict[str, Any]:
    return v if isinstance(v, dict) else {}


def part_facts(doc: Any) -> dict[str, Any]:
    """What the summaries show of a part beyond its quality, read from its
    ``result.json`` document (defensively: every key may be missing or odd).

    warnings: the document's top-level ``warnings`` and the plate's, once each;
    buildable / buildable_reasons: ``buildable.ok`` and ``.reasons`` (None when
    the document has no verdict); hole_zone: the smallest hole position zone,
    diameter in mm (``position_zone``, else twice ``position_tolerance``);
    set_force: the clamp's ``set_force`` (else its ``preload``), N.

    A document with ``grid`` (``fixture: grid``) is judged by its grid design:
    the drilled plate beside it is not what the shop builds, so its warnings,
    verdict and zones do not count; grid_q1 is the design's Q1 and grid_reason
    why none was found (then also the warning ``no grid fixture: <reason>``).
    """
    if not isinstance(doc, dict):
        return {}
    if isinstance(doc.get("grid"), dict):
        return _grid_facts(doc, doc["grid"])
    plate = _dict(doc.get("plate"))
    warnings = list(dict.fromkeys(_strings(doc.get("warnings"))
                                  + _strings(plate.get("warnings"))))
    verdict = _dict(doc.get("buildable"))
    ok = verdict.get("ok")
    zones = []
    holes = plate.get("holes")
    for h in holes if isinstance(holes, list) else []:
        if isinstance(h, dict):
            zone = _finite(h.get("position_zone"))
            tol = _finite(h.get("position_tolerance"))
            zone = zone if zone is not None else None if tol is None else 2 * tol
            if zone is not None:
                zones.append(zone)
    clamp = _dict(plate.get("clamp"))
    force = _finite(clamp.get("set_force"))
    return {"warnings": tuple(warnings), "buildable": ok if isinstance(ok, bool) else None,
            "buildable_reasons": tuple(_strings(verdict.get("reasons"))),
            "hole_zone": min(zones) if zones else None,
            "set_force": force if force is not None else _finite(clamp.get("preload"))}


def _grid_facts(doc: dict[str, Any], grid: dict[str, Any]) -> dict[str, Any]:
    """The facts of a grid part: its import warnings, the grid's Q1 or reason."""
    q1 = _finite(grid.get("q1"))
    reason = None
    warnings = _strings(doc.get("warnings"))
    if q1 is None:
        reason = printable(str(grid.get("reason") or "the search found no design"))
        warnings.append(f"no grid fixture: {reason}")
    return {"warnings": tuple(dict.fromkeys(warnings)), "buildable": None,
            "buildable_reasons": (), "hole_zone": None,
            "set_force": _finite(_dict(grid.get("clamp")).get("set_force")),
            "grid_q1": q1, "grid_reason": reason}


def facts_fields(facts: dict[str, Any] | None) -> dict[str, Any]:
    """:func:`part_facts` as :class:`Row` keyword arguments."""
    keys = ("warnings", "buildable", "buildable_reasons", "hole_zone", "set_force", "grid_q1",
            "grid_reason")
    return {k: facts[k] for k in keys if k in facts} if facts else {}
