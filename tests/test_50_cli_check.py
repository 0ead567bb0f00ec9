"""``fixturegen check`` on a drawing the importer refuses: one line naming the
file as given, and the importer's own error class kept (``--debug`` shows it)."""

from __future__ import annotations

from pathlib import Path

import pytest

from fixturegen import errors
from fixturegen.cli import main
from fixturegen.importers.dxf import DxfImporter

BAD = Path(__file__).resolve().parents[1] / "samples" / "bad"
CASES = {"open_outline.dxf": errors.OpenOutline, "tree.dxf": errors.ChainError,
         "duplicate_hinge.dxf": errors.DuplicateHinge, "empty.dxf": errors.NotADrawing}


@pytest.mark.parametrize("name", sorted(CASES))
def test_check_keeps_the_error_class_and_names_the_file(name, capsys):
    path = BAD / name
    with pytest.raises(CASES[name]) as raised:
        DxfImporter().load(path)
    status = main(["check", str(path), "--debug"])
    err = capsys.readouterr().err
    assert status == 1
    last = err.strip().splitlines()[-1]
    assert last == f"{path}: {raised.value.detail}"
    # the traceback names the importer's class, not the ImportFailure base
    assert f"fixturegen.errors.{CASES[name].__name__}: {path}:" in err
    status = main(["check", str(path)])
    err = capsys.readouterr().err
    assert status == 1 and err.strip().splitlines() == [last]
