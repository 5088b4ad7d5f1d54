"""Convergence with resolution: errors against the exact solution for
ny = 20, 40, 80, 160 at fixed h / dx = 1.1 and dt a fixed fraction (0.42,
the paper's) of the viscous limit 0.125 h^2 / nu.

    .venv/bin/python benchmarks/convergence.py [--quick] [--workers 2] [--out DIR]

Runs the sweep file benchmarks/sweeps/convergence.toml (each flow at each
resolution with three options: the defaults; the viscous term normalised
on the lattice, viscosity_correction; and the most accurate, that with
Morris's mirror walls, beta not capped). Every point steps one column (the
scene is invariant along x), so ny = 160 takes seconds to a minute.
Flows: Poiseuille (Re 0.1) at t = 0.1 s and at t = 1 s (steady to 5e-5),
Couette (Re 0.1) at t = 1 s, Womersley (alpha 2.8) at every eighth of a
period over its three periods (the largest error).

For each flow and option, the fitted order p of L2 ~ dx^p over the four
resolutions and between neighbours, and where the error sits: L2 over the
particles within 3 h of a wall and over the core (more than L/4 from the
walls), from each point's profiles.csv. The fixed-h/dx lattice sum of
Morris's operator (derived viscous_lattice_sum, 1 + 2.8e-4 at h = 1.1 dx,
eta = 0.01 h) is the floor the default options cannot pass in the
Poiseuille flows; the correction removes it, and the walls then set what
remains.

Writes convergence.csv, convergence.md and convergence.png to
benchmarks/results (the sweep's own files in results/sweeps/convergence/).
--quick runs every point to t = 0.02 s.
"""

from __future__ import annotations

import itertools
import json
import sys

import numpy as np
from common import (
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
from sphchannel.output import read_profiles

#: flow: (case file, the output time it is measured at (None: the largest
#: error over all of them), what the error is)
FLOWS = {
    "poiseuille t=0.1": ("poiseuille_re0.1", 0.1, "at t = 0.1 s"),
    "poiseuille steady": ("poiseuille_re0.1", 1.0, "at t = 1 s (steady)"),
    "couette steady": ("couette_re0.1", 1.0, "at t = 1 s (steady)"),
    "womersley": ("womersley_a3", None, "largest over 3 periods"),
}
#: With --quick the points stop at 0.02 s: the times stand in for 0.1 and 1.
QUICK_TIMES = {0.1: 0.01, 1.0: 0.02}
OPTIONS = ("defaults", "corrected", "most accurate")


def measure(point: dict, folder, flow: str, quick: bool) -> dict:
    """One table row: a point's errors at the flow's time, split into the
    near-wall layer and the core."""
    _, at, _ = FLOWS[flow]
    run = folder / "sweeps" / "convergence" / "points" / point["id"]
    summary = json.loads((run / "summary.json").read_text())
    snaps = summary["snapshots"]
    if at is None:
        snap = max(snaps, key=lambda s: s["l2"])
    else:
        at = QUICK_TIMES[at] if quick else at
        snap = min(snaps, key=lambda s: abs(s["t_output"] - at))
    profile = read_profiles(run / "profiles.csv")[snap["t"]]
    derived, height = summary["derived"], summary["settings"]["height"]
    wall_distance = np.minimum(profile["y"], height - profile["y"])
    error = profile["u"] - profile["u_exact"]

    def part(mask):
        return float(np.sqrt(np.mean(error[mask] ** 2)) / derived["v_ref"])

    return {"flow": flow, "option": point["label"], "ny": summary["settings"]["ny"],
            "dx": derived["dx"], "dt": derived["dt"],
            "dt_over_viscous_limit": derived["dt"] / derived["dt_viscous"], "t": snap["t"],
            "l2": snap["l2"], "linf": snap["linf"],
            "l2_near_walls": part(wall_distance < 3 * derived["h"]),
            "l2_core": part(wall_distance > height / 4), "tau_error": snap["tau_error"],
            "flow_rate_error": snap["flow_rate_error"],
            "viscous_lattice_sum": derived["viscous_lattice_sum"], "steps": summary["steps"],
            "wall_seconds": summary["wall_seconds"], "point": point["id"]}


def fitted_order(rows: list[dict], key: str = "l2") -> float:
    dx = np.array([r["dx"] for r in rows])
    err = np.array([r[key] for r in rows])
    return float(np.polyfit(np.log(dx), np.log(err), 1)[0])


def local_orders(rows: list[dict]) -> list[float]:
    return [float(np.log(a["l2"] / b["l2"]) / np.log(a["dx"] / b["dx"]))
            for a, b in itertools.pairwise(rows)]


def markdown(rows: list[dict]) -> str:
    resolutions = sorted({r["ny"] for r in rows})
    lines = ["| flow | options | " + " | ".join(f"ny = {n}" for n in resolutions)
             + " | fitted order | orders between neighbours |",
             "|---|---|" + "---|" * (len(resolutions) + 2)]
    for flow in FLOWS:
        for option in OPTIONS:
            sel = sorted((r for r in rows if r["flow"] == flow and r["option"] == option),
                         key=lambda r: r["ny"])
            if len(sel) < 2:
                continue
            cells = [f"{100 * r['l2']:.4f} / {100 * r['linf']:.4f}" for r in sel]
            lines.append(f"| {flow} | {option} | " + " | ".join(cells)
                         + f" | {fitted_order(sel):.2f} | "
                         + ", ".join(f"{p:.2f}" for p in local_orders(sel)) + " |")
    lines += ["", "Cells: L2 / Linf in % of V_ref (" + "; ".join(
        f"{flow}: {what}" for flow, (_, _, what) in FLOWS.items()) + ").", "",
        ("| flow | options | ny | L2 near the walls (< 3 h) % | L2 in the core (> L/4) % "
         "| wall shear % | flow rate % | steps | wall s |"), "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['flow']} | {r['option']} | {r['ny']} | {100 * r['l2_near_walls']:.4f}"
                     f" | {100 * r['l2_core']:.4f} | {100 * r['tau_error']:.3f}"
                     f" | {100 * r['flow_rate_error']:.4f} | {r['steps']} "
                     f"| {r['wall_seconds']:.1f} |")
    return "\n".join(lines) + "\n"


def plot(rows: list[dict], path, info: dict) -> None:
    plt = pyplot()
    import matplotlib.ticker

    fig, axes = plt.subplots(1, len(FLOWS), figsize=(4 * len(FLOWS), 4.2), sharey=True)
    for ax, flow in zip(axes, FLOWS):
        for option, marker in zip(OPTIONS, "osd"):
            sel = sorted((r for r in rows if r["flow"] == flow and r["option"] == option),
                         key=lambda r: r["ny"])
            if len(sel) < 2:
                continue
            ny = [r["ny"] for r in sel]
            ax.loglog(ny, [100 * r["l2"] for r in sel], marker + "-",
                      label=f"{option} (p = {fitted_order(sel):.2f})")
        if ax.lines:
            first = ax.lines[0].get_xydata()[0]
            ny = np.array(sorted({r["ny"] for r in rows}))
            ax.loglog(ny, first[1] * (ny / ny[0]) ** -2.0, ":", color="0.5", label="order 2")
        ax.set_title(flow, fontsize=10)
        ax.set_xticks(sorted({r["ny"] for r in rows}))
        ax.xaxis.set_major_formatter(matplotlib.ticker.ScalarFormatter())
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.set_xlabel("ny (particles across)")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    axes[0].set_ylabel("L2 error [% of V_ref]")
    fig.suptitle("Convergence at h = 1.1 dx, dt = 0.42 of the viscous limit", fontsize=10)
    sign_figure(fig, info)
    fig.tight_layout(rect=(0, 0.02, 1, 1))
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    cli = parser(__doc__)
    cli.add_argument("--workers", type=int, default=None,
                     help="points at once (default: the sweep file's)")
    args = cli.parse_args(argv)
    folder = results_folder(args)
    points = run_sweep("convergence", folder, args)
    rows = [measure(point, folder, flow, args.quick) for flow, (case_name, _, _) in FLOWS.items()
            for point in points if point["case"].endswith(f"/{case_name}.nml")]
    rows.sort(key=lambda r: (list(FLOWS).index(r["flow"]), OPTIONS.index(r["option"]),
                             r["ny"]))
    info = provenance(threads=1)
    write_csv(folder / "convergence.csv", rows, info)
    table = markdown(rows) + "\n" + provenance_line(info) + "\n"
    (folder / "convergence.md").write_text(table)
    plot(rows, folder / "convergence.png", info)
    print(table)
    return done(folder, ["convergence.csv", "convergence.md", "convergence.png"])


if __name__ == "__main__":
    sys.exit(main())
