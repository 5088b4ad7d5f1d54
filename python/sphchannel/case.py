"""Case files: Fortran namelists, read by the Fortran core.

The core (``fortran/case/``, with the settings table
``fortran/tables/settings.toml``) owns the defaults, the validation and the derived
numbers. :func:`load_case` passes it a path and ``key=value`` overrides, once;
the :class:`Case` it returns holds the canonical text of every setting, and
every later call into the core passes that text, never the path: editing,
moving or deleting the file after :func:`load_case` changes nothing.
"""

from __future__ import annotations

import dataclasses
import numbers
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from . import _native
from .cases import resolve_case
from .errors import CaseError


def format_value(name: str, value: Any) -> str:
    """A setting's value in the namelist syntax the core reads.

    Python and NumPy numbers and booleans, strings (any characters but a
    newline; quotes are escaped), sequences of numbers (``output_times``)
    and of strings (``body_shape``).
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
            raise CaseError(f"setting {name} = {text!r} is not accepted: expected one line", "value")
        return "'" + text.replace("'", "''") + "'"
    if isinstance(value, (list, tuple, np.ndarray)):
        flat = list(np.ravel(np.asarray(value, dtype=object)))
        if flat and all(isinstance(item, (str, Path)) for item in flat):
            return ", ".join(format_value(name, str(item)) for item in flat)   # body_shape
        items = []
        for item in flat:
            if isinstance(item, (bool, np.bool_)) or not isinstance(item, numbers.Real):
                raise CaseError(f"setting {name} = {value!r} is not accepted: expected "
                                "a list of real numbers or a list of texts", "value")
            items.append(repr(float(item)))
        return ", ".join(items)
    raise CaseError(f"setting {name} = {value!r} is not accepted: expected a number, "
                    "a logical, a text or a list of numbers", "value")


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
    overrides : tuple of str
        The ``key=value`` overrides applied to the file, in order (what
        makes this case differ from the file).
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
    checkpoint : str
        The checkpoint the case was read from (:func:`load_restart`), which
        :func:`sphchannel.run` continues from; '' for a case from a file.
    solids : list of dict
        The solids: the walls (none with periodic_y), then the bodies, each
        {"id", "name", "kind" (its particles' kind in the VTK files),
        "shape", "area", "moment" (the polar second moment of area about the
        reference point), "reference_point", "outline": {"x", "y"}} (a
        body's closed outline counter-clockwise, a wall's line over the
        period; both at t = 0), and a body's "motion" ({"u", "v", "spin",
        "amplitude_x", "amplitude_y", "amplitude_angle", "frequency",
        "phase"}, the settings of &bodies), as the core makes them
        (``fortran/physics/sph_shapes.f90``, ``sph_solids.f90``).
    """

    path: str
    settings: dict[str, Any] = field(repr=False)
    derived: dict[str, Any] = field(repr=False)
    report: str = field(repr=False)
    text: str = field(repr=False)
    overrides: tuple[str, ...] = ()
    checkpoint: str = ""
    solids: list[dict[str, Any]] = field(default_factory=list, repr=False)

    @property
    def name(self) -> str:
        """The case file's name without its suffix ('case' for the defaults)."""
        return Path(self.path).stem if self.path else "case"

    def __repr__(self) -> str:
        changed = ", ".join(self.overrides)
        return (f"Case({self.path or 'defaults'!r}, {self.derived['n_fluid']} fluid particles "
                f"({self.settings['nx']} x {self.settings['ny']}), t_end = "
                f"{self.settings['t_end']:g} s" + (f", overrides: {changed}" if changed else "")
                + ")")

    def replace(self, **overrides: Any) -> Case:
        """A copy with some settings changed (validated again by the core)."""
        lines = tuple(format_override(k, v) for k, v in overrides.items())
        case = _load("", self.text + "".join(line + "\n" for line in lines), self.path)
        return dataclasses.replace(case, overrides=self.overrides + lines,
                                   checkpoint=self.checkpoint)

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
        built-in defaults (``sphchannel settings`` lists them). The defaults
        drive no flow (body_force, u_bottom and u_top are 0), so without a
        file give a drive: ``load_case(body_force=1e-4)``.
    **overrides
        Settings by their namelist names, e.g. ``nx=20, t_end=0.1``; numbers
        (NumPy's too), booleans, strings and lists of numbers.

    Raises
    ------
    CaseError
        For a missing file, an unknown setting or a bad value.

    Examples
    --------
    >>> case = load_case("poiseuille_re0.1", nx=20, ny=40, t_end=0.1)
    >>> case.derived["reynolds"], case.derived["n_fluid"]
    (0.1..., 800)
    >>> load_case("poiseuille_re0.1", h_factor=9)
    Traceback (most recent call last):
    ...
    sphchannel.errors.CaseError: setting h_factor = 9 is not accepted: expected a number in [0, 4] (smoothing length h / dx, 0.5 to 4; ...)
    """
    return load_case_with_entries(path, [format_override(k, v) for k, v in overrides.items()])


def load_case_with_entries(path: str | Path | None, entries: Iterable[str]) -> Case:
    """Like :func:`load_case`, with overrides as ``key=value`` text (the
    command line's ``--set``)."""
    lines = _override_lines(entries)
    path_text = str(resolve_case(path)) if path is not None else ""
    case = _load(path_text, "".join(line + "\n" for line in lines), path_text)
    return dataclasses.replace(case, overrides=lines)


def load_restart(checkpoint: str | Path, **overrides: Any) -> Case:
    """The case of a checkpoint: the settings it was run with (it carries
    them), with overrides of the settings a restart may change (t_end, the
    output settings, checkpoint_interval, steady_tol, skin_factor, the
    blow-up settings).
    ``sphchannel.run(case, out=...)`` continues it from the checkpoint
    (the command line writes into the checkpoint's folder unless --out says
    otherwise).

    Raises
    ------
    CaseError
        For a checkpoint that cannot be read, or an override a restart may
        not make.
    """
    return load_restart_with_entries(checkpoint, [format_override(k, v)
                                                  for k, v in overrides.items()])


def load_restart_with_entries(checkpoint: str | Path, entries: Iterable[str]) -> Case:
    """Like :func:`load_restart`, with overrides as ``key=value`` text."""
    lines = _override_lines(entries)
    status, n_reply = _native.api.case_load_restart(
        _native.encode(str(checkpoint)), _native.encode("".join(line + "\n" for line in lines)))
    if status != _native.STATUS_OK:
        raise _native.refusal(status, n_reply)
    return dataclasses.replace(_case_of_reply(n_reply), overrides=lines,
                               checkpoint=str(checkpoint))


def _override_lines(entries: Iterable[str]) -> tuple[str, ...]:
    lines = tuple(entries)
    for entry in lines:
        if "\n" in entry or "\r" in entry:
            raise CaseError(f"override {entry!r} is not accepted: one key=value a line", "syntax")
    return lines


def _load(path: str, overrides: str, source: str) -> Case:
    status, n_reply = _native.api.case_load(_native.encode(path), _native.encode(overrides),
                                            _native.encode(source))
    if status != _native.STATUS_OK:
        raise _native.refusal(status, n_reply)
    return _case_of_reply(n_reply)


def _case_of_reply(n_reply: int) -> Case:
    data = _native.reply_json(n_reply)
    return Case(path=data["source"], settings=data["settings"], derived=data["derived"],
                report=data["report"], text=data["text"], solids=data["solids"])


def case_from_text(text: str, source: str = "") -> Case:
    """The case of canonical ``key=value`` text (a summary's settings, say)."""
    return _load("", text, source)


def settings_as_text(settings: Mapping[str, Any]) -> str:
    """Settings (a summary's, say) as ``key=value`` lines."""
    return "".join(format_override(k, v) + "\n" for k, v in settings.items())
