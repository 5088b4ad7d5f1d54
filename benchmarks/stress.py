"""Stress test: where the method holds and where it breaks.

    .venv/bin/python benchmarks/stress.py [--quick] [--workers 2] [--out DIR]

Sweeps, on the Poiseuille case at 20 x 40 particles (unless said), from rest
to t = 0.5 s:
  (a) dt / dt_viscous from 0.25 to 6, for each integrator;
  (b) Reynolds number 0.1, 1, 10, 100, by the body force (Poiseuille) and
      by the wall speed (Couette), dt = 0 (automatic);
  (c) h / dx from 1.0 to 1.6;
  (d) random initial jitter of the positions, 0 to 10 % of dx;
  (e) the sound speed, 0.5 to 4 times Morris's choice;
  (f) a long run to t = 10 s.
Each point records stable or not (the blow-up criterion), the L2 and Linf
errors against the exact solution at the last good time, the largest
density deviation, and the mass balance (particle masses are fixed, so the
total mass is exact; the volume sum_i m_i / rho_i against the channel's
measures how well the continuity equation keeps the density consistent).
Writes stress.csv, stress.md and stability_map.png to benchmarks/results,
and prints the predicted stability limits next to the observed ones.
--quick runs a few points of each sweep to t = 0.02 s.
"""

from __future__ import annotations

import csv
import multiprocessing
import os
import sys
import time
from pathlib import Path

import numpy as np
from common import (
    CASES,
    done,
    parser,
    provenance,
    provenance_line,
    results_folder,
    sign_figure,
    write_csv,
)

POISEUILLE = CASES / "poiseuille_re0.1.nml"
COUETTE = CASES / "couette_re0.1.nml"
BASE = {"nx": 20, "ny": 40, "t_end": 0.5, "output_times": [0.1, 0.5], "allow_unstable": True,
            "wall_layers": 0}  # as many wall layers as the kernel support needs
QUICK = {"t_end": 0.02, "output_times": [0.01, 0.02]}
DT_FACTORS = [0.25, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0, 6.0]


def points(quick: bool) -> list[tuple[str, str, float, str, dict]]:
    """(sweep, label, value, case file, overrides)."""
    out = [point + (quick,) for point in all_points()]
    if not quick:
        return out
    # The first and the last point of each sweep.
    keys = [(p[0], p[1]) for p in out] + [None]
    return [p for k, p in enumerate(out)
            if k == 0 or keys[k] != keys[k - 1] or keys[k] != keys[k + 1]]


def all_points() -> list[tuple[str, str, float, str, dict]]:
    out = []
    for integrator in ("euler", "kdk"):
        for f in DT_FACTORS:
            out.append(("a: dt / dt_viscous", integrator, f, str(POISEUILLE),
                        {"integrator": integrator, "dt_factor": f}))
    for re in (0.1, 1.0, 10.0, 100.0):
        out.append(("b: Reynolds number", "poiseuille (force)", re, str(POISEUILLE),
                    {"body_force": 8e-4 * re / 0.1, "dt": 0.0}))
        out.append(("b: Reynolds number", "couette (wall)", re, str(COUETTE),
                    {"u_top": 1e-4 * re / 0.1, "dt": 0.0}))
    for hf in (1.0, 1.1, 1.2, 1.3, 1.4, 1.5, 1.6):
        out.append(("c: h / dx", "euler", hf, str(POISEUILLE), {"h_factor": hf, "dt": 0.0}))
    for jitter in (0.0, 0.02, 0.04, 0.06, 0.08, 0.1):
        out.append(("d: jitter / dx", "euler", jitter, str(POISEUILLE),
                    {"jitter": jitter, "dt": 0.0}))
    for cf in (0.5, 0.75, 1.0, 1.5, 2.0, 3.0, 4.0):
        out.append(("e: c / c_Morris", "euler", cf, str(POISEUILLE),
                    {"sound_factor": cf, "dt": 0.0}))
    out.append(("f: long run", "euler", 10.0, str(POISEUILLE),
                {"dt": 0.0, "t_end": 10.0, "output_times": [1.0, 5.0, 10.0]}))
    return out


def run_point(point) -> dict:
    sweep, label, value, path, overrides, quick = point
    os.environ["OMP_NUM_THREADS"] = "1"
    import sphchannel

    overrides = dict(overrides)
    if quick:
        overrides |= QUICK
    probe = sphchannel.load_case(path, **BASE)
    if "dt_factor" in overrides:
        overrides["dt"] = overrides.pop("dt_factor") * probe.derived["dt_viscous"]
    if "sound_factor" in overrides:
        factor = overrides.pop("sound_factor")
        overrides["sound_speed"] = factor * sphchannel.load_case(
            path, **(BASE | {k: v for k, v in overrides.items() if k != "dt"})).derived["c"]
    case = sphchannel.load_case(path, **(BASE | overrides))
    start = time.perf_counter()
    try:
        result = sphchannel.run(case)
        outcome, last = "stable", result.snapshots[-1]
    except sphchannel.UnstableRun as unstable:
        outcome, last = unstable.criterion, unstable.last_good
    seconds = time.perf_counter() - start
    l2 = linf = float("nan")
    if last.step > 0:
        l2, linf = sphchannel.velocity_errors(case, last.y, last.u, last.t)
    dx = case.derived["dx"]
    volume = np.sum(dx * dx * case.rho0 / last.rho)  # sum m_i / rho_i, m = rho0 dx^2
    return {"sweep": sweep, "label": label, "value": value, "outcome": outcome,
                "dt_over_viscous": case.derived["dt"] / case.derived["dt_viscous"],
                "t_last": last.t, "l2": l2, "linf": linf,
                "max_density_deviation": float(np.max(np.abs(last.rho / case.rho0 - 1))),
                "volume_balance": float(volume / (case.length * case.height) - 1),
                "seconds": seconds, "reynolds": case.derived["reynolds"],
                "mach": case.derived["mach"]}


def predicted_limits() -> dict[str, float]:
    """Stability limits from the largest eigenvalue of Morris's viscous
    operator on the infinite lattice (quintic, h = 1.1 dx, eta = 0.01 h):
    lambda(k) = 2 nu sum_j V_j G_j (1 - cos k.r_j), G = r^2 F / (r^2 + eta^2).
    Euler is stable for dt |lambda| <= 2; the one-evaluation kdk for
    dt |lambda| <= 1 (its amplification matrix, see sph_time_stepping)."""
    from sphchannel import _core

    h = 1.1
    reach = 4
    offsets = [(i, j) for i in range(-reach, reach + 1) for j in range(-reach, reach + 1)
               if (i, j) != (0, 0)]
    r = np.array([np.hypot(i, j) for i, j in offsets])
    _, f, _ = _core.sph_api.kernel("quintic", h, r)
    g = r**2 * f / (r**2 + (0.01 * h) ** 2)
    k = np.linspace(0.0, np.pi, 121)
    kx, ky = np.meshgrid(k, k)
    lam = np.zeros_like(kx)
    for (i, j), gj in zip(offsets, g):
        lam += 2.0 * gj * (1.0 - np.cos(kx * i + ky * j))
    lam_max = np.max(np.abs(lam))  # in units of nu / dx^2
    dt_viscous = 0.125 * h * h  # in units of dx^2 / nu
    return {"euler": 2.0 / lam_max / dt_viscous, "kdk": 1.0 / lam_max / dt_viscous}


def stability_map(rows: list[dict], path: Path, info: dict) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import LogNorm

    sweeps = sorted({r["sweep"] for r in rows} - {"f: long run"})
    fig, axes = plt.subplots(len(sweeps), 1, figsize=(9, 2.2 * len(sweeps) + 1),
                             gridspec_kw={"hspace": 0.65})
    norm = LogNorm(1e-4, 1e-1)
    for ax, sweep in zip(axes, sweeps):
        sel = [r for r in rows if r["sweep"] == sweep]
        labels = sorted({r["label"] for r in sel})
        for row_y, label in enumerate(labels):
            pts = [r for r in sel if r["label"] == label]
            xs = [r["value"] for r in pts]
            good = [r for r in pts if r["outcome"] == "stable"]
            bad = [r for r in pts if r["outcome"] != "stable"]
            sc = ax.scatter([r["value"] for r in good], [row_y] * len(good),
                            c=[max(r["l2"], 1e-4) for r in good], cmap="viridis_r",
                            norm=norm, s=160, marker="s", edgecolors="k")
            ax.scatter([r["value"] for r in bad], [row_y] * len(bad), marker="x", s=120,
                       c="red", linewidths=2.5)
            for r in bad:
                ax.annotate(r["outcome"], (r["value"], row_y), textcoords="offset points",
                            xytext=(0, 9), ha="center", fontsize=7, color="red")
            if xs and min(xs) > 0 and max(xs) / min(xs) > 50:
                ax.set_xscale("log")
        if sweep.startswith("a"):
            predicted = predicted_limits()
            for row_y, label in enumerate(labels):
                ax.plot([predicted[label]] * 2, [row_y - 0.35, row_y + 0.35], "k--", lw=1)
            ax.axvline(1.0, color="0.5", lw=0.8, ls=":")
            ax.text(1.02, -0.62, "Morris's limit", fontsize=7, color="0.4")
            ax.text(predicted["kdk"] + 0.05, 1.25, "predicted", fontsize=7)
        ax.set_yticks(range(len(labels)), labels)
        ax.set_ylim(-0.7, len(labels) - 0.3)
        ax.set_title(sweep, fontsize=9, loc="left")
    fig.colorbar(sc, ax=axes, label="relative L2 error at the last time", shrink=0.6)
    fig.suptitle("Stability map (Poiseuille 20 x 40 from rest to 0.5 s; red x: blow-up,"
                 " with the criterion)", fontsize=10)
    sign_figure(fig, info)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    cli = parser(__doc__)
    cli.add_argument("--workers", type=int, default=2)
    cli.add_argument("--replot", action="store_true",
                     help="only redraw stability_map.png from stress.csv")
    args = cli.parse_args(argv)
    folder = results_folder(args)
    info = provenance(threads=1)
    if args.replot:
        with open(folder / "stress.csv") as stream:
            rows = [{k: (v if k in ("sweep", "label", "outcome") else float(v))
                     for k, v in row.items() if not k.startswith("run_")}
                    for row in csv.DictReader(stream)]
        stability_map(rows, folder / "stability_map.png", info)
        return 0
    start = time.perf_counter()
    with multiprocessing.get_context("spawn").Pool(args.workers) as pool:
        rows = pool.map(run_point, points(args.quick))
    write_csv(folder / "stress.csv", rows, info)
    stability_map(rows, folder / "stability_map.png", info)

    lines = [("| sweep | label | value | outcome | dt/dt_visc | t | L2 % | Linf % "
             "| max density dev % | volume balance | seconds |"), "|" + "---|" * 11]
    for r in rows:
        lines.append(f"| {r['sweep']} | {r['label']} | {r['value']:g} | {r['outcome']} "
                     f"| {r['dt_over_viscous']:.3g} | {r['t_last']:.3g} "
                     f"| {100 * r['l2']:.3f} | {100 * r['linf']:.3f} "
                     f"| {100 * r['max_density_deviation']:.3f} "
                     f"| {r['volume_balance']:.1e} | {r['seconds']:.1f} |")
    predicted = predicted_limits()
    observed = {}
    for integrator in ("euler", "kdk"):
        sel = sorted((r for r in rows if r["sweep"].startswith("a") and r["label"] == integrator),
                     key=lambda r: r["value"])
        stable = [r["value"] for r in sel if r["outcome"] == "stable"]
        broken = [r["value"] for r in sel if r["outcome"] != "stable"]
        observed[integrator] = (max(stable) if stable else None,
                                min(broken) if broken else None)
    summary = ["", ("Observed and predicted dt limits, in units of Morris's viscous limit"
               " 0.125 h^2 / nu:"), ""]
    for integrator, (ok, bad) in observed.items():
        summary.append(f"- {integrator}: stable up to {ok}, blows up from {bad}; lattice "
                       f"eigenvalue predicts {predicted[integrator]:.2f}")
    text = ("\n".join(lines + summary) + f"\n\nTotal {time.perf_counter() - start:.0f} s.\n\n"
            + provenance_line(info) + "\n")
    (folder / "stress.md").write_text(text)
    print(text)
    return done(folder, ["stress.csv", "stress.md", "stability_map.png"])


if __name__ == "__main__":
    sys.exit(main())
