"""Regenerate the regression reference of tests/test_regression.py.

    .venv/bin/python scripts/make_reference.py

Runs tests/reference/small_mixed.nml through the Python API and writes
tests/reference/small_mixed_profiles.csv (t, y, u, v, rho of every fluid
particle at each output time). Do this only after a change that is meant to
change the numbers, say why in the commit message, and commit both.
"""

from pathlib import Path

import numpy as np
import sphchannel

REFERENCE = Path(__file__).resolve().parents[1] / "tests" / "reference"


def main() -> None:
    case = sphchannel.load_case(REFERENCE / "small_mixed.nml")
    result = sphchannel.run(case)
    rows = [np.column_stack([np.full(s.y.size, s.t), s.y, s.u, s.v, s.rho])
            for s in result.snapshots]
    np.savetxt(REFERENCE / "small_mixed_profiles.csv", np.vstack(rows), delimiter=",",
               fmt="%.17g", header="t,y,u,v,rho", comments="")
    print(f"wrote {REFERENCE / 'small_mixed_profiles.csv'}: {result.steps} steps, "
          f"errors {[round(100 * e['l2'], 4) for e in result.errors]} % L2")


if __name__ == "__main__":
    main()
