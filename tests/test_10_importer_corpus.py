"""Real drawings from other CAD programs, every layer read as a link layer:
each gives its closed outlines or a clear importer error, quickly."""

from __future__ import annotations

import time
from pathlib import Path

import pytest

from fixturegen.errors import ChainError, HingeError, ImportFailure
from fixturegen.importers import ImportSettings
from fixturegen.importers.dxf import DxfImporter, read_outlines

CORPUS = Path(__file__).resolve().parents[2] / "shared" / "dxf-corpus"
ALL = ImportSettings(links="*")

# file -> (closed loops, outer outlines, open ends/gaps, loops refused) as observed;
# a change in any of them is a change in what the importer reads
EXPECTED = {
    "d2g_132_r14.dxf": (6, 1, 0, 0),
    "d2g_132_r2004.dxf": (6, 1, 0, 0),
    "d2g_1997_ac1003.dxf": (6, 4, 0, 0),
    "d2g_blocks_ellipses_turbocad.dxf": (39, 39, 16, 0),
    "d2g_demo_r10.dxf": (13, 7, 38, 0),
    "d2g_flh001_r12.dxf": (3, 1, 0, 0),
    "d2g_frontplatte_qcad2.dxf": (18, 18, 51, 0),
    "d2g_inkscape_old_splines.dxf": (1, 1, 0, 0),
    "d2g_stir1_r12.dxf": (14, 1, 0, 0),
    "d2g_test_spline_ellipse.dxf": (4, 4, 6, 0),
    "d2g_wing_ribs_r2004.dxf": (27, 27, 36, 0),
    "d2gp_celtic_knot_librecad.dxf": (40, 1, 1, 0),
    "d2gp_fc_mounting_r12.dxf": (8, 8, 0, 0),
    "d2gp_fc_mounting_r2013.dxf": (8, 8, 0, 0),
    "d2gp_layers_nested_librecad.dxf": (60, 30, 0, 0),
    "d2gp_pumpenteile.dxf": (58, 36, 2, 0),
    "d2gp_schluessel_andi.dxf": (13, 3, 20, 0),
    "ezdxf_ac1003_lines_arcs.dxf": (0, 0, 1, 0),
    "ezdxf_bin_r2000.dxf": (0, 0, 0, 0),
    "ezdxf_cadman_no_handles.dxf": (2, 2, 0, 0),
    "ezdxf_closed_loop_arcs_r2013.dxf": (0, 0, 0, 1),
    "ezdxf_dup_handles_r13.dxf": (3, 1, 102, 0),
    "ezdxf_forms_r2018.dxf": (40, 23, 0, 0),
    "ezdxf_hatches1_r2018_inch.dxf": (16, 10, 0, 0),
    "ezdxf_issue1106_r12.dxf": (3, 3, 7, 0),
    "ezdxf_polylines_r2018.dxf": (8, 5, 2, 0),
    "librecad_dim_sample.dxf": (5, 1, 1, 0),
    "mearm_2of2_inkscape.dxf": (724, 556, 36, 34),
    "obh_lefthand_4mm.dxf": (103, 83, 4, 0),
    "openfixture_rfid_fob.dxf": (2, 1, 0, 0),
}

pytestmark = pytest.mark.skipif(not CORPUS.is_dir(), reason="no dxf-corpus folder")


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_corpus_outlines(name):
    t0 = time.perf_counter()
    out = read_outlines(CORPUS / name, ALL)
    assert time.perf_counter() - t0 < 20
    got = (out.count, len(out.of_role("link")), len(out.gaps), len(out.issues))
    assert got == EXPECTED[name]
    for loops in out.loops.values():
        assert all(r.polygon.is_valid or r.polygon.buffer(0).area > 0 for r in loops)


@pytest.mark.parametrize("name", sorted(n for n in EXPECTED if not n.startswith("mearm")))
def test_corpus_load_fails_only_cleanly(name):
    """As a part: either a part or an ImportFailure, never another exception."""
    try:
        part = DxfImporter().load(CORPUS / name, ALL)
    except ImportFailure as exc:
        assert str(exc).startswith(name)
    else:
        assert part.n >= 1


def test_corpus_is_all_covered():
    assert {p.name for p in CORPUS.glob("*.dxf")} == set(EXPECTED)


def test_hinges_from_pin_holes_in_a_real_drawing():
    """A nesting sheet of 23 unrelated plates, unprepared, read with pin holes as
    hinges: not one chain, and the error says so and names the links."""
    with pytest.raises((ChainError, HingeError)) as info:
        DxfImporter().load(CORPUS / "ezdxf_forms_r2018.dxf",
                           ImportSettings(links="*", hinge_source="holes"))
    assert "disconnected" in str(info.value) or "pin hole" in str(info.value)
