"""The sweep file: its points read and each validated by the core before
any runs (``sphchannel sweep --help``; the user guide, "Sweeps").

A sweep file names a case and the settings to vary::

    case = "poiseuille_re0.1.nml"     # relative to the sweep file, or a shipped case
    workers = 2                       # optional; --workers wins
    [set]                             # overrides for every point
    t_end = 0.1
    [grid]                            # the Cartesian product of these lists
    kernel = ["quintic", "wendland"]
    resolution = [0.5, 1, 2]          # a factor on the case's nx and ny
    [[points]]                        # and/or explicit points, each a table
    label = "wide kernel"             # optional: a name, a column of sweep.csv
    h_factor = 1.3
    [quick]                           # overrides with --quick
    t_end = 0.01

Every point is ``set``, then one combination of the grid, then one of the
``points`` (the product of the two when both are given); ``case`` and
``label`` may also be grid axes or a point's keys. Each is validated by the core before any
runs. A point's id is a hash of its validated settings (the output folder
left out), so a sweep started again skips what it has done.
"""

from __future__ import annotations

import hashlib
import itertools
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .case import Case, load_case
from .errors import CaseError

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

#: Top-level keys of a sweep file.
SWEEP_KEYS = {"case", "workers", "set", "grid", "points", "quick"}

class SweepError(ValueError):
    """A sweep file or one of its points was rejected, or its results folder
    cannot be written; the message says what."""


@dataclass(frozen=True)
class Point:
    """One validated point: its id, the settings it sets (the sweep's
    columns) and the case the core made of them."""

    id: str
    swept: dict[str, Any]
    case: Case


@dataclass
class Sweep:
    """A sweep file read and every point validated."""

    path: Path
    text: str
    points: list[Point]
    invalid: list[tuple[dict[str, Any], str]]
    workers: int | None
    columns: list[str]                       # the swept settings, in file order


def point_id(case: Case) -> str:
    """12 hex digits of the SHA-256 of the canonical settings, the output
    folder left out."""
    text = "".join(line + "\n" for line in case.text.splitlines()
                   if not line.startswith("output_dir="))
    return hashlib.sha256(text.encode()).hexdigest()[:12]


def _as_list(name: str, value: Any) -> list:
    if not isinstance(value, list) or not value:
        raise SweepError(f"grid.{name} = {value!r} is not accepted: expected a non-empty list")
    return value


def load_sweep(path: str | Path, quick: bool = False) -> Sweep:
    """Read a sweep file and validate every point with the core.

    Raises
    ------
    SweepError
        For a file that cannot be read or parsed, or a key it does not know.
        Points the core refuses are listed in ``Sweep.invalid``.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
        data = tomllib.loads(text)
    except OSError as error:
        raise SweepError(f"sweep file {path} cannot be read ({error.strerror or error})") \
            from error
    except tomllib.TOMLDecodeError as error:
        raise SweepError(f"sweep file {path} is not valid TOML: {error}") from error
    unknown = sorted(set(data) - SWEEP_KEYS)
    if unknown:
        raise SweepError(f"sweep file {path}: key {unknown[0]} is not accepted: expected "
                         + ", ".join(sorted(SWEEP_KEYS)))
    for name in ("set", "grid", "quick"):
        if not isinstance(data.get(name, {}), dict):
            raise SweepError(f"sweep file {path}: {name} must be a table")
    workers = data.get("workers")
    if workers is not None and (not isinstance(workers, int) or workers < 1):
        raise SweepError(f"sweep file {path}: workers = {workers!r} is not accepted: "
                         "expected an integer >= 1")
    explicit = data.get("points", [{}])
    if not isinstance(explicit, list) or not all(isinstance(p, dict) for p in explicit):
        raise SweepError(f"sweep file {path}: points must be an array of tables ([[points]])")
    grid = {name: _as_list(name, values) for name, values in data.get("grid", {}).items()}
    base = dict(data.get("set", {}))
    quick_settings = dict(data.get("quick", {})) if quick else {}
    if "case" not in data and "case" not in grid and not all("case" in p for p in explicit):
        raise SweepError(f"sweep file {path}: case is missing: expected the case file to sweep")
    combos = [dict(zip(grid, values)) for values in itertools.product(*grid.values())]
    columns = list(dict.fromkeys([*grid, *(k for p in explicit for k in p)]))
    points, invalid = [], []
    for combo, extra in itertools.product(combos, explicit):
        swept = combo | extra
        # --quick's overrides win: they shorten every point alike.
        settings = base | swept | quick_settings
        case_file = settings.pop("case", data.get("case"))
        settings.pop("label", None)            # a name for the point, not a setting
        try:
            case = _point_case(path.parent, case_file, settings)
        except CaseError as error:
            invalid.append((swept, str(error)))
            continue
        points.append(Point(id=point_id(case), swept=swept, case=case))
    return Sweep(path=path, text=text, points=points, invalid=invalid, workers=workers,
                 columns=columns)


def _point_case(folder: Path, case_file: Any, settings: dict) -> Case:
    if not isinstance(case_file, str):
        raise CaseError(f"case = {case_file!r} is not accepted: expected a case file name", "value")
    local = folder / case_file
    source = local if local.exists() else case_file       # else a shipped case
    resolution = settings.pop("resolution", None)
    if resolution is not None:
        # A factor on nx and ny (the case's, or the point's own), so that
        # the particles stay square.
        base = load_case(source, **{k: v for k, v in settings.items()
                                    if k in ("nx", "ny", "length", "height")})
        if not isinstance(resolution, (int, float)) or isinstance(resolution, bool) \
                or resolution <= 0:
            raise CaseError(f"setting resolution = {resolution!r} is not accepted: "
                            "expected a factor > 0 on nx and ny", "value")
        for name in ("nx", "ny"):
            scaled = base.settings[name] * resolution
            if abs(scaled - round(scaled)) > 1e-9 or round(scaled) < 1:
                raise CaseError(f"setting resolution = {resolution!r} is not accepted: "
                                f"{name} = {base.settings[name]} x {resolution} = {scaled:g} "
                                "is not a whole number of particles", "value")
            settings[name] = round(scaled)
    return load_case(source, **settings)
