"""Translation-invariant flows on one column: every periodic image within
the support (any nx >= 1, a particle's own images cancelling), and
reduction = 'auto' (one column, expanded to the nx columns) against 'none'
(the full lattice) at every output time: u and v to 1e-10 of V_ref,
positions to 1e-12 of dx (per particle, modulo the periodic length).

Tolerances: the two paths sum the same terms in another order, so they
differ by rounding (measured: 5e-15 of V_ref in u, 3e-14 of dx in x at 300
steps); 1e-10 leaves room for runs of thousands of steps while any
mistake in the images or the expansion (a missing image is a 1e-3 error of
the viscous term) fails by orders of magnitude."""

import json
import sys

import numpy as np
import pytest
import sphchannel
from conftest import CASES, ROOT, run_command

SMALL = {"nx": 12, "ny": 24, "dt": 5e-5, "t_end": 0.015, "output_times": [0.005, 0.01]}
SCENES = {
    "poiseuille": (CASES / "poiseuille_re0.1.nml", {}),
    "half height": (CASES / "poiseuille_re0.05.nml", {"nx": 10, "ny": 20}),
    "couette": (CASES / "couette_re0.1.nml", {}),
    "shear": (CASES / "shear_re0.1.nml", {}),
    "mixed": (ROOT / "tests" / "reference" / "small_mixed.nml", {}),
}
OPTIONS = {
    "euler, shepard": {},
    "kdk, shepard": {"integrator": "kdk"},
    "euler, mirror": {"wall_rule": "mirror", "mirror_beta_max": 1000.0},
    "kdk, mirror": {"integrator": "kdk", "wall_rule": "mirror"},
}


def assert_same(auto, none, case, tol_v=1e-10, tol_x=1e-12):
    v_ref, dx, length = case.derived["v_ref"], case.derived["dx"], case.settings["length"]
    assert [s.t for s in auto.snapshots] == [s.t for s in none.snapshots]
    for a, b in zip(auto.snapshots, none.snapshots, strict=True):
        assert np.max(np.abs(a.u - b.u)) <= tol_v * v_ref
        assert np.max(np.abs(a.v - b.v)) <= tol_v * v_ref
        assert np.max(np.abs(a.y - b.y)) <= tol_x * dx
        offset = (a.x - b.x) - length * np.round((a.x - b.x) / length)
        assert np.max(np.abs(offset)) <= tol_x * dx
        np.testing.assert_allclose(a.rho, b.rho, rtol=1e-13)


@pytest.mark.parametrize("scene", SCENES)
@pytest.mark.parametrize("option", OPTIONS)
def test_one_column_gives_the_full_lattice_answer(scene, option):
    path, extra = SCENES[scene]
    settings = SMALL | extra | OPTIONS[option]
    auto = sphchannel.load_case(path, **settings)
    none = sphchannel.load_case(path, **settings, reduction="none")
    assert auto.derived["columns"] == 1 and none.derived["columns"] == settings["nx"]
    assert auto.derived["n_fluid"] == none.derived["n_fluid"]
    assert_same(sphchannel.run(auto), sphchannel.run(none), auto)


def test_rows_travel_many_dx_and_still_match():
    # Couette at 6e-3 m/s (Re 6) for 0.2 s: the top rows travel 29 dx, more
    # than twice around the 12-column period.
    settings = {"nx": 12, "ny": 24, "u_top": 6e-3, "t_end": 0.2, "dt": 0.0,
                "output_times": [0.1]}
    auto = sphchannel.load_case(CASES / "couette_re0.1.nml", **settings)
    none = auto.replace(reduction="none")
    travelled = 6e-3 * 0.2 / auto.derived["dx"]
    assert travelled > 2 * auto.settings["nx"] and auto.derived["columns"] == 1
    assert_same(sphchannel.run(auto), sphchannel.run(none), auto)


@pytest.mark.parametrize("nx", [1, 2, 3])
def test_short_periods_with_every_image_match_the_lattice(nx):
    # reduction = 'none': the core steps nx columns over nx dx, with every
    # periodic image within the support. A particle's own images are left
    # out: their pressure terms cancel in +-pairs and their viscous and
    # continuity terms are zero (the velocity difference is); the lattice's
    # same-row neighbours, which they stand for, cancel up to rounding. So
    # the rows must match the 12-column lattice's.
    base = {"ny": 24, "dt": 5e-5, "t_end": 0.015, "output_times": [0.005, 0.01],
            "reduction": "none", "body_force": 4e-4, "u_top": 2e-5}
    dx = 1e-3 / 24
    short = sphchannel.load_case(CASES / "poiseuille_re0.1.nml", nx=nx, length=nx * dx, **base)
    wide = sphchannel.load_case(CASES / "poiseuille_re0.1.nml", nx=12, length=12 * dx, **base)
    assert short.derived["images"] == {1: 3, 2: 2, 3: 1}[nx]
    assert wide.derived["images"] == 0
    a, b = sphchannel.run(short), sphchannel.run(wide)
    v_ref = short.derived["v_ref"]
    for s, w in zip(a.snapshots, b.snapshots, strict=True):
        # Row by row: every particle of a lattice row is in its row's state.
        rows_short = s.u.reshape(24, nx)
        rows_wide = w.u.reshape(24, 12)
        assert np.max(np.abs(rows_short[:, :1] - rows_wide)) <= 1e-10 * v_ref
        assert np.max(np.abs(s.v.reshape(24, nx)[:, :1] - w.v.reshape(24, 12))) <= 1e-10 * v_ref
        np.testing.assert_allclose(s.rho.reshape(24, nx)[:, 0], w.rho.reshape(24, 12)[:, 0],
                                   rtol=1e-13)
    assert a.measures[-1]["l2"] == pytest.approx(b.measures[-1]["l2"], rel=1e-9)


@pytest.mark.slow
def test_the_report_and_summary_say_which_lattice_and_why(tmp_path):
    for reduction, columns in (("auto", 1), ("none", 12)):
        out = tmp_path / reduction
        done = run_command([sys.executable, "-m", "sphchannel", "run",
                            str(CASES / "couette_re0.1.nml"), "--set", "nx=12", "--set",
                            "ny=24", "--set", "t_end=0.005", "--set", f"reduction={reduction}",
                            "--out", str(out)])
        assert done.returncode == 0, done.stderr
        lattice = next(line for line in done.stdout.splitlines() if line.startswith("lattice"))
        summary = json.loads((out / "summary.json").read_text())
        assert summary["derived"]["columns"] == columns
        assert summary["particles"] == 12 * 24 + 2 * 4 * 12
        assert summary["stepped_particles"] == columns * (24 + 8)
        if reduction == "auto":
            assert "1 column stepped for all 12" in lattice and "invariant along x" in lattice
        else:
            assert "all 12 columns" in lattice and "reduction = 'none'" in lattice
    jittered = sphchannel.load_case(CASES / "couette_re0.1.nml", nx=12, ny=24, jitter=0.01)
    assert jittered.derived["columns"] == 12
    assert "jitter" in jittered.derived["reduction"]



@pytest.mark.slow
def test_the_executable_expands_one_column_like_the_python_front_end(tmp_path):
    from conftest import fortran_executable

    args = [str(CASES / "shear_re0.1.nml"), "--set", "nx=12", "--set", "ny=24", "--set",
            "t_end=0.005"]
    for name, head in (("python", [sys.executable, "-m", "sphchannel", "run"]),
                       ("fortran", [fortran_executable()])):
        assert run_command(head + args + ["--out", str(tmp_path / name)]).returncode == 0
    assert (tmp_path / "python" / "profiles.csv").read_bytes() == \
        (tmp_path / "fortran" / "profiles.csv").read_bytes()
