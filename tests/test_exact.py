"""The series solution itself: at rest at t = 0, the steady profile at late
times, the walls' speeds at the walls, and the diffusion equation
u_t = nu u_yy + F in between (finite differences)."""

import numpy as np
import pytest
from sphchannel import exact_velocity, load_case

MIXED = {"body_force": 5e-4, "u_bottom": -3e-5, "u_top": 7e-5}


@pytest.fixture(scope="module")
def case():
    return load_case(None, **MIXED)


def steady(case, y):
    s = case.settings
    height, nu = s["height"], s["nu"]
    return (s["body_force"] * y * (height - y) / (2 * nu) + s["u_bottom"]
            + (s["u_top"] - s["u_bottom"]) * y / height)


def test_fluid_starts_at_rest_and_walls_keep_their_speed(case):
    y = np.linspace(0.0, case.height, 11)
    u0 = exact_velocity(case, y, 0.0)
    assert np.all(u0[1:-1] == 0)
    assert u0[0] == case.u_bottom and u0[-1] == case.u_top
    # A moment later the walls still move at their own speed.
    u = exact_velocity(case, np.array([0.0, case.height]), 1e-3)
    assert u == pytest.approx([case.u_bottom, case.u_top], abs=1e-12)


def test_late_time_is_the_steady_profile(case):
    y = np.linspace(0.0, case.height, 101)
    # Slowest decay time L^2 / (pi^2 nu) = 0.1 s: at 5 s the transient is e^-49.
    assert exact_velocity(case, y, 5.0) == pytest.approx(steady(case, y), abs=1e-16)


@pytest.mark.parametrize("t", [0.003, 0.02, 0.1, 0.4])
def test_series_satisfies_the_diffusion_equation(case, t):
    nu, force = case.nu, case.body_force
    y = np.linspace(0.1, 0.9, 9) * case.height
    dy, dt = 1e-6, 1e-6
    u_t = (exact_velocity(case, y, t + dt) - exact_velocity(case, y, t - dt)) / (2 * dt)
    u_yy = (exact_velocity(case, y + dy, t) - 2 * exact_velocity(case, y, t)
            + exact_velocity(case, y - dy, t)) / dy**2
    # Truncation of the central differences and rounding: about 1e-6 of
    # the force term.
    assert u_t == pytest.approx(nu * u_yy + force, rel=1e-4, abs=1e-3 * force)


def test_poiseuille_peak_is_v_ref_and_re_is_0_1():
    case = load_case("cases/poiseuille_re0.1.nml")
    assert case.derived["v_ref"] == pytest.approx(1e-4, rel=1e-12)
    assert case.derived["reynolds"] == pytest.approx(0.1, rel=1e-12)
    # docs/physics.md, "Reference speed and sound speed": Morris's c.
    assert case.derived["c"] == pytest.approx(8.944e-3, rel=1e-3)
    assert exact_velocity(case, 0.5e-3, 10.0) == pytest.approx(1e-4, rel=1e-12)


def test_y_and_t_broadcast_like_numpy(case):
    # A history at one height and a grid are the pointwise values, to the bit.
    times = np.linspace(0.0, 0.5, 6)
    heights = np.linspace(0.0, case.height, 5)
    history = exact_velocity(case, 0.3 * case.height, times)
    assert history.shape == times.shape
    assert np.array_equal(history, [exact_velocity(case, 0.3 * case.height, t)[0] for t in times])
    grid = exact_velocity(case, heights[None, :], times[:, None])
    assert grid.shape == (6, 5)
    for k, t in enumerate(times):
        assert np.array_equal(grid[k], exact_velocity(case, heights, t))
