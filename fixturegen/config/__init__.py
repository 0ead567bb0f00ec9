"""The production-run config: YAML in, a validated :class:`RunConfig` out.

- :mod:`.settings`: the effective settings of one part, their defaults and
  their hash (no YAML, no pydantic: all that ``fixturegen solve`` needs
  without ``--config``);
- :mod:`.schema`: the YAML schema, its part sections generated from the option
  declarations of :mod:`fixturegen.options` (one declaration per option);
- :mod:`.reading`: safe YAML loading (alias limits, float forms) and messages
  with the line of each problem;
- :mod:`.inputs`: globs, folders and files made real, the run's own outputs
  left out;
- :mod:`.resolve`: the document checked as a whole, per-input overrides, the
  effective settings of each part (``--resume``);
- :mod:`.docs`: the option table of docs/config.md.

The public names are imported on first use, so a name from :mod:`.settings`
or :mod:`.inputs` does not pay for pydantic, YAML and the schema.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .._lazy import lazy_names

if TYPE_CHECKING:
    from .docs import schema_rows, schema_table
    from .inputs import display_path, printable
    from .resolve import RunConfig, load_config, parse_config, part_settings_from
    from .schema import (
        NAMING_FIELDS,
        Executor,
        PartFields,
        ReportSection,
        RunSchema,
        check_naming,
        plain_name,
    )
    from .settings import DEFAULT_FORMATS, PartSettings, default_part_settings, settings_hash

_PUBLIC = {
    "PartSettings": "settings", "DEFAULT_FORMATS": "settings",
    "default_part_settings": "settings", "settings_hash": "settings",
    "display_path": "inputs", "printable": "inputs",
    "RunConfig": "resolve", "load_config": "resolve", "parse_config": "resolve",
    "part_settings_from": "resolve",
    "Executor": "schema", "ReportSection": "schema", "RunSchema": "schema",
    "PartFields": "schema", "NAMING_FIELDS": "schema", "check_naming": "schema",
    "plain_name": "schema",
    "schema_rows": "docs", "schema_table": "docs",
}

__all__ = ["PartSettings", "DEFAULT_FORMATS", "default_part_settings", "settings_hash",
           "display_path", "printable", "RunConfig", "load_config", "parse_config",
           "part_settings_from", "Executor", "ReportSection", "RunSchema", "PartFields",
           "NAMING_FIELDS", "check_naming", "plain_name", "schema_rows", "schema_table"]


__getattr__ = lazy_names(__name__, _PUBLIC)
