"""Long runs with the defaults: do Poiseuille, Couette and shear flow hold
from Re = 0.1 to 100, to t = 10 s, with L2 <= 0.5 % of V_ref at the end?

    .venv/bin/python benchmarks/long_runs.py [--quick] [--workers 2] [--out DIR]

Runs the sweep file benchmarks/sweeps/long_runs.toml (each flow at Re 0.1,
1, 3, 10, 30 at 20 x 40 and 40 x 80, Re 100 at 20 x 40, from rest to
t = 10 s = 100 height^2 / (pi^2 nu), dt = 0; and a few of them on the full
lattice (20 x 40) where the defaults step one column, to check the growth bound that
lets them). Writes long_runs.csv and long_runs.md: for each point the
lattice and shifting the defaults chose, the outcome, the errors at the
end and the largest over the run, the early warning if any, and the wall
time (one thread a point, two at once: the times are for comparison only).
--quick runs every point to t = 0.02 s.
"""

from __future__ import annotations

import json
import math
import sys

from common import done, parser, provenance, provenance_line, results_folder, run_sweep, write_csv

#: The defaults' promise checked here, in fractions of V_ref.
L2_BOUND = 0.005


def measure(row: dict, folder) -> dict:
    summary = json.loads((folder / "points" / row["id"] / "summary.json").read_text())
    derived, snaps = summary["derived"], summary["snapshots"]
    return {"point": row["label"], "resolution": f"{summary['settings']['nx']}x"
            f"{summary['settings']['ny']}", "reynolds": derived["reynolds"],
            "columns": derived["columns"], "shifting": "on" if derived["shifting"] else "off",
            "outcome": row["outcome"], "t_last": snaps[-1]["t"] if snaps else 0.0,
            "l2_end": row.get("l2_final", math.nan), "linf_end": row.get("linf_final", math.nan),
            "l2_max": row.get("l2_max", math.nan),
            "warning": "; ".join(summary["warnings"]), "wall_seconds": row["wall_seconds"],
            "id": row["id"]}


def markdown(rows: list[dict]) -> str:
    lines = [("| point | resolution | lattice | shifting | outcome | t end s | L2 % at end "
             "| Linf % at end | largest L2 % | within 0.5 % | wall s |"),
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lattice = "one column" if r["columns"] == 1 else f"{r['columns']} columns"
        ok = "yes" if r["outcome"] in ("completed", "steady") and r["l2_end"] <= L2_BOUND \
            else "**no**"
        lines.append(f"| {r['point']} | {r['resolution']} | {lattice} | {r['shifting']} "
                     f"| {r['outcome']} | {r['t_last']:.3g} | {100 * r['l2_end']:.3f} "
                     f"| {100 * r['linf_end']:.3f} | {100 * r['l2_max']:.3f} | {ok} "
                     f"| {r['wall_seconds']:.0f} |")
    warned = [r for r in rows if r["warning"]]
    lines += ["", (f"{sum(r['outcome'] in ('completed', 'steady') for r in rows)} of {len(rows)} "
              "points ran to the end; early warnings:")]
    lines += [f"- {r['point']} ({r['resolution']}): {r['warning']}" for r in warned] or ["- none"]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    cli = parser(__doc__)
    cli.add_argument("--workers", type=int, default=None,
                     help="points at once (default: the sweep file's 2)")
    args = cli.parse_args(argv)
    folder = results_folder(args)
    points = run_sweep("long_runs", folder, args)
    rows = sorted((measure(r, folder / "sweeps" / "long_runs") for r in points),
                  key=lambda r: ("full lattice" in r["point"], r["point"].split()[0],
                                 r["reynolds"], r["resolution"]))
    info = provenance(threads=1)
    write_csv(folder / "long_runs.csv", rows, info)
    table = markdown(rows) + "\n" + provenance_line(info) + "\n"
    (folder / "long_runs.md").write_text(table)
    print(table)
    return done(folder, ["long_runs.csv", "long_runs.md"])


if __name__ == "__main__":
    sys.exit(main())
