"""Opening a DXF file: tell drawings from non-drawings, survive damaged files,
and find the drawing's units.

Plain ``ezdxf.readfile`` keeps the most geometry (``recover`` audits, and an
audit may delete entities that share a handle), so it goes first; ``recover``
is the fallback for files the strict loader rejects.
"""

from __future__ import annotations

import logging
import re
import threading
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import ezdxf
import ezdxf.units
from ezdxf import recover
from ezdxf.document import Drawing

from ..errors import ImportFailure, NotADrawing, PartTimeout

_DWG = re.compile(rb"^AC1\d{3}")
_BINARY = b"AutoCAD Binary DXF"

#: Unit names accepted by ``ImportSettings.units`` -> $INSUNITS code.
UNIT_CODES: dict[str, int] = {
    "mm": ezdxf.units.MM, "millimeter": 4, "millimeters": 4, "millimetre": 4,
    "cm": ezdxf.units.CM, "centimeter": 5, "centimeters": 5,
    "m": ezdxf.units.M, "meter": 6, "meters": 6, "metre": 6,
    "in": ezdxf.units.IN, "inch": 1, "inches": 1,
    "ft": ezdxf.units.FT, "foot": 2, "feet": 2,
    "um": 13, "µm": 13, "micron": 13, "microns": 13,
    "dm": ezdxf.units.DM, "yd": ezdxf.units.YD, "yard": 10, "km": ezdxf.units.KM,
    "nm": 12, "mi": 3, "mile": 3, "dam": 15, "hm": 16,
    "uin": 8, "µin": 8, "microinch": 8, "mil": 9, "thou": 9,
    "us_ft": 21, "us_in": 22, "us_yd": 23, "us_mi": 24,
}

#: $INSUNITS codes whose factor ezdxf lacks (or carries with an error of 3e-10,
#: yards and miles), by their definitions (mm per unit): microinch, mil (a
#: thousandth of an inch), the US survey units (1 survey foot = 1200/3937 m).
_EXTRA_FACTORS: dict[int, tuple[str, float]] = {
    3: ("mi", 1_609_344.0), 10: ("yd", 914.4),
    8: ("uin", 25.4e-6), 9: ("mil", 0.0254),
    21: ("us_ft", 1_200_000 / 3937), 22: ("us_in", 100_000 / 3937),
    23: ("us_yd", 3_600_000 / 3937), 24: ("us_mi", 6_336_000_000 / 3937),
}


@dataclass(frozen=True)
class Units:
    """How drawing units map to millimetres."""

    name: str
    scale: float  # mm per drawing unit
    warning: str | None = None


class _QuietThreads(logging.Filter):
    """Drops ezdxf's records below CRITICAL from the threads inside
    :func:`quiet_ezdxf`; other threads' records pass untouched."""

    def __init__(self) -> None:
        super().__init__()
        self.local = threading.local()
        self.lock = threading.Lock()
        self.users = 0

    def filter(self, record: logging.LogRecord) -> bool:
        return record.levelno >= logging.CRITICAL or not getattr(self.local, "depth", 0)


_QUIET = _QuietThreads()


@contextmanager
def quiet_ezdxf():
    """ezdxf logs every repaired handle; the importer reports what matters itself.

    Scoped to the calling thread and the block: a filter on the ``ezdxf``
    logger while any thread is inside, its level never changed."""
    log = logging.getLogger("ezdxf")
    with _QUIET.lock:
        if _QUIET.users == 0:
            log.addFilter(_QUIET)
        _QUIET.users += 1
    _QUIET.local.depth = getattr(_QUIET.local, "depth", 0) + 1
    try:
        yield
    finally:
        _QUIET.local.depth -= 1
        with _QUIET.lock:
            _QUIET.users -= 1
            if _QUIET.users == 0:
                log.removeFilter(_QUIET)


def _sniff(data: bytes, name: str) -> None:
    """Reject what is certainly not a DXF before ezdxf guesses at it."""
    if not data.strip():
        raise NotADrawing("empty file, not a DXF drawing", source=name)
    if _DWG.match(data):
        raise NotADrawing(f"a DWG file ({data[:6].decode('ascii')}), not DXF: save or "
                          "export it as DXF", source=name)
    if data.startswith(_BINARY):
        if b"EOF" not in data[-32:]:
            raise NotADrawing("truncated binary DXF: the file ends without EOF",
                              source=name)
        return
    head = data[:4096].decode("latin-1", errors="replace").splitlines()
    tags = [s.strip() for s in head if s.strip()]
    # A text DXF is pairs of lines: an integer group code, then a value; the
    # first structure tag is "0 / SECTION" (after optional 999 comments).
    ok = False
    for code, value in zip(tags[0::2], tags[1::2], strict=False):
        if not code.lstrip("-").isdigit():
            break
        if code == "999":
            continue
        ok = code == "0" and value.upper() == "SECTION"
        break
    if not ok:
        raise NotADrawing("not a DXF file (no DXF section at the start)", source=name)
    tail = data[-64:].rstrip(b"\x00\x1a \t\r\n").decode("latin-1", errors="replace").split()
    if not tail or tail[-1].upper() != "EOF":
        raise NotADrawing("truncated DXF: the file ends without the EOF marker",
                          source=name)


def open_document(path: Path) -> tuple[Drawing, bytes, list[str]]:
    """The document, the raw bytes and any repair notes; NotADrawing otherwise."""
    name = path.name
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise NotADrawing(f"cannot read file: {exc.strerror or exc}", source=name) from exc
    _sniff(data, name)
    notes: list[str] = []
    errors: list[str] = []
    with quiet_ezdxf():
        try:
            return ezdxf.readfile(path), data, notes
        except PartTimeout:  # the part's time is up: not a reader failure
            raise
        except Exception as exc:  # noqa: BLE001 - any reader failure means: try recover
            errors.append(f"{type(exc).__name__}: {exc}")
        try:
            doc, auditor = recover.readfile(path)
        except PartTimeout:
            raise
        except Exception as exc:  # noqa: BLE001
            errors.append(f"{type(exc).__name__}: {exc}")
            raise NotADrawing(f"unreadable DXF ({errors[-1][:120]})", source=name) from exc
    if auditor.has_errors:
        notes.append(f"damaged DXF repaired on reading ({len(auditor.errors)} problems)")
    return doc, data, notes


def drawing_units(doc: Drawing, data: bytes, override: str | None, name: str) -> Units:
    """Units from $INSUNITS (only when the file really has it: ezdxf invents a
    default header for files without one) or from the override."""
    if override is not None:
        code = UNIT_CODES.get(override.strip().lower())
        if code is None:
            raise ImportFailure(f"unknown units {override!r} (known: "
                                f"{', '.join(sorted(set(UNIT_CODES)))})", source=name)
        return Units(_symbol(code), _factor(code))
    code = 0
    if b"$INSUNITS" in data:
        try:
            code = int(doc.header.get("$INSUNITS", 0) or 0)
        except (TypeError, ValueError):
            code = 0
    if code:
        try:
            return Units(_symbol(code), _factor(code))
        except Exception:  # noqa: BLE001 - a code no one knows a factor for
            raise ImportFailure(f"drawing units $INSUNITS={code} are unknown: set units: "
                                "(e.g. units: mm) to say what a drawing unit is",
                                source=name) from None
    return Units("mm", 1.0, "drawing has no units ($INSUNITS unset): read as millimetres")


def _symbol(code: int) -> str:
    if code in _EXTRA_FACTORS:
        return _EXTRA_FACTORS[code][0]
    return (ezdxf.units.decode(code) or "mm").replace("µ", "u")


def _factor(code: int) -> float:
    # conversion_factor carries float noise (25.400000000101603); round it off.
    # ezdxf annotates InsertUnits but documents and indexes plain int codes (its own
    # MM constant is an int); converting to the enum would reject codes it accepts.
    if code in _EXTRA_FACTORS:
        return _EXTRA_FACTORS[code][1]
    factor = ezdxf.units.conversion_factor(code, ezdxf.units.MM)  # type: ignore[arg-type]
    return float(f"{factor:.10g}")
