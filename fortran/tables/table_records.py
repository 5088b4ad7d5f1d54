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
    "torques": ("real(dp), allocatable :: {name}(:)", "reals_json"),
}

#: Measures with a value per solid (a 'per' field: body or wall): forces,
#: [F_x, F_y] each; torques, one number each.
PER_SOLID = {"forces": 2, "torques": 1}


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
    for e in entries:
        per = e.get("per")
        if (e["type"] in PER_SOLID) != (per is not None) or per not in (None, "body", "wall"):
            raise TableError(f"{path.name}: {e['name']}: a forces or torques measure, and only "
                             "one, has per = \"body\" or \"wall\"")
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
    order for checkpoints (record_values, record_of). The measures with a
    value per solid (forces: 2 numbers a solid, torques: 1; per body or per
    wall) come after the fixed numbers, in the JSON too, and in the numbers
    each as its count then its values."""
    scalars = [e for e in entries if e["type"] not in PER_SOLID]
    arrays = [e for e in entries if e["type"] in PER_SOLID]
    n = len(scalars)
    out = [f"!> GENERATED from {source} by generate_tables.py at build time: do not edit.",
           "!> The measures of one snapshot (declared in measures.toml, computed by",
           "!> sph_measures): the record, its JSON, and its numbers in a fixed order.",
           "module sph_record",
           "  use sph_kinds, only: dp",
           "  use sph_json, only: json_object_t, vectors_json",
           "  use sph_values, only: reals_json",
           "  implicit none",
           "  private",
           "  public :: snapshot_record_t, record_json, record_values, record_of, record_fields",
           "",
           "  !> The fixed numbers of a record (record_values; the per-solid ones follow).",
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
    for e in arrays:
        if e["type"] == "forces":
            out.append(f"    call j%add_json('{e['name']}', vectors_json(r%{e['name']}))")
        else:
            out += [f"    if (allocated(r%{e['name']})) then",
                    f"      call j%add_json('{e['name']}', reals_json(r%{e['name']}))",
                    "    else",
                    f"      call j%add_json('{e['name']}', '[]')",
                    "    end if"]
    out += ["    json = j%text()", "  end function record_json", "",
            "  !> The record's numbers in the table's order (integers exact as doubles),",
            "  !> then each per-solid measure's count and values.",
            "  pure function record_values(r) result(values)",
            "    type(snapshot_record_t), intent(in) :: r",
            "    real(dp), allocatable :: values(:)",
            f"    allocate (values({n}))"]
    for k, e in enumerate(scalars, start=1):
        value = f"real(r%{e['name']}, dp)" if e["type"] == "integer" else f"r%{e['name']}"
        out.append(f"    values({k}) = {value}")
    for e in arrays:
        name, width = e["name"], PER_SOLID[e["type"]]
        out += [f"    if (allocated(r%{name})) then",
                (f"      values = [values, real(size(r%{name}) / {width}, dp), "
                 f"reshape(r%{name}, [size(r%{name})])]"),
                "    else",
                "      values = [values, 0.0_dp]",
                "    end if"]
    out += ["  end function record_values", "",
            "  !> The record of its numbers (record_values); ok false where they do not",
            "  !> make one (a count that does not fit).",
            "  pure subroutine record_of(values, r, ok)",
            "    real(dp), intent(in) :: values(:)",
            "    type(snapshot_record_t), intent(out) :: r",
            "    logical, intent(out) :: ok",
            "    integer :: at, count",
            "    ok = size(values) >= record_fields"]
    out.append("    if (.not. ok) return")
    for k, e in enumerate(scalars, start=1):
        value = f"nint(values({k}))" if e["type"] == "integer" else f"values({k})"
        out.append(f"    r%{e['name']} = {value}")
    out.append("    at = record_fields + 1")
    for e in arrays:
        name, width = e["name"], PER_SOLID[e["type"]]
        shape = f"[{width}, count]" if e["type"] == "forces" else "[count]"
        out += ["    ok = at <= size(values)",
                "    if (.not. ok) return",
                "    count = nint(values(at))",
                f"    ok = count >= 0 .and. at + {width} * count <= size(values)",
                "    if (.not. ok) return",
                f"    r%{name} = reshape(values(at + 1:at + {width} * count), {shape})",
                f"    at = at + 1 + {width} * count"]
    out += ["    ok = at == size(values) + 1",
            "  end subroutine record_of", "", "end module sph_record", ""]
    return check_lines("\n".join(out))


def measures_schema(entries: list[dict], top: dict) -> str:
    document = {"measures": [{k: e[k] for k in ("name", "type", "unit", "meaning")}
                             | {"nullable": e.get("nullable", False)}
                             | ({"per": e["per"]} if "per" in e else {}) for e in entries],
                "sweep_columns": top.get("sweep_columns", []),
                "sweep_at": top.get("sweep_at", [])}
    return json.dumps(document, indent=1) + "\n"
