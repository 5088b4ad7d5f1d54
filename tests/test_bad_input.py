"""Bad input gets one clear line naming the setting (as a word), the value
given and what is accepted; exit status 2; no traceback, no Fortran runtime
dump and no output written. Both front ends, and the Python API (CaseError
is a ValueError, with the refusal's kind and the setting it names). These
are the tests of the messages' wording, one table per family; other tests
tell refusals apart by their kind."""

import re
import sys

import pytest
import sphchannel
from conftest import CASES, ROOT, run_command
from sphchannel.case import load_case_with_entries

GOOD = CASES / "poiseuille_re0.1.nml"

#: label: (file text, the setting or group named, the value named, other words)
BAD_FILES = {
    "unknown setting": ("&domain\n  nx = 20\n  nxx = 3\n/\n", "nxx", "", ["line 3", "accepted"]),
    "bad integer": ("&domain\n  nx = 1.5\n/\n", "nx", "1.5", ["line 2", "whole number"]),
    "bad real": ("&fluid\n  nu = abc\n/\n", "nu", "abc", ["line 2", "real number"]),
    "real with trailing text": ("&fluid\n  nu = 1e-6x\n/\n", "nu", "1e-6x", ["real number"]),
    "wrong group": ("&fluid\n  nx = 20\n/\n", "nx", "", ["&domain", "&fluid"]),
    "unknown group": ("&numeric\n  dt = 1e-5\n/\n", "&numeric", "", ["line 1", "accepted"]),
    "unclosed group": ("&domain\n  nx = 20\n", "&domain", "", ["not closed"]),
    "unclosed text": ("&numerics\n  kernel = 'cubic\n/\n", "", "", ["line", "not closed"]),
    "no value": ("&domain\n  nx =\n/\n", "nx", "", ["line 2", "no value"]),
    "outside a group": ("nx = 20\n&domain\n/\n", "nx", "", ["line 1", "outside"]),
    "bad kernel": ("&numerics\n  kernel = 'gauss'\n/\n", "kernel", "gauss", ["'quintic'"]),
    "bad geometry": ("&domain\n  nx = 40\n  ny = 40\n/\n", "ny", "40", ["square"]),
    "dt above limit": ("&fluid\n body_force = 8e-4 /\n&numerics\n dt = 1e-4\n/\n",
                       "dt", "1e-04", ["viscous limit", "allow_unstable"]),
    "output times not increasing": (("&fluid\n body_force = 8e-4 /\n&output\n"
                                    " output_times = 0.2, 0.1\n/\n"),
                                    "output_times", "0.1", ["increasing"]),
}

#: label: (the refusal's kind, the setting CaseError.setting names)
KINDS = {
    "unknown setting": ("name", "nxx"), "bad integer": ("value", "nx"),
    "bad real": ("value", "nu"), "real with trailing text": ("value", "nu"),
    "wrong group": ("name", "nx"), "unknown group": ("name", None),
    "unclosed group": ("syntax", None), "unclosed text": ("syntax", None),
    "no value": ("value", "nx"), "outside a group": ("syntax", None),
    "bad kernel": ("value", "kernel"), "bad geometry": ("combination", "nx"),
    "dt above limit": ("limit", "dt"), "output times not increasing": ("value", "output_times"),
    "unknown override": ("name", "nxx"), "bad override value": ("value", "nx"),
    "negative dt": ("value", "dt"), "negative viscosity": ("value", "nu"),
    "thin wall": ("combination", "wall_layers"),
    "channel narrower than the support": ("combination", "ny"),
    "no driver": ("combination", "body_force"), "mach above 0.1": ("limit", "sound_speed"),
    "not key=value": ("syntax", None), "bad logical": ("value", "write_profiles"),
    "bad choice": ("value", "integrator"), "jitter out of range": ("value", "jitter"),
}

#: label: (overrides, the setting named, the value named, other words)
BAD_OVERRIDES = {
    "unknown override": (["nxx=3"], "nxx", "", ["accepted"]),
    "bad override value": (["nx=abc"], "nx", "abc", ["whole number"]),
    "negative dt": (["dt=-1"], "dt", "-1", [">= 0"]),
    "negative viscosity": (["nu=-1e-6"], "nu", "-1e-06", ["> 0"]),
    "thin wall": (["wall_layers=2"], "wall_layers", "2", ["at least 4"]),
    "channel narrower than the support": (["nx=1", "ny=2"], "ny", "2",
                                          ["at least 4 particles across"]),
    "no driver": (["body_force=0"], "body_force", "0", ["nothing drives"]),
    "mach above 0.1": (["sound_speed=5e-4"], "sound_speed", "5e-04", ["Mach", "0.1", "raise it"]),
    "not key=value": (["nx"], "nx", "", ["key=value"]),
    "bad logical": (["write_profiles=maybe"], "write_profiles", "maybe", [".true."]),
    "bad choice": (["integrator=rk4"], "integrator", "rk4", ["'euler'", "'kdk'"]),
    "jitter out of range": (["jitter=0.5"], "jitter", "0.5", ["[0, 0.5)"]),
}


def assert_names(line, name, value, words):
    if name:
        assert re.search(r"(?<![\w&])" + re.escape(name) + r"(?!\w)", line), (name, line)
    if value:
        assert re.search(r"(?<![\w.])" + re.escape(value) + r"(?![\w])", line), (value, line)
    for word in words:
        assert word in line, (word, line)


def assert_one_clean_line(done, name, value, words):
    assert done.returncode == 2, (done.stdout, done.stderr)
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1, done.stderr
    assert_names(lines[0], name, value, words)
    for noise in ("Traceback", "Error termination", "backtrace", "At line"):
        assert noise not in done.stderr


@pytest.mark.parametrize("label", BAD_FILES)
def test_bad_case_file_is_refused_by_both_front_ends(label, tmp_path, fortran):
    text, name, value, words = BAD_FILES[label]
    path = tmp_path / "bad.nml"
    path.write_text(text)
    out = tmp_path / "out"
    for args in ([fortran, str(path)], [sys.executable, "-m", "sphchannel", "run", str(path)]):
        done = run_command(args + ["--out", str(out)])
        assert_one_clean_line(done, name, value, words)
        assert not out.exists()
    with pytest.raises(sphchannel.CaseError) as error:
        sphchannel.load_case(path)
    assert_names(str(error.value), name, value, words)
    assert (error.value.kind, error.value.setting) == KINDS[label]


@pytest.mark.parametrize("label", BAD_OVERRIDES)
def test_bad_override_is_refused_by_both_front_ends(label, tmp_path, fortran):
    entries, name, value, words = BAD_OVERRIDES[label]
    sets = [arg for entry in entries for arg in ("--set", entry)]
    out = tmp_path / "out"
    for args in ([fortran, str(GOOD)], [sys.executable, "-m", "sphchannel", "run", str(GOOD)]):
        done = run_command(args + sets + ["--out", str(out)])
        assert_one_clean_line(done, name, value, words)
        assert not out.exists()
    with pytest.raises(sphchannel.CaseError) as error:
        load_case_with_entries(GOOD, entries)
    assert str(error.value) == done.stderr.strip().removeprefix("sphchannel: ")
    assert (error.value.kind, error.value.setting) == KINDS[label]


def test_every_table_entry_has_its_kind():
    assert set(KINDS) == set(BAD_FILES) | set(BAD_OVERRIDES)


def test_missing_case_file(tmp_path, fortran):
    missing = str(tmp_path / "nope.nml")
    for args in ([fortran, missing], [sys.executable, "-m", "sphchannel", "run", missing]):
        assert_one_clean_line(run_command(args), "", "", ["nope.nml", "cannot be opened"])
    with pytest.raises(sphchannel.CaseError, match="cannot be opened") as error:
        sphchannel.load_case(missing)
    assert error.value.kind == "file"


def test_api_overrides_name_the_setting():
    with pytest.raises(ValueError, match="unknown setting \"viscosity\""):
        sphchannel.load_case(GOOD, viscosity=1e-6)
    with pytest.raises(ValueError, match="kernel = spline is not accepted.*'quintic'"):
        sphchannel.load_case(GOOD, kernel="spline")
    with pytest.raises(ValueError, match=r"\bnx = 20.0 is not a whole number"):
        sphchannel.load_case(GOOD, nx=20.0)
    with pytest.raises(ValueError, match=r"\boutput_dir\b.*one line"):
        sphchannel.load_case(GOOD, output_dir="a\nb")


def test_output_folder_that_cannot_be_made_is_refused_before_the_run(tmp_path, fortran):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    out = blocker / "run"
    for args in ([fortran, str(GOOD)], [sys.executable, "-m", "sphchannel", "run", str(GOOD)]):
        done = run_command(args + ["--set", "t_end=100", "--out", str(out)])
        assert done.returncode == 2, done.stderr
        line = done.stderr.strip().splitlines()
        assert len(line) == 1 and str(out) in line[0] and "cannot" in line[0], done.stderr
        assert "Traceback" not in done.stderr
        assert not any(line.startswith("t = ") for line in done.stdout.splitlines())
    with pytest.raises(sphchannel.CaseError) as error:
        sphchannel.run(sphchannel.load_case(GOOD, t_end=100), out=out)
    assert error.value.kind == "output" and str(out) in str(error.value)
    assert blocker.read_text() == "not a folder"


def test_the_kinds_of_refusal_are_the_cores_and_documented():
    """The core names its kinds (fortran/base/sph_refusals.f90): the case
    files' page and CaseError's docstring list them all, and no other."""
    from sphchannel import _native

    kinds = {_native.reply(_native.api.refusal_kind(status)) for status in range(2, 100)}
    page = (ROOT / "docs" / "guide" / "case-files.md").read_text()
    documented = set(re.findall(r"^\| `(\w+)` \|", page, flags=re.MULTILINE))
    assert documented == kinds
    docstring = sphchannel.CaseError.__doc__
    assert set(re.findall(r"``'(\w+)'``", docstring)) == kinds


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
        for word in ("--set", "--out", "summary.json", "profiles.csv", "exit status",
                     "sphchannel settings"):
            assert word in done.stdout, word
