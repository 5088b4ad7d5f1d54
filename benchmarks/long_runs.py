"""Long runs with the defaults: do Poiseuille, Couette and shear flow hold
from Re = 0.1 to 100, to t = 10 s, with L2 <= 0.5 % of V_ref at the end?

    .venv/bin/python benchmarks/long_runs.py [--quick] [--workers 2] [--out DIR]

Runs the sweep files benchmarks/sweeps/long_runs_fine.toml (each flow at
Re 100 at 40 x 80 on the full lattice, one point at a time on every core)
and long_runs.toml (each flow at Re 0.1, 1, 3, 10, 30 at 20 x 40 and
40 x 80, Re 100 at 20 x 40, one thread a point, two at once; and a few of
them on the full lattice where the defaults step one column, to check the
growth bound that lets them), all from rest to t = 10 s =
100 height^2 / (pi^2 nu), dt = 0. Writes long_runs.csv, long_runs.md and
long_runs.png (L2 and the spread of u along the rows against t at Re 100):
for each point the lattice and shifting the defaults chose, the outcome, the
errors at the end and the largest over the run (at Re 100, over the output
times from t = 0.5 s), the early warning if any, and the wall time with its
thread count (the times are for comparison only). --quick runs every point
to t = 0.02 s.
"""

from __future__ import annotations

import json
import math
import sys

from common import (
    done,
    parser,
    provenance,
    provenance_line,
    pyplot,
    results_folder,
    run_sweep,
    save_figure,
    write_csv,
)

#: The defaults' promise checked here, in fractions of V_ref: L2 within it at
#: every output time from LATE_FROM seconds (before, the flow is still
#: starting and its error is not the scheme's steady one).
L2_BOUND = 0.005
LATE_FROM = 0.5

#: The sweeps, in the order they run.
SWEEPS = ["long_runs_fine", "long_runs"]


def measure(row: dict, folder) -> dict:
    summary = json.loads((folder / "points" / row["id"] / "summary.json").read_text())
    derived, snaps = summary["derived"], summary["snapshots"]
    t_last = snaps[-1]["t"] if snaps else 0.0
    late = [s["l2"] for s in snaps if s["t"] >= min(LATE_FROM, t_last) - 1e-12]
    return {"point": row["label"], "resolution": f"{summary['settings']['nx']}x"
            f"{summary['settings']['ny']}", "reynolds": derived["reynolds"],
            "kernel": derived["kernel"], "h_factor": derived["h_factor"],
            "columns": derived["columns"], "shifting": "on" if derived["shifting"] else "off",
            "outcome": row["outcome"], "t_last": t_last,
            "l2_end": row.get("l2_final", math.nan), "linf_end": row.get("linf_final", math.nan),
            "l2_max": row.get("l2_max", math.nan),
            "l2_max_late": max(late) if late else math.nan,
            "warning": "; ".join(summary["warnings"]), "wall_seconds": row["wall_seconds"],
            "threads": summary["threads"], "restarted_at_step":
            (summary["restarted_from"] or {}).get("step", 0), "steps": summary["steps"],
            "sweep": folder.name, "id": row["id"]}


def markdown(rows: list[dict]) -> str:
    lines = [("| point | resolution | kernel | lattice | shifting | outcome | t end s "
              "| L2 % at end | Linf % at end | largest L2 % | largest L2 % from 0.5 s "
              "| within 0.5 % | wall s | threads |"),
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lattice = "one column" if r["columns"] == 1 else f"{r['columns']} columns"
        # A point stopped and continued from its checkpoint: its wall time
        # is the continued run's, over the steps after the checkpoint.
        wall = (f"{r['wall_seconds']:.0f} (steps {r['restarted_at_step']} to {r['steps']})"
                if r["restarted_at_step"] else f"{r['wall_seconds']:.0f}")
        ok = "yes" if r["outcome"] in ("completed", "steady") \
            and r["l2_max_late"] <= L2_BOUND else "**no**"
        lines.append(f"| {r['point']} | {r['resolution']} | {r['kernel']} {r['h_factor']:g} dx "
                     f"| {lattice} | {r['shifting']} "
                     f"| {r['outcome']} | {r['t_last']:.3g} | {100 * r['l2_end']:.3f} "
                     f"| {100 * r['linf_end']:.3f} | {100 * r['l2_max']:.3f} "
                     f"| {100 * r['l2_max_late']:.3f} | {ok} "
                     f"| {wall} | {r['threads']} |")
    warned = [r for r in rows if r["warning"]]
    lines += ["", (f"{sum(r['outcome'] in ('completed', 'steady') for r in rows)} of {len(rows)} "
              "points ran to the end; early warnings:")]
    lines += [f"- {r['point']} ({r['resolution']}): {r['warning']}" for r in warned] or ["- none"]
    return "\n".join(lines) + "\n"


def plot(rows: list[dict], folder, path, info: dict) -> None:
    """L2 and the rows' spread against t for the Re 100 points (full lattice)."""
    plt = pyplot()
    fig, (left, right) = plt.subplots(1, 2, figsize=(10, 4))
    for r in rows:
        if r["reynolds"] < 99:
            continue
        summary = json.loads((folder / r["sweep"] / "points" / r["id"] / "summary.json")
                             .read_text())
        snaps = [s for s in summary["snapshots"] if s["t"] > 0]
        t = [s["t"] for s in snaps]
        label = f"{r['point']}, {r['resolution']}, {summary['derived']['kernel']}"
        left.plot(t, [100 * s["l2"] for s in snaps], "o-", ms=3, label=label)
        right.semilogy(t, [max(s["spread"], 1e-17) for s in snaps], "o-", ms=3, label=label)
    left.axhline(100 * L2_BOUND, color="0.5", lw=0.8, ls="--")
    left.set_xlabel("t [s]")
    left.set_ylabel("L2 error [% of V_ref]")
    left.set_title("the defaults at Re = 100, full lattice", fontsize=10)
    left.legend(fontsize=7)
    right.set_xlabel("t [s]")
    right.set_ylabel("largest spread of u along a row [V_ref]")
    right.set_title("the x-varying mode (rounding: 1e-14 to 1e-13)", fontsize=10)
    save_figure(fig, path, info)


def main(argv: list[str] | None = None) -> int:
    cli = parser(__doc__)
    cli.add_argument("--workers", type=int, default=None,
                     help="points at once (default: the sweep file's 2)")
    args = cli.parse_args(argv)
    folder = results_folder(args)
    rows = [measure(r, folder / "sweeps" / name) for name in SWEEPS
            for r in run_sweep(name, folder, args)]
    rows.sort(key=lambda r: ("full lattice" in r["point"], r["point"].split()[0],
                             r["reynolds"], int(r["resolution"].split("x")[0])))
    info = provenance(threads=1)
    info["threads"] = "each row's"          # the threads column: a point's own count
    write_csv(folder / "long_runs.csv", rows, info)
    table = markdown(rows) + "\n" + provenance_line(info) + "\n"
    (folder / "long_runs.md").write_text(table)
    plot(rows, folder / "sweeps", folder / "long_runs.png", info)
    print(table)
    return done(folder, ["long_runs.csv", "long_runs.md", "long_runs.png"])


if __name__ == "__main__":
    sys.exit(main())
