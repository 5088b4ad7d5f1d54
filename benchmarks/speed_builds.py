"""This build against another, per particle-step, on the scenes every change
must not slow: the paper's Poiseuille case on the full lattice (40 x 80,
3000 steps of dt = 1e-5 s), the square array of cylinders
(cases/cylinder_array.nml, 60 x 60, to t = 0.3 s), and Re 100 with the
defaults on the full lattice (20 x 40: the Wendland C2 at 2 dx, shifting,
the semi-implicit density, to t = 0.05 s).

    .venv/bin/python benchmarks/speed_builds.py --baseline DIR [--rounds 7] [--threads 2]

DIR holds another build of the sphchannel package (a copy of an installed
one: DIR/sphchannel/), run in place of this one. Each round runs every
scene with both builds in fresh processes, the order of the builds
alternating from round to round; the figure is the median over the rounds
of the core's stepping time per particle-step, and the ratio of the
medians. Writes speed_builds.csv and speed_builds.md. --quick: one short
round (it checks that the script runs). Run it alone on the machine: two
OpenMP processes on 2 cores slow each other many times over.
"""

from __future__ import annotations

import statistics
import sys
from pathlib import Path

from common import done, parser, provenance, provenance_line, results_folder, timed_run, write_csv

#: name: (case file, overrides); each scene's runs are from rest.
SCENES = {
    "plain channel (paper case, full lattice)": (
        "poiseuille_re0.1.nml", {"reduction": "none", "t_end": 0.03, "output_times": [0.03]}),
    "body array (cylinder_array, 60 x 60)": (
        "cylinder_array.nml", {"t_end": 0.3, "output_times": [0.3], "steady_tol": 0.0}),
    "Re 100, the defaults (20 x 40, full lattice)": (
        "poiseuille_re0.1.nml", {"nx": 20, "ny": 40, "body_force": 0.8, "kernel": "auto",
                                 "h_factor": 0.0, "dt": 0.0, "shifting": "on",
                                 "reduction": "none", "t_end": 0.05, "output_times": [0.05]}),
}


def measure(baseline: Path, rounds: int, threads: int, quick: bool) -> list[dict]:
    builds = {"this build": None, "baseline": baseline}
    times: dict = {(scene, name): [] for scene in SCENES for name in builds}
    for k in range(rounds):
        order = list(builds.items()) if k % 2 == 0 else list(reversed(builds.items()))
        for scene, (case, overrides) in SCENES.items():
            if quick:
                overrides = overrides | {"t_end": 2e-4, "output_times": [2e-4]}
            for name, build in order:
                run = timed_run(case, threads=threads, build=build, write_profiles=False,
                                **overrides)
                times[(scene, name)].append(run["seconds"] / (run["steps"] * run["n_stepped"]))
                print(f"round {k + 1}: {scene}, {name}: "
                      f"{1e9 * times[(scene, name)][-1]:.1f} ns", flush=True)
    rows = []
    for scene in SCENES:
        now = statistics.median(times[(scene, "this build")])
        then = statistics.median(times[(scene, "baseline")])
        rows.append({"scene": scene, "ns_this_build": 1e9 * now, "ns_baseline": 1e9 * then,
                     "ratio": now / then, "rounds": rounds, "threads": threads,
                     "this_build_runs_ns": [round(1e9 * t, 2) for t in times[(scene, "this build")]],
                     "baseline_runs_ns": [round(1e9 * t, 2) for t in times[(scene, "baseline")]]})
    return rows


def main(argv: list[str] | None = None) -> int:
    cli = parser(__doc__)
    cli.add_argument("--baseline", type=Path, required=True,
                     help="a folder holding another build of the sphchannel package")
    cli.add_argument("--rounds", type=int, default=7, help="rounds (default 7)")
    cli.add_argument("--threads", type=int, default=2, help="OMP_NUM_THREADS (default 2)")
    args = cli.parse_args(argv)
    folder = results_folder(args)
    rows = measure(args.baseline, 1 if args.quick else args.rounds, args.threads, args.quick)
    info = provenance(threads=args.threads)
    write_csv(folder / "speed_builds.csv", rows, info)
    lines = [(f"## This build against the baseline ({args.baseline}), median of "
              f"{rows[0]['rounds']} interleaved rounds"), "",
             "| scene | ns per particle-step, this build | baseline | ratio |", "|---|---|---|---|"]
    lines += [f"| {r['scene']} | {r['ns_this_build']:.1f} | {r['ns_baseline']:.1f} "
              f"| {r['ratio']:.3f} |" for r in rows]
    text = "\n".join(lines) + "\n\n" + provenance_line(info) + "\n"
    (folder / "speed_builds.md").write_text(text)
    print(text)
    return done(folder, ["speed_builds.csv", "speed_builds.md"])


if __name__ == "__main__":
    sys.exit(main())
