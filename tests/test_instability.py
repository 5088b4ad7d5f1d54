"""The two failures of long and fast runs, and their cures (docs/physics.md,
"Time stepping", "The x-varying instability", "Particle shifting",
"Density re-initialisation"): each against the exact solution or the
study's figures (benchmarks/results/stability.md)."""

import numpy as np
import pytest
import sphchannel
from conftest import CASES

POISEUILLE = CASES / "poiseuille_re0.1.nml"
COUETTE = CASES / "couette_re0.1.nml"
LATTICE = {"nx": 20, "ny": 40, "dt": 0.0, "reduction": "none", "output_times": []}


def growth(result, t_from):
    t = np.array([e["t"] for e in result.measures])
    spread = np.array([e["spread"] for e in result.measures])
    use = (t >= t_from) & (spread > 1e-13) & (spread < 1e-3)
    assert use.sum() >= 3, spread
    return np.polyfit(t[use], np.log(spread[use]), 1)[0]


@pytest.mark.slow
def test_a_seeded_mode_grows_at_the_studys_rate():
    # Re = 10, 20 x 40, shifting off: the study measures 6.4 nu/height^2
    # (1/s here) from rounding; a seed of 1e-9 V_ref grows at the same rate
    # once the seed's own (decaying) shape has given way to the mode.
    case = sphchannel.load_case(POISEUILLE, **LATTICE, body_force=8e-2, t_end=1.2,
                                output_interval=0.1, shifting="off",
                                perturbation_amplitude=1e-9)
    assert case.derived["columns"] == 20
    seeded = case.replace(reduction="auto")
    assert seeded.derived["columns"] == 20 and "perturbation_amplitude" in seeded.derived[
        "reduction"]
    rate = growth(sphchannel.run(case), 0.4)
    assert rate == pytest.approx(6.4, rel=0.2)


@pytest.mark.slow
def test_shifting_removes_the_growth_and_keeps_the_accuracy():
    # Re = 10 on the lattice, shifted ('auto' chooses it: unshifted the mode
    # would grow by e^19 by t_end, from rounding to about 1e-7 V_ref): the
    # spread stays at rounding (study: growth rate about 0), and the error
    # at its unshifted value (L2 0.127 %; bar 0.2 %).
    case = sphchannel.load_case(POISEUILLE, **LATTICE, body_force=8e-2, t_end=3.0,
                                output_interval=0.5)
    assert case.settings["shifting"] == "auto" and "shifting on" in case.report
    result = sphchannel.run(case)
    assert result.outcome == "completed"
    assert max(e["spread"] for e in result.measures) < 1e-12
    for errors in result.measures[1:]:
        assert errors["l2"] < 0.002 and errors["linf"] < 0.005, errors


@pytest.mark.slow
def test_density_reinitialisation_keeps_the_density_where_shifting_drifts_it():
    # Shifting alone drifts the mean density (7e-4 in 8 s at Re = 10, and
    # L2 0.13 -> 0.18 %); re-initialised every 20 steps it holds (2e-4).
    base = {"nx": 20, "ny": 40, "dt": 0.0, "body_force": 8e-2, "t_end": 3.0,
            "output_times": [3.0], "shifting": "on"}
    drifting = sphchannel.run(sphchannel.load_case(POISEUILLE, **base, density_reinit=0))  # never
    held = sphchannel.run(sphchannel.load_case(POISEUILLE, **base, density_reinit=20))
    drift = np.mean(drifting.snapshots[-1].rho) / 1000 - 1
    assert 1e-4 < drift < 1e-3
    assert abs(np.mean(held.snapshots[-1].rho) / 1000 - 1) < 2e-4
    assert held.measures[-1]["l2"] < drifting.measures[-1]["l2"]
    assert held.measures[-1]["l2"] < 0.0015


@pytest.mark.parametrize(("path", "drive"), [(POISEUILLE, {"body_force": 0.8}),
                                             (COUETTE, {"u_top": 3e-2})])
def test_the_start_at_mach_0_1_passes(path, drive):
    # Re = 100 (Poiseuille) and 30 (Couette), Morris's c (Mach 0.1), dt = 0:
    # the acoustic step, where c^2 dt / nu is 6.9 and 2.1, so euler takes
    # the density from the kicked velocities. Once stopped on the density
    # criterion at 0.01 and 0.03 s; against the exact solution now.
    case = sphchannel.load_case(path, nx=20, ny=40, dt=0.0, t_end=0.1,
                                output_times=[0.01, 0.05, 0.1], **drive)
    assert case.derived["mach"] == pytest.approx(0.1, rel=1e-9)
    assert "density from the kicked velocities" in case.report
    result = sphchannel.run(case)
    for errors in result.measures:
        assert errors["l2"] < 0.002 and errors["linf"] < 0.005, errors
    assert np.max(np.abs(result.snapshots[-1].rho / 1000 - 1)) < 0.01


@pytest.mark.slow
def test_the_early_warning_comes_long_before_the_blow_up():
    case = sphchannel.load_case(POISEUILLE, **LATTICE, body_force=8e-2, t_end=2.6,
                                output_interval=0.5, shifting="off")
    warned = []
    result = sphchannel.run(case, warning=warned.append)
    assert len(warned) == 1 == len(result.warnings)
    early = result.early_warning
    # The rate the study measures (6.4 nu/height^2), within 15 %: the
    # warning fits it over three decades of the spread, the study over more.
    assert early["rate_nu_per_height2"] == pytest.approx(6.4, rel=0.15)
    assert early["rate_per_second"] == pytest.approx(
        early["rate_nu_per_height2"] * case.settings["nu"] / case.settings["height"] ** 2)
    # The mode grows from rounding (1e-16 to 1e-15 of V_ref), so the time at
    # which the spread passes 1e-9 V_ref moves by ln(10) / 6.4 = 0.36 s for
    # each decade of the rounding: 1.9 s, give or take 0.4 s (a portable
    # build warns at 1.90 s). The density criterion fires at 4.8 s.
    assert early["spread"] == pytest.approx(1e-9)
    assert early["time"] == pytest.approx(1.9, abs=0.4)
    assert early["time"] < 0.5 * 4.8
    quiet = sphchannel.run(case.replace(body_force=8e-4, t_end=0.5), warning=warned.append)
    assert quiet.warnings == [] and quiet.early_warning is None and len(warned) == 1


@pytest.mark.slow
def test_re_10_runs_the_same_way_on_one_column_and_the_lattice():
    # Never a false stability: 'auto' and 'none' have the same outcome (both
    # shifted, both complete to 5.5 s, past the 4.9 s at which the unshifted
    # lattice blew up), with the same answer to 1e-6 of V_ref.
    settings = {"nx": 20, "ny": 40, "dt": 0.0, "body_force": 8e-2, "t_end": 5.5,
                "output_times": [5.5]}
    auto = sphchannel.load_case(POISEUILLE, **settings)
    none = auto.replace(reduction="none")
    assert auto.derived["columns"] == 1 and none.derived["columns"] == 20
    a, b = sphchannel.run(auto), sphchannel.run(none)
    assert a.outcome == b.outcome == "completed"
    assert np.max(np.abs(a.snapshots[-1].u - b.snapshots[-1].u)) < 1e-6 * auto.derived["v_ref"]


@pytest.mark.slow
def test_the_wendland_kernel_turns_the_shifted_growth_at_re_100_into_decay():
    # Re = 100, 20 x 40, shifted, a seed of 1e-9 V_ref, t = 0.1 to 0.5 s:
    # with the quintic at 1.1 dx (the cases' kernel) the mode still grows
    # (the study: 10.7 nu/height^2; 10.9 here), with the Wendland C2 at
    # 2 dx, which kernel = 'auto' takes above Re 30, it decays (-6.7). The
    # bounds sit about halfway to zero, so a kernel not applied, or shifting
    # not reaching it, fails.
    seeded = {**LATTICE, "body_force": 0.8, "t_end": 0.5, "output_interval": 0.02,
              "shifting": "on", "perturbation_amplitude": 1e-9}
    quintic = sphchannel.load_case(POISEUILLE, **seeded)
    wendland = quintic.replace(kernel="auto", h_factor=0.0, wall_layers=0)
    assert (quintic.derived["kernel"], wendland.derived["kernel"]) == ("quintic", "wendland")
    assert wendland.derived["h_factor"] == 2.0
    assert growth(sphchannel.run(quintic), 0.1) > 5
    assert growth(sphchannel.run(wendland), 0.1) < -3


@pytest.mark.parametrize(("drive", "body", "kernel", "h_factor"), [
    ({"body_force": 8e-4}, False, "quintic", 1.1),   # Re 0.1, the paper's
    ({"body_force": 0.24}, False, "quintic", 1.1),   # Re 30: the quintic holds shifted
    ({"body_force": 0.2401}, False, "wendland", 2.0),  # just above Re 30
    ({"body_force": 0.8}, False, "wendland", 2.0),   # Re 100
    ({"body_force": 0.8}, True, "quintic", 1.1),     # a body: the bodies' study's kernel
])
def test_kernel_auto_takes_the_wendland_c2_above_re_30_in_a_channel(drive, body, kernel,
                                                                     h_factor):
    bodies = {"body_x": [2.5e-4], "body_y": [5e-4], "body_radius": [1e-4]} if body else {}
    case = sphchannel.load_case(POISEUILLE, nx=20, ny=40, dt=0.0, kernel="auto", h_factor=0.0,
                                wall_layers=0, **drive, **bodies)
    assert (case.derived["kernel"], case.derived["h_factor"]) == (kernel, h_factor)
    assert case.derived["h"] == pytest.approx(h_factor * case.derived["dx"], rel=1e-12)
    assert f"{kernel} kernel" in case.report
    # A kernel or h set is taken as it is.
    fixed = case.replace(kernel="cubic", h_factor=1.3)
    assert (fixed.derived["kernel"], fixed.derived["h_factor"]) == ("cubic", 1.3)


@pytest.mark.parametrize(("settings", "why"), [
    ({"kernel": "wendland", "h_factor": 1.1}, "at h = 1.1 dx"),   # grew at 10.4 there
    ({"kernel": "wendland", "nx": 10, "ny": 20}, "20 particles across"),  # grew at 15
    ({"kernel": "cubic", "body_force": 0.8}, "Re = 100"),         # measured to Re 30
])
def test_a_kernel_beyond_its_measured_growth_runs_the_full_lattice_shifted(settings, why):
    # Where the growth table has no rows for the kernel, h, lattice or Re,
    # 'auto' never steps one column (that would hide the mode) and shifts.
    base = {"nx": 20, "ny": 40, "dt": 0.0, "h_factor": 0.0, "wall_layers": 0,
            "body_force": 0.08, "t_end": 0.5}
    case = sphchannel.load_case(POISEUILLE, **(base | settings))
    assert case.derived["columns"] == case.settings["nx"] and case.derived["shifting"]
    assert "unmeasured" in case.derived["reduction"] and why in case.derived["reduction"]
    measured = case.replace(**{k: v for k, v in base.items() if k in settings})
    assert measured.derived["columns"] == 1


def test_kernel_auto_keeps_the_quintic_when_h_factor_is_set():
    # The shipped cases set h_factor = 1.1: 'auto' at Re 100 then keeps the
    # quintic, since the Wendland C2 at 1.1 dx grows as fast and is inaccurate.
    case = sphchannel.load_case(POISEUILLE, nx=20, ny=40, dt=0.0, kernel="auto",
                                body_force=0.8)
    assert case.settings["h_factor"] == 1.1
    assert case.derived["kernel"] == "quintic" and "h_factor is set" in case.report


def test_kernel_auto_runs_the_papers_case_bit_for_bit():
    # At Re 0.1 'auto' is the quintic at 1.1 dx that the case file sets.
    paper = sphchannel.load_case(POISEUILLE, nx=20, ny=40, t_end=0.02, output_times=[0.02])
    auto = paper.replace(kernel="auto", h_factor=0.0)
    a, b = sphchannel.run(paper).snapshots[-1], sphchannel.run(auto).snapshots[-1]
    for field in ("x", "y", "u", "v", "rho"):
        assert np.array_equal(getattr(a, field), getattr(b, field))


@pytest.mark.parametrize("h_factor", [0.1, 0.49])
def test_an_h_factor_between_0_and_one_half_is_refused(h_factor):
    with pytest.raises(sphchannel.CaseError) as error:
        sphchannel.load_case(POISEUILLE, h_factor=h_factor)
    assert (error.value.kind, error.value.setting) == ("value", "h_factor")
    # The range the table gives h_factor: the words of a value's refusal.
    assert str(error.value).startswith(f"setting h_factor = {h_factor} is not accepted: "
                                       "expected a number in [0, 4]")


@pytest.mark.parametrize(("drive", "short", "long", "shared"), [
    ({"body_force": 8e-2}, 1.0, 10.0, [0.5, 1.0]),   # Re 10, the quintic
    ({"body_force": 0.8}, 0.09, 1.0, [0.05, 0.09]),  # Re 100, the Wendland C2
])
def test_a_longer_run_that_shifts_agrees_with_a_shorter_one_that_does_not(drive, short, long,
                                                                          shared):
    # shifting 'auto' depends on t_end: the short run does not shift, the
    # long one does (and re-initialises the density). At the times both
    # reach, they agree to a tenth of the long runs' bar (L2 0.5 % of V_ref,
    # so 5e-4 V_ref), with the defaults' kernel, h and lattice (one column
    # here; measured: 1.5e-5 and 4e-5 V_ref, mostly the re-initialised density).
    settings = {"nx": 20, "ny": 40, "dt": 0.0, "kernel": "auto", "h_factor": 0.0, **drive}
    a = sphchannel.load_case(POISEUILLE, **settings, t_end=short, output_times=shared)
    b = sphchannel.load_case(POISEUILLE, **settings, t_end=long, output_times=shared + [long])
    assert not a.derived["shifting"] and b.derived["shifting"]
    assert a.derived["kernel"] == b.derived["kernel"] == ("wendland" if short < 1 else "quintic")
    ra, rb = sphchannel.run(a), sphchannel.run(b)
    for sa, sb in zip(ra.snapshots, rb.snapshots[:len(shared)]):
        assert sa.t == sb.t
        assert np.max(np.abs(sa.u - sb.u)) < 5e-4 * a.derived["v_ref"]
