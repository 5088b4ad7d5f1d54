"""Regenerate the regression references of tests/test_regression.py.

    .venv/bin/python scripts/make_reference.py [NAME ...]
    .venv/bin/python scripts/make_reference.py --check [NAME ...]

Runs each reference of tests/reference/references.toml (all, or those
named) through the Python API and writes tests/reference/NAME.csv (t, x, y,
u, v, rho, p of the fluid particles it keeps at each output time) and
NAME.json (the snapshot records: errors, flow rate, body forces). Do this
only after a change that is meant to move the numbers, within the accuracy
tier of tests/test_regression.py (say by how much and why in the commit),
and commit the files with the change. A reference whose errors left the
accuracy tier is not written (--new writes one that has no committed
reference yet).

--check writes nothing: it prints how far this build's runs lie from the
committed references, in the units of the rounding tier (tests/references.py,
deviations). Run from a build with fused multiply-adds and from the
portable build, it measures the rounding tier.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import sphchannel

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from references import (
    ACCURACY_TIER,
    COLUMNS,
    REFERENCE,
    accuracy_errors,
    deviations,
    load_reference,
    reference_case,
    references,
    snapshot_rows,
)


def beyond_the_accuracy_tier(case, records: list[dict], reference: list[dict]) -> dict:
    """The errors of records that left the accuracy tier of the reference's,
    as {name: (now, reference)}."""
    now, then = accuracy_errors(case, records), accuracy_errors(case, reference)
    return {key: (now[key], error) for key, error in then.items()
            if not abs(now[key] - error) <= ACCURACY_TIER * abs(error)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("names", nargs="*", help="references to make (default: all)")
    parser.add_argument("--check", action="store_true",
                        help="compare with the committed references, write nothing")
    parser.add_argument("--new", action="store_true",
                        help="write a reference that has no committed one to hold to")
    args = parser.parse_args()
    table = references()
    for name in args.names or table:
        entry = table[name]
        case = reference_case(entry)
        result = sphchannel.run(case)
        rows = snapshot_rows(entry, case, result.snapshots)
        if args.check:
            worst = deviations(case, rows, result.measures, *load_reference(name))
            print(f"{name:20s} " + "  ".join(f"{k} {v:.1e}" for k, v in worst.items()))
            continue
        if not args.new or (REFERENCE / f"{name}.json").exists():
            moved = beyond_the_accuracy_tier(case, result.measures, load_reference(name)[1])
            if moved:
                sys.exit(f"{name}: not written, beyond the accuracy tier "
                         f"({ACCURACY_TIER:g} of the reference's errors): {moved}")
        np.savetxt(REFERENCE / f"{name}.csv", rows, delimiter=",", fmt="%.17g",
                   header=",".join(COLUMNS), comments="")
        (REFERENCE / f"{name}.json").write_text(json.dumps(
            {"case": entry["case"], "set": entry.get("set", {}), "records": result.measures},
            indent=1) + "\n")
        print(f"wrote {name}: {len(result.measures)} snapshots, {rows.shape[0]} rows")


if __name__ == "__main__":
    main()
