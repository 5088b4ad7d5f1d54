"""Bad input gets one clear line naming the setting, the value and what is
accepted; exit status 2; no traceback, no Fortran runtime dump and no
output written. Both front ends, and the Python API (CaseError is a
ValueError)."""

import sys

import pytest
import sphchannel
from conftest import CASES, run_command

GOOD = CASES / "poiseuille_re0.1.nml"


def write_case(tmp_path, text):
    path = tmp_path / "bad.nml"
    path.write_text(text)
    return path


BAD_FILES = {
    "unknown setting": ("&domain\n  nx = 20\n  nxx = 3\n/\n", ["line 3", "nxx", "accepted"]),
    "bad integer": ("&domain\n  nx = 1.5\n/\n", ["line 2", "nx", "1.5", "whole number"]),
    "bad real": ("&fluid\n  nu = abc\n/\n", ["nu", "abc", "real number"]),
    "wrong group": ("&fluid\n  nx = 20\n/\n", ["nx", "&domain", "&fluid"]),
    "unknown group": ("&numeric\n  dt = 1e-5\n/\n", ["&numeric", "accepted"]),
    "unclosed group": ("&domain\n  nx = 20\n", ["&domain", "not closed"]),
    "bad kernel": ("&numerics\n  kernel = 'gauss'\n/\n", ["kernel", "gauss", "quintic"]),
    "bad geometry": ("&domain\n  nx = 40\n  ny = 40\n/\n", ["ny", "square"]),
    "dt above limit": ("&fluid\n body_force = 8e-4 /\n&numerics\n dt = 1e-4\n/\n",
                       ["dt", "viscous limit", "allow_unstable"]),
}

BAD_OVERRIDES = {
    "unknown override": (["nxx=3"], ["nxx", "accepted"]),
    "bad override value": (["nx=abc"], ["nx", "abc", "whole number"]),
    "negative dt": (["dt=-1"], ["dt", "-1", ">= 0"]),
    "thin wall": (["wall_layers=2"], ["wall_layers", "2", "at least 4"]),
    "too few particles": (["nx=4", "ny=8"], ["nx", "at least"]),
    "no driver": (["body_force=0"], ["nothing drives"]),
    "mach above 0.1": (["sound_speed=5e-4"], ["Mach", "0.1"]),
    "not key=value": (["nx"], ["key=value"]),
}


def assert_one_clean_line(done, words):
    assert done.returncode == 2, (done.stdout, done.stderr)
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1, done.stderr
    for word in words:
        assert word in lines[0], (word, lines[0])
    for noise in ("Traceback", "Error termination", "backtrace", "At line"):
        assert noise not in done.stderr


@pytest.mark.parametrize("label", BAD_FILES)
def test_bad_case_file_is_refused_by_both_front_ends(label, tmp_path, fortran):
    text, words = BAD_FILES[label]
    path = write_case(tmp_path, text)
    out = tmp_path / "out"
    for args in ([fortran, str(path)], [sys.executable, "-m", "sphchannel", "run", str(path)]):
        done = run_command(args + ["--out", str(out)])
        assert_one_clean_line(done, words)
        assert not out.exists()
    with pytest.raises(ValueError) as error:
        sphchannel.load_case(path)
    for word in words:
        assert word in str(error.value)


@pytest.mark.parametrize("label", BAD_OVERRIDES)
def test_bad_override_is_refused_by_both_front_ends(label, tmp_path, fortran):
    entries, words = BAD_OVERRIDES[label]
    sets = [arg for entry in entries for arg in ("--set", entry)]
    out = tmp_path / "out"
    for args in ([fortran, str(GOOD)], [sys.executable, "-m", "sphchannel", "run", str(GOOD)]):
        done = run_command(args + sets + ["--out", str(out)])
        assert_one_clean_line(done, words)
        assert not out.exists()


def test_missing_case_file(tmp_path, fortran):
    missing = str(tmp_path / "nope.nml")
    for args in ([fortran, missing], [sys.executable, "-m", "sphchannel", "run", missing]):
        assert_one_clean_line(run_command(args), ["nope.nml", "cannot be opened"])
    with pytest.raises(sphchannel.CaseError, match="cannot be opened"):
        sphchannel.load_case(missing)


def test_api_overrides_name_the_setting():
    with pytest.raises(ValueError, match="unknown setting \"viscosity\""):
        sphchannel.load_case(GOOD, viscosity=1e-6)
    with pytest.raises(ValueError, match="kernel = spline is not accepted.*'quintic'"):
        sphchannel.load_case(GOOD, kernel="spline")


def test_bad_command_line_usage(fortran):
    for args in ([fortran, str(GOOD), "--bogus"], [fortran],
                 [sys.executable, "-m", "sphchannel", "run", str(GOOD), "--bogus"],
                 [sys.executable, "-m", "sphchannel", "fly"]):
        done = run_command(args)
        assert done.returncode == 2, args
        assert len(done.stderr.strip().splitlines()) == 1, done.stderr
        assert "Traceback" not in done.stderr


def test_help_answers_questions(fortran):
    for args in ([fortran, "--help"], [sys.executable, "-m", "sphchannel", "run", "--help"]):
        done = run_command(args)
        assert done.returncode == 0
        for word in ("--set", "--out", "summary.json", "profiles.csv", "exit status"):
            assert word in done.stdout, word
