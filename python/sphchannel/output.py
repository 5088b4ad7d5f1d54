"""Output files: summary.json, profiles.csv, and on a blow-up diagnosis.json
and last_good_state.csv. The Fortran executable writes the same files with
the same columns and fields. Each file is written under a temporary name
and renamed, so no half-written file is left behind."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from .runner import Result, Snapshot, exact_profile

PROFILE_COLUMNS = ("t", "x", "y", "u", "v", "rho", "p", "u_exact")
STATE_COLUMNS = ("t", "x", "y", "u", "v", "rho", "p")


def _replace_atomically(path: Path, write) -> None:
    part = path.with_name(path.name + ".part")
    with open(part, "w", encoding="utf-8") as stream:
        write(stream)
    os.replace(part, path)


def remove_stale(folder: Path, *names: str) -> None:
    """Remove files an earlier run left that this run's outcome does not write."""
    for name in names:
        (folder / name).unlink(missing_ok=True)


def summary(result: Result, threads: int) -> dict[str, Any]:
    case = result.case
    return {
        "front_end": "python",
        "case": case.path,
        "outcome": result.outcome,
        "steps": result.steps,
        "particles": case.derived["n_total"],
        "threads": threads,
        "wall_seconds": result.wall_seconds,
        "particle_steps_per_second": result.particle_steps_per_second,
        "snapshots": result.errors,
        "settings": case.settings,
        "derived": case.derived,
    }


def write_summary(folder: Path, result: Result, threads: int, **extra: Any) -> None:
    data = summary(result, threads) | extra
    _replace_atomically(folder / "summary.json",
                        lambda s: json.dump(data, s, indent=1, allow_nan=False))


def write_profiles(folder: Path, result: Result) -> None:
    def write(stream):
        stream.write(",".join(PROFILE_COLUMNS) + "\n")
        for snap in result.snapshots:
            table = np.column_stack([np.full(snap.x.size, snap.t), snap.x, snap.y, snap.u,
                                     snap.v, snap.rho, snap.p,
                                     exact_profile(result.case, snap)])
            np.savetxt(stream, table, delimiter=",", fmt="%.17g")
    _replace_atomically(folder / "profiles.csv", write)


def write_state(folder: Path, snap: Snapshot, name: str = "last_good_state.csv") -> None:
    def write(stream):
        stream.write(",".join(STATE_COLUMNS) + "\n")
        table = np.column_stack([np.full(snap.x.size, snap.t), snap.x, snap.y, snap.u,
                                 snap.v, snap.rho, snap.p])
        np.savetxt(stream, table, delimiter=",", fmt="%.17g")
    _replace_atomically(folder / name, write)


def write_diagnosis(folder: Path, diagnosis: dict[str, Any]) -> None:
    _replace_atomically(folder / "diagnosis.json",
                        lambda s: json.dump(diagnosis, s, indent=1))


def read_profiles(path: Path) -> dict[float, dict[str, np.ndarray]]:
    """profiles.csv (from either front end) as {t: {column: array}}."""
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    out = {}
    for t in np.unique(data[:, 0]):
        rows = data[data[:, 0] == t]
        out[float(t)] = {name: rows[:, k] for k, name in enumerate(PROFILE_COLUMNS)}
    return out
