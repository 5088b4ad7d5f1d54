"""The Fortran executable and the Python front end run the same case file to
the same numbers (1e-12 relative, issue 2), write the same files and fields,
and the neighbour search and thread count do not change the results."""

import json

import numpy as np
import pytest
import sphchannel
from conftest import CASES, run_command
from sphchannel.output import PROFILE_COLUMNS, read_profiles

CASE = CASES / "couette_re0.1.nml"
SETTINGS = ["nx=16", "ny=32", "dt=5e-5", "t_end=0.02", "output_times=0.01"]


def python_cli(tmp_path, *extra, threads=2):
    import sys
    args = [sys.executable, "-m", "sphchannel", "run", str(CASE)]
    for entry in SETTINGS + list(extra):
        args += ["--set", entry]
    return run_command(args + ["--out", str(tmp_path)], threads=threads)


def fortran_cli(fortran, tmp_path, *extra, threads=2):
    args = [fortran, str(CASE)]
    for entry in SETTINGS + list(extra):
        args += ["--set", entry]
    return run_command(args + ["--out", str(tmp_path)], threads=threads)


@pytest.fixture(scope="module")
def both(tmp_path_factory):
    from conftest import fortran_executable
    py_dir, f_dir = tmp_path_factory.mktemp("py"), tmp_path_factory.mktemp("f")
    py_done = python_cli(py_dir)
    f_done = fortran_cli(fortran_executable(), f_dir)
    assert py_done.returncode == 0, py_done.stderr
    assert f_done.returncode == 0, f_done.stderr
    return py_dir, f_dir, py_done.stdout, f_done.stdout


def test_both_front_ends_give_the_same_particle_velocities(both):
    py_dir, f_dir, _, _ = both
    py, f = read_profiles(py_dir / "profiles.csv"), read_profiles(f_dir / "profiles.csv")
    assert sorted(py) == sorted(f) == pytest.approx([0.01, 0.02])
    for t in py:
        for column in PROFILE_COLUMNS:
            scale = np.max(np.abs(py[t][column])) or 1.0
            np.testing.assert_allclose(f[t][column], py[t][column], rtol=1e-12,
                                       atol=1e-12 * scale, err_msg=column)


def test_python_api_matches_the_executable(both):
    _, f_dir, _, _ = both
    case = sphchannel.load_case(CASE, nx=16, ny=32, dt=5e-5, t_end=0.02, output_times=[0.01])
    result = sphchannel.run(case)
    f = read_profiles(f_dir / "profiles.csv")
    for snap in result.snapshots:
        np.testing.assert_allclose(f[snap.t]["u"], snap.u, rtol=1e-12, atol=1e-16)
        np.testing.assert_allclose(f[snap.t]["v"], snap.v, rtol=1e-12, atol=1e-16)


def test_summaries_hold_the_same_fields_and_numbers(both):
    py_dir, f_dir, _, _ = both
    py = json.loads((py_dir / "summary.json").read_text())
    f = json.loads((f_dir / "summary.json").read_text())
    assert set(f) == set(py)
    assert (py["front_end"], f["front_end"]) == ("python", "fortran")
    for key in ("steps", "particles", "outcome", "settings", "derived"):
        assert f[key] == py[key], key
    for a, b in zip(py["snapshots"], f["snapshots"]):
        assert a.keys() == b.keys()
        for key in a:
            assert a[key] == pytest.approx(b[key], rel=1e-12, abs=1e-15), key
    assert (py_dir / "profiles.png").stat().st_size > 10_000


def test_both_print_the_derived_numbers_and_error_lines(both):
    _, _, py_out, f_out = both
    for out in (py_out, f_out):
        for expected in ("V_ref", "Re", "c = ", "h = ", "acoustic", "force", "viscous",
                         "particle-steps/s", "L2 =", "Linf ="):
            assert expected in out, expected
    lines = lambda out: [line for line in out.splitlines() if line.startswith("t = ")]
    assert lines(py_out) == lines(f_out)


def test_neighbour_search_does_not_change_the_numbers(tmp_path):
    # Sorted neighbour lists: all-pair and cell lists sum in the same order,
    # and pairs in the skin add exact zeros, so results are bit-identical.
    base = dict(nx=16, ny=32, dt=5e-5, t_end=0.005, output_times=[0.005])
    cell = sphchannel.run(sphchannel.load_case(CASE, **base)).snapshots[-1]
    pair = sphchannel.run(sphchannel.load_case(CASE, neighbour_search="all-pair",
                                               **base)).snapshots[-1]
    np.testing.assert_array_equal(cell.u, pair.u)
    np.testing.assert_array_equal(cell.rho, pair.rho)


def test_one_and_two_threads_give_bit_identical_particles(fortran, tmp_path):
    one, two = tmp_path / "one", tmp_path / "two"
    for folder, threads in ((one, 1), (two, 2)):
        done = fortran_cli(fortran, folder, threads=threads)
        assert done.returncode == 0, done.stderr
    assert (one / "profiles.csv").read_bytes() == (two / "profiles.csv").read_bytes()
