"""The production-run config: YAML in, a validated :class:`RunConfig` out.

- :mod:`.schema`: the YAML schema, its part sections generated from the option
  declarations of :mod:`fixturegen.options` (one declaration per option);
- :mod:`.reading`: safe YAML loading (alias limits, float forms) and messages
  with the line of each problem;
- :mod:`.inputs`: globs, folders and files made real, the run's own outputs
  left out;
- :mod:`.resolve`: the document checked as a whole, per-input overrides, the
  effective settings of each part and their hash (``--resume``);
- :mod:`.docs`: the option table of docs/config.md.
"""

from __future__ import annotations

from .docs import schema_rows, schema_table
from .resolve import (
    PartSettings,
    RunConfig,
    default_part_settings,
    display_path,
    load_config,
    parse_config,
    part_settings_from,
    printable,
    settings_hash,
)
from .schema import (
    DEFAULT_FORMATS,
    NAMING_FIELDS,
    Executor,
    PartFields,
    ReportSection,
    RunSchema,
    check_naming,
    plain_name,
)

__all__ = ["RunConfig", "PartSettings", "Executor", "ReportSection", "RunSchema", "PartFields",
           "load_config", "parse_config", "part_settings_from", "settings_hash",
           "default_part_settings", "schema_rows", "schema_table", "DEFAULT_FORMATS",
           "NAMING_FIELDS", "check_naming", "plain_name", "display_path", "printable"]
