"""The sample drawings, shared by the test modules that solve every one of them."""

from __future__ import annotations

from pathlib import Path

from fixturegen.importers import ImportSettings, load_part
from fixturegen.model import Part

SAMPLES = Path(__file__).resolve().parents[1] / "samples"
SAMPLE_FILES = sorted(SAMPLES.glob("*.dxf"))


def load_sample(path: Path) -> Part:
    """Import a sample with the settings samples/production.yaml gives it."""
    settings = ImportSettings(hinge_source="holes") if "holes" in path.stem else ImportSettings()
    return load_part(path, settings)
