"""Bodies in the flow: a cylinder held in a square periodic cell (periodic
across y too), driven by a body force. Each refusal of the bodies' settings;
the force balance at steady state; the drag coefficient K at a coarse
resolution against Sangani & Acrivos; the outputs of a scene with no exact
solution; both front ends' bytes; a restart with a body, bit for bit."""

import json
import math
import sys

import numpy as np
import pytest
import sphchannel
from conftest import CASES, fortran_executable, run_command
from sphchannel.output import read_checkpoint, read_profiles, read_vtu

ARRAY = CASES / "cylinder_array.nml"
#: phi = 0.1 on a 28 x 28 lattice: a = 5.0 dx, 784 particles, steady by
#: t = 0.5 s (about 2500 steps, a second or two).
PHI = 0.1
RADIUS = 1.0e-3 * math.sqrt(PHI / math.pi)
SMALL = {"nx": 28, "ny": 28, "body_radius": [RADIUS], "t_end": 0.8}
SMALL_SETS = ["nx=28", "ny=28", f"body_radius={RADIUS!r}"]
#: Sangani & Acrivos (1982), square array, phi = 0.1.
K_TABLE = 24.83


def body_force_on_fluid(case):
    """F times the fluid's mass per unit depth [N/m]."""
    d = case.derived
    return case.settings["body_force"] * case.settings["rho0"] * d["n_fluid"] * d["dx"] ** 2


def small_case(**overrides):
    return sphchannel.load_case(ARRAY, **(SMALL | overrides))


@pytest.fixture(scope="module")
def steady(tmp_path_factory):
    out = tmp_path_factory.mktemp("array")
    return sphchannel.run(small_case(), out=out), out


#: overrides: the setting the refusal names (all are settings that do not
#: go together: kind 'combination')
REFUSALS = {
    "lists of different lengths": ({"body_y": [5e-4, 2e-4]}, "body_y"),
    "periodic y without a body": ({"body_x": [], "body_y": [], "body_radius": []},
                                  "periodic_y"),
    "periodic y with a moving wall": ({"u_top": 1e-5}, "u_top"),
    "periodic y with wall layers": ({"wall_layers": 4}, "wall_layers"),
    "mirror rule with a body": ({"wall_rule": "mirror"}, "wall_rule"),
    "too thin for the support": ({"body_radius": [3e-5]}, "body_radius"),
    "overlaps its own image": ({"body_radius": [5.5e-4]}, "body_radius"),
    "no fluid between it and its image": ({"body_radius": [4.9e-4]}, "body_radius"),
    "centre outside the cell": ({"body_x": [1.2e-3]}, "body_x"),
    "overlaps another body": ({"body_x": [3e-4, 5e-4], "body_y": [5e-4, 5e-4],
                               "body_radius": [1.5e-4, 1.5e-4]}, "body_x"),
    "overlaps a wall": ({"periodic_y": False, "body_y": [1.2e-4]}, "body_y"),
    "nothing drives a periodic cell": ({"body_force": 0.0}, "body_force"),
}


@pytest.mark.parametrize("label", REFUSALS)
def test_each_body_setting_is_refused_naming_it(label):
    overrides, name = REFUSALS[label]
    with pytest.raises(sphchannel.CaseError) as error:
        small_case(**overrides)
    assert (error.value.kind, error.value.setting) == ("combination", name), error.value
    assert len(str(error.value).splitlines()) == 1, error.value


#: The wording of the bodies' refusals: each names the body and why.
WORDING = {
    "lists of different lengths": ["2 values given, 1 expected", "one per body"],
    "too thin for the support": ["kernel support", "dx", "body 1", "raise nx and ny"],
    "overlaps its own image": ["own periodic image", "body 1"],
    "no fluid between it and its image": ["length - dx", "no fluid between"],
    "overlaps another body": ["overlaps body 1", "body 2"],
    "overlaps a wall": ["from each wall", "body 1"],
    "nothing drives a periodic cell": ["a non-zero force", "periodic_y has no walls"],
}


def test_the_body_refusals_say_which_body_and_why():
    for label, words in WORDING.items():
        with pytest.raises(sphchannel.CaseError) as error:
            small_case(**REFUSALS[label][0])
        for word in words:
            assert word in str(error.value), (label, word, str(error.value))
    # periodic_y refuses a wall speed: the remedy does not offer one.
    with pytest.raises(sphchannel.CaseError) as error:
        small_case(body_force=0.0)
    assert "wall speed" not in str(error.value)


def test_both_front_ends_refuse_a_body_with_exit_2_and_write_nothing(tmp_path):
    out = tmp_path / "out"
    for head in ([fortran_executable(), str(ARRAY)],
                 [sys.executable, "-m", "sphchannel", "run", str(ARRAY)]):
        done = run_command(head + ["--set", "body_radius=3e-5", "--out", str(out)])
        assert done.returncode == 2, done.stderr
        assert len(done.stderr.strip().splitlines()) == 1, done.stderr
        assert "body_radius" in done.stderr and "Traceback" not in done.stderr
        assert not out.exists()


def test_the_body_force_on_the_fluid_balances_the_drag_at_steady_state(steady):
    """At steady state the fluid's momentum stops changing, so F times its
    mass equals the force on the body: the pair forces are antisymmetric and
    the same sums make both. 0.5 %: the steady stop leaves changes below
    1e-4 over 0.1 s, so the balance holds to about that."""
    result, _ = steady
    assert result.outcome == "steady"
    drive = body_force_on_fluid(result.case)
    fx, fy = result.measures[-1]["body_forces"][0]
    assert fx == pytest.approx(drive, rel=5e-3)
    # The cell is symmetric about the flow's axis: no lift.
    assert abs(fy) < 1e-6 * fx


def test_k_at_a_coarse_resolution_is_within_2_percent_of_sangani_acrivos(steady):
    """phi = 0.1, a = 5.0 dx: measured K = 24.81 (-0.07 %). The tolerance,
    2 %, is the scatter of K with the lattice's staircase at this
    resolution (-3.8 % at 30 x 30, where a = 5.35 dx; benchmarks/bodies.py);
    an error in the wall rule or the forces moves K by far more (the
    virtual velocity in the continuity equation: +1 % at 40 x 40, a missing pressure
    term: tens of %)."""
    result, _ = steady
    k = result.measures[-1]["drag_coefficient"]
    q = result.measures[-1]["flow_rate"]
    case = result.case
    assert k == pytest.approx(case.settings["body_force"] * 1e-9 / (case.settings["nu"] * q))
    assert k == pytest.approx(K_TABLE, rel=0.02)


def test_a_scene_without_exact_solution_writes_no_errors_and_no_u_exact(steady):
    result, out = steady
    summary = json.loads((out / "summary.json").read_text())
    for snapshot in summary["snapshots"]:
        for key in ("l2", "linf", "tau_bottom", "tau_top", "tau_error", "flow_rate_exact",
                    "flow_rate_error"):
            assert snapshot[key] is None, key
        assert len(snapshot["body_forces"]) == 1
    assert summary["derived"]["reduction"].startswith("not invariant along x: a body")
    header = (out / "profiles.csv").read_text().splitlines()[0]
    assert header == "t,x,y,u,v,rho,p"
    profiles = read_profiles(out / "profiles.csv")
    assert all(p["x"].size == result.case.derived["n_fluid"] for p in profiles.values())
    vtu = read_vtu(out / "particles_0000.vtu")
    assert "u_exact" not in vtu
    assert np.count_nonzero(vtu["kind"] == 3) == result.case.derived["n_body"]
    # Every body particle is inside the cylinder, every fluid particle outside.
    r = np.hypot(vtu["x"] - 5e-4, vtu["y"] - 5e-4)
    assert np.all(r[vtu["kind"] == 3] < RADIUS) and np.all(r[vtu["kind"] == 0] >= RADIUS)
    written = sphchannel.plot(out)
    assert {p.name for p in written} == {"forces.png", "particles.png"}


def test_a_body_across_the_periodic_boundaries_feels_what_it_feels_at_the_centre():
    """The cell moved by half a period in x, in y and in both, so that the
    body straddles the boundaries: the same flow, every pair near them
    taken to its nearest image. Fast enough (F 100 times the case's) that
    the fluid crosses the boundaries in the run. Tolerance 1e-12 of the
    drag: the lists' orders differ, so the sums round differently (1e-15
    seen); a pair missed or wrapped wrongly changes the drag by far more."""
    run = dict(SMALL, t_end=0.02, output_times=[0.01, 0.02], body_force=5.0e-2,
               write_vtk=False, write_profiles=False)
    centre = sphchannel.run(small_case(**run))
    for x, y in ((5.0e-4, 0.0), (0.0, 5.0e-4), (0.0, 0.0)):
        moved = sphchannel.run(small_case(body_x=[x], body_y=[y], **run))
        for a, b in zip(centre.measures, moved.measures, strict=True):
            drag = abs(a["body_forces"][0][0])
            np.testing.assert_allclose(b["body_forces"], a["body_forces"], rtol=0,
                                       atol=1e-12 * drag)
            assert b["flow_rate"] == pytest.approx(a["flow_rate"], rel=1e-12)


def test_both_front_ends_give_the_same_bytes_with_a_body(tmp_path):
    outs = {}
    for front in ("python", "fortran"):
        outs[front] = tmp_path / front
        head = ([fortran_executable(), str(ARRAY)] if front == "fortran"
                else [sys.executable, "-m", "sphchannel", "run", str(ARRAY)])
        sets = SMALL_SETS + ["t_end=0.02", "output_interval=0.01"]
        done = run_command(head + [a for s in sets for a in ("--set", s)]
                           + ["--out", str(outs[front])])
        assert done.returncode == 0, done.stderr
        assert "no exact solution" in done.stdout and "K =" in done.stdout
    assert (outs["python"] / "profiles.csv").read_bytes() == \
        (outs["fortran"] / "profiles.csv").read_bytes()
    summaries = [json.loads((outs[f] / "summary.json").read_text()) for f in outs]
    for s in summaries:
        for key in ("front_end", "wall_seconds", "write_seconds", "particle_steps_per_second",
                    "checkpoint", "build", "threads"):
            s.pop(key)
    assert summaries[0] == summaries[1]


def test_a_checkpoint_with_a_body_restarts_bit_for_bit(tmp_path):
    """The y-wraps and the body forces travel in the checkpoint: the run
    continued from t = 0.01 s ends with the particles and the record of the
    run from rest to 0.02 s."""
    common = SMALL_SETS + ["output_interval=0.005"]

    def run(out, t_end, restart=None):
        args = [fortran_executable(), str(ARRAY), "--out", str(out)]
        args += [a for s in common + [f"t_end={t_end}"] for a in ("--set", s)]
        if restart:
            args += ["--restart", str(restart)]
        done = run_command(args)
        assert done.returncode == 0, done.stderr

    run(tmp_path / "whole", 0.02)
    run(tmp_path / "first", 0.01)
    run(tmp_path / "second", 0.02, restart=tmp_path / "first" / "checkpoint.sphc")
    whole = read_checkpoint(tmp_path / "whole" / "checkpoint.sphc")
    second = read_checkpoint(tmp_path / "second" / "checkpoint.sphc")
    for name in ("x", "y", "u", "v", "rho", "p", "drho", "ax", "ay", "owner", "wraps",
                 "wraps_y", "records", "forces", "torques", "force_rows"):
        np.testing.assert_array_equal(whole[name], second[name], err_msg=name)
    assert (tmp_path / "whole" / "forces.csv").read_bytes() == \
        (tmp_path / "second" / "forces.csv").read_bytes()
    # Each record: the fixed measures, then each per-solid measure's count
    # and values: [F_x, F_y] and the torque of the one body, no walls.
    measures = sphchannel.settings.measures_schema()["measures"]
    fields = sum(m["type"] not in ("forces", "torques") for m in measures)
    assert whole["records"].shape[1] == fields + (1 + 2) + (1 + 1) + (1 + 0)


def test_the_estimated_reference_speed_bounds_the_flow_and_says_what_it_is(steady):
    """With a body V_ref is estimated from the dilute series (an
    overestimate of the mean speed) and the squeeze across the cell: at
    least the fluid's largest speed, within a factor of a few."""
    result, _out = steady
    derived = result.case.derived
    assert derived["v_ref_of"].startswith("estimate: 1.5 U height")
    snap = result.snapshots[-1]
    fastest = float(np.max(np.hypot(snap.u, snap.v)))
    assert fastest < derived["v_ref"] < 5 * fastest
    assert sphchannel.load_case(ARRAY, reference_speed=1e-4).derived["v_ref"] == 1e-4


def test_a_reference_speed_below_the_flow_warns_of_the_mach_number(tmp_path):
    """The fluid passing 0.1 c is told once, with the speed and what to set;
    the run goes on."""
    case = small_case(reference_speed=2e-6, sound_speed=2e-4, t_end=0.05,
                      output_interval=0.05)
    warnings = []
    result = sphchannel.run(case, out=tmp_path, warning=warnings.append)
    assert result.outcome == "completed"
    mach = [w for w in warnings if "Mach" in w]
    assert len(mach) == 1 and "reference_speed" in mach[0], warnings
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert any("Mach" in w for w in summary["warnings"])


def test_an_oscillating_drive_with_a_body_has_a_reference_speed():
    """V_ref of a body's scene comes from the largest force, so a drive that
    only oscillates is not taken for no drive."""
    case = small_case(body_force=0.0, body_force_amplitude=5e-4, oscillation_frequency=2.0)
    steady = small_case()
    assert case.derived["v_ref"] == pytest.approx(steady.derived["v_ref"])


#: A cylinder between the channel's walls: the finite-element reference's
#: geometries (benchmarks/fem_reference.py; H = 1 mm, period 1.5 mm), Stokes.
FEM = json.loads((CASES.parent / "benchmarks" / "results" / "fem_reference.json")
                 .read_text())["channel"]
#: The reference at the lattice's radius, and Navier-Stokes at small forces.
FEM_RADIUS = json.loads((CASES.parent / "benchmarks" / "results" / "fem_radius.json")
                        .read_text())["geometries"]


def channel_case(geometry, **overrides):
    g = FEM["geometries"][geometry]
    text = ("&domain\n length = 1.5e-3\n height = 1.0e-3\n nx = 60\n ny = 40\n/\n"
            "&fluid\n nu = 1.0e-6\n body_force = 1.0e-3\n/\n"
            f"&bodies\n body_x = 7.5e-4\n body_y = {g['y_c']!r}\n body_radius = {g['a']!r}\n/\n"
            "&numerics\n t_end = 1.5\n steady_tol = 2.0e-4\n/\n&output\n output_interval = 0.1\n/\n")
    return text, g["stokes"]["levels"][-1]


@pytest.mark.parametrize("geometry", ["C", "D"])
def test_a_cylinder_between_the_walls_matches_the_finite_element_stokes_flow(tmp_path,
                                                                             geometry):
    """60 x 40 particles (a = 5 dx), Stokes flow to the steady stop: the mean
    speed and the drag against the converged finite-element values per unit
    F. Measured: C (centred, blockage 0.25) U +0.38 %, drag -0.02 %; D (off
    centre) U +0.28 %, drag -0.03 %. Tolerance 1 %: the bar of Stokes flow,
    three times the mean speed's error here. The lift of the centred
    cylinder is zero by symmetry, to rounding. Off centre, at this force
    (Re = U 2a / nu = 0.008) the cylinder already carries an inertial lift:
    steady Navier-Stokes flow at the same force gives 1.28e-3 of the drag
    (benchmarks/fem_radius.py), SPH 1.9e-3; their difference (6e-4) is held
    below 1e-3 of the drag, the bar of the lift's symmetry in Stokes flow."""
    text, reference = channel_case(geometry)
    path = tmp_path / "case.nml"
    path.write_text(text)
    result = sphchannel.run(sphchannel.load_case(path), out=tmp_path / "out")
    assert result.outcome == "steady"
    last = result.measures[-1]
    force = 1.0e-3
    assert last["flow_rate"] / 1.0e-3 == pytest.approx(reference["U_per_F"] * force, rel=0.01)
    drag, lift = last["body_forces"][0]
    assert drag == pytest.approx(reference["drag_per_F"] * force, rel=0.01)
    assert last["drag_coefficient"] is None     # not an array
    # The walls' friction (measured D: bottom -0.12 %, top -0.06 %) and the
    # force balance: F times the fluid's mass = drag + the walls' friction
    # (measured 3e-5; the bar 0.5 %).
    walls = [last["wall_friction_bottom"], last["wall_friction_top"]]
    assert walls == pytest.approx([reference["wall_bottom_x_per_F"] * force,
                                   reference["wall_top_x_per_F"] * force], rel=0.01)
    assert drag + sum(walls) == pytest.approx(body_force_on_fluid(result.case), rel=5e-3)
    if geometry == "C":
        assert abs(lift) < 1e-10 * drag
    else:
        inertial = next(r["lift_over_drag"] for r in FEM_RADIUS[geometry]["inertial_lift"]
                        if r["F"] == force)
        assert abs(lift / drag - inertial) < 1e-3


@pytest.mark.slow
def test_the_lift_off_centre_falls_with_the_force_as_the_flows_inertia_does(tmp_path):
    """Geometry D, 60 x 40, Stokes settings at a tenth of the force (Re =
    0.0008): the lift over the drag falls from 1.9e-3 (F = 1e-3) to 6e-4
    (measured, at the steady stop near 2.4 s; Navier-Stokes: 1.3e-4).
    Tolerance: below 1e-3 of the drag, the bar of the lift's symmetry in
    Stokes flow, and within 1e-3 of the Navier-Stokes lift at this force."""
    force = 1.0e-4
    text, _ = channel_case("D")
    path = tmp_path / "case.nml"
    path.write_text(text.replace("body_force = 1.0e-3", f"body_force = {force!r}")
                    .replace("t_end = 1.5", "t_end = 4.0"))
    result = sphchannel.run(sphchannel.load_case(path, write_vtk=False), out=tmp_path / "out")
    assert result.outcome == "steady"
    drag, lift = result.measures[-1]["body_forces"][0]
    inertial = next(r["lift_over_drag"] for r in FEM_RADIUS["D"]["inertial_lift"]
                    if r["F"] == force)
    assert abs(lift) < 1e-3 * drag
    assert abs(lift / drag - inertial) < 1e-3


def test_the_shipped_channel_case_matches_the_finite_element_stokes_flow(tmp_path):
    """cases/cylinder_channel.nml (geometry B: blockage 0.5, off centre),
    60 x 40, to the steady stop. Measured: U +0.34 %, drag +0.05 %, the
    walls' friction -0.46 % and -0.25 %. Tolerance 1 %, the bar of Stokes
    flow."""
    case = sphchannel.load_case(CASES / "cylinder_channel.nml", write_vtk=False)
    result = sphchannel.run(case, out=tmp_path / "out")
    assert result.outcome == "steady"
    last = result.measures[-1]
    reference = FEM["geometries"]["B"]["stokes"]["reference"]["at_F=1e-3"]
    assert last["flow_rate"] / 1.0e-3 == pytest.approx(reference["U"], rel=0.01)
    assert last["body_forces"][0][0] == pytest.approx(reference["drag"], rel=0.01)
    assert [last["wall_friction_bottom"], last["wall_friction_top"]] == pytest.approx(
        [reference["wall_bottom_x"], reference["wall_top_x"]], rel=0.01)


def re1_case(tmp_path, **overrides):
    """Geometry B at Re = U 2a / nu = 1 (the reference's F), 60 x 40."""
    reference = FEM["geometries"]["B"]["re1"]["reference"]
    text, _ = channel_case("B")
    path = tmp_path / "re1.nml"
    path.write_text(text.replace("body_force = 1.0e-3", f"body_force = {reference['F']!r}"))
    return sphchannel.load_case(path, write_vtk=False, reference_speed=0.008, **overrides), \
        reference


def test_an_unshifted_body_scene_that_breaks_up_says_to_shift(tmp_path):
    """At Re 1 the unshifted particles streaming past the cylinder lose
    their order within 0.1 s (measured: the density bound at t = 0.075 s);
    the diagnosis names the settings that hold them."""
    case, _ = re1_case(tmp_path, shifting="off")
    with pytest.raises(sphchannel.UnstableRun) as caught:
        sphchannel.run(case, out=tmp_path / "out")
    assert "shifting = 'on', shifting_coefficient = 5, density_reinit = 1" in str(caught.value)


@pytest.mark.slow
def test_fluid_streaming_past_a_body_is_held_by_strong_shifting(tmp_path):
    """Re 1, geometry B, 60 x 40, shifting on with beta = 5 and the density
    re-initialised every step, to t = 0.6 s: the mean speed and the drag
    against the finite-element Navier-Stokes values. Measured at 0.2-0.6 s:
    Q and the drag within 0.3 % (a snapshot's drag wanders by about 0.3 %
    with the pressure noise). Tolerance 2 %, the bar at Re 10."""
    case, reference = re1_case(tmp_path, shifting="on", shifting_coefficient=5.0,
                               density_reinit=1, t_end=0.6, steady_tol=0.0)
    result = sphchannel.run(case, out=tmp_path / "out")
    last = result.measures[-1]
    assert last["flow_rate"] / 1.0e-3 == pytest.approx(reference["U"], rel=0.02)
    assert last["body_forces"][0][0] == pytest.approx(reference["drag"], rel=0.02)
