"""The settings table (settings.toml) into Fortran (sph_settings.f90) and
JSON (settings.json); generate_tables.py says what is written."""

from __future__ import annotations

import json
import math
import textwrap
from pathlib import Path

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib

from table_common import LINE, TableError

TYPES = ("real", "integer", "logical", "text", "reals", "texts")


def fortran_string(text: str) -> str:
    """A Fortran character literal, continued over lines when long."""
    pieces = [text[k:k + 80] for k in range(0, len(text), 80)] or [""]
    quoted = ["'" + p.replace("'", "''") + "'" for p in pieces]
    return " // &\n      ".join(quoted)


def parse_range(text: str) -> tuple[bool, float, bool, float]:
    """'(0, inf)' -> (closed_low, low, closed_high, high)."""
    text = text.strip()
    if len(text) < 5 or text[0] not in "([" or text[-1] not in ")]" or "," not in text:
        raise TableError(f"range {text!r} is not of the form (a, b) or [a, b]")
    low, high = (part.strip() for part in text[1:-1].split(","))
    return text[0] == "[", float(low), text[-1] == "]", float(high)


def range_phrase(text: str) -> str:
    closed_low, low, closed_high, high = parse_range(text)
    if math.isinf(low) and math.isinf(high):
        return "finite"
    if math.isinf(high):
        return (">= " if closed_low else "> ") + f"{low:g}"
    if math.isinf(low):
        return ("<= " if closed_high else "< ") + f"{high:g}"
    return f"in {text}"


def range_test(name: str, kind: str, text: str) -> str:
    """A Fortran logical expression that holds when the value is accepted."""
    closed_low, low, closed_high, high = parse_range(text)
    literal = (lambda v: f"{v!r}_dp") if kind in ("real", "reals") else (lambda v: f"{int(v)}")
    terms = []
    if not math.isinf(low):
        terms.append(f"{name} {'>=' if closed_low else '>'} {literal(low)}")
    if not math.isinf(high):
        terms.append(f"{name} {'<=' if closed_high else '<'} {literal(high)}")
    if kind in ("real", "reals") and (math.isinf(low) or math.isinf(high)):
        terms.append(f"abs({name}) < huge(1.0_dp)")  # finite: also refuses NaN
    return " .and. ".join(terms) or ".true."


def packed(words: list[str]) -> list[str]:
    """The body of an array constructor of quoted words, several a line."""
    lines, line = [], "   "
    for word in words:
        item = f" '{word}',"
        if len(line) + len(item) > LINE:
            lines.append(line + " &")
            line = "   "
        line += item
    lines.append(line[:-1] + "]")
    return lines


def constant_name(setting: str, choice: str) -> str:
    """The Fortran constant of a choice: kernel + 'all-pair' -> kernel_all_pair."""
    return f"{setting}_{''.join(c if c.isalnum() else '_' for c in choice)}"


def load_table(path: Path) -> list[dict]:
    with open(path, "rb") as stream:
        groups = tomllib.load(stream)
    settings = []
    seen = set()
    for group, members in groups.items():
        for name, spec in members.items():
            where = f"{path.name}: setting {name}"
            if name in seen:
                raise TableError(f"{where} is declared twice (names are unique across groups)")
            seen.add(name)
            unknown = set(spec) - {"type", "default", "range", "choices", "unit", "meaning",
                                   "restart", "optional"}
            if unknown:
                raise TableError(f"{where}: unknown fields {sorted(unknown)}")
            for key in ("type", "default", "unit", "meaning"):
                if key not in spec:
                    raise TableError(f"{where} has no {key}")
            if spec["type"] not in TYPES:
                raise TableError(f"{where}: type {spec['type']!r} is not one of {TYPES}")
            if "range" in spec:
                if spec["type"] not in ("real", "integer", "reals"):
                    raise TableError(f"{where}: a range needs a numeric type")
                parse_range(spec["range"])
            if "choices" in spec and spec["type"] not in ("text", "texts"):
                raise TableError(f"{where}: choices need type text or texts")
            if not isinstance(spec.get("restart", False), bool):
                raise TableError(f"{where}: restart must be true or false")
            if not isinstance(spec.get("optional", False), bool):
                raise TableError(f"{where}: optional must be true or false")
            if spec.get("optional", False) and (spec["type"] not in ("reals", "texts")
                                                or group != "bodies"):
                raise TableError(f"{where}: only a list of &bodies may be optional")
            defaults = spec["default"] if spec["type"] == "texts" else [spec["default"]]
            if "choices" in spec and any(d not in spec["choices"] for d in defaults):
                raise TableError(f"{where}: the default is not one of the choices")
            settings.append(dict(spec, name=name, group=group))
    return settings


def component(s: dict) -> str:
    text = s["meaning"] + (f" [{s['unit']}]" if s["unit"] else "")
    doc = "\n".join("  !> " + line for line in textwrap.wrap(text, LINE - 8))
    declaration = {
        "real": f"  real(dp) :: {s['name']} = 0",
        "integer": f"  integer :: {s['name']} = 0",
        "logical": f"  logical :: {s['name']} = .false.",
        "text": f"  character(len=:), allocatable :: {s['name']}",
        "reals": f"  real(dp), allocatable :: {s['name']}(:)",
        "texts": f"  character(len=text_item_length), allocatable :: {s['name']}(:)",
    }[s["type"]]
    return doc + "\n  " + declaration


def default_value(s: dict) -> str:
    value = s["default"]
    if s["type"] == "real":
        return f"{float(value)!r}_dp"
    if s["type"] == "integer":
        return str(int(value))
    if s["type"] == "logical":
        return ".true." if value else ".false."
    if s["type"] == "text":
        return fortran_string(value)
    if s["type"] == "texts":
        return ("[character(len=text_item_length) :: "
                + ", ".join(fortran_string(v) for v in value) + "]")
    if not value:
        return "[real(dp) ::]"
    return "[real(dp) :: " + ", ".join(f"{float(v)!r}_dp" for v in value) + "]"


def accepted_text(s: dict) -> str:
    """What the check message says is accepted."""
    unit = f" [{s['unit']}]" if s["unit"] else ""
    if "choices" in s:
        return "one of " + ", ".join(f"'{c}'" for c in s["choices"])
    noun = {"real": "a number", "integer": "a whole number", "reals": "numbers"}.get(
        s["type"], "a value")
    phrase = range_phrase(s["range"]) if "range" in s else ""
    text = f"a finite {noun[2:]}" if phrase == "finite" else f"{noun} {phrase}".strip()
    return text + unit + f" ({s['meaning']})"


def check_block(s: dict) -> list[str]:
    """The check of one setting (refuse keeps only the first refusal)."""
    name = s["name"]
    accepted = fortran_string(accepted_text(s))
    if "choices" in s and s["type"] == "texts":
        test = " .or. &\n          ".join(f"s%{name}(k) == '{c}'" for c in s["choices"])
        return [f"    do k = 1, size(s%{name})",
                f"      if (.not. ({test})) &",
                f"        call refuse('{name}', trim(s%{name}(k)), &\n        {accepted})",
                "    end do"]
    if "choices" in s:
        test = " .or. ".join(f"s%{name} == '{c}'" for c in s["choices"])
        return [f"    if (.not. ({test})) &",
                f"      call refuse('{name}', s%{name}, &\n      {accepted})"]
    if "range" not in s:
        return []
    if s["type"] == "reals":
        test = range_test(f"s%{name}(k)", "real", s["range"])
        return [f"    do k = 1, size(s%{name})",
                f"      if (.not. ({test})) &",
                f"        call refuse('{name}', number_text(s%{name}(k)), &\n        {accepted})",
                "    end do"]
    text = "number_text" if s["type"] == "real" else "int_text"
    test = range_test(f"s%{name}", s["type"], s["range"])
    return [f"    if (.not. ({test})) &",
            f"      call refuse('{name}', {text}(s%{name}), &\n      {accepted})"]


def json_entry(s: dict) -> str:
    """The call that adds setting s to a json_object_t."""
    name = s["name"]
    if s["type"] in ("reals", "texts"):
        return f"add_json('{name}', {s['type']}_json(s%{name}))"
    return f"add('{name}', s%{name})"


def value_entry(s: dict) -> str:
    """The value of setting s as text (`exact`: reals to 17 digits)."""
    name = s["name"]
    return {
        "real": f"real_text(s%{name}, exact)",
        "integer": f"int_text(s%{name})",
        "logical": f"logical_text(s%{name})",
        "text": f"quoted(s%{name})",
        "reals": f"reals_text(s%{name}, exact)",
        "texts": f"texts_text(s%{name})",
    }[s["type"]]


def schema(settings: list[dict]) -> str:
    """The table as JSON (name, group, type, default, range or choices, unit,
    meaning, and the accepted text of refusals), for the Python layer."""
    rows = []
    for s in settings:
        row = {k: s[k] for k in ("name", "group", "type", "default", "unit", "meaning")}
        row["restart"] = s.get("restart", False)
        if s.get("optional", False):
            row["optional"] = True
        if "range" in s:
            row["range"] = s["range"]
        if "choices" in s:
            row["choices"] = s["choices"]
        row["accepted"] = accepted_text(s)
        rows.append(json.dumps(row))
    return "[\n" + ",\n".join(rows) + "\n]\n"


def generate(settings: list[dict], source: str) -> str:
    n = len(settings)
    groups = list(dict.fromkeys(s["group"] for s in settings))
    width = max(len(s["name"]) for s in settings)
    out = [
        f"!> GENERATED from {source} by generate_tables.py at build time: do not edit.",
        "!> Every setting of a case (see settings.toml for the table and how to add one).",
        "module sph_settings",
        "  use sph_kinds, only: dp",
        "  use sph_text, only: number_text, int_text, logical_text, quoted, real_text",
        "  use sph_json, only: json_object_t",
        "  use sph_refusals, only: refused_value",
        "  use sph_values, only: value_t, read_real, read_integer, read_logical, &",
        "    read_text, read_reals, reals_json, reals_text, read_texts, texts_json, texts_text, &",
        "    text_item_length",
        "  implicit none",
        "  private",
        "  public :: settings_t, default_settings, assign_setting, check_settings",
        "  public :: settings_json, settings_text, setting_value, setting_list_size",
        "  public :: setting_count, setting_names, setting_groups, setting_types, group_names",
        "  public :: setting_restart, setting_optional, choice_index",
        "",
        f"  integer, parameter :: setting_count = {n}",
        (f"  character(len=*), parameter :: setting_names(setting_count) = "
        f"[character(len={width}) :: &"),
    ]
    out += packed([s["name"] for s in settings])
    out.append("  character(len=*), parameter :: setting_groups(setting_count) = "
               f"[character(len={max(map(len, groups))}) :: &")
    out += packed([s["group"] for s in settings])
    out.append("  character(len=*), parameter :: setting_types(setting_count) = "
               "[character(len=7) :: &")
    out += packed([s["type"] for s in settings])
    out.append("  !> Whether a restart may change the setting (the table's restart column).")
    out.append("  logical, parameter :: setting_restart(setting_count) = [ &")
    flags = [".true." if s.get("restart", False) else ".false." for s in settings]
    out += ["    " + ", ".join(flags[k:k + 8]) + (", &" if k + 8 < n else "]")
            for k in range(0, n, 8)]
    out.append("  !> A list of &bodies that may be left empty (0 for every body; the")
    out.append("  !> table's optional column); the others list one value a body.")
    out.append("  logical, parameter :: setting_optional(setting_count) = [ &")
    flags = [".true." if s.get("optional", False) else ".false." for s in settings]
    out += ["    " + ", ".join(flags[k:k + 8]) + (", &" if k + 8 < n else "]")
            for k in range(0, n, 8)]
    out.append(f"  character(len=*), parameter :: group_names({len(groups)}) = "
               f"[character(len={max(map(len, groups))}) :: &")
    out += packed(groups)
    choices = [s for s in settings if "choices" in s]
    for s in choices:
        names = [constant_name(s["name"], c) for c in s["choices"]]
        out.append(f"  !> The choices of {s['name']} (its component {s['name']}_kind).")
        out.append("  integer, parameter, public :: " + ", ".join(
            f"{name} = {k}" for k, name in enumerate(names, start=1)))
    out += ["", "  !> The settings, by namelist group. Defaults: default_settings.",
            "  type :: settings_t"]
    for group in groups:
        out.append(f"    ! &{group}")
        out += [component(s) for s in settings if s["group"] == group]
    out.append("    ! The choices as their constants (set by check_settings).")
    out += [f"    integer :: {s['name']}_kind = 0" if s["type"] == "text" else
            f"    integer, allocatable :: {s['name']}_kind(:)" for s in choices]
    out += ["  end type settings_t", "", "contains", "",
            "  !> Every setting at its default.",
            "  subroutine default_settings(s)",
            "    type(settings_t), intent(out) :: s"]
    out += [f"    s%{s['name']} = {default_value(s)}" for s in settings]
    out += ["  end subroutine default_settings", "",
            "  !> Reads the value items of setting k (index into setting_names) into s.",
            "  !> ok is .false. when they are not one value of the setting's type.",
            "  subroutine assign_setting(s, k, items, ok)",
            "    type(settings_t), intent(inout) :: s",
            "    integer, intent(in) :: k",
            "    type(value_t), intent(in) :: items(:)",
            "    logical, intent(out) :: ok",
            "    select case (k)"]
    for k, s in enumerate(settings, start=1):
        reader = {"real": "read_real", "integer": "read_integer", "logical": "read_logical",
                  "text": "read_text", "reals": "read_reals", "texts": "read_texts"}[s["type"]]
        out.append(f"    case ({k}); call {reader}(items, s%{s['name']}, ok)")
    out += ["    case default", "      ok = .false.", "    end select",
            "  end subroutine assign_setting", "",
            "  !> The range and choice checks of the table, in its order. status 0 if",
            "  !> every setting is accepted, else refused_value with a one-line message.",
            "  subroutine check_settings(s, status, message)",
            "    type(settings_t), intent(inout) :: s",
            "    integer, intent(out) :: status",
            "    character(len=:), allocatable, intent(out) :: message",
            "    integer :: k",
            "    status = 0",
            "    message = ''",
            "    k = 0"]
    for s in settings:
        out += check_block(s)
    for s in choices:
        name = s["name"]
        if s["type"] == "texts":
            out.append(f"    s%{name}_kind = [(choice_index('{name}', trim(s%{name}(k))), "
                       f"k = 1, size(s%{name}))]")
        else:
            out.append(f"    s%{name}_kind = choice_index('{name}', s%{name})")
    out += ["  contains",
            "    subroutine refuse(name, value, accepted)",
            "      character(len=*), intent(in) :: name, value, accepted",
            "      if (status /= 0) return",
            "      status = refused_value",
            "      message = 'setting ' // name // ' = ' // trim(adjustl(value)) &",
            "        // ' is not accepted: expected ' // accepted",
            "    end subroutine refuse",
            "  end subroutine check_settings", "",
            "  !> The constant of the choice `value` of setting `name`; 0 if it is none.",
            "  pure integer function choice_index(name, value) result(index)",
            "    character(len=*), intent(in) :: name, value",
            "    index = 0",
            "    select case (name)"]
    for s in choices:
        out.append(f"    case ('{s['name']}')")
        out.append("      select case (value)")
        for choice in s["choices"]:
            out.append(f"      case ('{choice}'); index = {constant_name(s['name'], choice)}")
        out.append("      end select")
    out += ["    end select",
            "  end function choice_index", "",
            "  !> The settings as one JSON object, in table order.",
            "  function settings_json(s) result(json)",
            "    type(settings_t), intent(in) :: s",
            "    character(len=:), allocatable :: json",
            "    type(json_object_t) :: j"]
    out += [f"    call j%{json_entry(s)}" for s in settings]
    out += ["    json = j%text()", "  end function settings_json", "",
            "  !> The value of setting k as text: exact (reals to 17 digits, texts",
            "  !> quoted; it reads back bit for bit) or short (for messages).",
            "  function setting_value(s, k, exact) result(text)",
            "    type(settings_t), intent(in) :: s",
            "    integer, intent(in) :: k",
            "    logical, intent(in) :: exact",
            "    character(len=:), allocatable :: text",
            "    select case (k)"]
    out += [f"    case ({k}); text = {value_entry(s)}" for k, s in enumerate(settings, start=1)]
    out += ["    case default", "      text = ''", "    end select",
            "  end function setting_value", "",
            "  !> How many values setting k lists (a reals setting), -1 for another type.",
            "  pure integer function setting_list_size(s, k) result(n)",
            "    type(settings_t), intent(in) :: s",
            "    integer, intent(in) :: k",
            "    n = -1",
            "    select case (k)"]
    out += [f"    case ({k}); n = size(s%{s['name']})" for k, s in enumerate(settings, start=1)
            if s["type"] in ("reals", "texts")]
    out += ["    end select",
            "  end function setting_list_size", "",
            "  !> Every setting as canonical key=value lines: read back as overrides",
            "  !> they give the same settings bit for bit.",
            "  function settings_text(s) result(text)",
            "    type(settings_t), intent(in) :: s",
            "    character(len=:), allocatable :: text",
            "    integer :: k",
            "    text = ''",
            "    do k = 1, setting_count",
            "      text = text // trim(setting_names(k)) // '=' // setting_value(s, k, .true.) &",
            "        // achar(10)",
            "    end do",
            "  end function settings_text", "", "end module sph_settings", ""]
    text = "\n".join(out)
    for number, line in enumerate(text.splitlines(), start=1):
        if len(line) > 132:
            raise TableError(f"generated line {number} is {len(line)} characters long")
    return text


# Derived numbers and measures ------------------------------------------------

#: Fortran declarations of the derived and measured types.
