"""Write Fortran and JSON from the project's declaration tables (run by meson
at build time): each name, unit and meaning is declared once, in a table,
and everything that lists them is written from it.

    python generate_tables.py settings settings.toml sph_settings.f90 settings.json
    python generate_tables.py derived derived.toml sph_case_type.f90 derived.json
    python generate_tables.py measures measures.toml sph_record.f90 measures.json

**Settings** (settings.toml) declares every setting once: name, group, type,
default, accepted range or choices, unit, meaning, and whether a restart may
change it. This script writes the Fortran that follows from it:

- ``settings_t``, one component per setting, and ``default_settings``;
- the tables of names, groups and types that the case reader looks up;
- ``assign_setting``, which reads one value into its component;
- ``check_settings``, the range and choice checks, with messages that name
  the setting, the value and what is accepted;
- for every choice, integer constants (``kernel_quintic``, ...) and the
  component ``<setting>_kind`` that holds the chosen one, so that the code
  compares constants, never texts;
- ``settings_json`` (the settings as a JSON object) and ``settings_text`` (the
  canonical key=value lines, which read back to the same values bit for bit);
- settings.json, the table itself, installed with the Python package for
  ``sphchannel settings`` and the settings page of the documentation.

**Derived numbers** (derived.toml): the numbers computed from the settings
(sph_case_derive.f90 computes them). Written: ``case_t`` (the settings and
these), ``derived_json`` (summary.json's "derived" object) and derived.json.

**Measures** (measures.toml): the numbers of a snapshot (sph_measures.f90
computes them). Written: ``snapshot_record_t``, its JSON, its numbers in a
fixed order for checkpoints, and measures.json, from which the Python layer
takes the fields of a result and the columns of sweep.csv.
"""

from __future__ import annotations

import sys
from pathlib import Path

from table_common import TableError
from table_records import (
    check_measures,
    derived_schema,
    generate_derived,
    generate_measures,
    load_entries,
    measures_schema,
)
from table_settings import generate, load_table, schema, tomllib


def main(argv: list[str]) -> int:
    if len(argv) != 5 or argv[1] not in ("settings", "derived", "measures"):
        print(__doc__, file=sys.stderr)
        return 2
    which, table, fortran, table_json = argv[1], Path(argv[2]), Path(argv[3]), Path(argv[4])
    try:
        if which == "settings":
            settings = load_table(table)
            text, schema_text = generate(settings, table.name), schema(settings)
        elif which == "derived":
            entries, _ = load_entries(table, ("real", "integer", "logical", "text"),
                                      {"type", "unit", "meaning", "json"})
            text, schema_text = generate_derived(entries, table.name), derived_schema(entries)
        else:
            entries, top = load_entries(table, ("real", "integer", "forces", "torques"),
                                        {"type", "unit", "meaning", "nullable", "per"})
            check_measures(entries, top, table)
            text = generate_measures(entries, table.name)
            schema_text = measures_schema(entries, top)
    except (TableError, tomllib.TOMLDecodeError) as error:
        print(f"generate_tables: {error}", file=sys.stderr)
        return 1
    fortran.write_text(text)
    table_json.write_text(schema_text)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
