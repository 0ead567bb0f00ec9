"""The documentation stands alone: every page the code, the docs, the README
and the templates point at is in the repository, every link and anchor
between pages resolves, and nothing points outside the project."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = sorted((ROOT / "docs").glob("*.md"))
TEXTS = sorted([*DOCS, ROOT / "README.md", ROOT / "samples" / "README.md",
                *(ROOT / "templates").glob("*.yaml"), *(ROOT / "fixturegen").rglob("*.py"),
                *(ROOT / "benchmarks").glob("*.py")])


def slug(heading: str) -> str:
    """The anchor a Markdown renderer gives a heading (GitHub style)."""
    text = re.sub(r"[^\w\- ]", "", heading.strip().lower())
    return text.replace(" ", "-")


def anchors(page: Path) -> set[str]:
    return {slug(m.group(1)) for m in re.finditer(r"^#+\s+(.*)$", page.read_text("utf-8"), re.M)}


@pytest.mark.parametrize("path", TEXTS, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_docs_page_named_exists(path):
    text = path.read_text(encoding="utf-8")
    for name in re.findall(r"docs/([\w\-]+\.md)", text):
        assert (ROOT / "docs" / name).is_file(), f"{path.name} names docs/{name}"
    # the contracts live in docs/, not in files users never see
    assert not re.search(r"\binterfaces\.md\b", text), path.name
    if re.search(r"(?<![\w/])mechanics\.md", text):
        assert path.parent == ROOT / "docs", f"{path.name}: say docs/mechanics.md"


@pytest.mark.parametrize("page", [*DOCS, ROOT / "README.md"], ids=lambda p: p.name)
def test_links_between_pages_resolve(page):
    for target, anchor in re.findall(r"\]\(([\w\-./]*\.md)?(?:#([\w\-]+))?\)",
                                     page.read_text(encoding="utf-8")):
        dest = (page.parent / target) if target else page
        assert dest.is_file(), f"{page.name} links to missing {target}"
        if anchor:
            assert anchor in anchors(dest), f"{page.name}: no heading #{anchor} in {dest.name}"


def test_the_pages_the_contracts_need_are_there():
    """Wrenches, force closure, Q1 and the tolerance proof; the drawing
    convention; the command line and the file contracts."""
    need = {
        "mechanics.md": ["J(p)^T n", "1e-9", "lambda(x) = A^-1 [x; 1]", "Qinf", "Proof",
                         "u_j . w'_i >= r"],
        "dxf-convention.md": ["LINK*", "HINGE*", "KEEPOUT*", "Link 1", "$INSUNITS",
                              "hinge_source: holes"],
        "cli.md": ["fixturegen solve", "fixturegen run", "fixturegen check",
                   "fixturegen init", "| 2 |"],
        "result-json.md": ["fixturegen.result/1", "fixturegen.summary/1", "part_seconds"],
    }
    for name, phrases in need.items():
        text = (ROOT / "docs" / name).read_text(encoding="utf-8")
        for phrase in phrases:
            assert phrase in text, (name, phrase)


def test_every_error_kind_written_is_documented():
    source = "\n".join(p.read_text(encoding="utf-8")
                       for p in sorted((ROOT / "fixturegen" / "batch").rglob("*.py")))
    kinds = set(re.findall(r'kind="(\w+)"', source)) | set(
        re.findall(r'failed\(job, "(\w+)"', source)) | set(
        re.findall(r'"(\w+)" if isinstance\(exc', source))
    kinds |= set(re.findall(r'else "(\w+)"\)', source))
    assert {"import", "solve", "timeout", "crash", "internal", "error"} <= kinds
    doc = (ROOT / "docs" / "result-json.md").read_text(encoding="utf-8")
    table = doc.split("### `error_kind`", 1)[1]
    documented = set(re.findall(r"^\| `(\w+)` \|", table, re.M))
    assert kinds <= documented, kinds - documented


def test_timing_fields_are_the_documented_ones():
    from fixturegen.batch import TIMING_FIELDS

    runs = (ROOT / "docs" / "production-runs.md").read_text(encoding="utf-8")
    result = (ROOT / "docs" / "result-json.md").read_text(encoding="utf-8")
    for path in TIMING_FIELDS:
        dotted = ".".join(path)
        if path[0] in ("search", "part_seconds"):
            assert f"`{dotted}`" in result and f"`{dotted}`" in runs, dotted
        else:
            assert "seconds" in runs
