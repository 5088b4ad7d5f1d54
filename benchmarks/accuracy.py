"""Errors against the exact solution at the paper's settings, per option.

    .venv/bin/python benchmarks/accuracy.py [--quick] [--workers 2] [--out DIR]

Runs the sweep file benchmarks/sweeps/accuracy.toml: the paper's four cases
(40 x 80 or 20 x 40 particles, h = 1.1 dx, dt = 1e-5 s, quintic kernel,
t = 0.01, 0.1, 0.5, 1 s) with each variant of the wall rule, eta,
continuity form, viscous correction and kernel (the file names and
describes them). Turns its sweep.csv into accuracy.csv and accuracy.md
(relative L2 and Linf of V_ref, docs/physics.md, "Error norms") in
benchmarks/results; the sweep's own files are in results/sweeps/accuracy/.
--quick runs at half resolution to t = 0.02 s. Each point takes one thread;
--workers runs that many at once (default: the sweep file's 2).
"""

from __future__ import annotations

import sys

from common import done, parser, provenance, provenance_line, results_folder, run_sweep, write_csv


def case_name(row: dict) -> str:
    return row["case"].rsplit("/", 1)[-1].removesuffix(".nml")


def table_rows(rows: list[dict]) -> list[dict]:
    """One row per point and output time, from sweep.csv's l2_at_<t> columns."""
    out = []
    for row in rows:
        for key in row:
            if key.startswith("l2_at_"):
                t = key.removeprefix("l2_at_")
                out.append({"case": case_name(row), "variant": row["label"], "t": float(t),
                            "l2": row[key], "linf": row[f"linf_at_{t}"],
                            "wall_seconds": row["wall_seconds"], "point": row["id"]})
    return out


def markdown(rows: list[dict]) -> str:
    times = sorted({r["t"] for r in rows})
    lines = ["| variant | case | " + " | ".join(f"t = {t:g} s" for t in times)
             + " | max L2 | max Linf |",
             "|---|---|" + "---|" * (len(times) + 2)]
    for variant in dict.fromkeys(r["variant"] for r in rows):
        for case in dict.fromkeys(r["case"] for r in rows):
            sel = [r for r in rows if r["variant"] == variant and r["case"] == case]
            if not sel:
                continue
            cells = []
            for t in times:
                hit = [r for r in sel if r["t"] == t]
                cells.append(f"{100 * hit[0]['l2']:.3f} / {100 * hit[0]['linf']:.3f}"
                             if hit else "")
            lines.append(f"| {variant} | {case} | " + " | ".join(cells)
                         + f" | {100 * max(r['l2'] for r in sel):.3f} "
                         f"| {100 * max(r['linf'] for r in sel):.3f} |")
    return "\n".join(lines) + "\n\nCells: L2 / Linf in % of V_ref.\n"


def main(argv: list[str] | None = None) -> int:
    cli = parser(__doc__)
    cli.add_argument("--workers", type=int, default=None,
                     help="points at once (default: the sweep file's)")
    args = cli.parse_args(argv)
    folder = results_folder(args)
    rows = table_rows(run_sweep("accuracy", folder, args))
    info = provenance(threads=1)
    write_csv(folder / "accuracy.csv", rows, info)
    table = markdown(rows) + "\n" + provenance_line(info) + "\n"
    (folder / "accuracy.md").write_text(table)
    print(table)
    return done(folder, ["accuracy.csv", "accuracy.md"])


if __name__ == "__main__":
    sys.exit(main())
