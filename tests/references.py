"""The regression references of tests/reference/ (references.toml): their
cases, the particles each keeps, and how far a run lies from one. Shared by
tests/test_regression.py and scripts/make_reference.py, which writes them."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import sphchannel

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

ROOT = Path(__file__).resolve().parents[1]
REFERENCE = ROOT / "tests" / "reference"
#: The columns of NAME.csv.
COLUMNS = ("t", "x", "y", "u", "v", "rho", "p")


def references() -> dict[str, dict]:
    """The table of tests/reference/references.toml, by name."""
    return tomllib.loads((REFERENCE / "references.toml").read_text())


def reference_case(entry: dict) -> sphchannel.Case:
    return sphchannel.load_case(ROOT / entry["case"], **entry.get("set", {}))


def stored(entry: dict, case: sphchannel.Case, rows: np.ndarray) -> np.ndarray:
    """The rows a reference keeps of a snapshot's fluid particles (one a
    row): all, or for a scene invariant along x the first column (the fluid
    is laid out row by row, nx a row: every nx-th particle)."""
    return rows[:: case.settings["nx"]] if entry["stored"] == "first column" else rows


def snapshot_rows(entry: dict, case: sphchannel.Case, snapshots) -> np.ndarray:
    """t, x, y, u, v, rho, p of the stored particles of each snapshot."""
    return np.vstack([stored(entry, case, np.column_stack(
        [np.full(s.x.size, s.t), s.x, s.y, s.u, s.v, s.rho, s.p])) for s in snapshots])


def load_reference(name: str) -> tuple[np.ndarray, list[dict]]:
    """NAME.csv's rows and NAME.json's snapshot records."""
    rows = np.loadtxt(REFERENCE / f"{name}.csv", delimiter=",", skiprows=1, ndmin=2)
    return rows, json.loads((REFERENCE / f"{name}.json").read_text())["records"]


def deviations(case: sphchannel.Case, rows: np.ndarray, records: list[dict],
               reference_rows: np.ndarray, reference_records: list[dict]) -> dict[str, float]:
    """The largest differences from a reference in the rounding tier's
    units: x and y over dx, u and v over V_ref, rho and p over rho0 and
    rho0 c^2; the flow rate over V_ref height; the forces on the solids
    (the bodies' and the walls') over the largest of them in the reference,
    and K over its own value."""
    if rows.shape != reference_rows.shape:
        raise AssertionError(f"{rows.shape[0]} rows against the reference's "
                             f"{reference_rows.shape[0]}")
    d = case.derived
    rho0 = case.settings["rho0"]
    scale = {"t": d["dt"], "x": d["dx"], "y": d["dx"], "u": d["v_ref"], "v": d["v_ref"],
             "rho": rho0, "p": rho0 * d["c"] ** 2}
    worst = {name: float(np.max(np.abs(rows[:, k] - reference_rows[:, k]))) / scale[name]
             for k, name in enumerate(COLUMNS)}

    def values(measure, of):
        return np.array([np.nan if r[measure] is None else r[measure] for r in of], dtype=float)

    forces = ("body_forces", "wall_friction_bottom", "wall_friction_top")
    force_unit = max((np.nanmax(np.abs(values(m, reference_records)), initial=0.0)
                      for m in forces), default=0.0)
    units = {"flow_rate": d["v_ref"] * case.settings["height"],
             "drag_coefficient": abs(reference_records[-1]["drag_coefficient"] or 0.0)}
    for measure in ("flow_rate", "drag_coefficient") + forces:
        now, then = values(measure, records), values(measure, reference_records)
        if now.shape != then.shape:
            raise AssertionError(f"{measure}: {now.shape} against the reference's {then.shape}")
        if np.all(np.isnan(then)) and np.all(np.isnan(now)):
            continue
        worst[measure] = float(np.max(np.abs(now - then)) / units.get(measure, force_unit))
    return worst


#: The rounding tier, in deviations()'s units: what a build with fused
#: multiply-adds (-ffp-contract=fast -march=native) and the portable build
#: differ by, measured on every reference at 4.3e-14 at most (the shifted
#: Re 100 run's v; 1e-14 or less without shifting), with room for longer
#: runs: a change of the physics or numerics moves these by far more.
ROUNDING_TIER = 1.0e-12

#: The accuracy tier: each error against the exact (or finite-element, or
#: published) solution, accuracy_errors(), within this fraction of the
#: reference's own. A change may move results within it when its note says
#: by how much and why, regenerating the references in the same commit.
ACCURACY_TIER = 0.05

#: Sangani & Acrivos (1982), K of a square array at phi = 0.1.
ARRAY_K = {0.1: 24.83}
#: The finite-element Stokes flow past the channel's cylinder (geometry B of
#: benchmarks/fem_reference.py) at F = 1e-3 m/s^2.
CHANNEL_FEM = json.loads((ROOT / "benchmarks" / "results" / "fem_reference.json")
                         .read_text())["channel"]["geometries"]["B"]["stokes"]["reference"][
                             "at_F=1e-3"]


def accuracy_errors(case: sphchannel.Case, records: list[dict]) -> dict[str, float]:
    """The errors the accuracy tier holds: for a flow with an exact
    solution, L2 and Linf over V_ref at every snapshot; for a body, at the
    last snapshot, K of an array against Sangani & Acrivos, or the mean
    speed, the drag and the walls' friction of the channel's cylinder against
    the finite-element flow (relative errors)."""
    if records[0]["l2"] is not None:
        return {f"{norm} at t = {r['t_output']:g}": r[norm] for r in records
                for norm in ("l2", "linf")}
    last = records[-1]
    if last["drag_coefficient"] is not None:
        phi = case.derived["solid_fraction"]
        exact = ARRAY_K[round(phi, 6)]
        return {"K": last["drag_coefficient"] / exact - 1}
    mean_speed = last["flow_rate"] / case.settings["height"]
    return {"U": mean_speed / CHANNEL_FEM["U"] - 1,
            "drag": last["body_forces"][0][0] / CHANNEL_FEM["drag"] - 1,
            "wall_bottom": last["wall_friction_bottom"] / CHANNEL_FEM["wall_bottom_x"] - 1,
            "wall_top": last["wall_friction_top"] / CHANNEL_FEM["wall_top_x"] - 1}
