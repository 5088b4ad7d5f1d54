"""Case files: Fortran namelists read by the Fortran core.

The core (``fortran/sph_case.f90``) owns the defaults, the validation and
the derived numbers; this module only passes a path and ``key=value``
overrides to it and turns its answer into a :class:`Case`.
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from . import _core

_api = _core.sph_api


class CaseError(ValueError):
    """A case file or an override was rejected; the message says which
    setting, the value given and what is accepted."""


def _text(raw: bytes | str) -> str:
    return (raw.decode() if isinstance(raw, bytes) else raw).rstrip()


def format_override(name: str, value: Any) -> str:
    """One ``key=value`` entry in the namelist syntax the core reads."""
    if isinstance(value, bool):
        text = ".true." if value else ".false."
    elif isinstance(value, (list, tuple)):
        # An empty list clears output_times (output_interval applies).
        text = ", ".join(repr(float(v)) for v in value)
    elif isinstance(value, float):
        text = repr(value)
    else:
        text = str(value)
    if "\n" in text or ";" in text:
        raise CaseError(f"setting {name} = {text!r} is not accepted: no newline or ';'")
    return f"{name}={text}"


@dataclass(frozen=True)
class Case:
    """A validated case: the file, the overrides, and what the core made of them.

    Attributes
    ----------
    path : str
        The case file ('' for the built-in defaults).
    overrides : tuple of str
        ``key=value`` entries applied after the file.
    settings : dict
        Every setting (namelist names) with its value.
    derived : dict
        Numbers derived by the core: dx, h, particle counts, V_ref, Re, the
        sound speed c, the time-step limits, the dt used, the output folder.
    report : str
        The lines both front ends print before a run.
    """

    path: str
    overrides: tuple[str, ...]
    settings: dict[str, Any] = field(repr=False)
    derived: dict[str, Any] = field(repr=False)
    report: str = field(repr=False)

    @property
    def spec(self) -> tuple[str, str]:
        """(path, overrides) as the core's API takes them."""
        return self.path, "\n".join(self.overrides)

    @property
    def name(self) -> str:
        return Path(self.path).stem if self.path else "case"

    def replace(self, **overrides: Any) -> Case:
        """A copy with more overrides (validated again by the core)."""
        return load_case(self.path or None, _base=self.overrides, **overrides)

    def __getattr__(self, name: str) -> Any:
        # Settings read as attributes: case.nx, case.body_force, ...
        settings = self.__dict__.get("settings", {})
        if name in settings:
            return settings[name]
        raise AttributeError(name)


def load_case(path: str | Path | None = None, *, _base: Iterable[str] = (),
              **overrides: Any) -> Case:
    """Read a namelist case file and apply overrides.

    Parameters
    ----------
    path : str or Path, optional
        The case file; None for the built-in defaults.
    **overrides
        Settings by their namelist names, e.g. ``nx=20, t_end=0.1``.

    Raises
    ------
    CaseError
        For a missing file, an unknown setting or a bad value.
    """
    entries = list(_base) + [format_override(k, v) for k, v in overrides.items()]
    return _load(str(path) if path is not None else "", entries)


def load_case_with_entries(path: str | Path | None, entries: Iterable[str]) -> Case:
    """Like :func:`load_case`, with overrides already as ``key=value`` text."""
    return _load(str(path) if path is not None else "", list(entries))


def _load(path: str, entries: list[str]) -> Case:
    for entry in entries:
        if "\n" in entry or ";" in entry:
            raise CaseError(f"override {entry!r} is not accepted: one key=value, no ';'")
    status, message, raw_json, report = _api.load_case(path, "\n".join(entries))
    if status != 0:
        raise CaseError(_text(message))
    data = json.loads(_text(raw_json))
    return Case(path=path, overrides=tuple(entries), settings=data["settings"],
                derived=data["derived"], report=_text(report))

