"""Tables of named numbers into Fortran and JSON: the derived numbers
(derived.toml -> sph_case_type.f90, derived.json) and the measures of a
snapshot (measures.toml -> sph_record.f90, measures.json);
generate_tables.py says what is written."""

from __future__ import annotations

import json
import textwrap
from pathlib import Path

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib

from table_common import LINE, TableError

FORTRAN_TYPES = {
    "real": ("real(dp) :: {name} = 0", "number_json"),
    "integer": ("integer :: {name} = 0", "int_text"),
    "logical": ("logical :: {name} = .false.", "logical_json"),
    "text": ("character(len=:), allocatable :: {name}", "json_string"),
    "forces": ("real(dp), allocatable :: {name}(:, :)", "vectors_json"),
}


def load_entries(path: Path, kinds: tuple[str, ...], fields: set[str]) -> tuple[list, dict]:
    """The entries of a table of named numbers (derived.toml, measures.toml),
    in file order, each with its group; and the table's top-level keys."""
    with open(path, "rb") as stream:
        table = tomllib.load(stream)
    entries, seen, top = [], set(), {}
    for group, members in table.items():
        if not isinstance(members, dict):
            top[group] = members
            continue
        for name, spec in members.items():
            where = f"{path.name}: {name}"
            if name in seen:
                raise TableError(f"{where} is declared twice")
            seen.add(name)
            unknown = set(spec) - fields
            if unknown:
                raise TableError(f"{where}: unknown fields {sorted(unknown)}")
            for key in ("type", "unit", "meaning"):
                if key not in spec:
                    raise TableError(f"{where} has no {key}")
            if spec["type"] not in kinds:
                raise TableError(f"{where}: type {spec['type']!r} is not one of {kinds}")
            entries.append(dict(spec, name=name, group=group))
    return entries, top


def doc_lines(entry: dict, indent: str) -> list[str]:
    text = entry["meaning"] + (f" [{entry['unit']}]" if entry["unit"] else "")
    return [indent + "!> " + line for line in textwrap.wrap(text, LINE - len(indent) - 4)]


def check_lines(text: str) -> str:
    for number, line in enumerate(text.splitlines(), start=1):
        if len(line) > 132:
            raise TableError(f"generated line {number} is {len(line)} characters long")
    return text


def generate_derived(entries: list[dict], source: str) -> str:
    """sph_case_type: case_t (the settings and the derived numbers) and
    derived_json (the numbers with a json key, in table order)."""
    out = [f"!> GENERATED from {source} by generate_tables.py at build time: do not edit.",
           "!> A case: its settings (sph_settings) and the numbers derived from them",
           "!> (computed by sph_case_derive; declared in derived.toml). Every module of",
           "!> the core reads the case through this type; only sph_case makes one.",
           "module sph_case_type",
           "  use sph_kinds, only: dp",
           "  use sph_settings, only: settings_t",
           "  use sph_json, only: json_object_t",
           "  implicit none",
           "  private",
           "  public :: case_t, derived_json", "",
           "  type, extends(settings_t) :: case_t"]
    group = None
    for e in entries:
        if e["group"] != group:
            group = e["group"]
            out.append(f"    ! {group}")
        out += doc_lines(e, "    ")
        out.append("    " + FORTRAN_TYPES[e["type"]][0].format(name=e["name"]))
    out += ["  end type case_t", "", "contains", "",
            "  !> The derived numbers as one JSON object, in the table's order.",
            "  function derived_json(c) result(json)",
            "    type(case_t), intent(in) :: c",
            "    character(len=:), allocatable :: json",
            "    type(json_object_t) :: j"]
    for e in entries:
        key = e.get("json", e["name"])
        if key is False:
            continue
        out.append(f"    call j%add('{key}', c%{e['name']})")
    out += ["    json = j%text()", "  end function derived_json", "",
            "end module sph_case_type", ""]
    return check_lines("\n".join(out))


def derived_schema(entries: list[dict]) -> str:
    rows = [json.dumps({"name": e.get("json", e["name"]), "group": e["group"], "type": e["type"],
                        "unit": e["unit"], "meaning": e["meaning"]})
            for e in entries if e.get("json", e["name"]) is not False]
    return "[\n" + ",\n".join(rows) + "\n]\n"


AGGREGATES = ("max", "final")


def check_measures(entries: list[dict], top: dict, path: Path) -> None:
    names = {e["name"] for e in entries}
    for column in top.get("sweep_columns", []):
        measure, _, aggregate = column.rpartition("_")
        if measure not in names or aggregate not in AGGREGATES:
            raise TableError(f"{path.name}: sweep column {column!r} is not <measure>_max or "
                             "<measure>_final of a declared measure")
    for name in top.get("sweep_at", []):
        if name not in names:
            raise TableError(f"{path.name}: sweep_at names {name!r}, not a measure")
    unknown = set(top) - {"sweep_columns", "sweep_at"}
    if unknown:
        raise TableError(f"{path.name}: unknown keys {sorted(unknown)}")


def generate_measures(entries: list[dict], source: str) -> str:
    """sph_record: snapshot_record_t, record_json, and its numbers in table
    order for checkpoints (record_values, record_of). A 'forces' measure
    (one vector of 2 numbers per body) comes after the fixed numbers, in
    the JSON too."""
    scalars = [e for e in entries if e["type"] != "forces"]
    vectors = [e for e in entries if e["type"] == "forces"]
    if len(vectors) > 1:
        raise TableError("measures.toml: at most one 'forces' measure")
    n = len(scalars)
    out = [f"!> GENERATED from {source} by generate_tables.py at build time: do not edit.",
           "!> The measures of one snapshot (declared in measures.toml, computed by",
           "!> sph_measures): the record, its JSON, and its numbers in a fixed order.",
           "module sph_record",
           "  use sph_kinds, only: dp",
           "  use sph_json, only: json_object_t, vectors_json",
           "  implicit none",
           "  private",
           "  public :: snapshot_record_t, record_json, record_values, record_of, record_fields",
           "",
           "  !> The fixed numbers of a record (record_values; the forces follow them).",
           f"  integer, parameter :: record_fields = {n}", "",
           "  !> One snapshot's measures; a measure without a value in a scene (no",
           "  !> exact solution) holds NaN, written as null.",
           "  type :: snapshot_record_t"]
    for e in entries:
        out += doc_lines(e, "    ")
        out.append("    " + FORTRAN_TYPES[e["type"]][0].format(name=e["name"]))
    out += ["  end type snapshot_record_t", "", "contains", "",
            "  !> The record as one JSON object, in the table's order.",
            "  function record_json(r) result(json)",
            "    type(snapshot_record_t), intent(in) :: r",
            "    character(len=:), allocatable :: json",
            "    type(json_object_t) :: j"]
    out += [f"    call j%add('{e['name']}', r%{e['name']})" for e in scalars]
    out += [f"    call j%add_json('{e['name']}', vectors_json(r%{e['name']}))" for e in vectors]
    out += ["    json = j%text()", "  end function record_json", "",
            "  !> The record's numbers in the table's order (integers exact as doubles),",
            "  !> then those of its forces, body by body.",
            "  pure function record_values(r) result(values)",
            "    type(snapshot_record_t), intent(in) :: r",
            "    real(dp), allocatable :: values(:)",
            "    integer :: extra",
            "    extra = 0"]
    for e in vectors:
        out.append(f"    if (allocated(r%{e['name']})) extra = size(r%{e['name']})")
    out.append("    allocate (values(record_fields + extra))")
    for k, e in enumerate(scalars, start=1):
        value = f"real(r%{e['name']}, dp)" if e["type"] == "integer" else f"r%{e['name']}"
        out.append(f"    values({k}) = {value}")
    for e in vectors:
        out.append(f"    if (extra > 0) values(record_fields + 1:) = "
                   f"reshape(r%{e['name']}, [extra])")
    out += ["  end function record_values", "",
            "  !> The record of values(record_fields + 2 n_bodies) (record_values).",
            "  pure function record_of(values) result(r)",
            "    real(dp), intent(in) :: values(:)",
            "    type(snapshot_record_t) :: r"]
    for k, e in enumerate(scalars, start=1):
        value = f"nint(values({k}))" if e["type"] == "integer" else f"values({k})"
        out.append(f"    r%{e['name']} = {value}")
    for e in vectors:
        out.append(f"    r%{e['name']} = reshape(values(record_fields + 1:), "
                   "[2, (size(values) - record_fields) / 2])")
    out += ["  end function record_of", "", "end module sph_record", ""]
    return check_lines("\n".join(out))


def measures_schema(entries: list[dict], top: dict) -> str:
    document = {"measures": [{k: e[k] for k in ("name", "type", "unit", "meaning")}
                             | {"nullable": e.get("nullable", False)} for e in entries],
                "sweep_columns": top.get("sweep_columns", []),
                "sweep_at": top.get("sweep_at", [])}
    return json.dumps(document, indent=1) + "\n"
