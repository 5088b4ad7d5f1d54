"""Oscillating drives: the exact solution (start-up from rest included)
against the closed-form periodic states written here independently, against
the diffusion equation by finite differences, its wall shear stress and flow
rate against its own profile; the two shipped cases against it at 20 x 40;
and the inputs an oscillation needs."""

import numpy as np
import pytest
from conftest import CASES, run_command
from sphchannel import CaseError, exact_velocity, exact_wall_measures, load_case, run

HEIGHT, NU = 1.0e-3, 1.0e-6
#: Force and both walls oscillating, on top of steady parts, at 7 Hz
#: (Womersley number 3.3): every term of the solution at once.
MIXED = {"body_force": 3e-4, "body_force_amplitude": 1.1e-3, "u_bottom": -2e-5,
         "u_bottom_amplitude": 4e-5, "u_top": 1e-5, "u_top_amplitude": -6e-5,
         "oscillation_frequency": 7.0}
#: The slowest transient decays as exp(-nu pi^2 t / L^2): e^-49 at 5 s.
LATE = 5.0


def periodic_state(y, t, f0=0.0, f1=0.0, a0=0.0, a1=0.0, b0=0.0, b1=0.0, frequency=1.0):
    """The periodic state in textbook form: Womersley's profile for the
    force, sinh(k y) / sinh(k L) for each wall, k = (1 + i) sqrt(w / 2 nu)."""
    w = 2 * np.pi * frequency
    k = (1 + 1j) * np.sqrt(w / (2 * NU))
    L = HEIGHT
    steady = f0 * y * (L - y) / (2 * NU) + a0 + (b0 - a0) * y / L
    womersley = f1 / (1j * w) * (1 - np.cosh(k * (y - L / 2)) / np.cosh(k * L / 2))
    walls = a1 * np.sinh(k * (L - y)) / np.sinh(k * L) + b1 * np.sinh(k * y) / np.sinh(k * L)
    return steady + np.real((womersley + walls) * np.exp(1j * w * t))


def mixed_state(y, t):
    m = MIXED
    return periodic_state(y, t, m["body_force"], m["body_force_amplitude"], m["u_bottom"],
                          m["u_bottom_amplitude"], m["u_top"], m["u_top_amplitude"],
                          m["oscillation_frequency"])


@pytest.fixture(scope="module")
def mixed():
    return load_case(None, **MIXED)


@pytest.mark.parametrize("phase", [0.0, 0.3, 0.55, 0.8])
def test_late_times_are_the_periodic_state(mixed, phase):
    y = np.linspace(0.0, HEIGHT, 101)
    t = LATE + phase / MIXED["oscillation_frequency"]
    # Rounding only: the series is e^-49 below the periodic state.
    assert exact_velocity(mixed, y, t) == pytest.approx(mixed_state(y, t), abs=1e-15)


@pytest.mark.parametrize("drive", [
    {"body_force_amplitude": 2e-3},                 # Womersley alone
    {"u_bottom_amplitude": 1e-4},                   # Stokes layer at the bottom
    {"u_top_amplitude": 1e-4},                      # and at the top
])
def test_each_part_alone_is_its_closed_form(drive):
    case = load_case(None, oscillation_frequency=10.0, **drive)
    y = np.linspace(0.0, HEIGHT, 51)
    closed = periodic_state(y, LATE, f1=drive.get("body_force_amplitude", 0.0),
                            a1=drive.get("u_bottom_amplitude", 0.0),
                            b1=drive.get("u_top_amplitude", 0.0), frequency=10.0)
    assert exact_velocity(case, y, LATE) == pytest.approx(closed, abs=1e-15)


@pytest.mark.parametrize("t", [0.004, 0.03, 0.11, 0.37])
def test_start_up_satisfies_the_diffusion_equation(mixed, t):
    m = MIXED
    w = 2 * np.pi * m["oscillation_frequency"]
    force = m["body_force"] + m["body_force_amplitude"] * np.cos(w * t)
    y = np.linspace(0.05, 0.95, 10) * HEIGHT
    dy, dt = 1e-6, 1e-6
    u_t = (exact_velocity(mixed, y, t + dt) - exact_velocity(mixed, y, t - dt)) / (2 * dt)
    u_yy = (exact_velocity(mixed, y + dy, t) - 2 * exact_velocity(mixed, y, t)
            + exact_velocity(mixed, y - dy, t)) / dy**2
    # Truncation of the central differences (u_ttt dt^2 / 6, nu u_yyyy dy^2 / 12)
    # and rounding (eps u / dy^2): below 1e-4 of the terms' size, about 1e-3.
    scale = np.max(np.abs(u_t)) + abs(force)
    assert np.max(np.abs(u_t - NU * u_yy - force)) < 1e-4 * scale


def test_walls_move_with_their_speed_and_the_fluid_starts_at_rest(mixed):
    m = MIXED
    w = 2 * np.pi * m["oscillation_frequency"]
    u0 = exact_velocity(mixed, np.linspace(0.0, HEIGHT, 11), 0.0)
    assert np.all(u0[1:-1] == 0)
    for t in (1e-3, 0.05, 0.26):
        walls = exact_velocity(mixed, np.array([0.0, HEIGHT]), t)
        assert walls == pytest.approx(
            [m["u_bottom"] + m["u_bottom_amplitude"] * np.cos(w * t),
             m["u_top"] + m["u_top_amplitude"] * np.cos(w * t)], abs=1e-13)
    # Just after the start the walls are not felt inside: u = F(0) t there.
    t = 1e-6
    inner = exact_velocity(mixed, np.linspace(0.3, 0.7, 5) * HEIGHT, t)
    assert inner == pytest.approx((m["body_force"] + m["body_force_amplitude"]) * t, rel=1e-6)


@pytest.mark.parametrize("t", [0.02, 0.13, LATE + 0.04])
def test_wall_shear_and_flow_rate_are_the_profiles(mixed, t):
    """rho nu du/dy at the walls by one-sided differences of order 4, the
    flow rate by Simpson's rule, both of exact_velocity itself."""
    rho0 = mixed.settings["rho0"]
    exact = exact_wall_measures(mixed, t)
    d = 1e-6
    y = np.arange(5) * d
    weights = np.array([-25, 48, -36, 16, -3]) / (12 * d)
    slope_bottom = weights @ exact_velocity(mixed, y, t)
    slope_top = -(weights @ exact_velocity(mixed, HEIGHT - y, t))
    scale = rho0 * NU * 1e-4 / HEIGHT
    assert exact["tau_bottom"] == pytest.approx(rho0 * NU * slope_bottom, abs=1e-5 * scale)
    assert exact["tau_top"] == pytest.approx(rho0 * NU * slope_top, abs=1e-5 * scale)
    y = np.linspace(0.0, HEIGHT, 2001)
    u = exact_velocity(mixed, y, t)
    simpson = (HEIGHT / 2000 / 3) * (u[0] + u[-1] + 4 * u[1:-1:2].sum() + 2 * u[2:-1:2].sum())
    assert exact["flow_rate"] == pytest.approx(simpson, rel=1e-9, abs=1e-16)


def test_steady_flows_keep_their_wall_shear_and_flow_rate():
    case = load_case(CASES / "poiseuille_re0.1.nml")
    force, rho0 = case.body_force, case.settings["rho0"]
    late = exact_wall_measures(case, 10.0)
    assert late["tau_bottom"] == pytest.approx(rho0 * force * HEIGHT / 2, rel=1e-12)
    assert late["tau_top"] == pytest.approx(-rho0 * force * HEIGHT / 2, rel=1e-12)
    assert late["flow_rate"] == pytest.approx(force * HEIGHT**3 / (12 * NU), rel=1e-12)


def test_v_ref_is_the_periodic_peak_and_does_not_depend_on_t_end():
    case = load_case(CASES / "womersley_a3.nml")
    y = np.linspace(0.0, HEIGHT, 401)
    phases = np.linspace(0.0, 0.2, 400, endpoint=False)
    peak = max(np.max(np.abs(periodic_state(y, t, f0=4e-4, f1=1.4e-3, frequency=5.0)))
               for t in phases)
    # The core samples 128 phases: within 1e-3 of the peak.
    assert case.derived["v_ref"] == pytest.approx(peak, rel=1e-3)
    assert case.derived["v_ref_of"] == "periodic state"
    assert load_case(CASES / "womersley_a3.nml", t_end=3.0).derived["v_ref"] \
        == case.derived["v_ref"]
    assert load_case(CASES / "poiseuille_re0.1.nml").derived["v_ref_of"] == "steady state"
    # Morris's sound speed and the force limit see the largest force.
    assert case.derived["c"] == pytest.approx(np.sqrt(1.8e-3 * HEIGHT / 0.01), rel=1e-12)


@pytest.mark.parametrize("name", ["womersley_a3", "stokes_wall"])
def test_shipped_case_follows_the_exact_solution_at_20x40(name):
    """Three periods at 20 x 40, every output time. At 40 x 80 the two cases
    stay below 0.06 % (L2) and 0.23 % (Linf); at 20 x 40 the largest are
    0.19 % and 0.77 % (the Stokes case; second order: four times more), the
    flow rate 0.13 % and the wall shear 4.4 % (the fit over three rows of a
    Stokes layer 7 dx thick, docs/physics.md). The bars are about 1.6 times
    these; a wrong drive, phase or wall term gives errors of 10 % and more."""
    result = run(load_case(CASES / f"{name}.nml", nx=20, ny=40))
    assert len(result.measures) == 24
    for e in result.measures:
        assert e["l2"] < 3e-3 and e["linf"] < 1.2e-2, e
        assert e["flow_rate_error"] < 2e-3, e
        assert e["tau_error"] < 0.07, e


def test_amplitude_needs_a_frequency(fortran, tmp_path):
    done = run_command([fortran, str(CASES / "stokes_wall.nml"), "--set",
                        "oscillation_frequency=0", "--out", str(tmp_path / "out")])
    assert done.returncode == 2
    line = done.stderr.strip()
    assert "oscillation_frequency = 0" in line and "u_top_amplitude" in line
    assert "\n" not in line and "Traceback" not in done.stderr
    assert not (tmp_path / "out").exists()
    with pytest.raises(CaseError) as error:
        load_case(CASES / "stokes_wall.nml", oscillation_frequency=0)
    assert (error.value.kind, error.value.setting) == ("combination", "oscillation_frequency")


def test_frequency_without_amplitude_warns(fortran, tmp_path):
    done = run_command([fortran, str(CASES / "couette_re0.1.nml"), "--set", "t_end=0.001",
                        "--set", "oscillation_frequency=3", "--out", str(tmp_path)])
    assert done.returncode == 0
    assert "oscillation_frequency = 3 has no effect" in done.stdout + done.stderr


def test_a_coarse_step_of_the_oscillation_is_refused(fortran, tmp_path):
    done = run_command([fortran, str(CASES / "stokes_wall.nml"), "--set",
                        "oscillation_frequency=2000", "--set", "dt=1e-5",
                        "--out", str(tmp_path / "out")])
    assert done.returncode == 2
    assert "fewer than 100 steps" in done.stderr
    with pytest.raises(CaseError) as error:
        load_case(CASES / "stokes_wall.nml", oscillation_frequency=2000, dt=1e-5)
    assert (error.value.kind, error.value.setting) == ("limit", "dt")
