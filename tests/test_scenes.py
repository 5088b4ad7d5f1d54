"""Short runs of every scene at reduced resolution against the exact
solution, during the transient and near steady state.

Resolution 20 x 40 (dx = 2.5e-5 m, twice the paper's), dt = 4e-5 s: the
same fraction (0.42) of the viscous limit as the paper's dt at 40 x 80.
Tolerance: the accuracy bar of the paper-resolution runs (L2 <= 0.2 %,
Linf <= 0.5 % of V_ref). Measured at this resolution: L2 <= 0.15 %,
Linf <= 0.29 % (the Couette and shear starts at t = 0.01 s are the worst),
so the bar holds with a margin while a 1 % error in the viscous term, a
wrong wall rule or a sign slip (docs/physics.md) breaks it many times over.
"""

import numpy as np
import pytest
import sphchannel

L2_BAR, LINF_BAR = 0.002, 0.005
TIMES = [0.01, 0.05, 0.1, 0.25]
COARSE = {"nx": 20, "ny": 40, "dt": 4e-5, "t_end": 0.25, "output_times": TIMES}

SCENES = {
    "poiseuille": ("cases/poiseuille_re0.1.nml", {}),
    "couette": ("cases/couette_re0.1.nml", {}),
    "shear": ("cases/shear_re0.1.nml", {}),
    # Force and moving walls together: the general exact solution.
    "mixed": ("cases/poiseuille_re0.1.nml", {"body_force": 5e-4, "u_bottom": -2e-5, "u_top": 5e-5}),
}


@pytest.fixture(scope="module")
def results():
    out = {}
    for name, (path, overrides) in SCENES.items():
        case = sphchannel.load_case(path, **(COARSE | overrides))
        out[name] = sphchannel.run(case)
    return out


@pytest.mark.parametrize("scene", SCENES)
def test_scene_matches_exact_solution_at_every_output_time(results, scene):
    result = results[scene]
    assert [e["t"] for e in result.measures] == pytest.approx(TIMES)
    for errors in result.measures:
        assert errors["l2"] <= L2_BAR, errors
        assert errors["linf"] <= LINF_BAR, errors


@pytest.mark.parametrize("scene", SCENES)
def test_transient_is_not_the_steady_profile(results, scene):
    # At t = 0.01 s the flow has barely started: the SPH profile must follow
    # the series, far from the steady state (which it would match only late).
    result = results[scene]
    snap = result.snapshots[0]
    steady = sphchannel.exact_velocity(result.case, snap.y, 50.0)
    v_ref = result.case.derived["v_ref"]
    assert np.max(np.abs(snap.u - steady)) / v_ref > 0.3
    assert result.measures[0]["linf"] <= LINF_BAR


def test_half_height_poiseuille_at_paper_resolution():
    # 20 x 40 particles is the paper's own resolution for this case; four
    # decay times (L^2 / (pi^2 nu) = 0.025 s) by t = 0.1 s.
    case = sphchannel.load_case("cases/poiseuille_re0.05.nml", t_end=0.1,
                                output_times=[0.005, 0.02, 0.1])
    assert case.derived["reynolds"] == pytest.approx(0.05)
    result = sphchannel.run(case)
    for errors in result.measures:
        assert errors["l2"] <= L2_BAR and errors["linf"] <= LINF_BAR, errors


def test_snapshot_arrays_describe_the_fluid(results):
    result = results["poiseuille"]
    case = result.case
    snap = result.snapshots[-1]
    n = case.derived["n_fluid"]
    for name in ("x", "y", "u", "v", "rho", "p"):
        assert getattr(snap, name).shape == (n,)
    assert np.all((snap.x >= 0) & (snap.x < case.length))
    assert np.all((snap.y > 0) & (snap.y < case.height))
    # Weakly compressible: density within 1 % of rho0 (Morris's c).
    assert np.max(np.abs(snap.rho / case.rho0 - 1)) < 0.01
    assert result.steps == round(0.25 / 4e-5)
    # The errors the core records are those of these arrays: recomputed
    # here (root mean square and largest deviation from the series, over
    # V_ref) at every output time, to rounding.
    v_ref = case.derived["v_ref"]
    for snap, errors in zip(result.snapshots, result.measures):
        assert snap.t == errors["t"]
        deviation = snap.u - sphchannel.exact_velocity(case, snap.y, snap.t)
        assert errors["l2"] == pytest.approx(np.sqrt(np.mean(deviation**2)) / v_ref, rel=1e-9)
        assert errors["linf"] == pytest.approx(np.max(np.abs(deviation)) / v_ref, rel=1e-9)
    assert result.particle_steps_per_second == pytest.approx(
        result.steps * case.derived["n_stepped"] / result.wall_seconds)
