"""Solids that move: a cylinder towed through a channel against the same
flow seen from the cylinder (Galilean invariance), a spinning cylinder and
a fixed one in Couette flow against this project's finite-element Stokes
solutions (benchmarks/results/fem_moving.json), the momentum balance of
the fluid and the solids at every step, an oscillating cylinder's periodic
force, a restart and the thread count bit for bit, and the refusals of
paths that reach a wall or another body."""

import csv
import json

import numpy as np
import pytest
import sphchannel
from conftest import CASES, ROOT, fortran_executable, run_command

CHANNEL = CASES / "cylinder_channel.nml"
FEM = json.loads((ROOT / "benchmarks" / "results" / "fem_moving.json").read_text())
#: Geometry B of the reference: H = 1 mm, L = 1.5 mm, a = 0.25 mm, the
#: centre 0.1 H below the centre line; no drive but what moves.
STILL = {"body_force": 0.0, "write_vtk": False, "write_profiles": False, "output_times": []}


def history(folder):
    """forces.csv as columns of numbers."""
    with open(folder / "forces.csv") as stream:
        rows = list(csv.DictReader(stream))
    return {key: np.array([float(row[key]) for row in rows]) for key in rows[0]}


def test_a_towed_cylinder_feels_what_a_fixed_one_feels_in_the_moving_frame(tmp_path):
    """The cylinder towed at U through fluid at rest between walls at rest,
    against the fixed cylinder with both walls and the fluid moving at -U
    (Re = U 2a / nu = 0.005, the same c, dt and t_end: V_ref is U in both).
    The relative positions and velocities are the same at every step, and
    so the forces, but for rounding: measured 6e-15 of the drag over 2100
    steps at 60 x 40. A wrong moving-wall term (the velocity of the wrong
    frame in the continuity equation, or the wall's speed missing from the
    virtual velocity) differs at the first step by tens of %."""
    speed = 1e-5
    common = STILL | {"nx": 30, "ny": 20, "t_end": 0.2, "force_interval": 1,
                      "output_interval": 0.1}
    towed = sphchannel.load_case(CHANNEL, **common, body_u=[speed])
    still = sphchannel.load_case(CHANNEL, **common, u_bottom=-speed, u_top=-speed,
                                 initial_u=-speed)
    for key in ("v_ref", "c", "dt", "n_steps"):
        assert towed.derived[key] == still.derived[key], key
    sphchannel.run(towed, out=tmp_path / "towed")
    sphchannel.run(still, out=tmp_path / "still")
    a, b = history(tmp_path / "towed"), history(tmp_path / "still")
    drag = np.max(np.abs(a["body_1_fx"]))
    assert drag > 0 and np.all(a["body_1_fx"][1:] < 0)      # the fluid holds it back
    for key in ("body_1_fx", "body_1_fy", "bottom_wall_fx", "top_wall_fx"):
        assert np.max(np.abs(a[key] - b[key])) < 1e-6 * drag, key
    assert np.max(np.abs(a["body_1_torque"] - b["body_1_torque"])) < 1e-6 * drag * 2.5e-4


def spin_case(**overrides):
    """The spinning cylinder of the reference's spin_B at a tenth of its
    Omega (0.04 rad/s, Re = Omega a 2a / nu = 0.005), 60 x 40, c = 0.01
    m/s (10 times Morris's: at his c the lubrication pressure under the
    cylinder moves the density by about 4 %, and the forces by several %),
    to steady state."""
    return sphchannel.load_case(CHANNEL, **(STILL | {"body_spin": [0.04], "sound_speed": 0.01,
                                                      "t_end": 3.0, "steady_tol": 1e-4,
                                                      "output_interval": 0.1} | overrides))


def reference(problem, scale):
    return {k: v * scale for k, v in FEM[problem]["nominal"]["reference"].items()}


def test_a_spinning_cylinder_near_a_wall_matches_the_finite_element_stokes_flow():
    """Against the finite-element Stokes solution (converged to 1e-7) at the
    nominal radius, 60 x 40 (a = 10 dx): measured torque +2.2 %, the
    cylinder's F_x (the push of the nearer wall) +2.5 %, the walls' F_x
    +1.6 and +1.3 %, Q +1.5 %; at 120 x 80 within 1.5 % each, and within
    0.7 % against the reference at the radius the lattice represents
    (benchmarks/moving.py). Tolerance 4 % at this resolution. Without the
    torque's correction for Morris's Laplacian viscous term the torque is
    about 50 % low; with the solid's velocity taken at the particle instead
    of the mirror point, 10 % and more."""
    result = sphchannel.run(spin_case())
    last = result.measures[-1]
    assert last["t"] >= 1.0            # steady from about 1 s (H^2 / nu)
    ref = reference("spin_B", 0.04 / 0.4)
    assert last["body_torques"][0] == pytest.approx(ref["T_cyl"], rel=0.04)
    assert last["body_forces"][0][0] == pytest.approx(ref["Fx_cyl"], rel=0.04)
    assert last["wall_forces"][0][0] == pytest.approx(ref["Fx_bottom"], rel=0.04)
    assert last["wall_forces"][1][0] == pytest.approx(ref["Fx_top"], rel=0.04)
    assert last["flow_rate"] == pytest.approx(ref["Q"], rel=0.04)
    # Stokes flow has no lift; the particles' give 0.2-2 % of the walls' forces.
    assert abs(last["body_forces"][0][1]) < 0.03 * abs(ref["Fx_bottom"])


def test_a_fixed_cylinder_in_couette_flow_takes_the_finite_element_torque():
    """The top wall at 1e-5 m/s, the cylinder held: measured torque +2.0 %
    (at the lattice's radius +1.4 %), its F_x +0.08 %, the walls' +0.1 %, Q
    -0.2 %, 60 x 40. Tolerances 3 % (torque) and 1 % (the rest)."""
    case = sphchannel.load_case(CHANNEL, **(STILL | {"u_top": 1e-5, "sound_speed": 0.01,
                                                      "t_end": 3.0, "steady_tol": 1e-4,
                                                      "output_interval": 0.1}))
    result = sphchannel.run(case)
    last = result.measures[-1]
    ref = reference("couette_B", 0.1)
    assert last["body_torques"][0] == pytest.approx(ref["T_cyl"], rel=0.03)
    assert last["body_forces"][0][0] == pytest.approx(ref["Fx_cyl"], rel=0.01)
    assert last["wall_forces"][1][0] == pytest.approx(ref["Fx_top"], rel=0.01)
    assert last["flow_rate"] == pytest.approx(ref["Q"], rel=0.01)


@pytest.mark.parametrize(("integrator", "shifting"), [("euler", "off"), ("kdk", "off"),
                                                      ("euler", "on")])
def test_the_forces_on_the_solids_balance_the_fluids_momentum_at_every_step(tmp_path,
                                                                            integrator,
                                                                            shifting):
    """A body force drives the fluid past a cylinder that is towed and spun
    at once, between walls: at every step the change of the fluid's
    momentum and the forces on the three solids add up to F times the
    fluid's mass (euler: the forces of the step's state; kdk: the mean of
    the step's two evaluations, whose rates it kicks with). The pair forces
    are antisymmetric, so the balance holds to rounding: measured 9e-14 of
    F M. A solid's force summed from pairs other than the momentum
    equation's breaks it at once."""
    case = sphchannel.load_case(CHANNEL, nx=30, ny=20, t_end=0.02, force_interval=1,
                                integrator=integrator, shifting=shifting, write_vtk=False,
                                body_spin=[0.2], body_u=[1e-5], output_times=[0.01, 0.02])
    sphchannel.run(case, out=tmp_path)
    h = history(tmp_path)
    assert np.all(np.diff(h["step"]) == 1)
    dt = case.derived["dt"]
    drive = case.settings["body_force"] * case.settings["rho0"] * case.derived["n_fluid"] \
        * case.derived["dx"] ** 2
    on_solids = {axis: h[f"body_1_f{axis}"] + h[f"bottom_wall_f{axis}"] + h[f"top_wall_f{axis}"]
                 for axis in "xy"}
    for axis, along in (("x", drive), ("y", 0.0)):
        change = np.diff(h[f"momentum_{axis}"]) / dt
        force = on_solids[axis][:-1] if integrator == "euler" else \
            0.5 * (on_solids[axis][:-1] + on_solids[axis][1:])
        assert np.max(np.abs(change + force - along)) < 1e-10 * drive, axis


def test_an_oscillating_cylinder_in_fluid_at_rest_settles_into_a_periodic_force(tmp_path):
    """Amplitude 1e-5 m along x at 5 Hz (Re = A w 2a / nu = 0.16), 30 x 20,
    ten periods with the defaults (c from the body's acceleration). Measured:
    the amplitude of F_x in the 9th and 10th periods within 2e-5 of each
    other, and the first period's start-up larger. Tolerance 1 %."""
    case = sphchannel.load_case(CHANNEL, **(STILL | {"nx": 30, "ny": 20, "t_end": 2.0,
                                                      "force_interval": 1,
                                                      "output_interval": 0.5,
                                                      "body_amplitude_x": [1e-5],
                                                      "body_frequency": [5.0]}))
    assert case.derived["dt_oscillation"] == pytest.approx(0.002)
    result = sphchannel.run(case, out=tmp_path)
    assert result.outcome == "completed"
    h = history(tmp_path)
    amplitude = []
    for period in range(10):
        inside = (h["t"] >= 0.2 * period) & (h["t"] < 0.2 * (period + 1))
        amplitude.append(0.5 * (h["body_1_fx"][inside].max() - h["body_1_fx"][inside].min()))
    assert amplitude[9] == pytest.approx(amplitude[8], rel=0.01)
    assert amplitude[0] > amplitude[9]


def test_a_moving_body_run_restarts_and_threads_bit_for_bit(tmp_path):
    """A towed, spinning, oscillating cylinder: stopped at its checkpoint
    and restarted, the run's checkpoint, summary snapshots and forces.csv
    are those of the run that never stopped, byte for byte; one thread
    gives the two threads' numbers."""
    settings = ["nx=30", "ny=20", "body_force=0", "body_u=1e-5", "body_spin=0.1",
                "body_amplitude_y=5e-6", "body_frequency=4", "write_vtk=.false.",
                "force_interval=7", "output_times=0.05, 0.1"]

    def run(out, t_end, restart=None, threads=2):
        args = [fortran_executable(), str(CHANNEL), "--out", str(out)]
        args += [a for s in settings + [f"t_end={t_end}"] for a in ("--set", s)]
        if restart:
            args += ["--restart", str(restart)]
        done = run_command(args, threads=threads)
        assert done.returncode == 0, done.stderr

    run(tmp_path / "whole", 0.1)
    run(tmp_path / "first", 0.05)
    run(tmp_path / "second", 0.1, restart=tmp_path / "first" / "checkpoint.sphc")
    run(tmp_path / "one", 0.1, threads=1)
    whole = (tmp_path / "whole" / "forces.csv").read_bytes()
    assert (tmp_path / "second" / "forces.csv").read_bytes() == whole
    assert (tmp_path / "one" / "forces.csv").read_bytes() == whole
    for other in ("second", "one"):
        a = json.loads((tmp_path / "whole" / "summary.json").read_text())["snapshots"]
        b = json.loads((tmp_path / other / "summary.json").read_text())["snapshots"]
        assert a == b, other


def test_the_snapshots_forces_are_the_histories_rows_at_their_steps(tmp_path):
    """Every snapshot's step has its row of forces.csv, and the row holds
    the snapshot's numbers (one evaluation gives both)."""
    case = sphchannel.load_case(CHANNEL, nx=30, ny=20, t_end=0.05, body_spin=[0.1],
                                output_times=[0.013, 0.05], write_vtk=False)
    result = sphchannel.run(case, out=tmp_path)
    h = history(tmp_path)
    for snapshot in result.measures:
        row = int(np.nonzero(h["step"] == snapshot["step"])[0][0])
        assert h["body_1_fx"][row] == snapshot["body_forces"][0][0]
        assert h["body_1_torque"][row] == snapshot["body_torques"][0]
        assert h["bottom_wall_fx"][row] == snapshot["wall_forces"][0][0]
        assert h["flow_rate"][row] == snapshot["flow_rate"]


#: overrides: the setting the refusal names (settings that do not go
#: together: kind 'combination')
PATHS = {
    "towed into the top wall": ({"body_v": [5e-4], "t_end": 1.0}, "body_v"),
    "oscillating into the bottom wall": ({"body_amplitude_y": [2e-4],
                                          "body_frequency": [1.0]}, "body_amplitude_y"),
    "an amplitude without its frequency": ({"body_amplitude_x": [1e-5]}, "body_frequency"),
    "a motion list of another length": ({"body_u": [1e-5, 1e-5]}, "body_u"),
}


@pytest.mark.parametrize("label", PATHS)
def test_a_path_that_reaches_a_wall_or_lacks_a_setting_is_refused(label):
    overrides, name = PATHS[label]
    with pytest.raises(sphchannel.CaseError) as error:
        sphchannel.load_case(CHANNEL, **overrides)
    assert (error.value.kind, error.value.setting) == ("combination", name), error.value


def test_two_bodies_whose_paths_cross_are_refused_naming_the_time():
    with pytest.raises(sphchannel.CaseError) as error:
        sphchannel.load_case(CHANNEL, body_x=[3e-4, 1.2e-3], body_y=[5e-4, 5e-4],
                             body_radius=[1e-4, 1e-4], body_u=[1e-3, 0.0], t_end=1.0)
    message = str(error.value)
    assert (error.value.kind, error.value.setting) == ("combination", "body_u"), message
    assert "bodies 1 and 2" in message and "at t = " in message
    # The same bodies, towed together, never meet.
    sphchannel.load_case(CHANNEL, body_x=[3e-4, 1.2e-3], body_y=[5e-4, 5e-4],
                         body_radius=[1e-4, 1e-4], body_u=[1e-3, 1e-3], t_end=1.0)
