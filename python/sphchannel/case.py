"""Case files: Fortran namelists, read by the Fortran core.

The core (``fortran/sph_case*.f90``, with the settings table
``fortran/settings.toml``) owns the defaults, the validation and the derived
numbers. :func:`load_case` passes it a path and ``key=value`` overrides, once;
the :class:`Case` it returns holds the canonical text of every setting, and
every later call into the core passes that text, never the path: editing,
moving or deleting the file after :func:`load_case` changes nothing.
"""

from __future__ import annotations

import numbers
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from . import _native


class CaseError(ValueError):
    """A case file or an override was rejected; the message says which
    setting, the value given and what is accepted."""


def format_value(name: str, value: Any) -> str:
    """A setting's value in the namelist syntax the core reads.

    Python and NumPy numbers and booleans, strings (any characters but a
    newline; quotes are escaped) and sequences of numbers (``output_times``).
    """
    if isinstance(value, (bool, np.bool_)):
        return ".true." if value else ".false."
    if isinstance(value, numbers.Integral):
        return str(int(value))
    if isinstance(value, numbers.Real):
        return repr(float(value))
    if isinstance(value, (str, Path)):
        text = str(value)
        if "\n" in text or "\r" in text:
            raise CaseError(f"setting {name} = {text!r} is not accepted: expected one line")
        return "'" + text.replace("'", "''") + "'"
    if isinstance(value, (list, tuple, np.ndarray)):
        items = []
        for item in np.ravel(np.asarray(value, dtype=object)):
            if isinstance(item, (bool, np.bool_)) or not isinstance(item, numbers.Real):
                raise CaseError(f"setting {name} = {value!r} is not accepted: expected "
                                "a list of real numbers")
            items.append(repr(float(item)))
        return ", ".join(items)
    raise CaseError(f"setting {name} = {value!r} is not accepted: expected a number, "
                    "a logical, a text or a list of numbers")


def format_override(name: str, value: Any) -> str:
    """One ``key=value`` line."""
    return f"{name}={format_value(name, value)}"


@dataclass(frozen=True)
class Case:
    """A validated case: what the core made of a file and its overrides.

    Attributes
    ----------
    path : str
        The case file ('' for the built-in defaults); it names the case.
    settings : dict
        Every setting (namelist names) with its value.
    derived : dict
        Numbers derived by the core: dx, h, particle counts, V_ref, Re, the
        sound speed c, the time-step limits, the dt used, the output folder.
    report : str
        The lines both front ends print before a run.
    text : str
        Every setting as canonical ``key=value`` lines: what the core is given
        by every later call.
    """

    path: str
    settings: dict[str, Any] = field(repr=False)
    derived: dict[str, Any] = field(repr=False)
    report: str = field(repr=False)
    text: str = field(repr=False)

    @property
    def name(self) -> str:
        return Path(self.path).stem if self.path else "case"

    def replace(self, **overrides: Any) -> Case:
        """A copy with some settings changed (validated again by the core)."""
        return _load("", self.text + "".join(format_override(k, v) + "\n"
                                             for k, v in overrides.items()), self.path)

    def __getattr__(self, name: str) -> Any:
        # Settings read as attributes: case.nx, case.body_force, ...
        settings = self.__dict__.get("settings", {})
        if name in settings:
            return settings[name]
        raise AttributeError(name)


def load_case(path: str | Path | None = None, **overrides: Any) -> Case:
    """Read a namelist case file and apply overrides.

    Parameters
    ----------
    path : str or Path, optional
        The case file, or the name of a case shipped with the package
        (``"poiseuille_re0.1"``; a file of that name wins); None for the
        built-in defaults.
    **overrides
        Settings by their namelist names, e.g. ``nx=20, t_end=0.1``; numbers
        (NumPy's too), booleans, strings and lists of numbers.

    Raises
    ------
    CaseError
        For a missing file, an unknown setting or a bad value.
    """
    lines = "".join(format_override(k, v) + "\n" for k, v in overrides.items())
    return load_case_with_entries(path, [], lines)


def load_case_with_entries(path: str | Path | None, entries: Iterable[str],
                           extra: str = "") -> Case:
    """Like :func:`load_case`, with overrides as ``key=value`` text (the
    command line's ``--set``)."""
    from .cases import resolve_case

    text = ""
    for entry in entries:
        if "\n" in entry or "\r" in entry:
            raise CaseError(f"override {entry!r} is not accepted: one key=value a line")
        text += entry + "\n"
    path_text = str(resolve_case(path)) if path is not None else ""
    return _load(path_text, text + extra, path_text)


def _load(path: str, overrides: str, source: str) -> Case:
    status, n_reply = _native.api.case_load(_native.encode(path), _native.encode(overrides),
                                            _native.encode(source))
    if status != _native.STATUS_OK:
        raise CaseError(_native.reply(n_reply))
    data = _native.reply_json(n_reply)
    return Case(path=source, settings=data["settings"], derived=data["derived"],
                report=data["report"], text=data["text"])


def case_from_text(text: str, source: str = "") -> Case:
    """The case of canonical ``key=value`` text (a summary's settings, say)."""
    return _load("", text, source)


def settings_as_text(settings: Mapping[str, Any]) -> str:
    """Settings (a summary's, say) as ``key=value`` lines."""
    return "".join(format_override(k, v) + "\n" for k, v in settings.items())
