"""A case is read once: load_case gives the core's validated settings, and
every later call passes their canonical text, never the file. Files with
other line ends or a byte-order mark read the same; Python and NumPy values
and any text a setting may hold are taken as they are."""

import json
import shutil
import sys

import numpy as np
import pytest
import sphchannel
from conftest import CASES, run_command
from sphchannel.case import case_from_text

CASE = CASES / "couette_re0.1.nml"
SHORT = {"nx": 12, "ny": 24, "dt": 5e-5, "t_end": 0.005, "output_times": [0.0025]}


def copy_case(tmp_path):
    path = tmp_path / "couette.nml"
    shutil.copy(CASE, path)
    return path


@pytest.mark.parametrize("change", ["edit", "move", "delete"])
def test_the_case_file_is_not_read_again_after_load_case(tmp_path, change):
    path = copy_case(tmp_path)
    case = sphchannel.load_case(path, **SHORT)
    reference = sphchannel.run(case)
    if change == "edit":
        path.write_text(path.read_text().replace("1.0e-4", "3.0e-4").replace("nu = 1.0e-6",
                                                                             "nu = 2.0e-6"))
        assert sphchannel.load_case(path, **SHORT).settings["u_top"] == 3e-4
    elif change == "move":
        path.rename(tmp_path / "elsewhere.nml")
    else:
        path.unlink()
    again = sphchannel.run(case)
    np.testing.assert_array_equal(again.snapshots[-1].u, reference.snapshots[-1].u)
    assert again.measures == reference.measures
    assert sphchannel.exact_velocity(case, 5e-4, 0.005) == pytest.approx(
        sphchannel.exact_velocity(sphchannel.load_case(CASE, **SHORT), 5e-4, 0.005), abs=0)


def test_a_relative_path_does_not_follow_the_working_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(CASES)
    case = sphchannel.load_case(CASE.name, **SHORT)
    monkeypatch.chdir(tmp_path)
    result = sphchannel.run(case, out=tmp_path / "out")
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["settings"] == case.settings
    absolute = sphchannel.run(sphchannel.load_case(CASE, **SHORT))
    np.testing.assert_array_equal(result.snapshots[-1].u, absolute.snapshots[-1].u)


@pytest.mark.parametrize("variant", ["no final newline", "crlf", "byte-order mark", "all three"])
def test_line_ends_and_byte_order_mark_read_as_the_plain_file(tmp_path, variant):
    plain = CASE.read_bytes()
    assert plain.endswith(b"/\n")
    text = plain
    if variant in ("no final newline", "all three"):
        text = text.rstrip(b"\n")
    if variant in ("crlf", "all three"):
        text = text.replace(b"\n", b"\r\n")
    if variant in ("byte-order mark", "all three"):
        text = b"\xef\xbb\xbf" + text
    path = tmp_path / "variant.nml"
    path.write_bytes(text)
    assert sphchannel.load_case(path).settings == sphchannel.load_case(CASE).settings
    assert sphchannel.load_case(path).text == sphchannel.load_case(CASE).text


def test_numpy_values_give_the_same_case_as_plain_values():
    plain = sphchannel.load_case(CASE, nu=1e-6, nx=20, ny=40, viscosity_correction=True,
                                 output_times=[0.01, 0.02], t_end=0.02)
    numpy = sphchannel.load_case(CASE, nu=np.float64(1e-6), nx=np.int64(20), ny=np.int32(40),
                                 viscosity_correction=np.bool_(True),
                                 output_times=np.array([0.01, 0.02]), t_end=np.float32(0.02))
    loop = [sphchannel.load_case(CASE, nu=nu, nx=20, ny=40).settings["nu"]
            for nu in np.linspace(1e-6, 2e-6, 3)]
    assert numpy.settings == plain.settings | {"t_end": float(np.float32(0.02))}
    assert loop == pytest.approx([1e-6, 1.5e-6, 2e-6], rel=1e-15)


@pytest.mark.parametrize("folder", ["a'b", 'c"d', "e\\f", "it's \"quoted\"", "g;h=i"])
def test_any_text_a_setting_may_hold_is_taken_as_it_is(folder):
    case = sphchannel.load_case(CASE, output_dir=folder)
    assert case.settings["output_dir"] == folder
    assert case.derived["output_dir"] == folder
    assert case_from_text(case.text).settings == case.settings


@pytest.mark.slow
def test_command_line_takes_a_bare_text_with_a_quote(tmp_path, fortran):
    folder = tmp_path / "run's"
    for args in ([fortran, str(CASE)], [sys.executable, "-m", "sphchannel", "run", str(CASE)]):
        sets = [a for entry in ("nx=12", "ny=24", "dt=5e-5", "t_end=0.0025",
                                f"output_dir={folder}") for a in ("--set", entry)]
        done = run_command(args + sets)
        assert done.returncode == 0, done.stderr
        summary = json.loads((folder / "summary.json").read_text())
        assert summary["settings"]["output_dir"] == str(folder)


def test_canonical_text_reads_back_to_the_same_settings_bit_for_bit():
    case = sphchannel.load_case(CASE, nu=1 / 3 * 1e-6, h_factor=1.1 + 1e-15,
                                output_times=[0.1 / 3, 0.2])
    again = case_from_text(case.text)
    assert again.settings == case.settings
    assert again.derived == case.derived | {"output_dir": "output/case"}
    assert again.text == case.text


def test_more_output_times_than_before_are_all_taken():
    times = list(np.linspace(1e-4, 0.01, 100))
    case = sphchannel.load_case(CASE, nx=12, ny=24, dt=5e-5, t_end=0.01, output_times=times)
    result = sphchannel.run(case)
    assert len(result.snapshots) == 100
    # Each time rounds up to a whole step (within 1e-6 of a step).
    expected = np.ceil(np.array(times) / 5e-5 - 1e-6).astype(int).tolist()
    assert [s.step for s in result.snapshots] == expected


def test_too_many_output_times_are_refused_with_the_bound():
    with pytest.raises(sphchannel.CaseError, match=r"\b100000 output times") as error:
        sphchannel.load_case(CASE, t_end=1.0, output_interval=1e-6, output_times=[])
    assert (error.value.kind, error.value.setting) == ("limit", "output_interval")


@pytest.mark.slow
def test_the_summary_reports_the_threads_the_run_used(tmp_path):
    # OMP_NUM_THREADS fixes the count of a run large enough for threads
    # (960 particles stepped); a small one (one column of 24) steps on one.
    for threads, settings, used in ((1, "reduction=none", 1), (2, "reduction=none", 2),
                                    (2, "reduction=auto", 1)):
        out = tmp_path / f"{threads}-{settings}"
        done = run_command([sys.executable, "-m", "sphchannel", "run", str(CASE), "--set",
                            "nx=20", "--set", "ny=40", "--set", "t_end=0.001", "--set",
                            settings, "--out", str(out)], threads=threads)
        assert done.returncode == 0, done.stderr
        summary = json.loads((out / "summary.json").read_text())
        assert summary["build"]["threads"] == threads
        assert summary["threads"] == used
        word = "thread" if used == 1 else "threads"
        assert f"particle-steps/s on {used} {word}\n" in done.stdout