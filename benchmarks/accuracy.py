"""Errors against the exact solution at the paper's settings, per option.

    .venv/bin/python benchmarks/accuracy.py [--quick] [--workers 2] [--out DIR]

Runs the paper's four cases (40 x 80 or 20 x 40 particles, h = 1.1 dx,
dt = 1e-5 s, quintic kernel, t = 0.01, 0.1, 0.5, 1 s) with each variant of
the wall rule, eta, continuity form, viscous correction and kernel, and
writes accuracy.csv and accuracy.md (relative L2 and Linf of V_ref,
docs/physics.md, "Error norms") to benchmarks/results. --quick runs at half
resolution to t = 0.02 s. Each run takes one thread; --workers runs that
many at once.
"""

from __future__ import annotations

import multiprocessing
import os
import sys

from common import CASES, done, parser, provenance, provenance_line, results_folder, write_csv

SCENES = ["poiseuille_re0.1", "poiseuille_re0.05", "couette_re0.1", "shear_re0.1"]
#: name: (overrides, what it is)
VARIANTS = {
    "morris-eta": ({"eta_factor": 0.1}, "Shepard walls, eta = 0.1 h (Morris's usual eta)"),
    "default": ({}, "Shepard walls, eta = 0.01 h (the defaults)"),
    "corrected": ({"viscosity_correction": True},
                  "Shepard walls, eta = 0.01 h, viscous term normalised on the lattice"),
    "volume-continuity": ({"continuity_form": "volume"},
                          "as default, the paper's Eq. 3 form of continuity"),
    "mirror-1.5": ({"wall_rule": "mirror"}, "Morris's mirror rule, beta capped at 1.5"),
    "mirror-uncapped": ({"wall_rule": "mirror", "mirror_beta_max": 1000.0},
                        "Morris's mirror rule, beta not capped"),
    "mirror-uncapped-corrected": ({"wall_rule": "mirror", "mirror_beta_max": 1000.0,
                                   "viscosity_correction": True},
                                  "mirror rule, beta not capped, viscous correction"),
    "cubic": ({"kernel": "cubic"}, "as default with the cubic spline (support 2h)"),
    "wendland": ({"kernel": "wendland"}, "as default with Wendland C2 (support 2h)"),
}


def run_one(job: tuple[str, str, bool]) -> list[dict]:
    case_name, variant, quick = job
    os.environ["OMP_NUM_THREADS"] = "1"
    import sphchannel

    overrides = dict(VARIANTS[variant][0])
    if quick:
        base = sphchannel.load_case(CASES / f"{case_name}.nml")
        overrides |= {"nx": base.nx // 2, "ny": base.ny // 2, "dt": 4e-5, "t_end": 0.02,
                      "output_times": [0.01, 0.02]}
    case = sphchannel.load_case(CASES / f"{case_name}.nml", **overrides)
    result = sphchannel.run(case)
    return [{"case": case_name, "variant": variant, "t": e["t"], "l2": e["l2"],
             "linf": e["linf"], "wall_seconds": result.wall_seconds} for e in result.errors]


def markdown(rows: list[dict]) -> str:
    times = sorted({r["t"] for r in rows})
    lines = ["| variant | case | " + " | ".join(f"t = {t:g} s" for t in times)
             + " | max L2 | max Linf |",
             "|---|---|" + "---|" * (len(times) + 2)]
    for variant in VARIANTS:
        for case_name in SCENES:
            sel = [r for r in rows if r["variant"] == variant and r["case"] == case_name]
            if not sel:
                continue
            cells = []
            for t in times:
                hit = [r for r in sel if r["t"] == t]
                cells.append(f"{100 * hit[0]['l2']:.3f} / {100 * hit[0]['linf']:.3f}"
                             if hit else "")
            lines.append(f"| {variant} | {case_name} | " + " | ".join(cells)
                         + f" | {100 * max(r['l2'] for r in sel):.3f} "
                         f"| {100 * max(r['linf'] for r in sel):.3f} |")
    return "\n".join(lines) + "\n\nCells: L2 / Linf in % of V_ref.\n"


def main(argv: list[str] | None = None) -> int:
    cli = parser(__doc__)
    cli.add_argument("--workers", type=int, default=2, help="runs at once (default 2)")
    cli.add_argument("--variants", nargs="*", default=list(VARIANTS), choices=list(VARIANTS))
    args = cli.parse_args(argv)
    folder = results_folder(args)
    jobs = [(c, v, args.quick) for v in args.variants for c in SCENES]
    with multiprocessing.get_context("spawn").Pool(args.workers) as pool:
        rows = [row for rows in pool.imap(run_one, jobs) for row in rows]
    info = provenance(threads=1)
    write_csv(folder / "accuracy.csv", rows, info)
    table = markdown(rows) + "\n" + provenance_line(info) + "\n"
    (folder / "accuracy.md").write_text(table)
    print(table)
    return done(folder, ["accuracy.csv", "accuracy.md"])


if __name__ == "__main__":
    sys.exit(main())
