"""Hints for a part that cannot be held: what about its shape makes it so.

Core module (no DXF, PDF or CLI): a message adds :func:`no_closure_hint` to
the solver's certificate so the user hears the reason in words.
"""

from __future__ import annotations

import numpy as np

from .model import Part


def _round(ring: np.ndarray) -> tuple[np.ndarray, float] | None:
    """Centre and radius of a ring whose vertices lie within 1 % of one
    radius from its centroid, else None."""
    c = ring.mean(axis=0)
    r = np.hypot(*(ring - c).T)
    if len(ring) < 8 or r.mean() <= 0 or r.max() - r.min() > 0.01 * r.mean():
        return None
    return c, float(r.mean())


def no_closure_hint(part: Part, use_holes: bool, pin_diameter: float) -> str:
    """Why a one-link round part has no force-closure grasp, and what may
    help; "" for other parts. Every frictionless push on a circle points at
    its centre, so no set of pins on the rim resists turning it; holes help
    only if pins can stand in them (wider than the pin) away from the centre."""
    if part.n != 1:
        return ""
    link = part.links[0]
    ring = link.outer.flatten(1e-3 * max(float(np.sqrt(link.area)), 1e-9))
    disc = _round(ring)
    if disc is None:
        return ""
    c, r = disc
    text = ("; the part is a disc: every push of a frictionless pin on its rim points at "
            "its centre, so no pins on the rim can stop it turning")
    if not link.holes:
        return text + " (a flat, a notch or a hole off the centre gives a pin a hold)"
    usable = []
    for h in link.holes:
        hr = h.flatten(1e-3 * r)
        hc, hrad = hr.mean(axis=0), float(np.hypot(*(hr - hr.mean(axis=0)).T).max())
        round_hole = _round(hr)
        off = float(np.hypot(*(hc - c))) > 1e-3 * r
        if 2 * hrad > pin_diameter and (off or round_hole is None):
            usable.append(h)
    if not usable:
        return text + (f"; its holes cannot help: each is centred on the disc or no wider "
                       f"than the pin (pin_diameter {pin_diameter:g} mm)")
    if not use_holes:
        return text + f"; solver: {{use_holes: true}} lets pins push on its {len(usable)} " \
                      "hole(s) off the centre"
    return text
