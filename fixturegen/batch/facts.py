"""What the summaries show of a part beyond its quality, read from its
``result.json`` document: warnings, the plate's verdict, the smallest hole
zone and the clamp force. The worker and resume both read them here (no
config or YAML behind it: ``fixturegen solve`` without a config imports it).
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
    """
    if not isinstance(doc, dict):
        return {}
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


def facts_fields(facts: dict[str, Any] | None) -> dict[str, Any]:
    """:func:`part_facts` as :class:`Row` keyword arguments."""
    keys = ("warnings", "buildable", "buildable_reasons", "hole_zone", "set_force")
    return {k: facts[k] for k in keys if k in facts} if facts else {}
