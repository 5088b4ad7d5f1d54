"""Reading a run's files back. The core writes them (``fortran/sph_output.f90``)
for both front ends; this module only reads."""

from __future__ import annotations

from pathlib import Path

import numpy as np

PROFILE_COLUMNS = ("t", "x", "y", "u", "v", "rho", "p", "u_exact")
STATE_COLUMNS = ("t", "x", "y", "u", "v", "rho", "p")


def read_profiles(path: Path) -> dict[float, dict[str, np.ndarray]]:
    """profiles.csv (from either front end) as {t: {column: array}}."""
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    out = {}
    for t in np.unique(data[:, 0]):
        rows = data[data[:, 0] == t]
        out[float(t)] = {name: rows[:, k] for k, name in enumerate(PROFILE_COLUMNS)}
    return out
