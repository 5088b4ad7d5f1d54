"""Finite-element reference for the spin-up of PySPH's lattice_cylinders: the
drag K(t) of the square array from rest, unsteady Navier-Stokes flow.

Install and run as benchmarks/fem_reference.py (NGSolve, optional, only for
the benchmarks)::

    OMP_NUM_THREADS=1 .fem-venv/bin/python benchmarks/fem_transient.py [--out DIR]

About two minutes on one core. Writes fem_transient.json and fem_transient.md.

Why
---
cases/pysph_lattice_cylinders.nml (L = 0.1 m, a = 0.02 m, nu = 1e-6 m^2/s,
F = 1.5e-7 m/s^2) starts from rest, and its viscous time L^2 / nu is
1e4 s: the flow is still spinning up at the times a run is stopped (PySPH's
example stops at 1000 s; its value quoted at 2500 s). K(t) = rho F L^2 /
(mu U(t)) then lies above the steady K, and a run is judged against the
exact K at the same time, not against the steady one. This script gives
K(t) every 100 s to 5000 s.

Equations
---------
Those of fem_reference.py with the time derivative kept, in its
dimensionless form (length L, velocity F L^2 / nu, time L^2 / nu):

    du/dt - div sigma + G div(u (x) u) = e_x,   div u = 0,   G = F L^3 / nu^2,

from u = 0. BDF2 in time (the first step from u^-1 = u^0 = 0), the
convection extrapolated from the two previous steps (2 u^n - u^n-1), so
each step solves the same Stokes-like system (factorised once). Taylor-Hood
P3/P2 on fem_reference.py's curved mesh. Converged in time (two time steps)
and in space (two mesh levels); the last K(t) against the steady
Navier-Stokes K of fem_reference.py.
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import sys
import time
from pathlib import Path

from fem_reference import array_solver
from fem_solver import RESULTS, log, ngs, rel

#: PySPH's examples/lattice_cylinders.py (cases/pysph_lattice_cylinders.nml).
LENGTH, RADIUS, NU, FORCE = 0.1, 0.02, 1.0e-6, 1.5e-7
#: The output interval and the end [s].
INTERVAL, T_END = 100.0, 5000.0
#: (mesh level, time step [s]): the reference, a coarser mesh, a longer step.
RUNS = ((1, 2.5), (0, 2.5), (1, 5.0))


def spin_up(level: int, dt_seconds: float) -> dict:
    """K(t) every INTERVAL seconds, from rest."""
    time_scale = LENGTH ** 2 / NU
    dt = dt_seconds / time_scale
    g = FORCE * LENGTH ** 3 / NU ** 2
    solver, _ = array_solver(math.pi * (RADIUS / LENGTH) ** 2, level)
    space = solver.X
    (u, p), (v, q) = space.TnT()
    stokes = (2 * ngs.InnerProduct(ngs.Sym(ngs.grad(u)), ngs.Sym(ngs.grad(v)))
              - ngs.div(v) * p - ngs.div(u) * q)
    mass = ngs.BilinearForm(space)
    mass += u * v * ngs.dx
    mass.Assemble()
    system = ngs.BilinearForm(space)
    system += (stokes + 1.5 / dt * u * v) * ngs.dx
    system.Assemble()
    inverse = system.mat.Inverse(solver.freedofs, inverse="umfpack")
    now, before, extrapolated = (ngs.GridFunction(space) for _ in range(3))
    u_ext = extrapolated.components[0]
    convection = ngs.LinearForm(space)
    convection += g * ngs.InnerProduct(ngs.grad(v) * u_ext, u_ext) * ngs.dx
    rhs, new = now.vec.CreateVector(), now.vec.CreateVector()
    history, steps = [], round(T_END / dt_seconds)
    every = round(INTERVAL / dt_seconds)
    for step in range(1, steps + 1):
        extrapolated.vec.data = 2.0 * now.vec - before.vec
        convection.Assemble()
        rhs.data = solver.f.vec + convection.vec + mass.mat * (2.0 / dt * now.vec
                                                              - 0.5 / dt * before.vec)
        new.data = inverse * rhs
        before.vec.data = now.vec
        now.vec.data = new
        if step % every == 0:
            mean_speed = ngs.Integrate(now.components[0][0], solver.mesh)   # cell area 1
            history.append({"t": step * dt_seconds, "K": 1.0 / mean_speed})
    return {"level": level, "dt": dt_seconds, "ndof": solver.ndof, "history": history}


def main(argv=None) -> int:
    cli = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    cli.add_argument("--out", type=Path, default=RESULTS, help="results folder")
    args = cli.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    runs = []
    for level, dt in RUNS:
        runs.append(spin_up(level, dt))
        log(f"level {level}, dt {dt} s: K(1000 s) {runs[-1]['history'][9]['K']:.5f}, "
            f"K(5000 s) {runs[-1]['history'][-1]['K']:.5f}")
    reference, coarse_mesh, long_step = runs
    steady = json.loads((RESULTS / "fem_reference.json").read_text())["array"][
        "lattice_cylinders"]["levels"][-1]["K_navier_stokes"]
    rows = [{"t": r["t"], "K": r["K"], "K_over_steady": r["K"] / steady,
             "relerr_mesh": rel(m["K"], r["K"]), "relerr_step": rel(s["K"], r["K"])}
            for r, m, s in zip(reference["history"], coarse_mesh["history"],
                               long_step["history"])]
    result = {"meta": {"script": "benchmarks/fem_transient.py", "ngsolve_version": ngs.__version__,
                       "python": platform.python_version(), "threads": 1,
                       "run_seconds": time.perf_counter() - start},
              "case": {"L": LENGTH, "a": RADIUS, "nu": NU, "F": FORCE},
              "K_steady_navier_stokes": steady, "runs": runs, "K_of_t": rows}
    (args.out / "fem_transient.json").write_text(json.dumps(result, indent=1) + "\n")
    lines = ["# The spin-up of PySPH's lattice_cylinders: K(t) from rest", "",
             (f"Unsteady Navier-Stokes, Taylor-Hood P3/P2, BDF2 (benchmarks/fem_transient.py). "
              f"Reference: mesh level {reference['level']} ({reference['ndof']} dofs), "
              f"dt = {reference['dt']:g} s; 'mesh' and 'step': the relative difference of "
              f"mesh level {coarse_mesh['level']} and of dt = {long_step['dt']:g} s. Steady "
              f"K (fem_reference.py): {steady:.4f}."), "",
             "| t [s] | K(t) | K(t) / K steady - 1 | mesh | step |", "|---|---|---|---|---|"]
    for r in rows:
        if r["t"] % 500 == 0 or r["t"] <= 300:
            lines.append(f"| {r['t']:.0f} | {r['K']:.4f} | {100 * (r['K_over_steady'] - 1):+.3f} % "
                         f"| {r['relerr_mesh']:.1e} | {r['relerr_step']:.1e} |")
    lines += ["", (f"NGSolve {ngs.__version__}, {result['meta']['run_seconds']:.0f} s on one "
                   "core; every 100 s in fem_transient.json.")]
    (args.out / "fem_transient.md").write_text("\n".join(lines) + "\n")
    log(f"wrote {args.out / 'fem_transient.json'} and .md")
    return 0


if __name__ == "__main__":
    sys.exit(main())
