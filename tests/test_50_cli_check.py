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


def test_an_importer_with_load_alone_gets_the_protocols_defaults(capsys, monkeypatch):
    """An importer plugin need only ``suffixes`` and ``load``: the optional methods
    of the protocol stand in for those it lacks, and one it has is its own."""
    from fixturegen import importers, plugins

    real = DxfImporter()

    class LoadOnly:
        suffixes = (".dxf",)

        def load(self, path, settings):
            return real.load(path, settings)

    class WithReport(LoadOnly):
        def load_with_report(self, path, settings):
            return real.load_with_report(path, settings)

    path = BAD.parent / "pliers.dxf"
    assert importers.complete(real) is real
    only = importers.complete(LoadOnly())
    assert isinstance(only, importers.Importer)
    (part, report), = only.load_parts_with_report(path, importers.ImportSettings())
    assert report is None and [p.n for p in only.load_parts(path, importers.ImportSettings())
                               ] == [part.n] == [2]
    (_, report), = importers.complete(WithReport()).load_parts_with_report(
        path, importers.ImportSettings())
    assert report is not None and report.link_layers

    for plugin, reported in ((LoadOnly(), False), (WithReport(), True)):
        monkeypatch.setattr(plugins, "load_group", lambda group, p=plugin: {"dxf": p})
        assert main(["check", str(path)]) == 0
        out = capsys.readouterr().out
        assert "2 links, 1 hinge" in out and ("\nlayers: " in out) == reported
