"""The PDF fonts: DejaVu Sans when it can be found, so names in Greek, Cyrillic,
Hebrew or Arabic print as letters, not as black boxes.

The standard PDF fonts (Helvetica) know Latin-1 only; a document whose texts
are all Latin-1 keeps them (nothing to embed, nothing to load), one with any
other character is written in DejaVu Sans (:func:`fonts_for` chooses, per
document, in a context variable that threads do not share). DejaVu Sans is looked
for where Linux distributions install it (Debian's fonts-dejavu-core) and
where matplotlib ships it; without it, reportlab's own Bitstream Vera is used.
A character the chosen font has no glyph for (CJK, ...) or past the Basic
Multilingual Plane (emoji) is printed as its code point, ``[U+4E2D]``, so the
report stays legible and says what the text was; result.json keeps the text
itself. Right-to-left text is printed in
its stored (logical) order, without shaping.
"""

from __future__ import annotations

import contextlib
import contextvars
import functools
import os
from collections.abc import Iterator
from pathlib import Path

__all__ = ["fonts", "fonts_for", "pdf_text", "pdf_escape", "FONT_CANDIDATES"]

_STANDARD = ("Helvetica", "Helvetica-Bold", "Helvetica-Oblique")
_CURRENT: contextvars.ContextVar[tuple[str, str, str]] = contextvars.ContextVar(
    "fixturegen_pdf_fonts", default=_STANDARD)

#: (regular, bold, oblique) file names in the folders searched, first found wins.
_DEJAVU = ("DejaVuSans.ttf", "DejaVuSans-Bold.ttf", "DejaVuSans-Oblique.ttf")
_VERA = ("Vera.ttf", "VeraBd.ttf", "VeraIt.ttf")
#: Folders searched for DejaVu Sans, in order.
FONT_CANDIDATES = ("/usr/share/fonts/truetype/dejavu", "/usr/share/fonts/dejavu",
                   "/usr/share/fonts/TTF", "/usr/local/share/fonts",
                   "/Library/Fonts", "C:/Windows/Fonts")
_NAMES = ("FixturegenSans", "FixturegenSans-Bold", "FixturegenSans-Oblique")


def _folders() -> list[Path]:
    out = [Path(p) for p in os.environ.get("FIXTUREGEN_FONT_DIR", "").split(os.pathsep) if p]
    out += [Path(p) for p in FONT_CANDIDATES]
    try:  # matplotlib ships DejaVu Sans
        import importlib.util

        spec = importlib.util.find_spec("matplotlib")
        if spec is not None and spec.origin:
            out.append(Path(spec.origin).parent / "mpl-data" / "fonts" / "ttf")
    except (ImportError, ValueError):
        pass
    return out


def fonts() -> tuple[str, str, str]:
    """The (regular, bold, oblique) font names of the document being written."""
    return _CURRENT.get()


@contextlib.contextmanager
def fonts_for(*texts: str) -> Iterator[tuple[str, str, str]]:
    """Write a document in the standard fonts when every one of ``texts`` is
    Latin-1, else in DejaVu Sans (registered on first use)."""
    wide = any(ord(c) > 0xFF for t in texts for c in str(t))
    token = _CURRENT.set(unicode_fonts() if wide else _STANDARD)
    try:
        yield _CURRENT.get()
    finally:
        _CURRENT.reset(token)


@functools.cache
def unicode_fonts() -> tuple[str, str, str]:
    """The registered (regular, bold, oblique) DejaVu Sans (else Vera) names,
    registered once."""
    import reportlab
    from reportlab.lib.fonts import addMapping
    from reportlab.pdfbase import pdfmetrics
    from reportlab.pdfbase.ttfonts import TTFError, TTFont

    choices = [(folder, _DEJAVU) for folder in _folders()]
    choices.append((Path(reportlab.__file__).parent / "fonts", _VERA))
    for folder, files in choices:
        paths = [folder / f for f in files]
        if not all(p.is_file() for p in paths):
            continue
        try:
            for name, path in zip(_NAMES, paths, strict=True):
                pdfmetrics.registerFont(TTFont(name, str(path)))
        except (TTFError, OSError):
            continue
        regular, bold, oblique = _NAMES
        addMapping(regular, 0, 0, regular)
        addMapping(regular, 1, 0, bold)
        addMapping(regular, 0, 1, oblique)
        addMapping(regular, 1, 1, bold)
        return _NAMES
    return _STANDARD


@functools.cache
def _covered(name: str) -> frozenset[int] | None:
    """Code points the font has glyphs for (None: a Latin-1 standard font)."""
    from reportlab.pdfbase import pdfmetrics

    if name in _STANDARD:
        return None
    face = pdfmetrics.getFont(name).face
    return frozenset(getattr(face, "charToGlyph", {}))


def pdf_text(text: str) -> str:
    """``text`` with every character the PDF font cannot draw as ``[U+XXXX]``."""
    covered = _covered(fonts()[0])
    out = []
    for ch in str(text):
        cp = ord(ch)
        # past the BMP reportlab writes a ToUnicode map readers refuse: code point
        ok = cp < 0x100 if covered is None else (cp <= 0xFFFF and cp in covered
                                                  or ch in "\n\t")
        out.append(ch if ok else f"[U+{cp:04X}]")
    return "".join(out)


def pdf_escape(text: str) -> str:
    """:func:`pdf_text`, escaped for a reportlab Paragraph."""
    from xml.sax.saxutils import escape

    return escape(pdf_text(text))
