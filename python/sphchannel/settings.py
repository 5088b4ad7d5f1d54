"""The declaration tables as the build installs them beside the core: the
settings (``fortran/tables/settings.toml`` -> ``settings.json``), for ``sphchannel
settings`` and the documentation; the derived numbers (``derived.json``);
the measures of a snapshot (``measures.json``), whose names are the fields
of a result's errors and whose sweep columns are sweep.csv's."""

from __future__ import annotations

import json
from functools import cache
from importlib import resources
from typing import Any

from . import _native


def _table(name: str) -> Any:
    return json.loads(resources.files("sphchannel").joinpath(name).read_text())


@cache
def settings_schema() -> list[dict[str, Any]]:
    """One dict a setting: name, group, type, default, range or choices,
    unit, meaning, restart (whether a restart may change it), accepted (the
    text of refusals)."""
    return _table("settings.json")


def namelist_groups() -> list[str]:
    """The namelist groups of a case file, in the table's order."""
    return list(dict.fromkeys(entry["group"] for entry in settings_schema()))


@cache
def derived_schema() -> list[dict[str, Any]]:
    """One dict a derived number: name (its key in ``case.derived``), group,
    type, unit, meaning."""
    return _table("derived.json")


@cache
def measures_schema() -> dict[str, Any]:
    """{"measures": one dict a measure (name, type, unit, meaning, nullable),
    "sweep_columns": sweep.csv's columns of aggregates, "sweep_at": the
    measures sweep.csv has at every output time}."""
    return _table("measures.json")


def measure_names() -> list[str]:
    """The measures of a snapshot, in order (the keys of a result's measures)."""
    return [m["name"] for m in measures_schema()["measures"]]


def default_text(entry: dict[str, Any]) -> str:
    """A default as a case file writes it."""
    value = entry["default"]
    if entry["type"] == "logical":
        return ".true." if value else ".false."
    if entry["type"] == "text":
        return f"'{value}'"
    if entry["type"] == "reals":
        return ", ".join(f"{v:g}" for v in value) if value else "none"
    if entry["type"] == "texts":
        return ", ".join(f"'{v}'" for v in value) if value else "none"
    return f"{value:g}"


def accepted_text(entry: dict[str, Any]) -> str:
    if "choices" in entry:
        return ", ".join(f"'{c}'" for c in entry["choices"])
    return entry.get("range", "")


def settings_markdown() -> str:
    """The table of settings in Markdown (the documentation's settings page)."""
    lines = ["| group | setting | default | accepted | unit | meaning |",
             "|---|---|---|---|---|---|"]
    group = None
    for entry in settings_schema():
        shown = f"`&{entry['group']}`" if entry["group"] != group else ""
        group = entry["group"]
        lines.append(f"| {shown} | `{entry['name']}` | {default_text(entry)} "
                     f"| {accepted_text(entry)} | {entry['unit']} | {entry['meaning']} |")
    return "\n".join(lines) + "\n"


def measures_markdown() -> str:
    """The table of a snapshot's measures in Markdown (the outputs page)."""
    lines = ["| measure | unit | meaning |", "|---|---|---|"]
    for entry in measures_schema()["measures"]:
        null = " (null where the scene has none)" if entry.get("nullable") else ""
        lines.append(f"| `{entry['name']}` | {entry['unit']} | {entry['meaning']}{null} |")
    return "\n".join(lines) + "\n"


def settings_listing() -> str:
    """All settings, a line each, for the terminal."""
    lines = []
    group = None
    for entry in settings_schema():
        if entry["group"] != group:
            group = entry["group"]
            lines.append(f"&{group}")
        unit = f" [{entry['unit']}]" if entry["unit"] else ""
        accepted = accepted_text(entry)
        lines.append(f"  {entry['name']:<22} = {default_text(entry):<10} "
                     f"{entry['meaning']}{unit}" + (f"; accepted {accepted}" if accepted else ""))
    return "\n".join(lines) + "\n"


def provenance() -> dict[str, Any]:
    """The build and machine: version, commit, native, compiler, cpu, threads."""
    return json.loads(_native.reply(_native.api.build_provenance()))
