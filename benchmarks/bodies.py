"""Bodies in the flow: the drag of a square array of cylinders against
Sangani & Acrivos (1982), its convergence with resolution, PySPH's
lattice_cylinders example, and the cost of a body per particle-step.

    .venv/bin/python benchmarks/bodies.py [--quick] [--out DIR] [--only PART]

Parts (--only picks one):

- ``array``: cases/cylinder_array.nml at phi = 0.1, 0.2, 0.3, 0.4 (the radius
  a = L sqrt(phi / pi)), each at nx = ny = 40, 60, 80, run from rest to the
  steady stop (Q and the drag changing by less than 1e-4 over 0.1 s). K is
  compared at the nominal phi with the published table, and at the
  effective phi_eff = 1 - n_fluid dx^2 / L^2 (the area the fluid particles
  leave) with this project's finite-element solution interpolated there
  (benchmarks/results/fem_reference.json, dense grid of phi, converged to
  1e-6). Also the force balance: the body force on the fluid against the
  force on the body.
- ``pysph``: cases/pysph_lattice_cylinders.nml, the configuration of PySPH's
  examples/lattice_cylinders.py (L = 0.1 m, a = 0.02 m, 100 x 100, Re about
  2), against the finite-element Navier-Stokes K of the same problem.
- ``cost``: the cost per particle-step of the array at phi = 0.2 (50 x 50)
  against the plain periodic channel of the same lattice, full lattice,
  2000 steps each, interleaved, median of 3.
- ``channel``: a cylinder between the channel walls against the
  finite-element reference, Stokes flow at three resolutions in four
  geometries and Re 10 off centre, and u along two lines behind the
  cylinder (benchmarks/bodies_channel.py says what is run; it writes
  bodies_channel.{csv,md,png}, bodies_channel_lines.{json,png}), and the
  lift against Re (bodies_channel_lift.csv).
- ``lift``: the channel's lift against Re only (a minute); the channel's
  markdown and figures are redrawn with the committed bodies_channel.csv.

Writes bodies.csv, bodies.md and bodies.png (K against phi with the table;
the error against resolution and against wall time) to benchmarks/results.
--quick runs each point for 0.05 s at nx = 30 and 40 (checks the script).
"""

from __future__ import annotations

import json
import math
import os
import statistics
import sys
import tempfile
import time

import numpy as np
import sphchannel
from bodies_channel import run_channel, run_lift, write_channel
from common import (
    CASES,
    RESULTS,
    body_force_on_fluid,
    done,
    parser,
    provenance,
    provenance_line,
    pyplot,
    results_folder,
    sign_figure,
    write_csv,
)

#: Sangani & Acrivos (1982), square array: K = F / (mu U) at phi.
SANGANI_ACRIVOS = {0.05: 15.56, 0.1: 24.83, 0.2: 51.53, 0.3: 102.9, 0.4: 217.89, 0.5: 532.55}
PHIS = (0.1, 0.2, 0.3, 0.4)
#: Particles across the cell at each phi: resolutions at which the radius is
#: a whole number of dx to within 1 % (a/dx = 5, 10, 15 at phi = 0.1; 10, 15,
#: 20, 25 at 0.2; 13, 17, 21 at 0.3; 15, 20, 25 at 0.4), so that the staircase of
#: lattice points inside the cylinder keeps its shape (the outermost points
#: on the axes half a dx inside the surface) and the error falls steadily.
#: Between them K scatters by about 1 % with the staircase (SCATTER).
RESOLUTIONS = {0.1: (28, 56, 84), 0.2: (40, 60, 80, 100), 0.3: (42, 55, 68), 0.4: (42, 56, 70)}
#: phi = 0.2 at resolutions between those: a/dx = 12.6 and 17.7, the points
#: on the axes 0.1 and 0.2 dx inside the surface.
SCATTER = (50, 70)
#: The steady stop: Q and the drag change by less than this over 0.1 s (the
#: particles streaming past the lattice of the body make K wander by about
#: 1e-4 over 0.1 s, so 1e-4 would not stop).
STEADY_TOL = 5.0e-4
#: PySPH's lattice_cylinders, run to t = 2500 s on these 2 cores (its own
#: 1000 s stops about 3 % short of steady state): K and wall time.
PYSPH = {"K": 30.64, "wall_seconds": 486.0}


def fem_k(phi: float) -> float:
    """K of the finite-element reference at phi: a cubic through the four
    nearest points of its dense grid (step 0.005), in ln K."""
    grid = json.loads((RESULTS / "fem_reference.json").read_text())["array"]["dense_grid"]
    phis, ks = np.array(grid["phi"]), np.log(np.array(grid["K"]))
    nearest = np.argsort(np.abs(phis - phi))[:4]
    return float(np.exp(np.polyval(np.polyfit(phis[nearest], ks[nearest], 3), phi)))


def fem_pysph_k() -> float:
    levels = json.loads((RESULTS / "fem_reference.json").read_text())["array"][
        "lattice_cylinders"]["levels"]
    return float(levels[-1]["K_navier_stokes"])


def run_array(phi: float, n: int, quick: bool) -> dict:
    length = 1.0e-3
    overrides = {"nx": n, "ny": n, "body_radius": [length * math.sqrt(phi / math.pi)],
                 "write_vtk": False, "write_profiles": False, "steady_tol": STEADY_TOL}
    if quick:
        overrides |= {"t_end": 0.05, "output_interval": 0.025}
    case = sphchannel.load_case(CASES / "cylinder_array.nml", **overrides)
    with tempfile.TemporaryDirectory() as folder:
        result = sphchannel.run(case, out=folder)
    last = result.errors[-1]
    d = case.derived
    k = last["drag_coefficient"]
    drive = body_force_on_fluid(case)
    row = {"phi": phi, "n": n, "a_over_dx": overrides["body_radius"][0] / d["dx"],
           "phi_eff": d["solid_fraction_effective"], "t": last["t"], "outcome": result.outcome,
           "K": k, "K_table": SANGANI_ACRIVOS[phi], "K_fem_at_phi_eff": fem_k(
               d["solid_fraction_effective"]),
           "force_balance": last["body_forces"][0][0] / drive - 1,
           "wall_seconds": result.wall_seconds, "particles": d["n_stepped"]}
    row["error_nominal"] = k / row["K_table"] - 1
    row["error_effective"] = k / row["K_fem_at_phi_eff"] - 1
    return row


def run_pysph(quick: bool) -> list[dict]:
    """The case as shipped (shifting on, twice Morris's sound speed), and
    with the defaults for both (the density of the particles that stream
    past the body's staircase then passes the 3 % blow-up bound)."""
    reference = fem_pysph_k()
    variants = {"shifting off (auto with a body), Morris's c": {"shifting": "auto",
                                                               "sound_speed": 0.0},
                "as shipped: shifting on, c twice Morris's": {}}
    rows = []
    for label, extra in variants.items():
        overrides = {"write_vtk": False, "write_profiles": False} | extra
        if quick:
            overrides |= {"t_end": 50.0, "output_interval": 25.0, "nx": 40, "ny": 40}
        case = sphchannel.load_case(CASES / "pysph_lattice_cylinders.nml", **overrides)
        with tempfile.TemporaryDirectory() as folder:
            try:
                result = sphchannel.run(case, out=folder)
                note = ""
            except sphchannel.UnstableRun as error:
                result = error.result
                note = f"blew up at t = {error.diagnosis['time']:.0f} s ({error.diagnosis['criterion']})"
        last = result.errors[-1] if result.errors else {"drag_coefficient": float("nan"), "t": 0.0}
        drive = body_force_on_fluid(case)
        forces = [e["body_forces"][0][0] / drive - 1 for e in result.errors[-5:]]
        rows.append({"variant": label, "K": last["drag_coefficient"], "K_fem": reference,
                     "t": last["t"], "error": last["drag_coefficient"] / reference - 1,
                     "force_balance_last5": forces, "wall_seconds": result.wall_seconds,
                     "outcome": result.outcome, "note": note})
    return rows


def run_cost(quick: bool) -> dict:
    steps = 200 if quick else 6000
    body = sphchannel.load_case(CASES / "cylinder_array.nml", write_vtk=False,
                                write_profiles=False, steady_tol=0.0)
    dt = body.derived["dt"]
    common = {"dt": dt, "t_end": steps * dt, "output_times": [steps * dt], "write_vtk": False,
              "write_profiles": False, "nx": 50, "ny": 50}
    cases = {
        "array": sphchannel.load_case(CASES / "cylinder_array.nml", steady_tol=0.0, **common),
        "channel": sphchannel.load_case(CASES / "poiseuille_re0.1.nml", length=1.0e-3,
                                        height=1.0e-3, reduction="none", body_force=5.0e-4,
                                        **common),
    }
    costs = {name: [] for name in cases}
    for _ in range(3):
        for name, case in cases.items():   # interleaved
            with tempfile.TemporaryDirectory() as folder:
                result = sphchannel.run(case, out=folder)
            costs[name].append(result.wall_seconds / result.steps)
    row = {}
    for name, case in cases.items():
        step = statistics.median(costs[name])
        row[f"{name}_particles"] = case.derived["n_stepped"]
        row[f"{name}_fluid"] = case.derived["n_fluid"]
        row[f"{name}_ns_per_particle_step"] = 1e9 * step / case.derived["n_stepped"]
        row[f"{name}_ns_per_fluid_step"] = 1e9 * step / case.derived["n_fluid"]
    row["ratio"] = row["array_ns_per_particle_step"] / row["channel_ns_per_particle_step"]
    row["ratio_fluid"] = row["array_ns_per_fluid_step"] / row["channel_ns_per_fluid_step"]
    return row


def write_markdown(path, rows, pysph, cost, info) -> None:
    lines = ["# Bodies: a square array of cylinders in Stokes flow", "",
             f"{provenance_line(info)}. Generated by `benchmarks/bodies.py`.", "",
             ("K = F L^2 / (nu U) from the flow rate, at the steady stop (Q and the drag "
             f"changing by < {STEADY_TOL:g} over 0.1 s). 'nominal': against Sangani & Acrivos at the "
             "phi asked for; 'effective': against the finite-element K at phi_eff = 1 - "
             "n_fluid dx^2 / L^2, the area the fluid particles leave, which the SPH drag "
             "follows (the comparison this project uses: docs/physics.md, Bodies). Force "
             "balance: drag / (F x fluid mass) - 1."), "",
             ("Rows marked * are between the resolutions of the convergence study "
             "(the radius not a whole number of dx): the scatter of the staircase."), "",
             ("| phi | n | a/dx | phi_eff | K | K table | error (nominal) | K FE at phi_eff | "
             "error (effective) | force balance | t [s] | wall [s] |"),
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        star = " *" if r["phi"] == 0.2 and r["n"] in SCATTER else ""
        lines.append(f"| {r['phi']} | {r['n']}{star} | {r['a_over_dx']:.2f} | {r['phi_eff']:.5f} | "
                     f"{r['K']:.3f} | {r['K_table']} | {100 * r['error_nominal']:+.2f} % | "
                     f"{r['K_fem_at_phi_eff']:.3f} | {100 * r['error_effective']:+.2f} % | "
                     f"{100 * r['force_balance']:+.3f} % | {r['t']:.2f} | "
                     f"{r['wall_seconds']:.1f} |")
    if pysph:
        lines += ["", "## PySPH's lattice_cylinders (L = 0.1 m, a = 0.02 m, 100 x 100, Re 2)",
                  "", "| code | K | error against the FE Navier-Stokes K | wall [s] | note |",
                  "|---|---|---|---|---|"]
        for r in pysph:
            lines.append(f"| sphchannel, {r['variant']} (t = {r['t']:.0f} s, {r['outcome']}) | "
                         f"{r['K']:.3f} | {100 * r['error']:+.2f} % | {r['wall_seconds']:.0f} | "
                         f"{r['note']}; force balance over the last 5 outputs: "
                         + ", ".join(f"{100 * f:+.1f} %" for f in r["force_balance_last5"])
                         + " |")
        lines += [(f"| PySPH, transport velocity (t = 2500 s) | {PYSPH['K']} | "
                  f"{100 * (PYSPH['K'] / pysph[0]['K_fem'] - 1):+.2f} % | "
                  f"{PYSPH['wall_seconds']:.0f} | its own measurement on these 2 cores |"),
                  "", f"Finite-element K (Navier-Stokes, converged): {pysph[0]['K_fem']:.4f}."]
    if cost:
        lines += ["", ("## Cost per particle-step (50 x 50 lattice, full lattice, 6000 steps, "
                  "Python API, median of 3, interleaved)"), "",
                  ("| scene | particles stepped (fluid) | ns per particle-step | "
                  "ns per fluid particle-step |"), "|---|---|---|---|",
                  (f"| array, phi = 0.2 | {cost['array_particles']} ({cost['array_fluid']}) | "
                  f"{cost['array_ns_per_particle_step']:.0f} | "
                  f"{cost['array_ns_per_fluid_step']:.0f} |"),
                  (f"| channel, walls | {cost['channel_particles']} ({cost['channel_fluid']}) | "
                  f"{cost['channel_ns_per_particle_step']:.0f} | "
                  f"{cost['channel_ns_per_fluid_step']:.0f} |"),
                  "", (f"Ratio array / channel: {cost['ratio']:.2f} per particle-step, "
                  f"{cost['ratio_fluid']:.2f} per fluid particle-step (the channel's 400 "
                  "wall particles cost less than fluid ones).")]
    path.write_text("\n".join(lines) + "\n")


def plot(path, rows, info) -> None:
    plt = pyplot()

    fig, axes = plt.subplots(1, 3, figsize=(14, 4.2))
    table_phi = sorted(SANGANI_ACRIVOS)
    axes[0].semilogy(table_phi, [SANGANI_ACRIVOS[p] for p in table_phi], "k-",
                     label="Sangani & Acrivos")
    finest = [max((r for r in rows if r["phi"] == phi), key=lambda r: r["n"])
              for phi in PHIS if any(r["phi"] == phi for r in rows)]
    axes[0].semilogy([r["phi"] for r in finest], [r["K"] for r in finest], "o", color="C0",
                     label="sphchannel, finest of each phi")
    axes[0].set_xlabel("solid fraction phi")
    axes[0].set_ylabel("K = F L^2 / (nu U)")
    axes[0].legend(fontsize=8)
    for k, phi in enumerate(PHIS):
        mine = [r for r in rows if r["phi"] == phi and r["n"] not in SCATTER]
        if not mine:
            continue
        axes[1].loglog([r["n"] for r in mine], [abs(r["error_nominal"]) * 100 for r in mine],
                       "o-", color=f"C{k}", label=f"phi = {phi}, nominal")
        axes[1].loglog([r["n"] for r in mine], [abs(r["error_effective"]) * 100 for r in mine],
                       "s--", color=f"C{k}", label=f"phi = {phi}, effective")
        axes[2].loglog([r["wall_seconds"] for r in mine],
                       [abs(r["error_effective"]) * 100 for r in mine], "s--", color=f"C{k}",
                       label=f"phi = {phi}")
    axes[1].set_xlabel("particles across the cell, n")
    axes[1].set_ylabel("|K error| [%]")
    axes[1].legend(fontsize=6)
    axes[2].set_xlabel("wall time to the steady stop [s]")
    axes[2].set_ylabel("|K error| at phi_eff [%]")
    axes[2].legend(fontsize=7)
    fig.tight_layout(rect=(0, 0.03, 1, 1))
    sign_figure(fig, info)
    fig.savefig(path, dpi=120)


def replot(folder) -> int:
    """bodies.png and bodies.md again from the rows of bodies.csv, and the
    PySPH and cost parts from bodies_pysph.json and bodies_cost.json."""
    import csv

    with open(folder / "bodies.csv", newline="") as stream:
        table = list(csv.DictReader(stream))
    info = {k[4:]: v for k, v in table[0].items() if k.startswith("run_")}
    rows = []
    for entry in table:
        row = {k: v for k, v in entry.items() if not k.startswith("run_")}
        for k, v in row.items():
            if k in ("n", "particles"):
                row[k] = int(v)
            elif k != "outcome":
                row[k] = float(v)
        rows.append(row)
    parts = [json.loads((folder / f"bodies_{p}.json").read_text())
             if (folder / f"bodies_{p}.json").exists() else None for p in ("pysph", "cost")]
    plot(folder / "bodies.png", rows, info)
    write_markdown(folder / "bodies.md", rows, parts[0], parts[1], info)
    names = ["bodies.png", "bodies.md"]
    if (folder / "bodies_channel.csv").exists():
        names += write_channel(folder, None, None, info)
    return done(folder, names)


def main() -> int:
    cli = parser(__doc__)
    cli.add_argument("--only", choices=("array", "pysph", "cost", "channel", "lift"),
                     default=None, help="one part (lift: the channel's lift against Re only)")
    cli.add_argument("--replot", action="store_true",
                     help="redraw the markdown and figures from the CSV files (no runs)")
    args = cli.parse_args()
    folder = results_folder(args)
    info = provenance(threads=os.cpu_count() or 1)
    if args.replot:
        return replot(folder)
    rows, pysph, cost = [], None, None
    points = [(phi, n) for phi in PHIS for n in ((30, 40) if args.quick else RESOLUTIONS[phi])]
    if not args.quick:
        points += [(0.2, n) for n in SCATTER]
    if args.only in (None, "array"):
        for phi, n in points:
                started = time.perf_counter()
                rows.append(run_array(phi, n, args.quick))
                r = rows[-1]
                print(f"phi {phi} n {n}: K {r['K']:.3f} ({100 * r['error_nominal']:+.2f} % "
                      f"nominal, {100 * r['error_effective']:+.2f} % effective), "
                      f"{time.perf_counter() - started:.0f} s", file=sys.stderr)
    if args.only in (None, "pysph"):
        pysph = run_pysph(args.quick)
        for r in pysph:
            print(f"pysph case, {r['variant']}: K {r['K']:.3f} ({100 * r['error']:+.2f} %), "
                  f"{r['wall_seconds']:.0f} s {r['note']}", file=sys.stderr)
    if args.only in (None, "cost"):
        cost = run_cost(args.quick)
        print(f"cost: {cost}", file=sys.stderr)
    names = []
    if args.only in (None, "channel"):
        names += write_channel(folder, run_channel(args.quick), run_lift(args.quick), info)
    elif args.only == "lift":
        names += write_channel(folder, None, run_lift(args.quick), info)
    if rows:
        write_csv(folder / "bodies.csv", rows, info)
        plot(folder / "bodies.png", rows, info)
        names += ["bodies.csv", "bodies.png"]
    for name, part in (("pysph", pysph), ("cost", cost)):
        if part is not None:
            (folder / f"bodies_{name}.json").write_text(json.dumps(part, indent=1) + "\n")
            names.append(f"bodies_{name}.json")
    if rows:
        write_markdown(folder / "bodies.md", rows, pysph, cost, info)
        names.append("bodies.md")
    return done(folder, names)


if __name__ == "__main__":
    raise SystemExit(main())
