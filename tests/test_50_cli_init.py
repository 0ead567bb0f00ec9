"""``fixturegen init``: the templates of templates/, listed with their one-line
descriptions, each one a config that ``run`` accepts; the folder ships with
the package."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import tomllib

import pytest
import yaml
from common import ROOT, SAMPLES
from setuptools import find_packages

from fixturegen.cli import main
from fixturegen.config import load_config
from fixturegen.run_templates import DEFAULT, template, templates

FILES = sorted((ROOT / "templates").glob("*.yaml"))


def cli(capsys, *args: str) -> tuple[int, str, str]:
    status = main(list(args))
    cap = capsys.readouterr()
    return status, cap.out, cap.err


def test_every_file_of_templates_is_a_template_with_a_description():
    assert {p.stem for p in FILES} >= {"plain", "fast"}
    found = templates()
    assert sorted(found) == [p.stem for p in FILES]
    for path in FILES:
        first = path.read_text(encoding="utf-8").splitlines()[0]
        assert first.startswith("# ") and len(first) > 20, path.name
        assert found[path.stem].description == first[2:].strip()
        assert found[path.stem].text == path.read_text(encoding="utf-8")
    assert DEFAULT in found


def test_init_list_shows_every_template_and_its_description(capsys):
    status, out, err = cli(capsys, "init", "--list")
    assert status == 0 and err == ""
    lines = out.strip().splitlines()
    assert len(lines) == len(FILES)
    for line, path in zip(lines, FILES, strict=True):
        name, description = line.split(None, 1)
        assert name == path.stem
        assert description == path.read_text(encoding="utf-8").splitlines()[0][2:].strip()


@pytest.mark.parametrize("name", [p.stem for p in FILES])
def test_every_template_is_a_valid_config(tmp_path, capsys, name):
    status, _, err = cli(capsys, "init", str(tmp_path), "--template", name)
    assert status == 0, err
    text = (tmp_path / "production.yaml").read_text(encoding="utf-8")
    assert text == template(name).text
    yaml.safe_load(text)
    (tmp_path / "part.dxf").write_bytes((SAMPLES / "pliers.dxf").read_bytes())
    cfg = load_config(tmp_path / "production.yaml")  # raises ConfigError when invalid
    assert [p.name for p in cfg.inputs] == ["part.dxf"]


def test_init_fast_writes_a_config_that_run_accepts(tmp_path, capsys):
    status, out, err = cli(capsys, "init", str(tmp_path), "--template", "fast")
    assert status == 0 and "production.yaml" in out, err
    (tmp_path / "pliers.dxf").write_bytes((SAMPLES / "pliers.dxf").read_bytes())
    status, _, err = cli(capsys, "run", str(tmp_path / "production.yaml"),
                         "--executor", "serial")
    assert status == 0, err
    doc = json.loads((tmp_path / "out" / "pliers.result.json").read_text(encoding="utf-8"))
    assert doc["force_closure"] is True
    # the template's own settings took effect: a coarse search, no tolerances
    assert doc["search"]["restarts"] == 2 and doc["search"]["candidates"] < 1000
    assert all("tolerance_mm" not in lc for lc in doc["locators"])
    assert (tmp_path / "out" / "summary.json").exists()


def test_unknown_template_is_exit_2_with_one_line(tmp_path, capsys):
    status, out, err = cli(capsys, "init", str(tmp_path), "--template", "nope")
    assert status == 2 and out == ""
    assert len(err.strip().splitlines()) == 1
    assert "'nope'" in err and "plain" in err and "fast" in err
    assert not (tmp_path / "production.yaml").exists()


def test_package_list_ships_every_package_and_the_templates():
    """The wheel's packages are listed by hand (templates/ is mapped into the
    package), so a new subpackage must be added there too."""
    conf = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["tool"]
    conf = conf["setuptools"]
    assert set(conf["packages"]) == set(find_packages(ROOT, include=["fixturegen*"])) | {
        "fixturegen.templates", "fixturegen.samples"}
    assert conf["package-dir"]["fixturegen.templates"] == "templates"
    assert conf["package-data"]["fixturegen.templates"] == ["*.yaml"]


def test_an_installed_copy_finds_its_templates(tmp_path):
    """The layout the wheel installs (templates/ inside the package), away from
    the source checkout: init --list and init --template read from there."""
    site = tmp_path / "site"
    shutil.copytree(ROOT / "fixturegen", site / "fixturegen",
                    ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copytree(ROOT / "templates", site / "fixturegen" / "templates")
    (site / "fixturegen" / "templates" / "extra.yaml").write_text(
        "# A template dropped into the folder.\ninputs: ['*.dxf']\n", encoding="utf-8")
    code = ("import sys, fixturegen; from fixturegen.cli import main; "
            "assert fixturegen.__file__.startswith(sys.argv[1]), fixturegen.__file__; "
            "sys.exit(main(sys.argv[2:]))")
    run = tmp_path / "run"
    run.mkdir()
    env = {"PYTHONPATH": str(site), "PATH": "/usr/bin:/bin"}
    done = subprocess.run([sys.executable, "-c", code, str(site), "init", "--list"],
                          capture_output=True, text=True, cwd=run, env=env, timeout=60)
    assert done.returncode == 0, done.stderr
    names = [line.split()[0] for line in done.stdout.splitlines()]
    assert names == sorted([p.stem for p in FILES] + ["extra"])
    assert "A template dropped into the folder." in done.stdout
    done = subprocess.run([sys.executable, "-c", code, str(site), "init", str(run),
                           "--template", "fast"], capture_output=True, text=True, cwd=run,
                          env=env, timeout=60)
    assert done.returncode == 0, done.stderr
    assert (run / "production.yaml").read_text(encoding="utf-8") == template("fast").text
