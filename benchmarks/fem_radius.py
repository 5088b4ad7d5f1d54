"""Finite-element Stokes reference for the cylinder between the channel walls
at the radius the SPH lattice actually represents.

Install and run as benchmarks/fem_reference.py (NGSolve, optional, only for
the benchmarks)::

    OMP_NUM_THREADS=1 .fem-venv/bin/python benchmarks/fem_radius.py [--out DIR]

About six minutes on one core. Writes fem_radius.json and fem_radius.md.

Why
---
An SPH body is the set of lattice points inside its circle: the points
((i + 1/2) dx, (j + 1/2) dx) with distance < a from the centre are removed
from the fluid (fortran/physics/sph_bodies.f90). The fluid then lacks
N_inside dx^2 of area, not pi a^2, so the lattice represents a cylinder of
the area-equivalent radius

    a_eff = dx sqrt(N_inside / pi),

which wanders with a / dx (the lattice points in a circle, Gauss's circle
problem): +0.29 % at a = 10 dx and 20 dx, +0.65 % at 15 dx, -1.34 % at
7.5 dx. With half the channel blocked the mean speed changes 2-3 times as
fast as the radius, so this alone moves U by up to 1.7 %, and the SPH error
against the reference at the nominal radius does not fall monotonically with
resolution. This script solves the Stokes reference (the same solver, mesh
rule and mesh levels as fem_reference.py, only the radius changed) at a_eff
for each geometry and each resolution of benchmarks/bodies_channel.py,
and the steady Navier-Stokes flow at the force of the Re 10 reference for
the off-centre geometries (B, D), which the benchmark reports its errors
against as well as against the nominal radius.
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import sys
import time
from pathlib import Path

import numpy as np
from fem_reference import channel_quantities, channel_solver
from fem_solver import CH_H, CH_L, CHANNEL_GEOMS, NU, RESULTS, log, ngs, rel

#: The resolutions of benchmarks/bodies_channel.py (nx, ny: dx = L/nx = H/ny).
RESOLUTIONS = ((60, 40), (90, 60), (120, 80))
#: The centre along x of the benchmark's cylinder (half way along the period).
X_CENTRE = 0.5 * CH_L
#: The geometries of the benchmark's Re 10 runs (off centre).
RE10_GEOMETRIES = ("B", "D")
#: The body forces of the lift against Re (the Stokes runs' 1e-3 among them).
LIFT_FORCES = (1.0e-4, 3.0e-4, 1.0e-3, 3.0e-3)
#: The two finest mesh levels of fem_reference.py.
LEVELS = (1, 2)


def lattice_inside(a: float, y_c: float, nx: int, ny: int) -> int:
    """The lattice points strictly inside the circle (the SPH rule)."""
    dx = CH_L / nx
    x = (np.arange(nx) + 0.5) * dx
    y = (np.arange(ny) + 0.5) * dx
    xx, yy = np.meshgrid(x, y)
    return int(np.count_nonzero((xx - X_CENTRE) ** 2 + (yy - y_c) ** 2 < a * a))


def stokes(geometry: str, radius: float, level: int) -> dict:
    """U and drag per unit F of Stokes flow with the cylinder's radius changed."""
    g = dict(CHANNEL_GEOMS[geometry], a=radius)
    solver, _ = channel_solver(g, level)
    solver.solve(0.0)
    q = channel_quantities(solver, g, 1.0)
    return {"level": level, "ndof": solver.ndof, "U_per_F": q["U"], "drag_per_F": q["drag"]}


def navier_stokes(geometry: str, radius: float, force: float, level: int) -> dict:
    """U, drag and lift of steady Navier-Stokes flow at the body force of the
    Re 10 reference (fem_reference.py), with the cylinder's radius changed."""
    g = dict(CHANNEL_GEOMS[geometry], a=radius)
    solver, _ = channel_solver(g, level)
    solver.solve(0.0)                       # Stokes, Newton's first iterate
    solver.solve(force * CH_H ** 3 / NU ** 2)
    q = channel_quantities(solver, g, force)
    return {"level": level, "U": q["U"], "drag": q["drag"], "lift": q["lift"]}


def main(argv=None) -> int:
    cli = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    cli.add_argument("--out", type=Path, default=RESULTS, help="results folder")
    args = cli.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    result = {"meta": {"script": "benchmarks/fem_radius.py", "levels": list(LEVELS),
                       "ngsolve_version": ngs.__version__, "python": platform.python_version(),
                       "threads": 1},
              "geometries": {}}
    re10 = json.loads((RESULTS / "fem_reference.json").read_text())["channel"]["geometries"]
    for name, geometry in CHANNEL_GEOMS.items():
        a = geometry["a"]
        force = re10[name]["re10"]["reference"]["F"]
        nominal = {level: stokes(name, a, level) for level in LEVELS}
        entry = {"a": a, "y_c": geometry["yc"],
                 "nominal": {"U_per_F": nominal[LEVELS[-1]]["U_per_F"],
                             "drag_per_F": nominal[LEVELS[-1]]["drag_per_F"]},
                 "resolutions": {}}
        for nx, ny in RESOLUTIONS:
            dx = CH_L / nx
            assert math.isclose(dx, CH_H / ny)
            inside = lattice_inside(a, geometry["yc"], nx, ny)
            a_eff = dx * math.sqrt(inside / math.pi)
            solved = [stokes(name, a_eff, level) for level in LEVELS]
            fine, coarse = solved[-1], solved[0]
            entry["resolutions"][f"{nx}x{ny}"] = {
                "nx": nx, "ny": ny, "a_over_dx": a / dx, "N_inside": inside, "a_eff": a_eff,
                "a_eff_over_a": a_eff / a, "U_per_F": fine["U_per_F"],
                "drag_per_F": fine["drag_per_F"],
                "U_over_nominal": fine["U_per_F"] / entry["nominal"]["U_per_F"],
                "drag_over_nominal": fine["drag_per_F"] / entry["nominal"]["drag_per_F"],
                "U_relerr_two_finest": rel(coarse["U_per_F"], fine["U_per_F"]),
                "drag_relerr_two_finest": rel(coarse["drag_per_F"], fine["drag_per_F"])}
            r = entry["resolutions"][f"{nx}x{ny}"]
            # Re 10 at the reference's F (the benchmark's Re 10 runs: B, D).
            if name in RE10_GEOMETRIES:
                flows = [navier_stokes(name, a_eff, force, level) for level in LEVELS]
                r["re10"] = {"F": force, **{k: flows[-1][k] for k in ("U", "drag", "lift")},
                             "relerr_two_finest": {k: rel(flows[0][k], flows[-1][k])
                                                   for k in ("U", "drag", "lift")}}
            log(f"{name} {nx} x {ny}: N_inside {inside}, a_eff/a - 1 = {a_eff / a - 1:+.3%}, "
                f"U {r['U_over_nominal'] - 1:+.3%}, drag {r['drag_over_nominal'] - 1:+.3%} "
                f"(two finest meshes {r['U_relerr_two_finest']:.1e}, "
                f"{r['drag_relerr_two_finest']:.1e})")
        # The inertial lift at small Re (the nominal radius): Navier-Stokes at
        # the Stokes runs' forces.
        entry["inertial_lift"] = []
        for small_force in LIFT_FORCES:
            flows = [navier_stokes(name, a, small_force, level) for level in LEVELS]
            fine = flows[-1]
            entry["inertial_lift"].append(
                {"F": small_force, "U": fine["U"], "drag": fine["drag"], "lift": fine["lift"],
                 "Re": fine["U"] * 2 * a / NU, "lift_over_drag": fine["lift"] / fine["drag"],
                 "lift_relerr_two_finest": rel(flows[0]["lift"], fine["lift"])})
            log(f"{name} F {small_force:g}: lift / drag {fine['lift'] / fine['drag']:+.3e}")
        result["geometries"][name] = entry
    result["meta"]["run_seconds"] = time.perf_counter() - start
    (args.out / "fem_radius.json").write_text(json.dumps(result, indent=1))
    lines = ["## Stokes reference at the lattice's effective radius", "",
             ("| geometry | resolution | a / dx | lattice points inside | a_eff / a - 1 "
              "| U / U(a) - 1 | drag / drag(a) - 1 | two finest meshes (U, drag) |"),
             "|---|---|---|---|---|---|---|---|"]
    for name, entry in result["geometries"].items():
        for key, r in entry["resolutions"].items():
            lines.append(f"| {name} | {key.replace('x', ' x ')} | {r['a_over_dx']:g} "
                         f"| {r['N_inside']} | {100 * (r['a_eff_over_a'] - 1):+.3f} % "
                         f"| {100 * (r['U_over_nominal'] - 1):+.3f} % "
                         f"| {100 * (r['drag_over_nominal'] - 1):+.3f} % "
                         f"| {r['U_relerr_two_finest']:.1e}, {r['drag_relerr_two_finest']:.1e} |")
    lines += ["", "## The inertial lift at small Reynolds numbers (nominal radius)", "",
              ("Steady Navier-Stokes flow at small body forces: the lift over the drag "
               "(zero in Stokes flow; in geometries A and C zero by symmetry at any Re)."), "",
              "| geometry | F [m/s^2] | Re = U 2a / nu | lift / drag | two finest meshes (lift) |",
              "|---|---|---|---|---|"]
    for name, entry in result["geometries"].items():
        if name not in RE10_GEOMETRIES:
            continue
        for r in entry["inertial_lift"]:
            lines.append(f"| {name} | {r['F']:g} | {r['Re']:.4f} | {r['lift_over_drag']:+.3e} "
                         f"| {r['lift_relerr_two_finest']:.1e} |")
    lines += ["", (f"NGSolve {ngs.__version__}, mesh levels {LEVELS[0]} and {LEVELS[-1]} of "
                   f"fem_reference.py, {result['meta']['run_seconds']:.0f} s on one core.")]
    (args.out / "fem_radius.md").write_text("\n".join(lines) + "\n")
    log(f"wrote {args.out / 'fem_radius.json'} and .md")
    return 0


if __name__ == "__main__":
    sys.exit(main())
