"""Regression against reference output committed in tests/reference/.

small_mixed.nml (12 x 24 particles, 300 steps, body force and both walls
moving) is run through both front ends and compared with
small_mixed_profiles.csv. When a change is meant to alter the numbers,
regenerate the reference with `python scripts/make_reference.py`, say why in
the commit, and commit both files.

Tolerance 1e-10 of V_ref: the reference holds 17 significant digits; other
compilers or -march=native (FMA) change rounding at 1e-16 per operation,
which 300 steps of a diffusive (damping) scheme do not grow past ~1e-13.
Any change of the physics or numerics moves the values by far more.
"""

import numpy as np
import pytest
import sphchannel
from conftest import ROOT, run_command
from sphchannel.output import read_profiles

REFERENCE = ROOT / "tests" / "reference"
CASE = REFERENCE / "small_mixed.nml"


@pytest.fixture(scope="module")
def reference():
    data = np.loadtxt(REFERENCE / "small_mixed_profiles.csv", delimiter=",", skiprows=1)
    return {float(t): data[data[:, 0] == t] for t in np.unique(data[:, 0])}


@pytest.fixture(scope="module")
def v_ref():
    return sphchannel.load_case(CASE).derived["v_ref"]


def test_python_api_reproduces_the_reference(reference, v_ref):
    result = sphchannel.run(sphchannel.load_case(CASE))
    assert [s.t for s in result.snapshots] == pytest.approx(sorted(reference))
    for snap in result.snapshots:
        ref = reference[min(reference, key=lambda t: abs(t - snap.t))]
        np.testing.assert_allclose(snap.y, ref[:, 1], rtol=0, atol=1e-10 * ref[:, 1].max())
        np.testing.assert_allclose(snap.u, ref[:, 2], rtol=0, atol=1e-10 * v_ref)
        np.testing.assert_allclose(snap.v, ref[:, 3], rtol=0, atol=1e-10 * v_ref)
        np.testing.assert_allclose(snap.rho, ref[:, 4], rtol=1e-13)


def test_fortran_executable_reproduces_the_reference(fortran, tmp_path, reference, v_ref):
    done = run_command([fortran, str(CASE), "--out", str(tmp_path)])
    assert done.returncode == 0, done.stderr
    profiles = read_profiles(tmp_path / "profiles.csv")
    assert sorted(profiles) == pytest.approx(sorted(reference))
    for t, columns in profiles.items():
        ref = reference[min(reference, key=lambda r: abs(r - t))]
        np.testing.assert_allclose(columns["u"], ref[:, 2], rtol=0, atol=1e-10 * v_ref)
        np.testing.assert_allclose(columns["v"], ref[:, 3], rtol=0, atol=1e-10 * v_ref)
        np.testing.assert_allclose(columns["rho"], ref[:, 4], rtol=1e-13)
