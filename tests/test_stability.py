"""Blow-up detection: each criterion on a tiny case made to fail it, in both
front ends. The run stops with a diagnosis (exit 3, diagnosis.json,
last_good_state.csv; sphchannel.UnstableRun in Python) and no output file
holds a NaN. Also the step limits, the integrators' orders in time, the
automatic time step and the steady-state stop."""

import json
import sys

import numpy as np
import pytest
import sphchannel
from conftest import CASES, run_command

CASE = CASES / "poiseuille_re0.1.nml"
TINY = {"nx": 12, "ny": 24, "t_end": 1.0, "output_times": [1.0], "allow_unstable": True}
DT_VISCOUS = 2.6259e-4  # 0.125 h^2 / nu at 12 x 24, h = 1.1 dx

# Observed here: euler blows up between 4 and 5 viscous limits, kdk between
# 2 and 3 (docs/results/stability.md, stability map); beyond them the criteria fire.
FAILING = {
    "speed": {"dt": 6 * DT_VISCOUS, "check_interval": 10},
    # The flow itself compresses the fluid by about 1e-5: a bound of 1e-6
    # fires on it, one column or the full lattice alike.
    "density": {"dt": DT_VISCOUS, "check_interval": 10, "max_density_deviation": 1e-6},
    "outside": {"dt": 5 * DT_VISCOUS, "check_interval": 1, "max_density_deviation": 1e3,
                    "max_speed_factor": 1e30},
    # c^2 (rho - rho0) overflows: the pressure becomes infinite, then NaN.
    "non-finite": {"sound_speed": 1e160, "dt": 2e-5, "check_interval": 10},
}
FIELDS = {"criterion", "step", "time", "particle", "x", "y", "u", "v", "rho", "p",
          "value", "threshold", "message"}


def as_args(settings):
    args = []
    for key, value in (TINY | settings).items():
        text = sphchannel.case.format_override(key, value)
        args += ["--set", text]
    return args


@pytest.mark.parametrize("reduction", ["auto", "none"])
@pytest.mark.parametrize("criterion", FAILING)
def test_python_api_raises_unstable_run_with_a_diagnosis(criterion, reduction):
    case = sphchannel.load_case(CASE, **(TINY | FAILING[criterion]), reduction=reduction)
    assert case.derived["columns"] == (1 if reduction == "auto" else 12)
    with pytest.raises(sphchannel.UnstableRun) as caught:
        sphchannel.run(case)
    error = caught.value
    assert error.criterion == criterion
    assert FIELDS <= set(error.diagnosis)
    assert error.time == pytest.approx(error.step * case.derived["dt"])
    # The last good state is the last check passed: finite, before the failure.
    good = error.last_good
    assert good.step < error.step
    for name in ("x", "y", "u", "v", "rho", "p"):
        assert np.all(np.isfinite(getattr(good, name)))
    assert criterion in str(error) and "dt = " in str(error)


# Through both command lines: one criterion in the fast set (the Python API
# test above takes every criterion), the others in the slow one.
@pytest.mark.parametrize("criterion", [c if c == "density" else pytest.param(c, marks=pytest.mark.slow)
                                       for c in FAILING])
def test_both_front_ends_stop_with_exit_3_and_no_nan(criterion, fortran, tmp_path):
    for front, args in (("fortran", [fortran, str(CASE)]),
                        ("python", [sys.executable, "-m", "sphchannel", "run", str(CASE)])):
        out = tmp_path / front
        done = run_command(args + as_args(FAILING[criterion]) + ["--out", str(out)])
        assert done.returncode == 3, (done.stdout, done.stderr)
        assert "Traceback" not in done.stderr and "unstable run" in done.stderr
        diagnosis = json.loads((out / "diagnosis.json").read_text())
        assert diagnosis["criterion"] == criterion
        assert FIELDS <= set(diagnosis)
        # No NaN or infinity in any number written (JSON writes them as null).
        for path in out.glob("*.json"):
            json.loads(path.read_text(),
                       parse_constant=lambda c, p=path: pytest.fail(f"{c} in {p}"))
        for path in out.glob("*.csv"):
            assert np.all(np.isfinite(np.loadtxt(path, delimiter=",", skiprows=1))), path
        state = np.loadtxt(out / "last_good_state.csv", delimiter=",", skiprows=1)
        assert state.shape == (12 * 24, 7) and np.all(np.isfinite(state))
        summary = json.loads((out / "summary.json").read_text())
        assert summary["outcome"] == "unstable"


def test_front_ends_diagnose_the_same_failure(fortran, tmp_path):
    found = []
    for front, args in (("fortran", [fortran, str(CASE)]),
                        ("python", [sys.executable, "-m", "sphchannel", "run", str(CASE)])):
        out = tmp_path / front
        run_command(args + as_args(FAILING["speed"]) + ["--out", str(out)])
        found.append(json.loads((out / "diagnosis.json").read_text()))
    assert found[0]["step"] == found[1]["step"]
    assert found[0]["particle"] == found[1]["particle"]
    assert found[0]["u"] == pytest.approx(found[1]["u"], rel=1e-12)


def test_a_stale_diagnosis_is_removed_by_a_good_run(fortran, tmp_path):
    run_command([fortran, str(CASE)] + as_args(FAILING["speed"]) + ["--out", str(tmp_path)])
    assert (tmp_path / "diagnosis.json").exists()
    done = run_command([fortran, str(CASE)] + as_args({"dt": 0.0, "t_end": 0.01,
                                                            "output_times": [0.01]})
                       + ["--out", str(tmp_path)])
    assert done.returncode == 0, done.stderr
    assert not (tmp_path / "diagnosis.json").exists()


@pytest.mark.parametrize("setting", ["dt=1e-3", "sound_speed=1e-4"])
def test_broken_limits_are_refused_unless_allowed(setting):
    key, value = setting.split("=")
    with pytest.raises(sphchannel.CaseError) as error:
        sphchannel.load_case(CASE, **{key: float(value)})
    assert (error.value.kind, error.value.setting) == ("limit", key)
    case = sphchannel.load_case(CASE, allow_unstable=True, **{key: float(value)})
    assert "warning" in case.report


def test_dt_zero_picks_the_smallest_limit():
    case = sphchannel.load_case(CASE, dt=0.0)
    d = case.derived
    assert d["dt"] == pytest.approx(min(d["dt_acoustic"], d["dt_force"], d["dt_viscous"]))
    assert d["dt"] == pytest.approx(0.125 * (1.1 * 1.25e-5) ** 2 / 1e-6)  # viscous rules
    couette = sphchannel.load_case(CASES / "couette_re0.1.nml", dt=0.0)
    assert couette.derived["dt_force"] is None  # no body force: no force limit (JSON null)


@pytest.mark.parametrize(("integrator", "order"), [("euler", 1.0), ("kdk", 2.0)])
def test_integrator_order_in_time(integrator, order):
    # Couette start-up to t = 0.01 s, 20 x 40 particles: only the time step
    # varies, and the reference is a run 32 times finer, so the difference
    # is time error alone (spatial error cancels).
    t_end = 0.01
    base = {"nx": 20, "ny": 40, "t_end": t_end, "output_times": [t_end], "integrator": integrator}
    couette = CASES / "couette_re0.1.nml"
    reference = sphchannel.run(sphchannel.load_case(
        couette, **(base | {"integrator": "kdk", "dt": t_end / 3392}))).snapshots[-1].u
    errors = []
    for n in (106, 212, 424):
        snap = sphchannel.run(sphchannel.load_case(couette, **(base | {"dt": t_end / n})))
        errors.append(np.max(np.abs(snap.snapshots[-1].u - reference)))
    measured = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    # Measured: euler 1.000, kdk 2.01-2.02.
    assert measured == pytest.approx([order, order], abs=0.1)


@pytest.mark.slow
@pytest.mark.parametrize("reduction", ["auto", "none"])
def test_steady_tol_stops_at_steady_state_without_the_exact_solution(reduction):
    case = sphchannel.load_case(CASE, nx=20, ny=40, dt=0.0, t_end=3.0, output_times=[],
                                output_interval=0.05, steady_tol=1e-3, reduction=reduction)
    result = sphchannel.run(case)
    assert result.outcome == "steady"
    last = result.measures[-1]
    # Slowest mode e^(-t / 0.101 s): a change below 1e-3 V_ref per 0.05 s
    # means the transient is below ~2e-3 V_ref, so stopping near t = 0.7 s.
    assert 0.4 < last["t"] < 1.2
    assert last["change"] < 1e-3
    assert last["l2"] < 0.002
    assert result.steps < case.derived["n_steps"]
