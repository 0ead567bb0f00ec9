"""Write the sample drawings in ``samples/`` and the broken ones in ``samples/bad/``.

Each good sample is authored in a different style so that every import path
is exercised: bulge polylines, LINE+ARC chains, splines, nested and
scaled/rotated/mirrored blocks, inch units, R12 polylines, ellipses, round
pin holes without a hinge layer. Output is deterministic (fixed metadata,
sequential handles, seeded shuffles):

    python samples/generate.py
"""

from __future__ import annotations

import math
import os
import random
import sys
from pathlib import Path

import ezdxf
import numpy as np
from ezdxf.document import Drawing

HERE = Path(__file__).resolve().parent
BAD = HERE / "bad"

ezdxf.options.write_fixed_meta_data_for_testing = True  # same bytes every run


def new(version: str = "R2000", insunits: int | None = 4) -> Drawing:
    doc = ezdxf.new(version)
    if insunits is not None:
        doc.header["$INSUNITS"] = insunits
    return doc


def rot(p, angle_deg: float, about=(0.0, 0.0)) -> tuple[float, float]:
    a = math.radians(angle_deg)
    x, y = p[0] - about[0], p[1] - about[1]
    return (about[0] + x * math.cos(a) - y * math.sin(a),
            about[1] + x * math.sin(a) + y * math.cos(a))


def strip(centre: list[tuple[float, float]], half: list[float]) -> list[tuple]:
    """A bar along a centre polyline: mitred sides, semicircular caps (bulge 1).
    Returns LWPOLYLINE ``xyb`` vertices, counter-clockwise."""
    c = np.asarray(centre, float)
    d = np.diff(c, axis=0)
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    nrm = np.stack([-d[:, 1], d[:, 0]], axis=1)
    left, right = [], []
    for i, p in enumerate(c):
        if i == 0:
            m, k = nrm[0], 1.0
        elif i == len(c) - 1:
            m, k = nrm[-1], 1.0
        else:
            m = nrm[i - 1] + nrm[i]
            m /= np.linalg.norm(m)
            k = 1.0 / float(np.dot(m, nrm[i]))
        left.append(tuple(p + half[i] * k * m))
        right.append(tuple(p - half[i] * k * m))
    # right side forward, cap, left side backward, cap
    pts = [(*right[i], 0.0) for i in range(len(c))]
    pts[-1] = (*right[-1], 1.0)
    back = [(*left[i], 0.0) for i in reversed(range(len(c)))]
    back[-1] = (*left[0], 1.0)
    return pts + back


def save(doc: Drawing, name: str, folder: Path = HERE) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    doc.saveas(folder / name)


# --------------------------------------------------------------------- samples
def pliers() -> None:
    """Slip-joint pliers: two bulge LWPOLYLINEs crossing at the pivot (R2000, mm)."""
    doc = new("R2000")
    msp = doc.modelspace()
    pivot = (60.0, 0.0)
    for layer, s in (("LINK-1", 1.0), ("LINK-2", -1.0)):
        centre = [(0.0, 4.0 * s), (30.0, 3.0 * s), pivot, (110.0, -14.0 * s), (178.0, -24.0 * s)]
        msp.add_lwpolyline(strip(centre, [3.0, 6.0, 10.0, 8.0, 7.0]), format="xyb",
                           close=True, dxfattribs={"layer": layer})
        msp.add_circle(pivot, 3.0, dxfattribs={"layer": layer})
    msp.add_point(pivot, dxfattribs={"layer": "HINGE"})
    save(doc, "pliers.dxf")


def _scissor_blade(s: float) -> list[tuple]:
    """Outline of one blade as ("line", p, q) / ("arc", c, r, a0, a1) pieces."""
    ring, R = (-58.0, -20.0 * s), 16.0
    a_deg, b_deg = (60.0, 350.0) if s > 0 else (10.0, 300.0)
    A = (ring[0] + R * math.cos(math.radians(a_deg)), ring[1] + R * math.sin(math.radians(a_deg)))
    B = (ring[0] + R * math.cos(math.radians(b_deg)), ring[1] + R * math.sin(math.radians(b_deg)))
    if s < 0:
        A, B = B, A
    T, P1, P2 = (118.0, 1.5 * s), (12.0, 8.0 * s), (-8.0, 6.0 * s)
    P3, P4 = (-4.0, -8.0 * s), (12.0, -3.0 * s)
    return [("line", T, P1), ("line", P1, P2), ("line", P2, A),
            ("arc", ring, R, a_deg, b_deg),
            ("line", B, P3), ("line", P3, P4), ("line", P4, T)]


def scissors() -> None:
    """Scissors: overlapping blades with finger rings, as shuffled and reversed
    LINEs and ARCs; finger holes are two half ARCs each (R2010, mm)."""
    doc = new("R2010")
    msp = doc.modelspace()
    rng = random.Random(7)
    items = []
    for layer, s in (("LINK-UPPER", 1.0), ("LINK-LOWER", -1.0)):
        for piece in _scissor_blade(s):
            items.append((layer, piece))
        ring = (-58.0, -20.0 * s)
        items.append((layer, ("arc", ring, 10.0, 0.0, 180.0)))
        items.append((layer, ("arc", ring, 10.0, 180.0, 360.0)))
        items.append((layer, ("circle", (0.0, 0.0), 2.5)))
    rng.shuffle(items)
    for layer, p in items:
        attrs = {"layer": layer}
        if p[0] == "line":
            a, b = (p[1], p[2]) if rng.random() < 0.5 else (p[2], p[1])
            msp.add_line(a, b, dxfattribs=attrs)
        elif p[0] == "arc":
            msp.add_arc(p[1], p[2], p[3], p[4], dxfattribs=attrs)
        else:
            msp.add_circle(p[1], p[2], dxfattribs=attrs)
    msp.add_circle((0.0, 0.0), 2.5, dxfattribs={"layer": "HINGE-PIVOT"})
    save(doc, "scissors.dxf")


def stapler() -> None:
    """Stapler: a closed fit-point SPLINE base and an arm of LINEs plus an open
    control-point SPLINE; pin hole at the back (R2013, mm)."""
    doc = new("R2013")
    msp = doc.modelspace()
    base = [(0.0, 0.0), (80.0, -1.0), (160.0, 0.0), (166.0, 8.0), (160.0, 15.0),
            (80.0, 14.0), (30.0, 15.0), (20.0, 26.0), (8.0, 34.0), (-4.0, 28.0),
            (-5.0, 12.0), (0.0, 0.0)]
    sp = msp.add_spline(base, dxfattribs={"layer": "LINK-BASE"})
    sp.dxf.start_tangent = (1.0, -0.05, 0.0)
    sp.dxf.end_tangent = (1.0, -0.05, 0.0)
    msp.add_circle((6.0, 24.0), 3.0, dxfattribs={"layer": "LINK-BASE"})
    arm = "LINK-ARM"
    msp.add_line((0.0, 17.0), (150.0, 20.0), dxfattribs={"layer": arm})
    msp.add_open_spline([(150.0, 20.0), (162.0, 22.0), (158.0, 34.0), (110.0, 37.0),
                         (40.0, 40.0), (0.0, 38.0), (-6.0, 32.0)],
                        dxfattribs={"layer": arm})
    msp.add_line((-6.0, 32.0), (-7.0, 22.0), dxfattribs={"layer": arm})
    msp.add_line((-7.0, 22.0), (0.0, 17.0), dxfattribs={"layer": arm})
    msp.add_circle((6.0, 24.0), 3.0, dxfattribs={"layer": arm})
    msp.add_point((6.0, 24.0), dxfattribs={"layer": "HINGE"})
    save(doc, "stapler.dxf")


def laptop() -> None:
    """Laptop side view from blocks: one PANEL block (rounded LWPOLYLINE on
    layer 0, a nested rotated PINHOLE insert) placed as the base, and mirrored,
    rotated and non-uniformly scaled as the open lid; the hinge is an INSERT of
    a mark block (R2018, mm)."""
    doc = new("R2018")
    pin = doc.blocks.new("PINHOLE")
    pin.add_circle((0.0, 0.0), 2.5)
    panel = doc.blocks.new("PANEL")
    panel.add_lwpolyline([(0, 2, 0), (0, 0, 0), (148, 0, 0.4142135623730951), (150, 2, 0),
                          (150, 10, 0.4142135623730951), (148, 12, 0), (2, 12, 0.4142135623730951),
                          (0, 10, 0)], format="xyb", close=True)
    panel.add_blockref("PINHOLE", (6.0, 6.0), dxfattribs={"rotation": 45.0})
    mark = doc.blocks.new("HINGEMARK")
    mark.add_point((0.0, 0.0))
    mark.add_circle((0.0, 0.0), 2.5)
    msp = doc.modelspace()
    hinge = (6.0, 6.0)
    msp.add_blockref("PANEL", (0.0, 0.0), dxfattribs={"layer": "LINK-BASE"})
    sx, sy, angle = -0.96, 0.8, -80.0
    local = rot((sx * 6.0, sy * 6.0), angle)
    q = (hinge[0] - local[0], hinge[1] - local[1])
    msp.add_blockref("PANEL", q, dxfattribs={"layer": "LINK-LID", "xscale": sx,
                                             "yscale": sy, "rotation": angle})
    msp.add_blockref("HINGEMARK", hinge, dxfattribs={"layer": "HINGE"})
    save(doc, "laptop.dxf")


def truck() -> None:
    """Toy dump truck in inches: body (LWPOLYLINE with rounded bulges) and a
    tipper tilted 15 degrees about its rear hinge; wheels on a detail layer are
    ignored; a keep-out over the cab (R2004, inch)."""
    doc = new("R2004", insunits=1)
    msp = doc.modelspace()
    hinge = (0.3, 1.65)
    body = [(0.0, 0.6, 0), (6.3, 0.6, 0.4142), (6.5, 0.8, 0), (6.5, 2.2, 0), (5.4, 2.6, 0),
            (5.2, 3.4, 0), (4.3, 3.4, 0), (4.2, 1.4, 0), (0.6, 1.4, 0), (0.6, 1.9, 0),
            (0.0, 1.9, 0)]
    msp.add_lwpolyline(body, format="xyb", close=True, dxfattribs={"layer": "LINK-BODY"})
    msp.add_circle(hinge, 0.08, dxfattribs={"layer": "LINK-BODY"})
    bed = [(0.1, 1.5), (4.1, 1.5), (4.3, 3.1), (0.0, 3.1), (0.0, 1.6)]
    bed = [(*rot(p, 15.0, hinge), 0.0) for p in bed]
    msp.add_lwpolyline(bed, format="xyb", close=True, dxfattribs={"layer": "LINK-TIPPER"})
    msp.add_circle(hinge, 0.08, dxfattribs={"layer": "LINK-TIPPER"})
    msp.add_point(hinge, dxfattribs={"layer": "HINGE"})
    for x in (1.2, 5.3):
        msp.add_circle((x, 0.6), 0.55, dxfattribs={"layer": "DETAIL-WHEELS"})
    msp.add_lwpolyline([(4.4, 2.6), (5.1, 2.6), (5.1, 3.2), (4.4, 3.2)], close=True,
                       dxfattribs={"layer": "KEEPOUT-CAB"})
    save(doc, "truck.dxf")


def _chain_centres(n: int, length: float, turns: list[float]) -> list[tuple[float, float]]:
    pts, heading = [(0.0, 0.0)], 0.0
    for k in range(n):
        heading += turns[k]
        x, y = pts[-1]
        pts.append((x + length * math.cos(math.radians(heading)),
                    y + length * math.sin(math.radians(heading))))
    return pts


def chain3() -> None:
    """Three-link chain as R12 2D POLYLINEs with bulge caps (AC1009, mm)."""
    doc = new("R12")
    msp = doc.modelspace()
    centres = _chain_centres(3, 80.0, [10.0, -35.0, 40.0])
    for k in range(3):
        a, b = centres[k], centres[k + 1]
        verts = strip([a, b], [8.0, 8.0])
        pl = msp.add_polyline2d([(x, y) for x, y, _ in verts], close=True,
                                dxfattribs={"layer": f"LINK-{k + 1}"})
        for v, (_, _, bulge) in zip(pl.vertices, verts, strict=True):
            v.dxf.bulge = bulge
        for h in (a, b):
            if h not in (centres[0], centres[-1]):
                msp.add_circle(h, 3.0, dxfattribs={"layer": f"LINK-{k + 1}"})
    for h in centres[1:-1]:
        msp.add_point(h, dxfattribs={"layer": "HINGE"})
    save(doc, "chain3.dxf")


def chain5() -> None:
    """Five-link chain in centimetres: each link a stadium with ELLIPSE-arc
    ends joined to LINEs, pin holes as full ELLIPSEs of ratio 1 and CIRCLEs,
    all five links on one layer ``LINK`` (R2007, cm)."""
    doc = new("R2007", insunits=5)
    msp = doc.modelspace()
    centres = _chain_centres(5, 6.0, [0.0, 30.0, -50.0, 45.0, -30.0])
    w = 0.8  # half-width, cm
    for k in range(5):
        a, b = np.array(centres[k]), np.array(centres[k + 1])
        d = (b - a) / np.linalg.norm(b - a)
        nrm = np.array([-d[1], d[0]])
        major = tuple(w * 1.25 * d)  # elliptic end caps, 1.25 w long, w wide
        # ELLIPSE params: cap at b from -90 to +90 deg, at a from 90 to 270
        msp.add_ellipse((*b, 0), major_axis=(*major, 0), ratio=0.8,
                        start_param=-math.pi / 2, end_param=math.pi / 2,
                        dxfattribs={"layer": "LINK"})
        msp.add_ellipse((*a, 0), major_axis=(*major, 0), ratio=0.8,
                        start_param=math.pi / 2, end_param=3 * math.pi / 2,
                        dxfattribs={"layer": "LINK"})
        msp.add_line(tuple(a - w * nrm), tuple(b - w * nrm), dxfattribs={"layer": "LINK"})
        msp.add_line(tuple(b + w * nrm), tuple(a + w * nrm), dxfattribs={"layer": "LINK"})
        for j, h in ((k, a), (k + 1, b)):
            if 0 < j < 5:
                if k % 2:
                    msp.add_ellipse((*h, 0), major_axis=(0.3, 0, 0), ratio=1.0,
                                    dxfattribs={"layer": "LINK"})
                else:
                    msp.add_circle(tuple(h), 0.3, dxfattribs={"layer": "LINK"})
    for h in centres[1:-1]:
        msp.add_circle(h, 0.3, dxfattribs={"layer": "HINGE"})
    save(doc, "chain5.dxf")


def bracket() -> None:
    """A single rigid angle bracket, unitless header (read as mm, with a
    warning): filleted LINE/ARC outline with two mounting holes and a slot, with
    a duplicated line and a zero-length line as real drawings have (R2000)."""
    doc = new("R2000", insunits=0)
    msp = doc.modelspace()
    L = "LINK-BRACKET"
    r = 6.0
    msp.add_line((r, 0), (120 - r, 0), dxfattribs={"layer": L})
    msp.add_arc((120 - r, r), r, 270, 360, dxfattribs={"layer": L})
    msp.add_line((120, r), (120, 20 - r), dxfattribs={"layer": L})
    msp.add_arc((120 - r, 20 - r), r, 0, 90, dxfattribs={"layer": L})
    msp.add_line((120 - r, 20), (40, 20), dxfattribs={"layer": L})
    msp.add_arc((40, 28), 8, 180, 270, dxfattribs={"layer": L})  # fillet in the inner corner
    msp.add_line((32, 28), (32, 110 - r), dxfattribs={"layer": L})
    msp.add_arc((32 - r, 110 - r), r, 0, 90, dxfattribs={"layer": L})
    msp.add_line((32 - r, 110), (r, 110), dxfattribs={"layer": L})
    msp.add_arc((r, 110 - r), r, 90, 180, dxfattribs={"layer": L})
    msp.add_line((0, 110 - r), (0, r), dxfattribs={"layer": L})
    msp.add_arc((r, r), r, 180, 270, dxfattribs={"layer": L})
    msp.add_line((r, 0), (120 - r, 0), dxfattribs={"layer": L})  # duplicate
    msp.add_line((0, 50), (0, 50), dxfattribs={"layer": L})  # zero length
    msp.add_circle((16, 90), 4.5, dxfattribs={"layer": L})
    msp.add_circle((100, 10), 4.5, dxfattribs={"layer": L})
    # slot: two lines and two half arcs
    msp.add_line((50, 7), (80, 7), dxfattribs={"layer": L})
    msp.add_arc((80, 10), 3, 270, 90, dxfattribs={"layer": L})
    msp.add_line((80, 13), (50, 13), dxfattribs={"layer": L})
    msp.add_arc((50, 10), 3, 90, 270, dxfattribs={"layer": L})
    save(doc, "bracket.dxf")


def caliper_holes() -> None:
    """Divider caliper with no hinge layer: the legs share a pin hole (a CIRCLE
    in one leg, a 48-gon in the other), so it needs ``hinge_source: holes``."""
    doc = new("R2000")
    msp = doc.modelspace()
    pivot = (0.0, 120.0)
    for layer, s in (("LINK-LEG-L", -1.0), ("LINK-LEG-R", 1.0)):
        tip = (s * 42.0, 0.0)
        msp.add_lwpolyline(strip([(s * -4.0, 130.0), pivot, tip], [9.0, 9.0, 2.0]),
                           format="xyb", close=True, dxfattribs={"layer": layer})
    msp.add_circle(pivot, 3.0, dxfattribs={"layer": "LINK-LEG-L"})
    poly = [(pivot[0] + 3.0 * math.cos(t), pivot[1] + 3.0 * math.sin(t))
            for t in np.linspace(0, 2 * math.pi, 48, endpoint=False)]
    msp.add_lwpolyline(poly, close=True, dxfattribs={"layer": "LINK-LEG-R"})
    save(doc, "caliper_holes.dxf")


# ----------------------------------------------------------------- bad samples
def _bar(msp, layer: str, a, b, half: float = 8.0) -> None:
    msp.add_lwpolyline(strip([a, b], [half, half]), format="xyb", close=True,
                       dxfattribs={"layer": layer})


def bad() -> None:
    rng = random.Random(1)
    BAD.mkdir(parents=True, exist_ok=True)
    (BAD / "not_a_dxf.dxf").write_bytes(bytes(rng.getrandbits(8) for _ in range(2048)))
    (BAD / "dwg_renamed.dxf").write_bytes(
        b"AC1032\x00\x00\x00\x00\x00\x0f\x01" + bytes(rng.getrandbits(8) for _ in range(2048)))
    (BAD / "empty.dxf").write_bytes(b"")

    doc = new()
    _bar(doc.modelspace(), "LINK-1", (0, 0), (80, 0))
    save(doc, "truncated.dxf", BAD)
    data = (BAD / "truncated.dxf").read_bytes()
    (BAD / "truncated.dxf").write_bytes(data[: int(len(data) * 0.6)])

    doc = new()
    _bar(doc.modelspace(), "OUTLINE", (0, 0), (80, 0))
    save(doc, "no_links.dxf", BAD)

    doc = new()  # the top edge misses 0.5 mm at (12.0, 40.5)
    msp = doc.modelspace()
    for a, b in [((0, 0), (60, 0)), ((60, 0), (60, 40.5)), ((60, 40.5), (12.25, 40.5)),
                 ((11.75, 40.5), (0, 40.5)), ((0, 40.5), (0, 0))]:
        msp.add_line(a, b, dxfattribs={"layer": "LINK-2"})
    save(doc, "open_outline.dxf", BAD)

    doc = new()  # a bow tie crossing itself at (40, 20)
    doc.modelspace().add_lwpolyline([(0, 0), (80, 40), (80, 0), (0, 40)], close=True,
                                    dxfattribs={"layer": "LINK-1"})
    save(doc, "self_intersecting.dxf", BAD)

    def two_bars(mark) -> Drawing:
        d = new()
        m = d.modelspace()
        _bar(m, "LINK-1", (0, 0), (80, 0))
        _bar(m, "LINK-2", (80, 0), (160, 0))
        m.add_point(mark, dxfattribs={"layer": "HINGE"})
        return d

    save(two_bars((40, 0)), "hinge_in_one_link.dxf", BAD)
    save(two_bars((80, 40)), "hinge_in_no_link.dxf", BAD)

    doc = new()
    msp = doc.modelspace()
    for k, ang in enumerate((0, 120, 240)):
        _bar(msp, f"LINK-{k + 1}", (0, 0), rot((80, 0), ang))
    msp.add_point((0, 0), dxfattribs={"layer": "HINGE"})
    save(doc, "hinge_in_three_links.dxf", BAD)

    doc = new()  # a centre link with three arms: a tree
    msp = doc.modelspace()
    _bar(msp, "LINK-HUB", (-60, 0), (60, 0))
    for k, (a, b) in enumerate([((-60, 0), (-60, 80)), ((60, 0), (60, 80)),
                                ((0, 0), (0, -80))]):
        _bar(msp, f"LINK-ARM{k + 1}", a, b)
        msp.add_point(a, dxfattribs={"layer": "HINGE"})
    save(doc, "tree.dxf", BAD)

    doc = new()  # three links in a triangle: a cycle
    msp = doc.modelspace()
    tri = [(0, 0), (100, 0), (50, 86.6)]
    for k in range(3):
        _bar(msp, f"LINK-{k + 1}", tri[k], tri[(k + 1) % 3])
        msp.add_point(tri[k], dxfattribs={"layer": "HINGE"})
    save(doc, "cycle.dxf", BAD)

    doc = new()
    msp = doc.modelspace()
    _bar(msp, "LINK-1", (0, 0), (80, 0))
    _bar(msp, "LINK-2", (80, 0), (160, 0))
    _bar(msp, "LINK-3", (0, 60), (80, 60))
    msp.add_point((80, 0), dxfattribs={"layer": "HINGE"})
    save(doc, "disconnected.dxf", BAD)

    doc = new()  # two links overlapping along 40 mm, hinged twice
    msp = doc.modelspace()
    _bar(msp, "LINK-1", (0, 0), (100, 0))
    _bar(msp, "LINK-2", (60, 0), (160, 0))
    msp.add_point((65, 0), dxfattribs={"layer": "HINGE"})
    msp.add_point((95, 0), dxfattribs={"layer": "HINGE"})
    save(doc, "duplicate_hinge.dxf", BAD)

    doc = new()  # a closed polyline whose vertices are collinear
    doc.modelspace().add_lwpolyline([(0, 0), (50, 0), (100, 0)], close=True,
                                    dxfattribs={"layer": "LINK-1"})
    save(doc, "zero_area.dxf", BAD)


def main() -> None:
    if os.environ.get("PYTHONHASHSEED") != "0":
        # ezdxf writes some objects in set order: fix the hash seed for equal bytes
        os.execve(sys.executable, [sys.executable, __file__, *sys.argv[1:]],
                  {**os.environ, "PYTHONHASHSEED": "0"})
    for make in (pliers, scissors, stapler, laptop, truck, chain3, chain5, bracket,
                 caliper_holes, bad):
        make()


if __name__ == "__main__":
    main()
