"""Values that are finite but absurd, API misuse, and budgets that cannot be
kept: each refused with one line naming the problem."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from fixturegen.cli import main
from fixturegen.config import parse_config
from fixturegen.errors import ConfigError
from fixturegen.model import Hinge, Part
from fixturegen.solver import solve
from fixturegen.testing import bar_chain

ROOT = Path(__file__).resolve().parents[1]
SAMPLES = ROOT / "samples"


@pytest.mark.parametrize(("yaml", "line"), [
    ("solver: {pin_diameter: 1e300}", "solver.pin_diameter: must be <= 1000000.0 (got 1e+300)"),
    ("solver: {min_pin_gap: 1e300}", "solver.min_pin_gap: must be <= 10000.0 (got 1e+300)"),
    ("solver: {torque_scale: 1e-300}", "solver.torque_scale: must be >= 1e-06 (got 1e-300)"),
    ("solver: {pin_clearance: 1e300}", "solver.pin_clearance: must be <= 1000000.0 (got 1e+300)"),
    ("solver: {reference_point: [1e300, 0]}",
     "solver.reference_point[0]: must be <= 1000000000000.0 (got 1e+300)"),
    ("solver: {load: {force: [1e20, 0]}}",
     "solver.load.force[0]: must be <= 1000000000.0 (got 1e+20)"),
    ("plate: {thickness: 1e300}", "plate.thickness: must be <= 500.0 (got 1e+300)"),
])
def test_huge_finite_options_are_config_errors(tmp_path, capsys, yaml, line):
    """They gave OverflowError / LinAlgError, or a load check that silently
    dropped out (1e20 N)."""
    (tmp_path / "p.dxf").write_bytes((SAMPLES / "pliers.dxf").read_bytes())
    with pytest.raises(ConfigError) as exc:
        parse_config(f"inputs: [p.dxf]\n{yaml}\n", base_dir=tmp_path)
    assert str(exc.value) == f"config.yaml:2: {line}"
    cfg = tmp_path / "c.yaml"
    cfg.write_text(f"inputs: [p.dxf]\n{yaml}\n")
    assert main(["solve", str(tmp_path / "p.dxf"), "--config", str(cfg)]) == 2
    assert capsys.readouterr().err.strip() == f"{cfg}:2: {line}"


def test_a_budget_must_leave_room_for_the_finish(tmp_path, capsys):
    """--budget 9.5 --timeout 10 passed the check, then timed out with no result."""
    status = main(["solve", str(SAMPLES / "pliers.dxf"), "--out", str(tmp_path),
                   "--budget", "9.5", "--timeout", "10"])
    err = capsys.readouterr().err.strip()
    assert status == 2 and err == ("a search budget of 9.5 s does not fit the time limit of "
                                   "10 s (--timeout): the finish and the reports need 2 s "
                                   "after the search")
    assert not list(tmp_path.iterdir())


def test_a_budget_with_the_paper_strategy_is_refused(tmp_path, capsys):
    """strategy: paper ignored budget_s silently."""
    (tmp_path / "p.dxf").write_bytes((SAMPLES / "pliers.dxf").read_bytes())
    cfg = tmp_path / "production.yaml"
    cfg.write_text("inputs: [p.dxf]\nsolver: {strategy: paper, budget_s: 5}\n")
    assert main(["run", str(cfg)]) == 2
    err = capsys.readouterr().err.strip()
    assert err == (f"{cfg}: solver.budget_s is given for p.dxf, whose strategy is paper "
                   "(Algorithm 1, run once): the budget would be ignored; remove it or use "
                   "strategy: default")


def test_solve_with_a_dict_of_options_is_a_type_error():
    """solve(part, {"seed": 1}) was an AttributeError deep inside."""
    with pytest.raises(TypeError, match=r"solve\(\): options must be a SolveOptions or None, "
                                        r"not dict \(build them with SolveOptions"):
        solve(bar_chain(2), {"seed": 1})  # type: ignore[arg-type]


@pytest.mark.parametrize("point", [(math.nan, 0.0), (0.0, math.inf), (1.0,), "here"])
def test_a_hinge_point_must_be_two_finite_numbers(point):
    """Hinge((nan, 0)) passed, then LinAlgError in the solver."""
    with pytest.raises(ValueError, match="a hinge point must be two finite numbers"):
        Hinge(point, (0, 1))  # type: ignore[arg-type]


def test_a_hinge_outside_both_links_is_refused():
    part = bar_chain(2)
    far = Hinge((1e4, 1e4), (0, 1))
    with pytest.raises(ValueError, match=r"hinge 1 at \(10000, 10000\) lies outside both "
                                         r"links it joins"):
        Part(part.links, (far,))
    assert Part(part.links, part.hinges).n == 2  # the real one is on both
