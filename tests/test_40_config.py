"""The production-run config: every kind of mistake gives its line and exit 2;
defaults come from the dataclasses; the template and docs list every option."""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import pytest
import yaml
from common import QUICK, QUICK_YAML, ROOT, SAMPLES, run_config_text

from fixturegen.cli import main, template_text
from fixturegen.config import load_config, parse_config, schema_rows, schema_table
from fixturegen.errors import ConfigError
from fixturegen.importers import ImportSettings
from fixturegen.options import LoadSpec, SolveOptions
from fixturegen.plate import PlateOptions


def run_config(tmp_path: Path, text: str, capsys) -> tuple[int, str]:
    cfg = tmp_path / "production.yaml"
    cfg.write_text(text, encoding="utf-8")
    status = main(["run", str(cfg)])
    err = capsys.readouterr().err
    assert "Traceback" not in err
    return status, err


GOOD = f'inputs: ["{SAMPLES.as_posix()}/pliers.dxf"]\n'

# kind of mistake -> (config text, expected line, regex on the message)
MISTAKES = {
    "unknown key": (GOOD + "output: out\nsolver:\n  restarts: 2\n  restart: 3\n", 5,
                    r"solver\.restart: unknown key \(did you mean 'restarts'\?\)"),
    "unknown top-level key": (GOOD + "outptu: out\n", 2, r"outptu: unknown key"),
    "wrong type": (GOOD + "solver:\n  seed: lots\n", 3,
                   r"solver\.seed: expected an integer \(got 'lots'\)"),
    "wrong type bool": (GOOD + "report:\n  thumbnails: 3\n", 3,
                        r"report\.thumbnails: expected true or false \(got 3\)"),
    "bad value": (GOOD + "output: out\n\n\n\nsolver:\n  restarts: 0\n", 7,
                  r"solver\.restarts: must be >= 1 \(got 0\)"),
    "bad choice": (GOOD + "hinge_source: pins\n", 2,
                   r"hinge_source: must be one of 'layer' or 'holes' \(got 'pins'\)"),
    "bad point": (GOOD + "solver:\n  reference_point: [1, 2, 3]\n", 3,
                  r"solver\.reference_point: expected a point \[x, y\]"),
    "missing inputs key": ("output: out\n", 1, r"inputs: required key is missing"),
    "inputs match nothing": ('inputs:\n  - "nowhere/*.dxf"\n', 2,
                             r"inputs\[0\]: no file matches: 'nowhere/\*\.dxf'"),
    "missing input file": ('inputs: ["gone.dxf"]\n', 1,
                           r"inputs\[0\]: no such file or folder: 'gone\.dxf'"),
    "bad yaml syntax": (GOOD + "solver:\n  restarts: [1, 2\n", 4, r"YAML syntax error"),
    "tab indentation": (GOOD + "solver:\n\trestarts: 2\n", 3, r"YAML syntax error"),
    "non-mapping top level": ("- a.dxf\n- b.dxf\n", 1,
                              r"the config must be a mapping .*\(got a list\)"),
    "empty file": ("", 1, r"the config must be a mapping .*\(got nothing"),
    "hostile python object": (GOOD + "output: !!python/object/apply:os.system ['echo hi']\n", 2,
                              r"unsupported YAML tag tag:yaml\.org,2002:python/object/apply"),
    "hostile python name": (GOOD + "solver: !!python/name:os.system\n", 2,
                            r"unsupported YAML tag"),
    "duplicate key": (GOOD + "output: a\noutput: b\n", 3, r"output: key given twice"),
    "bad override": (GOOD + "overrides:\n  - match: '*.dxf'\n    solver: {candidates: 5}\n", 4,
                     r"overrides\[0\]\.solver\.candidates: must be >= 10 \(got 5\)"),
    "override without match": (GOOD + "overrides:\n  - hinge_source: holes\n", 3,
                               r"overrides\[0\]\.match: required key is missing"),
    "unknown reporter": (GOOD + "report:\n  formats: [json, svg]\n", 3,
                         r"report\.formats\[1\]: unknown reporter 'svg'"),
    "bad naming field": (GOOD + "naming: '{base}'\n", 2, r"naming: unknown field 'base'"),
}


@pytest.mark.parametrize("kind", sorted(MISTAKES))
def test_config_mistake(kind, tmp_path, capsys):
    text, line, pattern = MISTAKES[kind]
    status, err = run_config(tmp_path, text, capsys)
    assert status == 2
    first = err.strip().splitlines()[0]
    assert first.startswith(f"{tmp_path / 'production.yaml'}:{line}: "), err
    assert re.search(pattern, first), err


def test_hostile_yaml_is_never_executed(tmp_path, capsys):
    marker = tmp_path / "pwned"
    text = GOOD + f"output: !!python/object/apply:os.system ['touch {marker}']\n"
    status, _ = run_config(tmp_path, text, capsys)
    assert status == 2 and not marker.exists()


def test_all_problems_are_reported_together(tmp_path, capsys):
    text = ('inputs: ["nothing/*.dxf"]\nlayers: {link: "L*"}\nsolver:\n  restarts: 0\n'
            '  seed: -1\nexecutor: {kind: cloud}\ntimeout: 0\n')
    status, err = run_config(tmp_path, text, capsys)
    lines = err.strip().splitlines()
    assert status == 2
    assert lines[0].endswith("6 problems in the config")
    where = [int(re.match(r".*production\.yaml:(\d+): ", ln).group(1)) for ln in lines[1:]]
    assert where == sorted(where) == [1, 2, 4, 5, 6, 7]


def test_defaults_come_from_the_dataclasses(tmp_path):
    (tmp_path / "a.dxf").write_bytes((SAMPLES / "pliers.dxf").read_bytes())
    cfg = parse_config('inputs: ["a.dxf"]\n', base_dir=tmp_path)
    s = cfg.settings_for(tmp_path / "a.dxf")
    assert s.solve_options == SolveOptions()
    assert s.import_settings == ImportSettings()
    assert s.plate == PlateOptions()
    assert cfg.executor.kind == "process"
    assert cfg.formats == ("json", "dxf", "pdf", "plate", "template", "holes", "preview")


def test_every_option_is_in_the_schema():
    keys = {k for k, _, _ in schema_rows()}
    for f in dataclasses.fields(SolveOptions):
        assert f"solver.{f.name}" in keys, f.name
    for f in dataclasses.fields(LoadSpec):
        assert f"solver.load.{f.name}" in keys, f.name
    for f in dataclasses.fields(ImportSettings):
        name = {"links": "layers.links", "hinges": "layers.hinges",
                "keepout": "layers.keepout",
                "include_hidden": "layers.include_hidden"}.get(f.name, f.name)
        assert name in keys, f.name


def test_values_map_onto_the_options(tmp_path):
    (tmp_path / "a.dxf").write_bytes(b"")
    (tmp_path / "holes.dxf").write_bytes(b"")
    cfg = parse_config(
        'inputs: ["*.dxf"]\nlayers: {links: "PART*"}\nunits: inch\njoin_tol: 0.1\n'
        'solver:\n  restarts: 3\n  reference_point: [1, 2]\n  torque_scale: 50\n'
        '  allowed_links: [1]\n  reachable: [[[0, 0], [9, 0], [9, 9]]]\n'
        '  load: {force: [0, -10], moment: 5}\n'
        'overrides:\n  - match: "holes.dxf"\n    hinge_source: holes\n'
        '    solver: {seed: 7}\n', base_dir=tmp_path)
    a = cfg.settings_for(tmp_path / "a.dxf")
    h = cfg.settings_for(tmp_path / "holes.dxf")
    assert a.import_settings == ImportSettings(links="PART*", units="inch", join_tol=0.1)
    assert a.solve_options == SolveOptions(
        restarts=3, reference_point=(1.0, 2.0), torque_scale=50.0, allowed_links=(1,),
        reachable=(((0.0, 0.0), (9.0, 0.0), (9.0, 9.0)),),
        load=LoadSpec(force=(0.0, -10.0), moment=5.0))
    assert h.import_settings.hinge_source == "holes" and h.import_settings.links == "PART*"
    assert h.solve_options == a.solve_options.with_changes(seed=7)
    assert [p.name for p in cfg.inputs] == ["a.dxf", "holes.dxf"]


def test_template_lists_every_option_with_its_default(tmp_path):
    text = template_text()
    data = yaml.safe_load(text)
    for key, _, _ in schema_rows():
        leaf = key.split(".")[-1]
        assert re.search(rf"^\s*#?\s*{re.escape(leaf)}:", text, re.M), key
    (tmp_path / "a.dxf").write_bytes(b"")
    cfg = parse_config(text, base_dir=tmp_path)
    assert cfg.settings_for(tmp_path / "a.dxf").solve_options == SolveOptions()
    assert cfg.settings_for(tmp_path / "a.dxf").import_settings == ImportSettings()
    assert data["executor"]["kind"] == "process"


def test_docs_table_is_the_schema():
    docs = (ROOT / "docs" / "config.md").read_text(encoding="utf-8")
    assert schema_table() in docs, "regenerate: python -c 'from fixturegen.config import " \
                                   "schema_table; print(schema_table())'"


def test_samples_config_is_valid():
    cfg = load_config(SAMPLES / "production.yaml")
    names = {p.name for p in cfg.inputs}
    assert names == {p.name for p in SAMPLES.glob("*.dxf")}
    holes = cfg.settings_for(SAMPLES / "caliper_holes.dxf").import_settings
    assert holes.hinge_source == "holes"
    assert cfg.output == SAMPLES / "out"


def test_config_error_is_a_value_error():
    with pytest.raises(ValueError):
        parse_config("inputs: 3\n")
    with pytest.raises(ConfigError, match=r"config\.yaml:1: inputs: expected a list"):
        parse_config("inputs: 3\n")


def test_the_tests_quick_config_line_gives_the_quick_options(tmp_path):
    """The YAML the batch and CLI tests write and the options the Python tests
    pass are one set of settings."""
    assert QUICK_YAML.startswith("solver: {") and "candidates: 600" in QUICK_YAML
    (tmp_path / "a.dxf").write_bytes(b"")
    cfg = parse_config(run_config_text([tmp_path / "a.dxf"]), base_dir=tmp_path)
    assert cfg.settings_for(tmp_path / "a.dxf").solve_options == QUICK
    holes = cfg.settings_for(tmp_path / "caliper_holes.dxf").import_settings
    assert holes.hinge_source == "holes"
