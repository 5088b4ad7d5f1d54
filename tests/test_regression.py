"""Regression against the references committed in tests/reference/.

Each reference of references.toml (the paper's four cases, a body array
periodic across y, a cylinder between walls, shifting at Re 100, the mirror
rule, kdk and its restart, and a mixed drive of both walls and a body force)
is run through both front ends and held to two tiers (tests/references.py):

- the **rounding tier**, ROUNDING_TIER = 1e-12 in units of dx, V_ref, rho0
  and rho0 c^2 (the flow rate in V_ref height, the body forces in the
  reference's drag): what a build with fused multiply-adds and the portable
  build differ by, measured at 4.3e-14 at most on these runs;
- the **accuracy tier**, ACCURACY_TIER = 5 %: each error against the exact
  solution (L2 and Linf at every snapshot), against Sangani & Acrivos (the
  array's K) or against the finite-element flow (the channel's cylinder:
  mean speed, drag, the walls' friction) within 5 % of the reference's own.

A change that is meant to move the numbers stays within the accuracy tier,
says by how much and why, and regenerates the references in the same commit
(`python scripts/make_reference.py`, which refuses a reference that leaves
the accuracy tier).
"""

import json

import numpy as np
import pytest
import sphchannel
from conftest import run_command
from references import (
    ACCURACY_TIER,
    ROUNDING_TIER,
    accuracy_errors,
    deviations,
    load_reference,
    reference_case,
    references,
    snapshot_rows,
    stored,
)
from sphchannel.case import format_override
from sphchannel.output import read_profiles

TABLE = references()


def written_rows(entry: dict, case, folder) -> tuple[np.ndarray, list[dict]]:
    """The stored rows of a run's profiles.csv, and its summary's records."""
    profiles = read_profiles(folder / "profiles.csv")
    rows = np.vstack([stored(entry, case, np.column_stack(
        [p["t"], p["x"], p["y"], p["u"], p["v"], p["rho"], p["p"]])) for p in profiles.values()])
    return rows, json.loads((folder / "summary.json").read_text())["snapshots"]


def assert_within_the_tiers(name: str, case, rows: np.ndarray, records: list[dict]) -> None:
    reference_rows, reference_records = load_reference(name)
    worst = deviations(case, rows, records, reference_rows, reference_records)
    beyond = {k: v for k, v in worst.items() if not v <= ROUNDING_TIER}
    assert not beyond, f"{name}: beyond the rounding tier {ROUNDING_TIER:g}: {beyond}"
    now, then = accuracy_errors(case, records), accuracy_errors(case, reference_records)
    for key, error in then.items():
        assert abs(now[key] - error) <= ACCURACY_TIER * abs(error), (name, key, now[key], error)


@pytest.mark.parametrize("name", TABLE)
def test_the_python_api_reproduces_the_reference(name):
    entry = TABLE[name]
    case = reference_case(entry)
    result = sphchannel.run(case)
    assert_within_the_tiers(name, case, snapshot_rows(entry, case, result.snapshots),
                            result.measures)


@pytest.mark.parametrize("name", TABLE)
def test_the_fortran_executable_reproduces_the_reference(fortran, tmp_path, name):
    entry = TABLE[name]
    case = reference_case(entry)
    sets = [a for k, v in entry.get("set", {}).items() for a in ("--set", format_override(k, v))]
    done = run_command([fortran, str(case.path), *sets, "--out", str(tmp_path)])
    assert done.returncode == 0, done.stderr
    assert_within_the_tiers(name, case, *written_rows(entry, case, tmp_path))


@pytest.mark.parametrize("name", [n for n in TABLE if "restart_at" in TABLE[n]])
def test_a_run_stopped_and_restarted_reproduces_the_reference(tmp_path, name):
    """The run stopped at restart_at (its checkpoint) and continued from it:
    the files of the continued run hold the whole record from t = 0."""
    entry = TABLE[name]
    case = reference_case(entry)
    sphchannel.run(case.replace(t_end=entry["restart_at"]), out=tmp_path)
    continued = sphchannel.load_restart(tmp_path / "checkpoint.sphc",
                                        t_end=case.settings["t_end"])
    result = sphchannel.run(continued, out=tmp_path)
    assert result.start_step > 0
    assert_within_the_tiers(name, case, *written_rows(entry, case, tmp_path))
