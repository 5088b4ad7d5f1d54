"""The Fortran executable and the Python front end run a case through the
same core driver and the same writers: their profiles.csv are the same
bytes, their summary.json the same but for the front end's name and the
timing fields. Also the neighbour search and the thread count do not change
the results, and JSON stays valid whatever the folder is called."""

import json
import sys

import numpy as np
import pytest
import sphchannel
from conftest import CASES, fortran_executable, run_command
from sphchannel.output import read_profiles

CASE = CASES / "couette_re0.1.nml"
SETTINGS = ["nx=16", "ny=32", "dt=5e-5", "t_end=0.02", "output_times=0.01"]
TIMING = {"front_end", "wall_seconds", "write_seconds", "particle_steps_per_second"}


def cli(front, out, *extra, threads=2, case=CASE):
    head = ([fortran_executable(), str(case)] if front == "fortran"
            else [sys.executable, "-m", "sphchannel", "run", str(case)])
    args = head + [a for entry in SETTINGS + list(extra) for a in ("--set", entry)]
    return run_command(args + ["--out", str(out)], threads=threads)


@pytest.fixture(scope="module")
def both(tmp_path_factory):
    dirs = {}
    for front in ("python", "fortran"):
        dirs[front] = tmp_path_factory.mktemp(front)
        done = cli(front, dirs[front])
        assert done.returncode == 0, done.stderr
        dirs[front + "_stdout"] = done.stdout
    return dirs


def test_both_front_ends_write_the_same_profiles_bytes(both):
    python = (both["python"] / "profiles.csv").read_bytes()
    assert python == (both["fortran"] / "profiles.csv").read_bytes()
    profiles = read_profiles(both["python"] / "profiles.csv")
    assert sorted(profiles) == pytest.approx([0.01, 0.02])


def test_summaries_are_equal_but_for_front_end_and_timing(both):
    py = json.loads((both["python"] / "summary.json").read_text())
    f = json.loads((both["fortran"] / "summary.json").read_text())
    assert (py["front_end"], f["front_end"]) == ("python", "fortran")
    # The checkpoint's path names each run's own folder.
    assert py["checkpoint"] == str(both["python"] / "checkpoint.sphc")
    assert f["checkpoint"] == str(both["fortran"] / "checkpoint.sphc")
    same = TIMING | {"checkpoint"}
    assert {k: v for k, v in py.items() if k not in same} == \
        {k: v for k, v in f.items() if k not in same}
    assert py["build"]["version"] == sphchannel.__version__
    for key in ("version", "commit", "native", "compiler", "cpu", "threads"):
        assert key in py["build"]
    assert (both["python"] / "profiles.png").stat().st_size > 10_000


def test_python_api_gives_the_executables_numbers(both):
    case = sphchannel.load_case(CASE, nx=16, ny=32, dt=5e-5, t_end=0.02, output_times=[0.01])
    result = sphchannel.run(case)
    profiles = read_profiles(both["fortran"] / "profiles.csv")
    for snap in result.snapshots:
        # 17 significant digits in the file: the same doubles.
        np.testing.assert_array_equal(profiles[snap.t]["u"], snap.u)
        np.testing.assert_array_equal(profiles[snap.t]["rho"], snap.rho)


def test_both_print_the_same_report_and_lines(both):
    py, f = both["python_stdout"], both["fortran_stdout"]
    for expected in ("V_ref", "Re", "c = ", "h = ", "acoustic", "force", "viscous",
                     "particle-steps/s", "L2 =", "Linf ="):
        assert expected in py and expected in f, expected
    same = lambda out: [line for line in out.splitlines()
                        if not line.startswith(("wall time", "wrote"))]
    assert same(py) == same(f)


@pytest.mark.parametrize("front", [pytest.param("python", marks=pytest.mark.slow), "fortran"])
def test_json_is_valid_whatever_the_folder_is_called(tmp_path, front):
    out = tmp_path / 'odd "name" \\ with é'
    case = tmp_path / 'case "x" é.nml'
    case.write_bytes(CASE.read_bytes())
    done = cli(front, out, "dt=8e-4", "allow_unstable=.true.", "max_speed_factor=2",
               "check_interval=1", case=case)
    assert done.returncode == 3, done.stderr   # unstable: summary and diagnosis
    for name in ("summary.json", "diagnosis.json"):
        data = json.loads((out / name).read_text(encoding="utf-8"))
        assert data
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert summary["case"] == str(case)
    assert summary["outcome"] == "unstable"


@pytest.mark.parametrize("front", [pytest.param("python", marks=pytest.mark.slow), "fortran"])
def test_write_profiles_false_writes_no_profiles_even_on_a_blow_up(tmp_path, front):
    for extra, code in (((), 0), (("dt=8e-4", "allow_unstable=.true.", "max_speed_factor=2",
                                   "check_interval=1"), 3)):
        out = tmp_path / str(code)
        done = cli(front, out, "write_profiles=.false.", *extra)
        assert done.returncode == code, done.stderr
        assert not (out / "profiles.csv").exists() and not (out / "profiles.png").exists()
        summary = json.loads((out / "summary.json").read_text())
        if code == 0:
            assert summary["outcome"] == "completed" and summary["snapshots"]
        else:
            assert summary["outcome"] == "unstable" and (out / "diagnosis.json").exists()


@pytest.mark.parametrize("front", [pytest.param("python", marks=pytest.mark.slow), "fortran"])
def test_output_dir_setting_chooses_the_folder(tmp_path, front):
    target = tmp_path / "chosen" / "deeper"
    head = ([fortran_executable(), str(CASE)] if front == "fortran"
            else [sys.executable, "-m", "sphchannel", "run", str(CASE)])
    args = head + [a for entry in SETTINGS + [f"output_dir={target}"] for a in ("--set", entry)]
    done = run_command(args)
    assert done.returncode == 0, done.stderr
    assert (target / "summary.json").exists() and (target / "profiles.csv").exists()


def test_neighbour_search_does_not_change_the_numbers():
    # Sorted neighbour lists: all-pair and cell lists sum in the same order,
    # and pairs in the skin add exact zeros, so results are bit-identical.
    base = {"nx": 16, "ny": 32, "dt": 5e-5, "t_end": 0.005, "output_times": [0.005]}
    cell = sphchannel.run(sphchannel.load_case(CASE, **base)).snapshots[-1]
    pair = sphchannel.run(sphchannel.load_case(CASE, neighbour_search="all-pair",
                                               **base)).snapshots[-1]
    np.testing.assert_array_equal(cell.u, pair.u)
    np.testing.assert_array_equal(cell.rho, pair.rho)


def test_one_and_two_threads_give_bit_identical_particles(tmp_path):
    one, two = tmp_path / "one", tmp_path / "two"
    for folder, threads in ((one, 1), (two, 2)):
        done = cli("fortran", folder, threads=threads)
        assert done.returncode == 0, done.stderr
    assert (one / "profiles.csv").read_bytes() == (two / "profiles.csv").read_bytes()
