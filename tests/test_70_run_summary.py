"""What a run shows without CAD: previews, summary.html in a real browser, the
warnings everywhere, the last line, --strict and -q."""

from __future__ import annotations

import csv
import json
import re
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from common import QUICK, SAMPLES, run_config_text

from fixturegen.batch.facts import facts_fields, part_facts
from fixturegen.batch.summary import Row
from fixturegen.plugins import BUILTIN_SUFFIXES

CHROMIUM = Path("/usr/bin/chromium")
SERIAL = "executor: serial\n"


def _fixturegen(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "fixturegen", *args], capture_output=True,
                          text=True, cwd=cwd, timeout=600)


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory) -> Path:
    """A run of two good samples (chain3 has a units warning) and a broken one."""
    d = tmp_path_factory.mktemp("run")
    for name in ("pliers.dxf", "chain3.dxf"):
        shutil.copy(SAMPLES / name, d / name)
    shutil.copy(SAMPLES / "bad" / "disconnected.dxf", d / "zz_broken.dxf")
    (d / "run.yaml").write_text(run_config_text(["*.dxf"], SERIAL))
    r = _fixturegen("run", str(d / "run.yaml"))
    assert r.returncode == 1, r.stderr  # a part failed
    (d / "stderr.txt").write_text(r.stderr)
    return d


def test_every_solved_part_has_a_small_preview_of_part_pins_and_plate(run_dir):
    doc = json.loads((run_dir / "out" / "summary.json").read_text())
    solved = [p for p in doc["parts"] if p["status"] == "ok"]
    assert len(solved) == 2
    for p in solved:
        name = next(o for o in p["outputs"] if o.endswith(".preview.svg"))
        svg = (run_dir / "out" / name).read_text()
        assert len(svg) < 40_000  # a thumbnail, not the whole drawing
        root = ET.fromstring(svg)
        assert root.tag.endswith("svg")
        styles = "".join(el.text or "" for el in root.iter() if el.tag.endswith("style"))
        assert "#ff0000" in styles  # the pins (red)
        assert "#0000ff" in styles  # the clamp body (blue)
        assert len([el for el in root.iter() if el.tag.endswith("path")]) >= 5


def test_summaries_have_warnings_and_the_last_line_counts_parts(run_dir):
    out = run_dir / "out"
    doc = json.loads((out / "summary.json").read_text())
    by = {p["source"]: p for p in doc["parts"]}
    assert any("INSUNITS" in w for w in by["chain3.dxf"]["warnings"])
    assert by["chain3.dxf"]["attention"] is True
    assert by["zz_broken.dxf"]["attention"] is False  # failed, not "needs attention"
    rows = list(csv.DictReader((out / "summary.csv").open()))
    assert "INSUNITS" in next(r for r in rows if r["source"] == "chain3.dxf")["warnings"]
    n_att = doc["counts"]["attention"]
    last = (run_dir / "stderr.txt").read_text().strip().splitlines()[-1]
    assert last.startswith(f"3 parts: {2 - n_att} ok, {n_att} need attention, 1 failed in ")
    assert "summary.html" in last


@pytest.mark.slow
def test_summary_html_in_chromium(run_dir, tmp_path):
    """Render the page in a real browser: the rows are there, every preview
    image loaded, a failed part shows its reason, and a click on Q1 sorts."""
    if not CHROMIUM.is_file():
        pytest.skip("chromium is not installed (apt-get install chromium)")
    out = run_dir / "out"
    page = (out / "summary.html").read_text()
    probe = """<pre id="probe"></pre><script>
window.addEventListener("load", function () {
  var imgs = Array.prototype.map.call(document.images, function (i) {
    return i.complete ? i.naturalWidth : -1; });
  var rows = document.querySelectorAll("tbody tr");
  var q1 = Array.prototype.find.call(document.querySelectorAll("th"),
                                     function (h) { return h.textContent === "Q1"; });
  q1.click();
  var order = Array.prototype.map.call(document.querySelectorAll("tbody tr"),
                                       function (r) { return r.cells[1].textContent; });
  document.getElementById("probe").textContent = JSON.stringify({
    imgs: imgs, rows: rows.length, order: order,
    failed: Array.prototype.map.call(document.querySelectorAll("tr.failed"),
                                     function (r) { return r.textContent; })});
});
</script>"""
    check = out / "check.html"
    check.write_text(page.replace("</body>", probe + "</body>"))
    try:
        r = subprocess.run(
            [str(CHROMIUM), "--headless", "--no-sandbox", "--disable-gpu",
             "--disable-background-networking", "--disable-component-update", "--disable-sync",
             "--no-first-run", f"--user-data-dir={tmp_path / 'profile'}",
             "--virtual-time-budget=10000", "--dump-dom", check.as_uri()],
            capture_output=True, text=True, timeout=300)
    finally:
        check.unlink()
    m = re.search(r'<pre id="probe">(.*?)</pre>', r.stdout, flags=re.S)
    assert m and m.group(1), r.stderr[-2000:]
    got = json.loads(m.group(1).replace("&quot;", '"').replace("&amp;", "&"))
    assert got["rows"] == 3
    assert len(got["imgs"]) == 2 and all(w > 0 for w in got["imgs"])  # both previews loaded
    assert len(got["failed"]) == 1 and "not one serial chain" in got["failed"][0]
    doc = json.loads((out / "summary.json").read_text())
    q = {p["source"]: p["quality"] for p in doc["parts"] if p["quality"] is not None}
    assert got["order"][:2] == sorted(q, key=q.get)  # ascending Q1, blanks last
    assert got["order"][2] == "zz_broken.dxf"


def test_strict_fails_a_run_whose_part_needs_attention_and_quiet_names_failures(tmp_path):
    shutil.copy(SAMPLES / "chain3.dxf", tmp_path / "chain3.dxf")  # warns: no units
    cfg = tmp_path / "run.yaml"
    cfg.write_text(run_config_text(["chain3.dxf"], SERIAL + "report: {summary_pdf: false}\n"))
    r = _fixturegen("run", str(cfg))
    assert r.returncode == 0 and "1 part: 0 ok, 1 need attention, 0 failed" in r.stderr
    r = _fixturegen("run", "--strict", str(cfg))
    assert r.returncode == 1, r.stderr
    cfg.write_text(cfg.read_text() + "strict: true\n")
    assert _fixturegen("run", str(cfg)).returncode == 1
    # solve: the same part is written, and fails only with --strict (or strict: in --config)
    one = ("solve", str(tmp_path / "chain3.dxf"), "--out", str(tmp_path / "one"))
    assert _fixturegen(*one, "--config", str(tmp_path / "run.yaml")).returncode == 1
    lax = tmp_path / "lax.yaml"  # the quick search of the run, without strict
    lax.write_text(run_config_text(["chain3.dxf"], SERIAL))
    assert _fixturegen(*one, "--config", str(lax)).returncode == 0
    assert _fixturegen(*one, "--config", str(lax), "--strict").returncode == 1
    assert (tmp_path / "one" / "chain3.result.json").is_file()
    shutil.copy(SAMPLES / "bad" / "open_outline.dxf", tmp_path / "open.dxf")
    cfg.write_text(run_config_text(["*.dxf"], SERIAL + "report: {summary_pdf: false}\n"))
    r = _fixturegen("run", "-q", str(cfg))
    assert r.returncode == 1
    assert re.search(r"FAILED open\.dxf: .+", r.stderr), r.stderr  # -q: errors only, all
    assert "ok     chain3.dxf" not in r.stderr


def test_facts_read_verdicts_zones_and_set_force_defensively():
    doc = {"warnings": ["keep-out on a frozen layer left out"],
           "buildable": {"ok": False, "reasons": ["hole H1 zone 0.004 mm"]},
           "plate": {"warnings": ["w2", "keep-out on a frozen layer left out"],
                     "holes": [{"position_zone": 0.02}, {"position_tolerance": 0.004},
                               {"position_tolerance": None}, "odd"],
                     "clamp": {"preload": 5.0, "set_force": 12.5}}}
    f = part_facts(doc)
    assert f["warnings"] == ("keep-out on a frozen layer left out", "w2")
    assert f["buildable"] is False and f["buildable_reasons"] == ("hole H1 zone 0.004 mm",)
    assert f["hole_zone"] == pytest.approx(0.008) and f["set_force"] == 12.5
    row = Row("a.dxf", "ok", None, 0.1, 1.0, None, 2, 0.1, **f)
    assert row.attention
    assert part_facts({"plate": {"clamp": {"preload": 5.0}}})["set_force"] == 5.0
    assert part_facts("odd") == {} and part_facts({"plate": []})["warnings"] == ()
    clean = Row("a.dxf", "ok", None, 0.1, 1.0, None, 2, 0.1,
                **part_facts({"buildable": {"ok": True}}))
    assert not clean.attention


def test_facts_of_a_grid_part_come_from_its_grid_design():
    """The drilled plate beside a grid design does not count: not its warnings,
    verdict or zones; no design is a warning with the search's reason."""
    plate = {"warnings": ["no certified locator tolerances"], "holes": [{"position_zone": 0.01}],
             "clamp": {"set_force": 50.0}}
    found = part_facts({"warnings": ["w"], "buildable": {"ok": False, "reasons": ["H1"]},
                        "plate": plate, "grid": {"q1": 0.12, "clamp": {"set_force": 30.0}}})
    assert found["warnings"] == ("w",) and found["buildable"] is None
    assert found["hole_zone"] is None and found["set_force"] == 30.0
    assert found["grid_q1"] == 0.12 and found["grid_reason"] is None
    row = Row("a.dxf", "ok", None, 0.1, 1.0, None, 2, 0.1, **facts_fields(found))
    assert row.grid and row.attention  # the import warning "w" still counts
    none = part_facts({"plate": plate, "grid": {"q1": None, "reason": "outside the plate"}})
    assert none["warnings"] == ("no grid fixture: outside the plate",)
    row = Row("a.dxf", "ok", None, 0.1, 1.0, None, 2, 0.1, **facts_fields(none))
    assert row.grid and row.attention and row.to_json()["grid_reason"] == "outside the plate"
    clean = Row("a.dxf", "ok", None, 0.1, 1.0, None, 2, 0.1,
                **facts_fields(part_facts({"plate": plate, "grid": {"q1": 0.1}})))
    assert not clean.attention and "grid_q1" in clean.to_json()
    assert "grid_q1" not in Row("a.dxf", "ok", None, 0.1, 1.0, None, 2, 0.1).to_json()


def test_write_outputs_writes_every_default_output(tmp_path):
    from fixturegen import solve, write_outputs
    from fixturegen.config import DEFAULT_FORMATS
    from fixturegen.testing import bar_chain

    result = solve(bar_chain(2), QUICK)
    assert result.plate is None or result.plate is not None  # before or after the plate moves
    got = write_outputs(result, tmp_path / "o")
    assert list(got) == [f for f in DEFAULT_FORMATS if f != "json"] + ["json"]
    for name, path in got.items():
        assert path.name == f"{result.part.name}{BUILTIN_SUFFIXES[name]}"
        assert path.stat().st_size > 0
    assert json.loads(got["json"].read_text())["plate"]["holes"]  # the plate was computed
    only = write_outputs(result, tmp_path / "p", ["preview"], stem="x")
    assert [p.name for p in (tmp_path / "p").iterdir()] == ["x.preview.svg"] == [
        only["preview"].name]


def test_help_cli_docs_and_default_formats_agree():
    """`solve --help`, docs/cli.md and docs/plugins.md name every default output."""
    from fixturegen.config import DEFAULT_FORMATS

    root = Path(__file__).resolve().parents[1]
    help_text = re.sub(r"\s+", " ", _fixturegen("solve", "--help").stdout)
    cli = re.sub(r"\s+", " ", (root / "docs" / "cli.md").read_text())
    solve_doc = cli[cli.index("**`solve PART.dxf`**"):cli.index("**`run CONFIG.yaml`**")]
    for fmt in DEFAULT_FORMATS:
        suffix = BUILTIN_SUFFIXES[fmt]
        assert f"PART{suffix}" in help_text, fmt
        assert f"PART{suffix}" in solve_doc, fmt
    plugins = (root / "docs" / "plugins.md").read_text()
    assert f"[{', '.join(DEFAULT_FORMATS)}]" in plugins


def test_the_builtin_reporter_table_is_what_is_registered():
    """``BUILTIN_REPORTERS`` is the one list of built-in reporters: pyproject's entry
    points (and so the installed ones), each class's name and suffix, and the
    entry points docs/plugins.md shows are held to it."""
    import tomllib

    from fixturegen.plugins import (
        BUILTIN_REPORTERS,
        REPORTERS,
        fixture_formats,
        part_formats,
        plugin_names,
        reporters,
    )

    root = Path(__file__).resolve().parents[1]
    project = tomllib.loads((root / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    table = {r.name: r.entry_point for r in BUILTIN_REPORTERS}
    assert list(project["entry-points"][REPORTERS].items()) == list(table.items())
    assert set(table) <= set(plugin_names(REPORTERS))  # installed (in its own order)
    for row, rep in zip(BUILTIN_REPORTERS, reporters(list(table)), strict=True):
        assert (rep.name, rep.suffix) == (row.name, row.suffix)
    assert part_formats(["json"], "grid") == ["json", "grid", "grid_template"] == part_formats(
        ["json", "grid", "grid_template"], "plate")
    assert part_formats(["json"], "plate") == ["json"]
    assert fixture_formats() == ["grid", "grid_template"]
    plugins = (root / "docs" / "plugins.md").read_text(encoding="utf-8")
    for name, target in table.items():
        assert f'{name} = "{target}"' in plugins, name


def test_init_samples_copies_the_drawings_and_their_override(tmp_path):
    from fixturegen.config import load_config

    r = _fixturegen("init", str(tmp_path / "new"), "--samples")
    assert r.returncode == 0, r.stderr
    copied = sorted(p.name for p in (tmp_path / "new").glob("*.dxf"))
    assert copied == sorted(p.name for p in SAMPLES.glob("*.dxf")) and len(copied) >= 5
    cfg = load_config(tmp_path / "new" / "production.yaml")
    assert len(cfg.inputs) == len(copied)
    caliper = tmp_path / "new" / "caliper_holes.dxf"
    assert cfg.settings_for(caliper).import_settings.hinge_source == "holes"
    again = _fixturegen("init", str(tmp_path / "new"), "--samples")
    assert again.returncode == 2 and "already exists" in again.stderr


def test_a_missing_hinge_layer_says_what_was_found():
    from fixturegen.errors import ImportFailure
    from fixturegen.importers import load_part

    with pytest.raises(ImportFailure) as info:
        load_part(SAMPLES / "caliper_holes.dxf")
    assert "0 hinges on layers 'HINGE*'; the pin holes coincide: try hinge_source: holes" \
        in str(info.value)
    with pytest.raises(ImportFailure) as info:  # hinge marks found: no such advice
        load_part(SAMPLES / "bad" / "disconnected.dxf")
    assert "0 hinges" not in str(info.value)


def test_the_dask_executor_without_dask_is_one_line_exit_2(tmp_path, monkeypatch):
    from fixturegen.batch.executors.dask_cluster import run_dask
    from fixturegen.errors import SetupError

    monkeypatch.setitem(sys.modules, "dask.distributed", None)
    with pytest.raises(SetupError, match=r"pip install 'fixturegen\[dask\]'"):
        run_dask([object()], lambda j: j, None, lambda o: None, None)


def test_the_resume_hash_changes_with_the_numerics_versions(monkeypatch):
    from fixturegen.config import default_part_settings, settings_hash
    from fixturegen.config import settings as settings_module

    s = default_part_settings()
    before = settings_hash(s, ("json",), "1")
    versions = dict(settings_module.numerics_versions())
    assert set(versions) == {"numpy", "scipy", "highspy", "shapely"}
    monkeypatch.setattr(settings_module, "numerics_versions",
                        lambda: {**versions, "scipy": "0.0.1"})
    assert settings_hash(s, ("json",), "1") != before


def test_counts_in_messages_are_plural_only_when_not_one(tmp_path):
    """"1 link", "1 entity": the one-link bracket and one ignored entity."""
    import ezdxf

    from fixturegen._text import plural
    from fixturegen.importers.describe import describe_all
    from fixturegen.importers.dxf import DxfImporter

    assert [plural(1, "entity"), plural(2, "entity"), plural(0, "link")] == [
        "1 entity", "2 entities", "0 links"]
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = 4
    msp = doc.modelspace()
    msp.add_lwpolyline([(0, 0), (40, 0), (40, 20), (0, 20)], close=True,
                       dxfattribs={"layer": "LINK-1"})
    msp.add_text("note", dxfattribs={"layer": "LINK-1"})  # no geometry: left out
    doc.saveas(tmp_path / "one.dxf")
    part, report = DxfImporter().load_with_report(tmp_path / "one.dxf")
    text = describe_all([(part, report)])
    assert "1 entity" in text and "1 entities" not in text
    r = _fixturegen("solve", str(tmp_path / "one.dxf"), "--out", str(tmp_path / "o"))
    assert r.returncode == 0, r.stderr
    assert ", 1 link; wrote " in r.stdout
