"""Each option declared once: the Python API refuses what YAML refuses, with the
same words; the schema's keys are the dataclasses' fields; numbers are stored
as their declared type; the settings hash of old runs is unchanged."""

from __future__ import annotations

import dataclasses
import subprocess
import sys
from pathlib import Path

import pytest
from common import SAMPLES

from fixturegen.config import default_part_settings, parse_config, settings_hash
from fixturegen.config.schema import PartFields, RunSchema
from fixturegen.declare import spec_of
from fixturegen.errors import ConfigError
from fixturegen.importers import ImportSettings
from fixturegen.options import GridOptions, LoadSpec, PartSpec, PlateOptions, SolveOptions

GOOD = f'inputs: ["{SAMPLES.as_posix()}/pliers.dxf"]\n'


@pytest.mark.parametrize("field, value, words", [
    ("kicks", -5, "kicks: must be >= 0 (got -5)"),
    ("pin_clearance", -1, "pin_clearance: must be >= 0.0 (got -1)"),
    ("allowed_links", (0,), "allowed_links: must be >= 1 (got 0)"),
    ("seed", -1, "seed: must be >= 0 (got -1)"),
    ("pin_diameter", 0, "pin_diameter: must be > 0.0 (got 0)"),  # not a 6 mm pin
])
def test_python_api_refuses_what_yaml_refuses(field, value, words):
    with pytest.raises(ConfigError) as err:
        SolveOptions(**{field: value})
    assert str(err.value) == f"SolveOptions: {words}"
    # and a copy is checked again
    with pytest.raises(ConfigError, match=field):
        SolveOptions().with_changes(**{field: value})


# (section of the YAML, dataclass, field, bad value as YAML text, the same value in Python)
SAME_WORDS = [
    ("solver", SolveOptions, "kicks", "-5", -5),
    ("solver", SolveOptions, "restarts", "0", 0),
    ("solver", SolveOptions, "budget_s", "0", 0),
    ("solver", SolveOptions, "pin_diameter", "0", 0),
    ("solver", SolveOptions, "seed", "lots", "lots"),
    ("solver", SolveOptions, "refine", "3", 3),
    ("solver", SolveOptions, "strategy", "fast", "fast"),
    ("solver", SolveOptions, "tolerance_alpha", "1", 1),
    ("solver", SolveOptions, "spacing", ".nan", float("nan")),
    ("solver", SolveOptions, "corner_angle_deg", "200", 200),
    ("solver", SolveOptions, "allowed_links", "[]", ()),
    ("solver", SolveOptions, "keepouts", "[[[0, 0], [1, 1], [2, 2]]]",
     (((0, 0), (1, 1), (2, 2)),)),
    ("solver", SolveOptions, "keepouts", "[[[0, 0], [2, 2], [2, 0], [0, 2]]]",
     (((0, 0), (2, 2), (2, 0), (0, 2)),)),
    ("plate", PlateOptions, "clamp", "L0", "L0"),
    ("plate", PlateOptions, "rotation", "90", 90),
    ("plate", PlateOptions, "thickness", "0", 0),
    ("plate", PlateOptions, "fit", '""', ""),
    ("plate", PlateOptions, "clamp_envelope", "[1.0e9, 20]", (1e9, 20.0)),
    ("plate", PlateOptions, "margin", "5e6", 5e6),
    ("", ImportSettings, "hinge_source", "pins", "pins"),
    ("", ImportSettings, "flatten_rel", "0.5", 0.5),
    ("layers", ImportSettings, "links", "3", 3),
]


@pytest.mark.parametrize("section, cls, field, text, value", SAME_WORDS,
                         ids=[f"{c.__name__}.{f}={t}" for _, c, f, t, _ in SAME_WORDS])
def test_yaml_and_python_say_the_same(section, cls, field, text, value):
    with pytest.raises(ConfigError) as api:
        cls(**{field: value})
    api_words = str(api.value).split(f"{field}: ", 1)[1]
    doc = GOOD + (f"{section}:\n  {field}: {text}\n" if section else f"{field}: {text}\n")
    with pytest.raises(ConfigError) as yml:
        parse_config(doc, name="p.yaml")
    yaml_words = str(yml.value).split(f"{field}", 1)[1]
    yaml_words = yaml_words.split(": ", 1)[1]  # past a list index like [0]
    assert api_words == yaml_words, (str(api.value), str(yml.value))


def _model_of(model, key):
    return model.model_fields[key].annotation


def test_the_schema_keys_are_the_dataclass_fields():
    """One declaration per option: nothing in the YAML that is not a field, and
    no field YAML cannot set."""
    solver = _model_of(PartFields, "solver")
    assert list(solver.model_fields) == [f.name for f in dataclasses.fields(SolveOptions)]
    load = [a for a in solver.model_fields["load"].annotation.__args__ if a is not type(None)][0]
    assert list(load.model_fields) == [f.name for f in dataclasses.fields(LoadSpec)]
    plate = _model_of(PartFields, "plate")
    # a plate field with a section of its own (part:) is that top-level section
    own = {f.name: spec_of(f).section for f in dataclasses.fields(PlateOptions)
           if spec_of(f).section}
    assert own == {"part": "part"}
    assert list(plate.model_fields) == [f.name for f in dataclasses.fields(PlateOptions)
                                        if f.name not in own]
    section = _model_of(PartFields, "part")
    assert list(section.model_fields) == [f.name for f in dataclasses.fields(PartSpec)]
    layers = _model_of(PartFields, "layers")
    part = set(PartFields.model_fields) - {"solver", "plate", "layers", "part", "grid",
                                           "fixture"}
    grid = _model_of(PartFields, "grid")
    assert list(grid.model_fields) == [f.name for f in dataclasses.fields(GridOptions)]
    assert PartFields.model_fields["fixture"].default == "plate"
    assert part | set(layers.model_fields) == {f.name for f in dataclasses.fields(ImportSettings)}
    assert not part & set(layers.model_fields)
    # the run's own keys are not options of a part
    assert set(RunSchema.model_fields) - set(PartFields.model_fields) == {
        "inputs", "output", "naming", "report", "executor", "timeout", "resume", "overrides",
        "strict"}


@pytest.mark.parametrize("cls", [ImportSettings, LoadSpec, SolveOptions, PlateOptions,
                                 PartSpec, GridOptions])
def test_every_field_is_declared_with_a_description(cls):
    for f in dataclasses.fields(cls):
        spec = spec_of(f)  # KeyError: declared without option()
        assert spec.doc and len(spec.doc) > 8, f.name


def test_defaults_and_descriptions_come_from_the_declaration():
    solver = _model_of(PartFields, "solver")
    for f in dataclasses.fields(SolveOptions):
        yaml_field = solver.model_fields[f.name]
        assert yaml_field.description == spec_of(f).doc
        default = yaml_field.default
        if isinstance(f.default, tuple):
            default = tuple(default)
        assert default == f.default, f.name
    assert _model_of(PartFields, "plate").model_fields["rotation"].default == 0  # as written


def test_numbers_and_sequences_are_stored_as_declared():
    s = SolveOptions(pin_diameter=6, reference_point=[1, 2], allowed_links=[1, 2],
                     keepouts=[[[0, 0], [4, 0], [4, 4]]], load=LoadSpec(force=[1, 0]))
    assert type(s.pin_diameter) is float and s.pin_diameter == 6.0
    assert s.reference_point == (1.0, 2.0) and all(type(v) is float for v in s.reference_point)
    assert s.allowed_links == (1, 2)
    assert s.keepouts == (((0.0, 0.0), (4.0, 0.0), (4.0, 4.0)),)
    assert s.load is not None and s.load.force == (1.0, 0.0)
    assert hash(s) == hash(SolveOptions(**dataclasses.asdict(s) | {"load": s.load}))
    assert PlateOptions(rotation=0).rotation == "0"
    assert ImportSettings(hole_tol=1).hole_tol == 1.0


def test_wrong_types_are_refused_by_the_api():
    with pytest.raises(ConfigError, match=r"restarts: expected an integer \(got true\)"):
        SolveOptions(restarts=True)
    with pytest.raises(ConfigError, match=r"load: expected a LoadSpec"):
        SolveOptions(load={"force": [1, 2]})  # type: ignore[arg-type]
    with pytest.raises(ConfigError, match=r"reference_point: expected a point"):
        SolveOptions(reference_point=(1.0, 2.0, 3.0))  # type: ignore[arg-type]
    with pytest.raises(ConfigError) as err:  # every problem at once
        SolveOptions(kicks=-1, starts=0)
    assert "kicks" in str(err.value) and "starts" in str(err.value)


COMPLEX = """
inputs: ["pliers.dxf"]
layers: {links: "L*", include_hidden: true}
join_tol: 0.5
hole_tol: 1
units: inch
solver:
  seed: 7
  spacing: 2
  corner_clearance: 1
  reference_point: [1, 2]
  torque_scale: 30
  pin_diameter: 8
  pin_clearance: 1
  allowed_links: [1, 2]
  reachable: [[[0, 0], [100, 0], [100, 100]]]
  keepouts: [[[0, 0], [10, 0], [10, 10.5]]]
  min_pin_gap: 2
  tolerance_alpha: 0.25
  load: {force: [1, 2], moment: 3, hinge_moments: [4]}
plate: {clamp: L2, clamp_envelope: [30, 10], margin: 5, rotation: auto, thickness: 10,
        fit_play: 0}
"""


def test_settings_hash_of_existing_runs_is_unchanged(monkeypatch):
    """--resume compares this hash with the one in each result: the values were
    computed by the code before the options were declared once and must stay
    while the outputs do (they changed with the buildable optimum, the catalogue
    clamps, the corner holes and the part: section: results from before are
    solved again). The hash also holds the numerics libraries' versions (an
    upgrade redoes a part): the values are those of its document without them."""
    import hashlib
    import json

    from fixturegen.config import settings as settings_module

    seen: list[str] = []
    real_sha256 = hashlib.sha256

    def spy(data: bytes = b""):
        seen.append(data.decode())
        return real_sha256(data)

    monkeypatch.setattr(settings_module.hashlib, "sha256", spy)
    settings_hash(default_part_settings(), ("json",), "X")
    cfg = parse_config(COMPLEX, base_dir=SAMPLES)
    (part,) = cfg.inputs
    settings_hash(cfg.parts[part], cfg.formats, "X")
    monkeypatch.undo()
    docs = [json.loads(t) for t in seen[-2:]]
    assert all(set(d.pop("numerics")) == {"numpy", "scipy", "highspy", "shapely"} for d in docs)
    assert docs[1]["formats"] == ["json", "dxf", "pdf", "plate", "template", "holes",
                                  "preview"]
    assert [real_sha256(json.dumps(d, sort_keys=True, default=str, separators=(",", ":"))
                        .encode()).hexdigest() for d in docs] == [
        "6206e433fb2c24ad1c89da96925ff9d6e1867bc1c16f8eb721f117b455f7e5c5",
        "5fc844a71a150e3962404eaa35d5b4b6df23d1fada987d2cdeecfd096d46cd99"]


def test_the_declarations_need_no_pydantic_or_yaml():
    code = ("import sys, fixturegen.options, fixturegen.declare, fixturegen.importers; "
            "bad = [m for m in ('yaml', 'pydantic', 'fixturegen.config', 'fixturegen.cli') "
            "if m in sys.modules]; print(bad); sys.exit(1 if bad else 0)")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=Path(__file__).parent)
    assert run.returncode == 0, run.stdout + run.stderr
