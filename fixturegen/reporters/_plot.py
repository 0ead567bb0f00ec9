"""The report's convergence plot, apart from pdf.py to keep that module short."""

from __future__ import annotations

import math

__all__ = ["convergence_plot"]


def convergence_plot(history, width: float, height: float):
    """Q1 after each improvement step of the search (a LinePlot)."""
    from reportlab.graphics.charts.lineplots import LinePlot
    from reportlab.graphics.shapes import Drawing, String
    from reportlab.lib import colors

    from .pdf import NORMAL

    d = Drawing(width, height)
    values = [float(q) for q in history] or [0.0]
    lp = LinePlot()
    lp.x, lp.y = 48, 30
    lp.width, lp.height = width - 60, height - 42
    lp.data = [list(enumerate(values))]
    lp.lines[0].strokeColor = colors.HexColor(NORMAL)
    lp.lines[0].strokeWidth = 1.2
    lp.xValueAxis.valueMin = 0
    lp.xValueAxis.valueMax = max(1, len(values) - 1)
    lo, hi = min(values), max(values)
    span = (hi - lo) or abs(hi) or 1.0
    lp.yValueAxis.valueMin = lo - 0.08 * span
    lp.yValueAxis.valueMax = hi + 0.08 * span
    lp.xValueAxis.labels.fontSize = lp.yValueAxis.labels.fontSize = 7
    digits = max(0, 1 - math.floor(math.log10(span / 5)))
    lp.yValueAxis.labelTextFormat = f"%.{digits}f"
    lp.xValueAxis.labelTextFormat = "%d"
    d.add(lp)
    d.add(String(lp.x + lp.width / 2, 6, "improvement step", fontSize=8, textAnchor="middle"))
    d.add(String(lp.x, lp.y + lp.height + 5, "Q1 (Ferrari-Canny L1)", fontSize=8))
    return d
