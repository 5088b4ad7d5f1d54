"""The case files ship with the package: listed, copied for editing, found
by name (a file of that name always wins), and an unknown name is a bad
input that lists the names."""

import sys

import pytest
import sphchannel
from conftest import CASES, run_command

SHIPPED = sorted(path.stem for path in CASES.glob("*.nml"))


def sphchannel_cli(*args, cwd=None):
    return run_command([sys.executable, "-m", "sphchannel", *args], cwd=cwd)


def test_cases_lists_every_case_of_the_repository_with_its_first_sentence():
    """Each case by name, then its comment's first sentence, whole (not cut
    at the end of a comment line), wrapped within 80 columns."""
    done = sphchannel_cli("cases")
    assert done.returncode == 0
    lines = done.stdout.splitlines()
    assert [line.split()[0] for line in lines if not line.startswith(" ")] == SHIPPED
    assert max(map(len, lines)) < 80
    entries = done.stdout.replace("\n" + " " * 24, " ").splitlines()
    assert all(len(entry.split()) > 3 and entry.endswith(".") for entry in entries), entries
    # The array's sentence runs over two comment lines of its file.
    array = next(entry for entry in entries if entry.startswith("cylinder_array"))
    assert array.endswith("the drag against Sangani & Acrivos 1982)."), array


def test_the_shipped_cases_are_the_repositorys(tmp_path):
    done = sphchannel_cli("cases", "--copy", str(tmp_path / "mine"))
    assert done.returncode == 0, done.stderr
    for name in SHIPPED:
        assert (tmp_path / "mine" / f"{name}.nml").read_bytes() == \
            (CASES / f"{name}.nml").read_bytes()
    again = sphchannel_cli("cases", "--copy", str(tmp_path / "mine"))
    assert again.returncode == 2 and "exists already" in again.stderr


def test_path_prints_a_shipped_case_and_refuses_others():
    done = sphchannel_cli("cases", "--path", "couette_re0.1")
    assert done.returncode == 0 and done.stdout.strip().endswith("couette_re0.1.nml")
    bad = sphchannel_cli("cases", "--path", "couette")
    assert bad.returncode == 2 and "couette_re0.1" in bad.stderr


@pytest.mark.slow
def test_a_case_runs_by_name_from_any_folder(tmp_path):
    done = sphchannel_cli("run", "couette_re0.1", "--set", "nx=12", "--set", "ny=24", "--set",
                          "t_end=0.001", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "output" / "couette_re0.1" / "summary.json").exists()
    case = sphchannel.load_case("couette_re0.1.nml")
    assert case.settings == sphchannel.load_case(CASES / "couette_re0.1.nml").settings


def test_a_file_of_that_name_wins(tmp_path, monkeypatch):
    (tmp_path / "couette_re0.1").write_text("&walls\n u_top = 3e-5\n/\n")
    monkeypatch.chdir(tmp_path)
    assert sphchannel.load_case("couette_re0.1").settings["u_top"] == 3e-5


def test_an_unknown_name_lists_the_shipped_cases(tmp_path):
    with pytest.raises(sphchannel.CaseError) as caught:
        sphchannel.load_case("poiseuille")
    for name in SHIPPED:
        assert name in str(caught.value)
    done = sphchannel_cli("run", "poiseuille", cwd=tmp_path)
    assert done.returncode == 2 and len(done.stderr.splitlines()) == 1
    assert "shipped: " in done.stderr
