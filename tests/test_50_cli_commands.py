"""The command line: exit statuses 0/1/2, one-line errors, --help/--version,
``init`` writes a config that ``run`` accepts."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from common import BAD_FILES, SAMPLES, run_config_text

from fixturegen import __version__
from fixturegen.cli import main

BAD = BAD_FILES


def cli(capsys, *args: str) -> tuple[int, str, str]:
    status = main(list(args))
    cap = capsys.readouterr()
    return status, cap.out, cap.err


def fast_config(tmp_path: Path) -> Path:
    cfg = tmp_path / "fast.yaml"
    cfg.write_text(run_config_text([]), encoding="utf-8")
    return cfg


def test_version(capsys):
    status, out, _ = cli(capsys, "--version")
    assert status == 0 and out.strip() == f"fixturegen {__version__}"


@pytest.mark.parametrize("command", [[], ["solve"], ["run"], ["check"], ["init"]])
def test_help(capsys, command):
    status, out, _ = cli(capsys, *command, "--help")
    assert status == 0 and out.startswith("usage: fixturegen")
    if command == ["solve"]:
        assert "--seed" in out and "--out" in out and "--config" in out
    if command == ["run"]:
        assert "--resume" in out and "--workers" in out


@pytest.mark.parametrize("args", [[], ["frobnicate"], ["solve"], ["run", "a", "b"],
                                  ["solve", "x.dxf", "--seed", "many"],
                                  ["run", "missing.yaml"], ["solve", "missing.dxf"]])
def test_bad_usage_is_2(capsys, args):
    status, _, err = cli(capsys, *args)
    assert status == 2 and "Traceback" not in err and err.strip()


def test_solve_writes_three_files(tmp_path, capsys):
    status, out, err = cli(capsys, "solve", str(SAMPLES / "pliers.dxf"), "--out",
                           str(tmp_path), "--config", str(fast_config(tmp_path)), "--seed", "5")
    assert status == 0, err
    doc = json.loads((tmp_path / "pliers.result.json").read_text())
    assert doc["search"]["seed"] == 5 and doc["force_closure"] is True
    assert doc["search"]["candidates"] <= 700  # the config's candidates: 600
    assert (tmp_path / "pliers.fixture.dxf").stat().st_size > 0
    assert (tmp_path / "pliers.report.pdf").read_bytes().startswith(b"%PDF")


def test_solve_honours_overrides(tmp_path, capsys):
    status, _, err = cli(capsys, "solve", str(SAMPLES / "caliper_holes.dxf"), "--out",
                         str(tmp_path), "--config", str(fast_config(tmp_path)))
    assert status == 0, err  # needs hinge_source: holes from the override


def test_solve_defaults_beside_the_input(tmp_path, capsys):
    part = tmp_path / "laptop.dxf"
    part.write_bytes((SAMPLES / "laptop.dxf").read_bytes())
    status, _, err = cli(capsys, "-q", "solve", str(part), "--config",
                         str(fast_config(tmp_path)))
    assert status == 0, err
    assert sorted(p.name for p in tmp_path.glob("laptop.*")) == [
        "laptop.dxf", "laptop.fixture.dxf", "laptop.holes.csv", "laptop.plate.dxf",
        "laptop.preview.svg",
        "laptop.report.pdf", "laptop.result.json", "laptop.template.pdf"]


@pytest.mark.parametrize("bad", BAD, ids=lambda p: p.name)
def test_bad_drawing_is_one_line_exit_1(tmp_path, capsys, bad):
    status, out, err = cli(capsys, "solve", str(bad), "--out", str(tmp_path))
    assert status == 1
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err
    assert lines[0].startswith(f"{bad}: ") and len(lines[0]) > len(str(bad)) + 5
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("bad", BAD[:4], ids=lambda p: p.name)
def test_check_bad_drawing_is_one_line_exit_1(capsys, bad):
    status, _, err = cli(capsys, "check", str(bad))
    assert status == 1 and len(err.strip().splitlines()) == 1 and str(bad) in err


def test_no_force_closure_is_exit_1(tmp_path, capsys):
    cfg = tmp_path / "c.yaml"
    cfg.write_text("inputs: []\nsolver: {candidates: 600, restarts: 2, allowed_links: [1]}\n",
                   encoding="utf-8")  # link 2 cannot be held: no force closure
    status, _, err = cli(capsys, "solve", str(SAMPLES / "pliers.dxf"), "--out",
                         str(tmp_path), "--config", str(cfg))
    assert status == 1 and len(err.strip().splitlines()) == 1
    assert "force-closure" in err and "pliers.dxf" in err


def test_check_describes_the_part(capsys):
    status, out, err = cli(capsys, "check", str(SAMPLES / "pliers.dxf"))
    assert status == 0, err
    assert "2 links" in out and "hinge" in out


def test_debug_shows_the_traceback(tmp_path, capsys):
    status, _, err = cli(capsys, "--debug", "solve", str(BAD[0]), "--out", str(tmp_path))
    assert status == 1
    assert len(err.strip().splitlines()) >= 1  # the reason is still the last line
    assert err.strip().splitlines()[-1].startswith(str(BAD[0]))


def test_init_then_run(tmp_path, capsys):
    status, out, err = cli(capsys, "init", str(tmp_path))
    assert status == 0, err
    cfg = tmp_path / "production.yaml"
    text = cfg.read_text()
    assert "inputs:" in text and "# " in text
    status, _, err = cli(capsys, "init", str(tmp_path))
    assert status == 2 and "already exists" in err  # no silent overwrite
    for name in ("pliers.dxf", "laptop.dxf"):
        (tmp_path / name).write_bytes((SAMPLES / name).read_bytes())
    cfg.write_text(text.replace("candidates: 2000", "candidates: 600")
                   .replace("restarts: 32", "restarts: 2").replace("kicks: 32", "kicks: 4"))
    status, _, err = cli(capsys, "run", str(cfg), "--workers", "2")
    assert status == 0, err
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert [p["status"] for p in summary["parts"]] == ["ok", "ok"]


def test_run_exit_1_when_a_part_fails(tmp_path, capsys):
    cfg = tmp_path / "p.yaml"
    cfg.write_text(run_config_text([SAMPLES / "pliers.dxf", SAMPLES / "bad" / "tree.dxf"],
                                   "executor: serial\nreport: {summary_pdf: false}\n"))
    status, _, err = cli(capsys, "run", str(cfg))
    assert status == 1 and "Traceback" not in err
    assert "FAILED" in err and "tree.dxf" in err


def test_console_script_and_module():
    for cmd in (["fixturegen", "--version"], [sys.executable, "-m", "fixturegen", "--version"]):
        done = subprocess.run(cmd, capture_output=True, text=True, timeout=60)
        assert done.returncode == 0 and __version__ in done.stdout
    done = subprocess.run([sys.executable, "-m", "fixturegen", "solve", str(BAD[0]), "--out",
                           "/nonexistent-never"], capture_output=True, text=True, timeout=60)
    assert done.returncode == 1 and "Traceback" not in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1
