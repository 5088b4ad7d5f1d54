"""What a run leaves behind: the ParaView series, read back by VTK's own
reader (and meshio); the figures; load_output against the in-memory
result; a full disk."""

import json
import resource
import signal
import subprocess
import sys
from xml.etree import ElementTree

import numpy as np
import pytest
import sphchannel
from conftest import CASES, ROOT, fortran_executable, run_command
from sphchannel.output import load_output, read_profiles

CASE = ROOT / "tests" / "reference" / "small_mixed.nml"   # force and both walls moving


def front(name):
    return ([fortran_executable()] if name == "fortran"
            else [sys.executable, "-m", "sphchannel", "run"])


@pytest.fixture(scope="module")
def mixed(tmp_path_factory):
    out = tmp_path_factory.mktemp("mixed")
    case = sphchannel.load_case(CASE)
    result = sphchannel.run(case, out=out)
    return case, result, out


def vtk_read(path):
    vtk = pytest.importorskip("vtk")
    from vtk.util.numpy_support import vtk_to_numpy

    reader = vtk.vtkXMLUnstructuredGridReader()
    reader.SetFileName(str(path))
    reader.Update()
    grid = reader.GetOutput()
    data = grid.GetPointData()
    arrays = {data.GetArrayName(k): vtk_to_numpy(data.GetArray(k))
              for k in range(data.GetNumberOfArrays())}
    arrays["points"] = vtk_to_numpy(grid.GetPoints().GetData())
    arrays["cell_types"] = {grid.GetCellType(k) for k in range(grid.GetNumberOfCells())}
    arrays["kind_type"] = data.GetArray("kind").GetDataTypeAsString()
    return arrays


def test_series_lists_every_snapshot_and_the_start(mixed):
    _case, result, out = mixed
    root = ElementTree.parse(out / "particles.pvd").getroot()
    entries = [(float(d.get("timestep")), d.get("file")) for d in root.iter("DataSet")]
    assert [t for t, _ in entries] == [0.0] + [s.t for s in result.snapshots]
    assert [f for _, f in entries] == [f"particles_{k:04d}.vtu" for k in range(len(entries))]
    # profiles.csv and the summary keep their own times (no t = 0 rows).
    assert sorted(read_profiles(out / "profiles.csv")) == [s.t for s in result.snapshots]
    summary = json.loads((out / "summary.json").read_text())
    assert [e["t"] for e in summary["snapshots"]] == [s.t for s in result.snapshots]


def test_vtk_reads_the_series_and_the_fluid_is_profiles_csv_to_the_last_bit(mixed):
    case, result, out = mixed
    profiles = read_profiles(out / "profiles.csv")
    n, n_fluid = case.derived["n_total"], case.derived["n_fluid"]
    for k, snap in enumerate(result.snapshots, start=1):
        data = vtk_read(out / f"particles_{k:04d}.vtu")
        assert data["points"].shape == (n, 3) and np.all(data["points"][:, 2] == 0)
        assert data["cell_types"] == {1}                     # VTK_VERTEX
        assert data["kind_type"] == "int"                    # Int32
        kind = data["kind"]
        assert (np.sum(kind == 0), np.sum(kind == 1), np.sum(kind == 2)) == \
            (n_fluid, (n - n_fluid) // 2, (n - n_fluid) // 2)
        fluid = kind == 0
        rows = profiles[snap.t]
        np.testing.assert_array_equal(data["points"][fluid, 0], rows["x"])
        np.testing.assert_array_equal(data["points"][fluid, 1], rows["y"])
        np.testing.assert_array_equal(data["velocity"][fluid, 0], rows["u"])
        np.testing.assert_array_equal(data["velocity"][fluid, 1], rows["v"])
        np.testing.assert_array_equal(data["density"][fluid], rows["rho"])
        np.testing.assert_array_equal(data["pressure"][fluid], rows["p"])
        np.testing.assert_array_equal(data["u_exact"][fluid], rows["u_exact"])
        assert np.all(data["velocity"][:, 2] == 0)
        # Virtual particles: their wall's speed as u_exact, never NaN.
        assert np.all(np.isfinite(data["u_exact"]))
        assert np.all(data["u_exact"][kind == 1] == case.settings["u_bottom"])
        assert np.all(data["u_exact"][kind == 2] == case.settings["u_top"])


def test_the_initial_state_is_at_rest_on_the_lattice(mixed):
    case, _, out = mixed
    data = vtk_read(out / "particles_0000.vtu")
    fluid = data["kind"] == 0
    assert np.all(data["velocity"][fluid] == 0)
    dx = case.derived["dx"]
    assert np.allclose((data["points"][fluid, :2] / dx) % 1.0, 0.5, atol=1e-9)


def test_meshio_reads_the_files_too(mixed):
    meshio = pytest.importorskip("meshio")
    case, _result, out = mixed
    mesh = meshio.read(out / "particles_0001.vtu")
    assert mesh.points.shape == (case.derived["n_total"], 3)
    assert set(mesh.point_data) == {"velocity", "density", "pressure", "u_exact", "kind"}


def test_load_output_gives_the_in_memory_result(mixed):
    case, result, out = mixed
    loaded = load_output(out)
    assert loaded.case.settings == case.settings
    assert loaded.case.derived == case.derived
    assert loaded.measures == result.measures
    assert (loaded.steps, loaded.outcome) == (result.steps, result.outcome)
    assert len(loaded.snapshots) == len(result.snapshots)
    for a, b in zip(loaded.snapshots, result.snapshots):
        assert (a.t, a.step) == (b.t, b.step)
        for name in ("x", "y", "u", "v", "rho", "p"):
            np.testing.assert_array_equal(getattr(a, name), getattr(b, name))


def test_load_output_reads_the_series_when_there_are_no_profiles(tmp_path):
    case = sphchannel.load_case(CASE, write_profiles=False)
    result = sphchannel.run(case, out=tmp_path)
    loaded = load_output(tmp_path)
    assert not (tmp_path / "profiles.csv").exists()
    for a, b in zip(loaded.snapshots, result.snapshots, strict=True):
        np.testing.assert_array_equal(a.u, b.u)
        np.testing.assert_array_equal(a.y, b.y)


def test_write_vtk_false_writes_no_series(tmp_path):
    sphchannel.run(sphchannel.load_case(CASE, write_vtk=False), out=tmp_path)
    assert not list(tmp_path.glob("particles*"))


@pytest.mark.slow
def test_cli_draws_the_figures_and_plot_redraws_them(tmp_path):
    done = run_command(front("python") + [str(CASE), "--out", str(tmp_path)])
    assert done.returncode == 0, done.stderr
    figures = ("profiles.png", "errors.png", "particles.png")
    for name in figures:
        assert (tmp_path / name).stat().st_size > 10_000, name
        (tmp_path / name).unlink()
    done = run_command([sys.executable, "-m", "sphchannel", "plot", str(tmp_path)])
    assert done.returncode == 0, done.stderr
    for name in figures:
        assert (tmp_path / name).stat().st_size > 10_000, name
    done = run_command([sys.executable, "-m", "sphchannel", "plot", str(tmp_path / "nothing")])
    assert done.returncode == 2 and len(done.stderr.splitlines()) == 1


def limited(limit_bytes):
    def apply():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)   # writes fail with EFBIG instead
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit_bytes, limit_bytes))
    return apply


@pytest.mark.parametrize("name", ["python", "fortran"])
@pytest.mark.parametrize("limit", [20_000, 60_000, 150_000])
def test_a_full_disk_stops_with_one_line_and_no_broken_file(tmp_path, name, limit):
    # 20 kB: the first VTK file (37 kB) fails; 60 kB: profiles.csv (167 kB)
    # fails at a snapshot; 150 kB: the same, later.
    out = tmp_path / "out"
    done = subprocess.run(front(name) + [str(CASE), "--out", str(out)], check=False,
                          capture_output=True, text=True, preexec_fn=limited(limit), timeout=300)
    assert done.returncode == 2, (done.stdout, done.stderr)
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "cannot be written" in lines[0], done.stderr
    assert "Traceback" not in done.stderr
    assert not list(out.glob("*.part"))
    for path in out.glob("*.json"):
        json.loads(path.read_text())
    if (out / "profiles.csv").exists():
        pytest.fail("profiles.csv written although the run failed")
    for path in out.glob("*.vtu"):
        vtk_read(path)


@pytest.mark.parametrize("name", ["python", "fortran"])
def test_version_is_the_one_meson_declares(name):
    exe = [fortran_executable()] if name == "fortran" else [sys.executable, "-m", "sphchannel"]
    done = run_command(exe + ["--version"])
    assert done.returncode == 0
    assert done.stdout.strip().endswith(sphchannel.__version__)
    meson = (ROOT / "meson.build").read_text()
    assert f"version: '{sphchannel.__version__}'" in meson


def test_help_lists_every_subcommand_and_flag(fortran):
    top = run_command([sys.executable, "-m", "sphchannel", "--help"]).stdout
    for word in ("run", "plot", "settings", "--version"):
        assert word in top, word
    run_help = run_command([sys.executable, "-m", "sphchannel", "run", "--help"]).stdout
    for word in ("--set", "--out", "--restart", "--quiet", "particles.pvd", "checkpoint.sphc",
                 "130"):
        assert word in run_help, word
    fortran_help = run_command([fortran, "--help"]).stdout
    for word in ("--set", "--out", "--restart", "--version", "--help", "particles.pvd"):
        assert word in fortran_help, word
    for sub in ("plot", "settings"):
        assert run_command([sys.executable, "-m", "sphchannel", sub, "--help"]).returncode == 0
    assert CASES.exists()
