"""What several test modules share, named once: the sample drawings and the
search settings the tests solve with. Fixtures built on them are in
conftest.py; parts built in code are in :mod:`fixturegen.testing`."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

from fixturegen.importers import ImportSettings, load_part
from fixturegen.model import Part
from fixturegen.options import PartSpec, PlateOptions, SolveOptions

ROOT = Path(__file__).resolve().parents[1]
SAMPLES = ROOT / "samples"
#: The good sample drawings and the broken ones (samples/README.md).
SAMPLE_FILES = sorted(SAMPLES.glob("*.dxf"))
BAD_FILES = sorted((SAMPLES / "bad").glob("*.dxf"))

#: Drawn with pin holes and no hinge layer (as samples/production.yaml says).
HOLES_OVERRIDE = "overrides:\n  - {match: caliper_holes.dxf, hinge_source: holes}\n"

#: Any force-closure result will do (reports, production runs, the CLI): a
#: coarse search, tolerances on, a fraction of the default's time.
QUICK = SolveOptions(candidates=600, restarts=2, kicks=4, alternatives=1)
#: The search and the fixture stage under test: near-default search quality.
SEARCH = SolveOptions(restarts=8, kicks=8)
#: The search alone, on fewer candidates, without the tolerance stage.
SEARCH_ONLY = SEARCH.with_changes(candidates=500, tolerances=False)


def shop(scale: float = 1.0) -> tuple[PlateOptions]:
    """The process defaults (profile tolerance, web, zone) scaled with a part,
    as ``solve(part, options, *shop(scale))`` takes them; ``shop(0.0)``: none,
    the drawing alone (tests of the search's own mechanics on a set part)."""
    plate, part = PlateOptions(), PartSpec()
    return (plate.with_changes(min_web=plate.min_web * scale,
                               position_zone_required=plate.position_zone_required * scale,
                               part=part.with_changes(
                                   profile_tolerance=part.profile_tolerance * scale)),)


def solver_yaml(options: SolveOptions) -> str:
    """The ``solver:`` line of a run config that gives ``options`` (their
    differences from the defaults), so YAML and Python tests share one set."""
    default = SolveOptions()
    changed = {f.name: getattr(options, f.name) for f in dataclasses.fields(SolveOptions)
               if getattr(options, f.name) != getattr(default, f.name)}
    return "solver: {" + ", ".join(f"{k}: {json.dumps(v)}" for k, v in changed.items()) + "}\n"


#: ``QUICK`` as a config line: "solver: {candidates: 600, restarts: 2, kicks: 4}".
QUICK_YAML = solver_yaml(QUICK)


#: The run tests exercise the batch, not the buildable search (tests/test_21_buildable.py
#: does): no hole zone is required, so no part runs its room searches (2-3x the time).
RUN_PLATE = "plate: {position_zone_required: 0, fit_play: 0}\n"


def run_config_text(inputs, extra: str = "") -> str:
    """A production config over ``inputs`` (paths or globs) with the QUICK search,
    no zone requirement, outputs in ``out/`` and the samples' hinge override,
    plus ``extra`` lines."""
    return (f"inputs: {json.dumps([str(i) for i in inputs])}\noutput: out\n" + QUICK_YAML
            + RUN_PLATE + HOLES_OVERRIDE + extra)


def load_sample(path: Path) -> Part:
    """Import a sample with the settings samples/production.yaml gives it."""
    settings = ImportSettings(hinge_source="holes") if "holes" in path.stem else ImportSettings()
    return load_part(path, settings)
