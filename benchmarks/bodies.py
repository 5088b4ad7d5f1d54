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
  against the plain periodic channel of the same lattice spacing with as
  many particles stepped (fewer rows: the fixed costs of a step weigh the
  same), against the square 50 x 50 channel, and against the first channel
  with its particles displaced at random by 0.1 dx (the flow past a body
  disorders the lattice, and with it the kernel-table lookups, which miss
  the first-level cache; the channel's rows stay in order), full lattice,
  6000 steps each, interleaved: each round runs the four once, the ratios are taken
  within a round (the machine's speed drifts between rounds) and the median
  over the rounds is quoted with its range.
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
    save_figure,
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
#: Rounds of the cost row (the four scenes once each, interleaved; the
#: median over the rounds is taken).
REPEATS = 15
#: The disordered channel of the cost row: jitter (fraction of dx).
DISORDER = 0.1
#: The steady stop: Q and the drag change by less than this over 0.1 s (the
#: particles streaming past the lattice of the body make K wander by about
#: 1e-4 over 0.1 s, so 1e-4 would not stop).
STEADY_TOL = 5.0e-4
#: PySPH's lattice_cylinders (100 x 100, transport-velocity formulation), run
#: to t = 2500 s on 2 cores like these: K and wall time. The flow is still
#: spinning up then (the exact K(2500 s) is 0.74 % above the steady K:
#: fem_transient.py), so K is judged against the exact K at that time.
PYSPH = {"K": 30.64, "t": 2500.0, "wall_seconds": 486.0}


def fem_k(phi: float) -> float:
    """K of the finite-element reference at phi: a cubic through the four
    nearest points of its dense grid (step 0.005), in ln K."""
    grid = json.loads((RESULTS / "fem_reference.json").read_text())["array"]["dense_grid"]
    phis, ks = np.array(grid["phi"]), np.log(np.array(grid["K"]))
    nearest = np.argsort(np.abs(phis - phi))[:4]
    return float(np.exp(np.polyval(np.polyfit(phis[nearest], ks[nearest], 3), phi)))


def run_array(phi: float, n: int, quick: bool) -> dict:
    length = 1.0e-3
    overrides = {"nx": n, "ny": n, "body_radius": [length * math.sqrt(phi / math.pi)],
                 "write_vtk": False, "write_profiles": False, "steady_tol": STEADY_TOL}
    if quick:
        overrides |= {"t_end": 0.05, "output_interval": 0.025}
    case = sphchannel.load_case(CASES / "cylinder_array.nml", **overrides)
    with tempfile.TemporaryDirectory() as folder:
        result = sphchannel.run(case, out=folder)
    last = result.measures[-1]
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
    """The case as shipped (PySPH's 100 x 100, shifted), the same at 60 x 60,
    at 60 x 60 on to 5000 s (the steady state), and with the shifting
    defaults (off with a body: the particles streaming past the body's
    staircase pack and the density passes the 3 % blow-up bound). K(t) at
    every output time against the finite-element spin-up at the same time."""
    exact = fem_spin_up()
    variants = {"as shipped (100 x 100)": {},
                "60 x 60": {"nx": 60, "ny": 60},
                "60 x 60 to 5000 s": {"nx": 60, "ny": 60, "t_end": 5000.0},
                "the defaults (unshifted), 100 x 100": {"shifting": "auto",
                                                        "shifting_coefficient": 1.0,
                                                        "density_reinit": -1}}
    rows = []
    for label, extra in variants.items():
        overrides = {"write_vtk": False, "write_profiles": False} | extra
        if quick:
            overrides |= {"t_end": 200.0, "output_interval": 100.0, "nx": 30, "ny": 30}
        case = sphchannel.load_case(CASES / "pysph_lattice_cylinders.nml", **overrides)
        with tempfile.TemporaryDirectory() as folder:
            try:
                result = sphchannel.run(case, out=folder)
                note = ""
            except sphchannel.UnstableRun as error:
                result = error.result
                note = (f"stopped at t = {error.diagnosis['time']:.0f} s "
                        f"({error.diagnosis['criterion']})")
        history = [{"t": e["t"], "K": e["drag_coefficient"],
                    "K_exact": exact_k(exact, e["t"])}
                   for e in result.measures if e["t"] >= exact["t"][0]]
        last = history[-1] if history else {"t": 0.0, "K": float("nan"), "K_exact": float("nan")}
        # The lattice's body has the area of phi_eff, not phi: the exact K
        # at phi_eff, scaled by the steady Stokes K's ratio (dense grid).
        d = case.derived
        area_factor = fem_k(d["solid_fraction_effective"]) / fem_k(d["solid_fraction"])
        drive = body_force_on_fluid(case)
        rows.append({"variant": label, "n": case.settings["nx"],
                     "phi_eff": d["solid_fraction_effective"], "t": last["t"], "K": last["K"],
                     "K_exact": last["K_exact"], "error": last["K"] / last["K_exact"] - 1,
                     "error_effective": last["K"] / (last["K_exact"] * area_factor) - 1,
                     "history": history,
                     "force_balance_last": (result.measures[-1]["body_forces"][0][0] / drive - 1
                                            if result.measures else float("nan")),
                     "wall_seconds": result.wall_seconds, "outcome": result.outcome,
                     "note": note})
    return rows


def fem_spin_up() -> dict:
    """The finite-element spin-up of the case (fem_transient.py): K(t) at
    its output times and the steady K."""
    result = json.loads((RESULTS / "fem_transient.json").read_text())
    return {"t": [r["t"] for r in result["K_of_t"]], "K": [r["K"] for r in result["K_of_t"]],
            "steady": result["K_steady_navier_stokes"]}


def exact_k(spin_up: dict, t: float) -> float:
    """The exact K at time t, interpolated between the spin-up's outputs."""
    return float(np.interp(t, spin_up["t"], spin_up["K"]))


def run_cost(quick: bool) -> dict:
    steps = 200 if quick else 6000
    body = sphchannel.load_case(CASES / "cylinder_array.nml", write_vtk=False,
                                write_profiles=False, steady_tol=0.0)
    dt = body.derived["dt"]
    common = {"dt": dt, "t_end": steps * dt, "output_times": [steps * dt], "write_vtk": False,
              "write_profiles": False, "nx": 50, "ny": 50}
    array = sphchannel.load_case(CASES / "cylinder_array.nml", steady_tol=0.0, **common)

    def channel(ny: int, jitter: float = 0.0):
        """The plain channel of the array's lattice (dx), ny rows of fluid."""
        return sphchannel.load_case(CASES / "poiseuille_re0.1.nml", length=1.0e-3,
                                    height=ny * 1.0e-3 / 50, reduction="none",
                                    body_force=5.0e-4, jitter=jitter, **(common | {"ny": ny}))

    # The channel with as many particles stepped as the array (its walls
    # count), and the square channel of the same lattice.
    square = channel(50)
    walls = square.derived["n_stepped"] - square.derived["n_fluid"]
    rows_same = round((array.derived["n_stepped"] - walls) / 50)
    # And the same channel with its particles displaced at random by up to
    # DISORDER dx: the lattice disordered as the flow past a body disorders
    # it, which the channel's rows never are.
    cases = {"array": array, "channel": channel(rows_same), "channel_square": square,
             "channel_disordered": channel(rows_same, DISORDER)}
    costs = {name: [] for name in cases}
    for _ in range(REPEATS):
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
    def ratios(other: str, per: str) -> list[float]:
        """The array against another scene, per particle-step ('n_stepped')
        or per fluid particle-step ('n_fluid'), round by round."""
        scale = cases[other].derived[per] / array.derived[per]
        return [a / b * scale for a, b in zip(costs["array"], costs[other])]

    for key, other, per in (("ratio", "channel", "n_stepped"),
                            ("ratio_fluid", "channel", "n_fluid"),
                            ("ratio_square", "channel_square", "n_stepped"),
                            ("ratio_disordered", "channel_disordered", "n_stepped")):
        by_round = ratios(other, per)
        row[key] = statistics.median(by_round)
        row[f"{key}_range"] = [min(by_round), max(by_round)]
    return row


def write_markdown(path, rows, pysph, cost, info) -> None:
    """bodies.md; pysph and cost: None or a part as bodies_*.json holds it,
    {"provenance": the line of the run that made it, "rows": its rows}."""
    made = {name: part["provenance"] for name, part in (("pysph", pysph), ("cost", cost))
            if part}
    pysph, cost = (part["rows"] if part else None for part in (pysph, cost))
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
        exact = fem_spin_up()
        pysph_exact, steady = exact_k(exact, PYSPH["t"]), exact["steady"]
        lines += ["", "## PySPH's lattice_cylinders (L = 0.1 m, a = 0.02 m, Re 2)", "",
                  f"{made['pysph']}.", "",
                  ("`cases/pysph_lattice_cylinders.nml` from rest. The flow spins up over "
                   "thousands of seconds (the viscous time L^2 / nu is 1e4 s): K(t) is "
                   "compared with the finite-element spin-up at the same time "
                   "(results/fem_transient.md; steady K "
                   f"{steady:.4f}, at 2500 s {pysph_exact:.4f}). 'At phi_eff': against "
                   "the exact K(t) times the steady Stokes K's ratio at phi_eff and phi (the "
                   "lattice's body has the area of phi_eff). Figure: bodies_pysph.png."), "",
                  ("| code | particles | t [s] | K | exact K(t) | error | at phi_eff "
                   "| error at 1000, 2000 s | wall [s] | note |"),
                  "|---|---|---|---|---|---|---|---|---|---|"]
        for r in pysph:
            at = {round(h["t"]): h["K"] / h["K_exact"] - 1 for h in r["history"]}
            middle = ", ".join(f"{100 * at[t]:+.2f} %" for t in (1000, 2000) if t in at)
            lines.append(f"| sphchannel, {r['variant']} ({r['outcome']}) | {r['n']} x {r['n']} "
                         f"| {r['t']:.0f} | {r['K']:.3f} | {r['K_exact']:.3f} "
                         f"| {100 * r['error']:+.2f} % | {100 * r['error_effective']:+.2f} % "
                         f"| {middle} | {r['wall_seconds']:.0f} | {r['note']} |")
        lines += [(f"| PySPH, transport velocity | 100 x 100 | {PYSPH['t']:.0f} | {PYSPH['K']} "
                   f"| {pysph_exact:.3f} | {100 * (PYSPH['K'] / pysph_exact - 1):+.2f} % | | "
                   f"| {PYSPH['wall_seconds']:.0f} | its own run on 2 cores like these |")]
    if cost:
        lines += ["", ("## Cost per particle-step (full lattice, dx = L / 50, 6000 steps, "
                  f"Python API, median of {REPEATS} rounds, interleaved)"), "",
                  f"{made['cost']}.", "",
                  ("| scene | particles stepped (fluid) | ns per particle-step | "
                  "ns per fluid particle-step |"), "|---|---|---|---|"]
        for key, name in (("array", "array, phi = 0.2, 50 x 50"),
                          ("channel", "channel, as many particles stepped"),
                          ("channel_square", "channel, 50 x 50 and its walls"),
                          ("channel_disordered",
                           f"channel, as many particles stepped, jitter {DISORDER} dx")):
            if f"{key}_particles" in cost:
                lines.append(f"| {name} | {cost[f'{key}_particles']} ({cost[f'{key}_fluid']}) "
                             f"| {cost[f'{key}_ns_per_particle_step']:.0f} "
                             f"| {cost[f'{key}_ns_per_fluid_step']:.0f} |")
        def ratio(key: str) -> str:
            spread = (f" ({cost[f'{key}_range'][0]:.2f}-{cost[f'{key}_range'][1]:.2f} "
                      "over the rounds)" if f"{key}_range" in cost else "")
            return f"{cost[key]:.2f}{spread}"

        lines += ["", (f"Ratio array / channel at the same particle count, the median of the "
                  f"rounds' ratios: {ratio('ratio')} per particle-step, {ratio('ratio_fluid')} "
                  "per fluid particle-step"
                  + (f"; against the 50 x 50 channel (more particles stepped): "
                     f"{ratio('ratio_square')}" if "ratio_square" in cost else "")
                  + (f"; against the disordered channel: {ratio('ratio_disordered')}"
                     if "ratio_disordered" in cost else "") + ".")]
    path.write_text("\n".join(lines) + "\n")


def plot_pysph(path, pysph, info) -> None:
    """K(t) of the PySPH case against the finite-element spin-up, and the
    error at every output time."""
    plt = pyplot()

    exact = fem_spin_up()
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    axes[0].semilogy(exact["t"], exact["K"], "k-", label="finite elements (spin-up)")
    for k, r in enumerate(pysph):
        t = [h["t"] for h in r["history"]]
        axes[0].semilogy(t, [h["K"] for h in r["history"]], "o", ms=3, mfc="none",
                         color=f"C{k}", label=f"sphchannel, {r['variant']}")
        axes[1].plot(t, [100 * (h["K"] / h["K_exact"] - 1) for h in r["history"]], "o-",
                     ms=3, color=f"C{k}", label=f"sphchannel, {r['variant']}")
    pysph_exact = exact_k(exact, PYSPH["t"])
    for ax, value in ((axes[0], PYSPH["K"]), (axes[1], 100 * (PYSPH["K"] / pysph_exact - 1))):
        ax.plot([PYSPH["t"]], [value], "k*", ms=10, label="PySPH (its run, 2500 s)")
    axes[0].set_ylabel("K(t) = F L^2 / (nu U(t))")
    axes[1].set_ylabel("K(t) / exact K(t) - 1 [%]")
    axes[1].set_ylim(-3, 3)
    axes[1].axhline(0, color="0.6", lw=1)
    for ax in axes:
        ax.set_xlabel("t [s]")
        ax.legend(fontsize=7)
    fig.suptitle("PySPH's lattice_cylinders from rest: K(t) against the exact spin-up",
                 fontsize=10)
    save_figure(fig, path, info)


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
    save_figure(fig, path, info)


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
        pysph = {"provenance": provenance_line(info), "rows": run_pysph(args.quick)}
        for r in pysph["rows"]:
            print(f"pysph case, {r['variant']}: K {r['K']:.3f} ({100 * r['error']:+.2f} %), "
                  f"{r['wall_seconds']:.0f} s {r['note']}", file=sys.stderr)
    if args.only in (None, "cost"):
        cost = {"provenance": provenance_line(info), "rows": run_cost(args.quick)}
        print(f"cost: {cost['rows']}", file=sys.stderr)
    names = []
    if args.only in (None, "channel"):
        names += write_channel(folder, run_channel(args.quick), run_lift(args.quick), info)
    elif args.only == "lift":
        names += write_channel(folder, None, run_lift(args.quick), info)
    if rows:
        write_csv(folder / "bodies.csv", rows, info)
        plot(folder / "bodies.png", rows, info)
        names += ["bodies.csv", "bodies.png"]
    if pysph is not None:
        plot_pysph(folder / "bodies_pysph.png", pysph["rows"], info)
        names.append("bodies_pysph.png")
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
