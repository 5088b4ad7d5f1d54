"""Each derived number and each measure is declared once (fortran/tables/derived.toml,
fortran/tables/measures.toml) and everything that lists them follows: the JSON of
the core, the fields of a result in Python, the columns of sweep.csv. And
the measure added to show it, the fluid's kinetic energy, against the exact
solution."""

import json
import subprocess
import sys

import numpy as np
import pytest
import sphchannel
from conftest import CASES, ROOT
from sphchannel.settings import derived_schema, measures_schema

GENERATOR = ROOT / "fortran" / "tables" / "generate_tables.py"
PAPER = CASES / "poiseuille_re0.1.nml"


def exact_kinetic_energy(case, t):
    """E = rho0 length / 2 integral of u(y, t)^2 dy, by the trapezium rule on a
    fine grid (the exact solution of sphchannel.exact_velocity)."""
    height = case.settings["height"]
    y = np.linspace(0.0, height, 4001)
    u = sphchannel.exact_velocity(case, y, t)
    integral = np.sum(0.5 * (u[1:] ** 2 + u[:-1] ** 2) * np.diff(y))
    return 0.5 * case.settings["rho0"] * case.settings["length"] * integral


@pytest.mark.parametrize("reduction", ["auto", "none"])
def test_kinetic_energy_follows_the_exact_solution(reduction):
    # Poiseuille from rest, 20 x 40: the particles' E against the exact
    # one at every output time. Its error is about twice the relative L2
    # error of u (0.1 % here), and the lattice sum of m u^2 against the
    # integral adds O(dx^2): a bar of 1 % of the steady value.
    case = sphchannel.load_case(PAPER, nx=20, ny=40, t_end=0.3, reduction=reduction,
                                output_times=[0.02, 0.1, 0.3], dt=0.0)
    result = sphchannel.run(case)
    steady = exact_kinetic_energy(case, 100.0)
    for errors in result.measures:
        exact = exact_kinetic_energy(case, errors["t"])
        assert abs(errors["kinetic_energy"] - exact) < 0.01 * steady, (errors["t"], exact)
    # And it grows from rest towards the steady value, which it does not pass.
    energies = [e["kinetic_energy"] for e in result.measures]
    assert energies == sorted(energies) and energies[-1] < 1.01 * steady


def test_every_snapshot_field_is_a_declared_measure_in_order(tmp_path):
    result = sphchannel.run(sphchannel.load_case(PAPER, nx=4, ny=8, t_end=0.01), out=tmp_path)
    names = [m["name"] for m in measures_schema()["measures"]]
    summary = json.loads((tmp_path / "summary.json").read_text())
    for snapshot in summary["snapshots"]:
        assert list(snapshot) == names
    assert [list(e) for e in result.measures] == [names] * len(result.measures)
    for measure in measures_schema()["measures"]:
        assert measure["meaning"] and isinstance(measure["unit"], str)


def test_the_derived_json_is_the_declared_table_in_order():
    case = sphchannel.load_case(PAPER)
    assert list(case.derived) == [d["name"] for d in derived_schema()]


@pytest.mark.slow
def test_sweep_columns_follow_the_declaration(tmp_path):
    sweep_file = tmp_path / "s.toml"
    sweep_file.write_text(f'case = "{PAPER}"\nworkers = 1\n[set]\nnx = 4\nny = 8\n'
                          't_end = 0.02\noutput_times = [0.01, 0.02]\n[grid]\nnu = [1e-6, 2e-6]\n')
    result = sphchannel.sweep(sweep_file, out=tmp_path / "out")
    header = (tmp_path / "out" / "sweep.csv").read_text().splitlines()[0].split(",")
    schema = measures_schema()
    at = [f"{m}_at_{t}" for t in ("0.01", "0.02") for m in schema["sweep_at"]]
    assert header == (["id", "nu", "outcome", "message", "steps", "wall_seconds",
                       "particle_steps_per_second", "kernel_used", "h_factor_used",
                       "columns", "shifting_used"] + schema["sweep_columns"] + at)
    row = result.rows[0]
    summary = json.loads((tmp_path / "out" / "points" / row["id"] / "summary.json").read_text())
    assert row["kinetic_energy_final"] == summary["snapshots"][-1]["kinetic_energy"]
    assert row["l2_max"] == max(s["l2"] for s in summary["snapshots"])


def generate(tmp_path, which, text):
    table = tmp_path / f"{which}.toml"
    table.write_text(text)
    return subprocess.run([sys.executable, str(GENERATOR), which, str(table),
                           str(tmp_path / "out.f90"), str(tmp_path / "out.json")],
                          capture_output=True, text=True, check=False)


@pytest.mark.parametrize(("which", "text", "words"), [
    ("measures", ('sweep_columns = ["l2_mean"]\n[a]\nl2 = { type = "real", unit = "", '
     'meaning = "m" }\n'), "sweep column 'l2_mean'"),
    ("measures", ('[a]\nx = { type = "real", unit = "", meaning = "m" }\n[b]\n'
     'x = { type = "real", unit = "", meaning = "m" }\n'), "x is declared twice"),
    ("measures", '[a]\nx = { type = "vector", unit = "", meaning = "m" }\n', "type 'vector'"),
    ("derived", '[a]\nx = { type = "real", unit = "", meaning = "m", colour = 1 }\n',
     "unknown fields ['colour']"),
    ("derived", '[a]\nx = { type = "real", meaning = "m" }\n', "x has no unit"),
])
def test_the_generator_refuses_a_table_it_cannot_follow(tmp_path, which, text, words):
    done = generate(tmp_path, which, text)
    assert done.returncode == 1 and words in done.stderr, done.stderr
    assert not (tmp_path / "out.f90").exists()


def test_a_new_measure_is_one_line_of_the_table(tmp_path):
    text = (ROOT / "fortran" / "tables" / "measures.toml").read_text() + (
        'momentum = { type = "real", unit = "kg/s", meaning = "x momentum per unit depth" }\n')
    done = generate(tmp_path, "measures", text)
    assert done.returncode == 0, done.stderr
    fortran = (tmp_path / "out.f90").read_text()
    assert "real(dp) :: momentum = 0" in fortran and "call j%add('momentum', r%momentum)" in fortran
    names = [m["name"] for m in json.loads((tmp_path / "out.json").read_text())["measures"]]
    assert names[-1] == "momentum"
