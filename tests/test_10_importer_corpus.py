"""Real drawings from other CAD programs, every layer read as a link layer:
each gives its closed outlines and its parts, or a clear one-line refusal.

Without the corpus folder these tests are skipped, and say so; in CI
(``CI=true``) a missing corpus fails them."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from fixturegen.errors import ChainError, HingeError, ImportFailure
from fixturegen.importers import ImportSettings
from fixturegen.importers.dxf import DxfImporter, read_outlines

CORPUS = Path(__file__).resolve().parents[2] / "shared" / "dxf-corpus"
ALL = ImportSettings(links="*")
SHEET = ImportSettings(links="*", hinge_source="holes", parts="each")
IN_CI = os.environ.get("CI", "").lower() == "true"

# file -> (closed loops, outer outlines, open ends/gaps, loops refused) as observed;
# a change in any of them is a change in what the importer reads
EXPECTED = {
    "d2g_132_r14.dxf": (6, 1, 0, 0),
    "d2g_132_r2004.dxf": (6, 1, 0, 0),
    "d2g_1997_ac1003.dxf": (6, 4, 0, 0),
    "d2g_blocks_ellipses_turbocad.dxf": (60, 60, 21, 0),  # circles cut in sectors by radii
    "d2g_demo_r10.dxf": (20, 12, 30, 0),  # a pyramid sketch: crossing lines are cuts
    "d2g_flh001_r12.dxf": (3, 1, 0, 0),
    "d2g_frontplatte_qcad2.dxf": (18, 3, 36, 0),  # lines ending on an edge: T joints
    "d2g_inkscape_old_splines.dxf": (1, 1, 0, 0),
    "d2g_stir1_r12.dxf": (14, 1, 0, 0),
    "d2g_test_spline_ellipse.dxf": (4, 4, 7, 0),
    "d2g_wing_ribs_r2004.dxf": (27, 27, 36, 0),
    "d2gp_celtic_knot_librecad.dxf": (40, 1, 1, 0),
    "d2gp_fc_mounting_r12.dxf": (8, 8, 0, 0),
    "d2gp_fc_mounting_r2013.dxf": (8, 8, 0, 0),
    "d2gp_layers_nested_librecad.dxf": (60, 30, 0, 0),
    "d2gp_pumpenteile.dxf": (61, 29, 1, 0),
    "d2gp_schluessel_andi.dxf": (13, 3, 0, 0),
    "ezdxf_ac1003_lines_arcs.dxf": (0, 0, 1, 0),
    "ezdxf_bin_r2000.dxf": (0, 0, 0, 0),
    "ezdxf_cadman_no_handles.dxf": (2, 1, 0, 0),
    "ezdxf_closed_loop_arcs_r2013.dxf": (0, 0, 0, 1),
    "ezdxf_dup_handles_r13.dxf": (3, 1, 95, 0),
    "ezdxf_forms_r2018.dxf": (40, 23, 0, 0),
    "ezdxf_hatches1_r2018_inch.dxf": (16, 10, 0, 0),  # frames in frames: parts
    "ezdxf_issue1106_r12.dxf": (3, 3, 4, 0),
    "ezdxf_polylines_r2018.dxf": (8, 5, 2, 0),
    "librecad_dim_sample.dxf": (5, 1, 0, 0),  # a LINE along an edge: a duplicate
    "mearm_2of2_inkscape.dxf": (729, 520, 8, 7),  # closed 2-vertex pieces joined; closed
    # there-and-back polylines that splines end on are opened, so 4 more plates close
    "obh_lefthand_4mm.dxf": (105, 20, 0, 0),  # the hand plates are parts again
    "openfixture_rfid_fob.dxf": (2, 1, 0, 0),
}

# file -> parts it yields read as a sheet (links "*", hinge_source holes,
# parts each); for none, why, as the error must say
PARTS: dict[str, int | tuple[int, str]] = {
    "d2g_132_r14.dxf": 1,
    "d2g_132_r2004.dxf": 1,
    "d2g_1997_ac1003.dxf": 4,  # the four letters of "1997" (inner counters are holes)
    "d2g_blocks_ellipses_turbocad.dxf": 60,  # each sector a piece
    "d2g_demo_r10.dxf": 12,  # all drawn dash-dot on layer 0: read all the same; the
    # faces of the box sketch (lines meeting at their ends or crossing) are pieces
    "d2g_flh001_r12.dxf": 1,
    "d2g_frontplatte_qcad2.dxf": 1,  # the panel: cut-outs on other layers are its holes
    "d2g_inkscape_old_splines.dxf": 1,
    "d2g_stir1_r12.dxf": 1,
    "d2g_test_spline_ellipse.dxf": 4,
    "d2g_wing_ribs_r2004.dxf": 22,
    "d2gp_celtic_knot_librecad.dxf": 1,  # the square panel, the knot cut out of it
    "d2gp_fc_mounting_r12.dxf": (0, "plain circles"),  # eight mounting holes, no
    # outline: holes, not parts (and a disc turns freely)
    "d2gp_fc_mounting_r2013.dxf": (0, "plain circles"),  # the same drawing
    "d2gp_layers_nested_librecad.dxf": 30,
    "d2gp_pumpenteile.dxf": 25,  # one of them a 2-link part pinned through shared holes;
    # the three square plates are parts (round counterbores are no sheet border)
    "d2gp_schluessel_andi.dxf": 3,
    "ezdxf_ac1003_lines_arcs.dxf": (0, "gap of 1.80 mm"),  # its outline is open: 1.8 mm
    # is far more than slop, so it is not closed silently
    "ezdxf_bin_r2000.dxf": (0, "no closed outline"),  # only a TEXT: nothing to fixture
    "ezdxf_cadman_no_handles.dxf": 1,
    "ezdxf_closed_loop_arcs_r2013.dxf": (0, "crosses itself"),  # its only loop is a
    # figure of eight (the polygon and the heart touch): no part outline
    "ezdxf_dup_handles_r13.dxf": 1,
    "ezdxf_forms_r2018.dxf": 22,
    "ezdxf_hatches1_r2018_inch.dxf": 10,  # a plate in a plate's window: two parts
    "ezdxf_issue1106_r12.dxf": (0, "plain circles"),  # three circles and loose
    # lines and arcs: no outline of a part
    "ezdxf_polylines_r2018.dxf": 5,
    "librecad_dim_sample.dxf": 1,
    "mearm_2of2_inkscape.dxf": 11,  # 497 glyphs of its licence text are text, not
    # parts; the base plate, the arm, a 10-hole and a 2-hole plate (Inkscape pieces
    # flagged closed, splines ending on them) are read; 6 of their slots were parts
    "obh_lefthand_4mm.dxf": 20,  # the 500 x 300 border left out; the two hand plates
    # (each with a part in a window) are parts, their cut-outs no longer
    "openfixture_rfid_fob.dxf": 1,
}

pytestmark = [pytest.mark.slow]  # an integration test: files of other CAD programs
if not CORPUS.is_dir() and not IN_CI:
    pytestmark.append(pytest.mark.skip(
        reason=f"corpus tests skipped: no DXF corpus at {CORPUS} (in CI, CI=true, a "
               "missing corpus fails them instead)"))


@pytest.fixture(scope="module", autouse=True)
def _read_each_file_once():
    """The outline and the sheet tests read a file with the same reading
    settings: read it once (the MeArm sheet alone takes seconds)."""
    import dataclasses

    import fixturegen.importers.dxf as dxf

    real, memo = dxf._read, {}

    def cached(path, settings):
        key = (str(path), dataclasses.replace(settings, hinge_source="layer", parts="one",
                                              hole_tol=0.05, base_link=None))
        if key not in memo:
            memo[key] = real(path, settings)
        return memo[key]

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(dxf, "_read", cached)
        yield


def test_corpus_is_there_in_ci():
    """In CI the corpus must be present: a missing folder fails, it never skips."""
    assert CORPUS.is_dir(), f"no DXF corpus at {CORPUS}"


@pytest.mark.parametrize("name", sorted(PARTS))
def test_corpus_parts_as_a_sheet(name):
    """Read as a sheet: the pinned number of parts, or, for none, one line
    with the pinned reason; never another exception."""
    want = PARTS[name]
    try:
        parts = DxfImporter().load_parts(CORPUS / name, SHEET)
    except ImportFailure as exc:
        msg = str(exc)
        assert isinstance(want, tuple), msg
        assert msg.startswith(name) and want[1] in msg and "\n" not in msg
    else:
        assert len(parts) == want
        assert [p.index for p in parts] == list(range(1, len(parts) + 1))
        assert all(p.source == name and p.n >= 1 for p in parts)


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_corpus_outlines(name):
    out = read_outlines(CORPUS / name, ALL)  # its time: benchmarks/bench_import.py
    got = (out.count, len(out.of_role("link")), len(out.gaps), len(out.issues))
    assert got == EXPECTED[name]
    for loops in out.loops.values():
        assert all(r.polygon.is_valid or r.polygon.buffer(0).area > 0 for r in loops)


def test_corpus_is_all_covered():
    assert {p.name for p in CORPUS.glob("*.dxf")} == set(EXPECTED) == set(PARTS)


def test_hinges_from_pin_holes_in_a_real_drawing():
    """A nesting sheet of plates read as one part: not one chain, and the error
    says how many groups and that parts: each takes them apart."""
    with pytest.raises((ChainError, HingeError)) as info:
        DxfImporter().load(CORPUS / "ezdxf_forms_r2018.dxf",
                           ImportSettings(links="*", hinge_source="holes"))
    assert "22 separate groups" in str(info.value) and "parts: each" in str(info.value)
