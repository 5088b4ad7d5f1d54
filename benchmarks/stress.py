"""Stress test: where the method holds and where it breaks.

    .venv/bin/python benchmarks/stress.py [--quick] [--workers 2] [--out DIR]

The sweep files benchmarks/sweeps/stress_dt.toml, stress_reynolds.toml and
stress_resolution.toml, on the Poiseuille case at 20 x 40 particles (unless
said), from rest to t = 0.5 s:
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
The sweeps' own files are in results/sweeps/stress_*/. --quick runs every
point to t = 0.02 s.
"""

from __future__ import annotations

import csv
import math
import sys
import time
from pathlib import Path

import numpy as np
from common import (
    SWEEPS,
    done,
    parser,
    provenance,
    provenance_line,
    pyplot,
    results_folder,
    run_sweep,
    sign_figure,
    write_csv,
)

#: The sweep files of the stress test, and how each point's row names it.
SWEEP_FILES = ("stress_dt", "stress_reynolds", "stress_resolution")
MORRIS_SOUND_SPEED = 0.00894427190999916   # c of the Poiseuille case, as in stress_resolution
SOUND_LABELS = {"h": ("c: h / dx", "h_factor"), "jitter": ("d: jitter / dx", "jitter"),
                "c": ("e: c / c_Morris", "sound_speed"), "long": ("f: long run", "t_end")}


def sweep_label(point, settings: dict) -> tuple[str, str, float]:
    """(sweep, label, value) of a point, for the table and the map."""
    swept = point.swept
    if "dt_fraction" in swept:
        return "a: dt / dt_viscous", swept["integrator"], swept["dt_fraction"]
    if "case" in swept:
        flow = "poiseuille (force)" if "body_force" in swept else "couette (wall)"
        return "b: Reynolds number", flow, round(point.case.derived["reynolds"], 6)
    sweep, key = SOUND_LABELS[swept["label"]]
    value = settings[key] / (MORRIS_SOUND_SPEED if key == "sound_speed" else 1.0)
    return sweep, "euler", value


def measure(point, folder: Path, outcome: str, message: str) -> dict:
    """A point's row: outcome, errors, density and volume at its last good
    state (the last snapshot, or on a blow-up the state written before it)."""
    import sphchannel
    from sphchannel.output import read_profiles

    run = folder / "points" / point.id
    result = sphchannel.load_output(run)
    case, derived = point.case, point.case.derived
    if (run / "last_good_state.csv").exists():
        data = np.loadtxt(run / "last_good_state.csv", delimiter=",", skiprows=1, ndmin=2)
        t, y, u, rho = data[0, 0], data[:, 2], data[:, 3], data[:, 5]
    else:
        profiles = read_profiles(run / "profiles.csv")
        t = max(profiles)
        y, u, rho = profiles[t]["y"], profiles[t]["u"], profiles[t]["rho"]
    if outcome == "unstable":
        outcome = message.removeprefix("unstable run: ").split(" ")[0]
    elif outcome in ("completed", "steady"):
        outcome = "stable"
    l2, linf = sphchannel.velocity_errors(case, y, u, t) if t > 0 else (math.nan, math.nan)
    dx = derived["dx"]
    volume = np.sum(dx * dx * case.rho0 / rho)  # sum m_i / rho_i, m = rho0 dx^2
    sweep, label, value = sweep_label(point, case.settings)
    return {"sweep": sweep, "label": label, "value": value, "outcome": outcome,
            "dt_over_viscous": derived["dt"] / derived["dt_viscous"], "t_last": t,
            "l2": l2, "linf": linf,
            "max_density_deviation": float(np.max(np.abs(rho / case.rho0 - 1))),
            "volume_balance": float(volume / (case.length * case.height) - 1),
            "seconds": result.wall_seconds, "reynolds": derived["reynolds"],
            "mach": derived["mach"], "point": point.id}


def run_all(folder: Path, args) -> list[dict]:
    import sphchannel

    rows = []
    for name in SWEEP_FILES:
        outcomes = {r["id"]: r for r in run_sweep(name, folder, args)}
        plan = sphchannel.load_sweep(SWEEPS / f"{name}.toml", quick=args.quick)
        for point in plan.points:
            if point.swept.get("label") == "c" and point.swept["sound_speed"] \
                    == MORRIS_SOUND_SPEED and point.case.derived["c"] != MORRIS_SOUND_SPEED:
                raise SystemExit("Morris's c of the case is no longer the sweep file's")
            row = outcomes[point.id]
            rows.append(measure(point, folder / "sweeps" / name, row["outcome"],
                                row["message"]))
    return rows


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
    plt = pyplot()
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
    cli.add_argument("--workers", type=int, default=None,
                     help="points at once (default: the sweep files' 2)")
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
    rows = run_all(folder, args)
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
