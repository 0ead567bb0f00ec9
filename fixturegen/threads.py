"""ISO metric screw threads: a designation read against a bounded table.

A thread name reaches the drawing (tapped holes, ISO 6410 callouts, screws in
the bill of materials), so it must be one a shop can cut: ``M6``, ``M6x1``
(``X`` too), ``M10x1.25``, ``M6-6H``, ``M10x1.25-6H``. The nominal diameters
and pitches are those of ISO 261 from M2 to M30 (coarse pitch first); the tap
drills are ISO 2306 (coarse: the table, fine: d - P). Anything else is refused
with one line, never drawn: ``M8 (tapped)`` or ``M1e300`` are not threads.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from .errors import ConfigError

__all__ = ["Thread", "parse_thread", "check_thread", "THREAD_PATTERN", "THREAD_WORDS"]

#: nominal diameter -> (coarse pitch, fine pitches), ISO 261 (mm)
_ISO_261: dict[float, tuple[float, tuple[float, ...]]] = {
    2.0: (0.4, (0.25,)), 2.5: (0.45, (0.35,)), 3.0: (0.5, (0.35,)), 4.0: (0.7, (0.5,)),
    5.0: (0.8, (0.5,)), 6.0: (1.0, (0.75,)), 8.0: (1.25, (1.0, 0.75)),
    10.0: (1.5, (1.25, 1.0, 0.75)), 12.0: (1.75, (1.5, 1.25, 1.0)),
    14.0: (2.0, (1.5, 1.25, 1.0)), 16.0: (2.0, (1.5, 1.0)), 18.0: (2.5, (2.0, 1.5, 1.0)),
    20.0: (2.5, (2.0, 1.5, 1.0)), 22.0: (2.5, (2.0, 1.5, 1.0)), 24.0: (3.0, (2.0, 1.5, 1.0)),
    27.0: (3.0, (2.0, 1.5, 1.0)), 30.0: (3.5, (3.0, 2.0, 1.5, 1.0)),
}
#: coarse-thread tap drills, ISO 2306 (mm)
_TAP_DRILL = {2.0: 1.6, 2.5: 2.05, 3.0: 2.5, 4.0: 3.3, 5.0: 4.2, 6.0: 5.0, 8.0: 6.8,
              10.0: 8.5, 12.0: 10.2, 14.0: 12.0, 16.0: 14.0, 18.0: 15.5, 20.0: 17.5,
              22.0: 19.5, 24.0: 21.0, 27.0: 24.0, 30.0: 26.5}

# bounded: at most two digits and two decimals, then a tolerance class like 6H or 6g
THREAD_PATTERN = (r"^M([0-9]{1,2}(?:\.[0-9])?)(?:[xX]([0-9](?:\.[0-9]{1,2})?))?"
                  r"(?:-([3-9][eEfFgGhH]))?$")
THREAD_WORDS = ("an ISO metric thread like M6, M6x1, M10x1.25 or M6-6H (M2 to M30, "
                "ISO 261 pitches)")


@dataclass(frozen=True)
class Thread:
    """One ISO metric thread: nominal diameter, pitch, tolerance class (mm)."""

    diameter: float
    pitch: float
    coarse: bool
    tolerance: str | None = None

    @property
    def name(self) -> str:
        """As a drawing writes it: M6 (coarse), M10x1.25 (fine), class kept."""
        base = f"M{self.diameter:g}" + ("" if self.coarse else f"x{self.pitch:g}")
        return base + (f"-{self.tolerance}" if self.tolerance else "")

    @property
    def size(self) -> str:
        """The name without the tolerance class (screws: ``ISO 4762 - M6 x 16``)."""
        return f"M{self.diameter:g}" + ("" if self.coarse else f"x{self.pitch:g}")

    @property
    def tap_drill(self) -> float:
        """Tap drill diameter (ISO 2306; d - P for a fine pitch)."""
        return _TAP_DRILL[self.diameter] if self.coarse else round(self.diameter - self.pitch, 2)

    @property
    def minor(self) -> float:
        """Internal minor diameter (ISO 68-1: D1 = D - 1.0825 P), drawn thin by ISO 6410."""
        return self.diameter - 1.082532 * self.pitch


def check_thread(text: str) -> None:
    """ValueError (the message without a key) unless ``text`` is an ISO 261 thread;
    the check of the option declarations."""
    try:
        parse_thread(text, "-")
    except ConfigError as exc:
        raise ValueError(str(exc)[3:]) from None


def parse_thread(text: object, where: str = "thread") -> Thread:
    """The thread a designation names, or ConfigError saying what is wrong."""
    if not isinstance(text, str):
        raise ConfigError(f"{where}: must be {THREAD_WORDS} (got {text!r})")
    m = re.match(THREAD_PATTERN, text.strip())
    if m is None:
        raise ConfigError(f"{where}: must be {THREAD_WORDS} (got {text!r})")
    d = float(m.group(1))
    if d not in _ISO_261:
        sizes = ", ".join(f"M{x:g}" for x in _ISO_261)
        raise ConfigError(f"{where}: {text!r} is not an ISO 261 size ({sizes})")
    coarse, fine = _ISO_261[d]
    pitch = coarse if m.group(2) is None else float(m.group(2))
    if pitch != coarse and pitch not in fine:
        allowed = ", ".join(f"{p:g}" for p in (coarse, *fine))
        raise ConfigError(f"{where}: {text!r}: M{d:g} has the ISO 261 pitches {allowed} mm")
    return Thread(diameter=d, pitch=pitch, coarse=pitch == coarse, tolerance=m.group(3))
