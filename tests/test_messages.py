"""What a user meets in the first hour: one line for each mistake, short
reprs, no Fortran asterisks, no matplotlib warnings, figures that are not
left stale."""

import json
import re
import subprocess
import sys
import warnings

import pytest
import sphchannel
from conftest import CASES, fortran_executable, run_command

PAPER = CASES / "poiseuille_re0.1.nml"
SMALL = {"nx": 4, "ny": 8, "t_end": 0.01, "output_times": [0.005, 0.01]}


def one_line(done: subprocess.CompletedProcess, status: int = 2) -> str:
    assert done.returncode == status, (done.stdout, done.stderr)
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in done.stderr, done.stderr
    return lines[0]


@pytest.mark.parametrize("front", ["python", "fortran"])
def test_a_misspelt_setting_says_which_was_meant_first(front):
    args = ([sys.executable, "-m", "sphchannel", "run"] if front == "python"
            else [fortran_executable()])
    line = one_line(run_command(args + [str(PAPER), "--set", "heigth=1e-3"]))
    assert line.index("did you mean height?") < line.index("accepted")
    line = one_line(run_command(args + [str(PAPER), "--set", "xyzzy=1"]))
    assert "did you mean" not in line and "xyzzy" in line


def test_particles_not_square_name_both_settings_and_the_ny_that_fits():
    line = one_line(run_command([fortran_executable(), str(PAPER), "--set", "nx=30"]))
    assert "nx = 30 and ny = 80" in line and "ny must be nx height/length = 60" in line


@pytest.mark.parametrize("front", [pytest.param("python", marks=pytest.mark.slow), "fortran"])
def test_no_number_printed_as_fortran_asterisks(tmp_path, front):
    args = ([sys.executable, "-m", "sphchannel", "run"] if front == "python"
            else [fortran_executable()])
    done = run_command(args + [str(PAPER), "--set", "nx=20", "--set", "ny=40", "--set",
                               "dt=6e-4", "--set", "allow_unstable=.true.", "--out",
                               str(tmp_path)])
    assert done.returncode == 3     # it blows up, as it should, after lines of huge errors
    assert "L2 = " in done.stdout and "*" not in done.stdout + done.stderr, done.stdout


@pytest.mark.slow
def test_run_takes_a_path_and_refuses_anything_else_clearly():
    result = sphchannel.run(str(CASES / "shear_re0.1.nml"))
    assert result.outcome == "completed" and result.case.name == "shear_re0.1"
    with pytest.raises(TypeError, match="load_case"):
        sphchannel.run(42)


def test_reprs_are_short_and_tell_cases_apart():
    a = sphchannel.load_case(PAPER, **SMALL)
    b = a.replace(nu=2e-6)
    assert repr(a) != repr(b) and "nu=2e-06" in repr(b) and "nx=4" in repr(a)
    result = sphchannel.run(a)
    text = repr(result)
    assert len(text) < 200 and "poiseuille_re0.1" in text and "completed" in text, text
    assert "2 output times 0.005..0.01 s" in text
    assert len(repr(a)) < 200


def test_load_case_without_a_file_needs_a_drive_and_says_so():
    with pytest.raises(sphchannel.CaseError, match="nothing drives") as error:
        sphchannel.load_case()
    assert (error.value.kind, error.value.setting) == ("combination", "body_force")
    assert "give a drive" in sphchannel.load_case.__doc__
    assert sphchannel.load_case(body_force=1e-4).derived["v_ref"] > 0


def test_sweep_folders_that_cannot_be_made_are_one_line(tmp_path):
    sweep_file = tmp_path / "s.toml"
    sweep_file.write_text(f'case = "{PAPER}"\n[set]\nnx = 4\nny = 8\nt_end = 0.001\n')
    a_file = tmp_path / "a_file"
    a_file.write_text("")
    for out in ("/proc/sphchannel-test", str(a_file)):
        line = one_line(run_command([sys.executable, "-m", "sphchannel", "sweep",
                                     str(sweep_file), "--out", out]))
        assert "cannot be made" in line and out in line


def test_copying_the_cases_onto_a_file_is_one_line(tmp_path):
    a_file = tmp_path / "a_file"
    a_file.write_text("")
    line = one_line(run_command([sys.executable, "-m", "sphchannel", "cases", "--copy",
                                 str(a_file)]))
    assert "is a file, not a folder" in line and "Errno" not in line


def test_a_truncated_summary_is_named_as_such(tmp_path):
    sphchannel.run(sphchannel.load_case(PAPER, **SMALL), out=tmp_path)
    text = (tmp_path / "summary.json").read_text()
    (tmp_path / "summary.json").write_text(text[: len(text) // 2])
    line = one_line(run_command([sys.executable, "-m", "sphchannel", "plot", str(tmp_path)]))
    assert f"{tmp_path}/summary.json is not a complete summary" in line
    with pytest.raises(sphchannel.OutputFolderError, match="not a complete summary"):
        sphchannel.load_output(tmp_path)


@pytest.mark.slow
def test_plot_of_a_summary_alone_draws_without_warnings(tmp_path):
    sphchannel.run(sphchannel.load_case(PAPER, **SMALL, write_vtk=False), out=tmp_path)
    (tmp_path / "profiles.csv").unlink()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        written = sphchannel.plot(tmp_path)
    assert [p.name for p in written] == ["errors.png", "history.png"]
    done = run_command([sys.executable, "-m", "sphchannel", "plot", str(tmp_path)])
    assert done.returncode == 0 and done.stderr == "", done.stderr


@pytest.mark.slow
def test_figures_a_record_cannot_give_are_removed(tmp_path):
    case = sphchannel.load_case(PAPER, **SMALL)
    sphchannel.run(case, out=tmp_path)
    sphchannel.plot(tmp_path)
    assert (tmp_path / "history.png").exists() and (tmp_path / "particles.png").exists()
    # Again into the folder, one output time and no VTK files: no history,
    # no particles figure, none left from before.
    again = case.replace(output_times=[0.01], write_vtk=False)
    done = run_command([sys.executable, "-m", "sphchannel", "run", str(PAPER), "--out",
                        str(tmp_path)] + [a for line in again.overrides
                                          for a in ("--set", line)])
    assert done.returncode == 0, done.stderr
    assert not (tmp_path / "history.png").exists() and not (tmp_path / "particles.png").exists()
    assert json.loads((tmp_path / "summary.json").read_text())["snapshots"][-1]["t"] == 0.01


def test_the_sweep_help_documents_every_key_of_a_sweep_file():
    done = run_command([sys.executable, "-m", "sphchannel", "sweep", "--help"])
    assert done.returncode == 0
    for key in ("case", "workers", "[set]", "[grid]", "[[points]]", "label", "resolution",
                "[quick]"):
        assert key in done.stdout, key
    assert re.search(r"grid\s+axis", done.stdout) and "interrupted" in done.stdout
