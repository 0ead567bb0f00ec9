"""Start-up: each command imports what it needs and no more (docs/solver.md,
"Start-up"). Each case runs the command in a fresh interpreter and lists the
modules it must not have imported, so an eager import anywhere on the path
fails here instead of silently adding tenths of a second to every run."""

from __future__ import annotations

import ast
import importlib
import subprocess
import sys
import tomllib
from importlib.metadata import PackageNotFoundError, version

import pytest
from common import ROOT, SAMPLES

import fixturegen

#: The config stack (pydantic, YAML, the schema) and the solver stack.
CONFIG = ("pydantic", "yaml", "fixturegen.config.schema", "fixturegen.config.reading")
SOLVER = ("fixturegen.solver", "fixturegen.search", "fixturegen.mechanics", "scipy.optimize",
          "reportlab", "highspy")
#: Not even numpy, nor the installed metadata (the version is a literal).
NOTHING = ("numpy", "shapely", "scipy", "ezdxf", "importlib.metadata", *CONFIG, *SOLVER)


def imported(args: list[str], banned: tuple[str, ...]) -> list[str]:
    """The banned modules that ``fixturegen ARGS`` imported (run in a subprocess)."""
    code = ("import sys\nfrom fixturegen.cli import main\n"
            f"status = main({args!r})\n"
            f"print([m for m in {banned!r} if m in sys.modules])\n"
            "sys.exit(status)")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=300, cwd=ROOT)
    assert run.returncode == 0, run.stdout + run.stderr
    return ast.literal_eval(run.stdout.strip().splitlines()[-1])


def test_solve_without_config_imports_no_pydantic_or_the_config_reader(tmp_path):
    # the clamp catalogue is YAML, read with yaml.safe_load alone (no schema, no pydantic)
    assert imported(["solve", str(SAMPLES / "pliers.dxf"), "--out", str(tmp_path), "-q"],
                    tuple(m for m in CONFIG if m != "yaml")) == []
    assert (tmp_path / "pliers.result.json").is_file()  # the guard ran a whole solve


def test_check_imports_no_solver_and_no_config():
    assert imported(["check", str(SAMPLES / "pliers.dxf")], SOLVER + CONFIG) == []


@pytest.mark.parametrize("args", [["--version"], ["--help"], ["solve", "--help"],
                                  ["init", "--list"]])
def test_version_help_and_init_import_no_numpy(args):
    assert imported(args, NOTHING) == []


def test_init_imports_no_numpy(tmp_path):
    assert imported(["init", str(tmp_path), "-q"], NOTHING) == []
    assert (tmp_path / "production.yaml").is_file()


def test_the_version_literal_is_the_installed_one():
    """pyproject.toml takes the version from fixturegen.__version__; a stale
    install (metadata of an older version) shows here."""
    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    assert project["tool"]["setuptools"]["dynamic"]["version"] == {
        "attr": "fixturegen.__version__"}
    try:
        assert version("fixturegen") == fixturegen.__version__
    except PackageNotFoundError:
        pytest.skip("fixturegen is not installed (pip install -e .)")


@pytest.mark.parametrize("package", ["fixturegen", "fixturegen.config", "fixturegen.batch"])
def test_every_lazy_public_name_resolves(package):
    """The packages that import their names on first use list each one once,
    in ``__all__`` and in the table that says where it lives."""
    module = importlib.import_module(package)
    public = set(module.__all__) - {"__version__"}
    assert public == set(module._PUBLIC)
    for name in public:
        assert getattr(module, name) is not None, name
