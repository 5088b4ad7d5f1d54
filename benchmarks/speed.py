"""Run time against error, and how the cost grows with N.

    .venv/bin/python benchmarks/speed.py [--quick] [--out DIR]

Every part runs the full lattice (reduction = 'none') unless it says so.
Part 1, the sweep file benchmarks/sweeps/speed.toml: the Poiseuille, Couette
and shear cases from rest to t = 1 s at 20 x 40 (every kernel) and 40 x 80
(quintic), each integrator, dt at 0.42 of the viscous limit (the paper's)
or at the limit (dt = 0). Records wall time, steps, particle-steps per
second and L2 / Linf at t = 0.1 and 1 s. The paper's algorithm (all-pair
search every step, forward Euler, dt = 1e-5 s) is timed per step over a
short run and extrapolated, as is the cell-list run of the same case, for
the ratio. Part 1b: the scene skip, the paper case on one column
(reduction = 'auto') against the full lattice to t = 1 s, interleaved,
median of 3. Part 2: cost per particle-step from 20 x 40 to 320 x 640
(200 steps, median of 3). Part 3: 1 against 2 threads on the paper case
(median of 3), in separate processes. Shared cores: the default thread
count against one thread, idle and with a busy neighbour (--only
shared-cores runs just this part). Part 4: dt = 0 and steady_tol to steady
state. Reynolds numbers (--only reynolds runs just this part): the cost
per particle-step of Poiseuille flow at Re 0.1 and Re 100 on the full
lattice (20 x 40) over a developed flow (from a checkpoint at t = 2 s to
3 s), with the same scheme, sound speed and time step (Re 100's defaults:
the Wendland C2 at h = 2 dx, shifting, density re-initialisation, the
semi-implicit density, dt = 0)
and with the defaults of each, and the neighbour-list builds per 1000
steps; median of 3, interleaved; then the Re 100 run from rest to 10 s.
--baseline DIR times another build of the package (a copy of an installed
one) in the Reynolds part too, each of its runs after this build's.
Writes speed.csv, speed.md and speed.png to benchmarks/results. --quick
shortens every part to a few steps (it checks that the script runs).
Run it alone on the machine: two OpenMP processes on 2 cores slow each
other many times over.
"""

from __future__ import annotations

import json
import statistics
import subprocess
import sys
from pathlib import Path

from common import (
    CASES,
    done,
    parser,
    provenance,
    provenance_line,
    pyplot,
    results_folder,
    run_sweep,
    sign_figure,
    timed_restart,
    timed_run,
    write_csv,
)

SCENES = {"poiseuille": "poiseuille_re0.1.nml", "couette": "couette_re0.1.nml",
          "shear": "shear_re0.1.nml"}


def part_one(folder: Path, args) -> list[dict]:
    """The sweep file speed.toml: run time against error on the full lattice."""
    rows = []
    for point in run_sweep("speed", folder, args):
        at_01 = "0.004" if args.quick else "0.1"
        at_1 = "0.004" if args.quick else "1"
        rows.append({"part": "time-vs-error", "scene": point["case"].rsplit("/", 1)[-1]
                     .split("_")[0], "resolution": f"{point['nx']}x{point['ny']}",
                     "kernel": point["kernel"], "search": "cell",
                     "dt": "fixed" if point["dt_fraction"] < 1 else "auto",
                     "integrator": point["integrator"], "steps": point["steps"],
                     "wall_seconds_to_1s": point["wall_seconds"], "extrapolated": False,
                     "particle_steps_per_s": point["particle_steps_per_second"],
                     "l2_t0_1": point[f"l2_at_{at_01}"], "linf_t0_1": point[f"linf_at_{at_01}"],
                     "l2_t1": point[f"l2_at_{at_1}"], "linf_t1": point[f"linf_at_{at_1}"]})
    # The paper's algorithm and the cell list on the paper case, per step.
    for search, steps in ((("all-pair", 2), ("cell", 20)) if args.quick
                          else (("all-pair", 20), ("cell", 2000))):
        run = timed_run(SCENES["poiseuille"], neighbour_search=search, dt=1e-5,
                        t_end=steps * 1e-5, output_times=[steps * 1e-5])
        per_step = run["seconds"] / run["steps"]
        rows.append({"part": "paper-algorithm", "scene": "poiseuille", "resolution": "40x80",
                     "kernel": "quintic", "search": search, "dt": "fixed 1e-5",
                     "integrator": "euler", "steps": 100000,
                     "wall_seconds_to_1s": per_step * 1e5, "extrapolated": True,
                     "particle_steps_per_s": run["steps"] * run["n"] / run["seconds"],
                     "l2_t0_1": float("nan"), "linf_t0_1": float("nan"), "l2_t1": float("nan"),
                     "linf_t1": float("nan")})
        print(rows[-1], flush=True)
    return rows


def part_one_column(quick: bool) -> list[dict]:
    """The paper case with the scene skip (reduction = 'auto': one column,
    the flow being invariant along x) and without, interleaved, median of 3."""
    t_end = 0.01 if quick else 1.0
    times: dict[str, list[float]] = {"auto": [], "none": []}
    errors = {}
    for _ in range(1 if quick else 3):
        for reduction in ("none", "auto"):
            run = timed_run(SCENES["poiseuille"], reduction=reduction, t_end=t_end,
                            output_times=[0.01] if quick else [0.01, 0.1, 0.5, 1.0])
            times[reduction].append(run["seconds"])
            errors[reduction] = (max(e["l2"] for e in run["errors"]),
                                 max(e["linf"] for e in run["errors"]), run["n_stepped"],
                                 run["steps"])
    rows = [{"part": "one-column", "reduction": r, "t_end": t_end, "particles": errors[r][2],
             "steps": errors[r][3], "wall_seconds": statistics.median(times[r]),
             "runs": len(times[r]), "l2_max": errors[r][0], "linf_max": errors[r][1]}
            for r in ("none", "auto")]
    for row in rows:
        print(row, flush=True)
    return rows


def part_two(quick: bool) -> list[dict]:
    rows = []
    steps = 20 if quick else 200
    for nx in ((20, 40) if quick else (20, 40, 80, 160, 320)):
        ny = 2 * nx
        dt = 0.42314 * 0.125 * (1.1 * 5e-4 / nx) ** 2 / 1e-6
        per = []
        for _ in range(1 if quick else 3):
            run = timed_run(SCENES["poiseuille"], nx=nx, ny=ny, dt=dt,
                            t_end=steps * dt * 1.0000001, output_times=[])
            per.append(run["seconds"] / (run["steps"] * run["n"]))
        rows.append({"part": "scaling", "resolution": f"{nx}x{ny}", "particles": run["n"],
                         "seconds_per_particle_step": statistics.median(per)})
        print(rows[-1], flush=True)
    return rows


def part_three(quick: bool) -> list[dict]:
    rows = []
    t_end = 0.0002 if quick else 0.02
    for threads in (1, 2):
        secs = [timed_run(SCENES["poiseuille"], threads=threads, t_end=t_end,
                          output_times=[t_end])["seconds"] for _ in range(1 if quick else 3)]
        rows.append({"part": "threads", "threads": threads, "steps": round(t_end / 1e-5),
                         "seconds": statistics.median(secs)})
        print(rows[-1], flush=True)
    return rows


def part_shared_cores(quick: bool) -> list[dict]:
    """The paper case on the full lattice (2000 steps), on an idle machine and
    with a busy neighbour (a process spinning on one of the cores), each
    with OMP_NUM_THREADS=1 and with the default (the core measures which
    count is faster: sph_threads), interleaved, median of 3."""
    steps = 50 if quick else 2000
    rows = []
    for load in ("idle", "busy neighbour"):
        neighbour = (subprocess.Popen([sys.executable, "-c", "while True: pass"])
                     if load != "idle" else None)
        try:
            times: dict[str, list[float]] = {"1": [], "default": []}
            used = []
            for _ in range(1 if quick else 3):
                for threads in (1, None):
                    run = timed_run(SCENES["poiseuille"], threads=threads, dt=1e-5,
                                    t_end=steps * 1e-5, output_times=[steps * 1e-5])
                    times["1" if threads == 1 else "default"].append(run["seconds"])
                    if threads is None:
                        used.append(run["threads"])
        finally:
            if neighbour is not None:
                neighbour.kill()
                neighbour.wait()
        one, default = statistics.median(times["1"]), statistics.median(times["default"])
        rows.append({"part": "shared-cores", "load": load, "steps": steps,
                     "one_thread_seconds": one, "default_seconds": default,
                     "default_over_one": default / one, "default_threads": used,
                     "runs": len(times["1"])})
        print(rows[-1], flush=True)
    return rows


def part_reynolds(folder: Path, quick: bool, baseline: Path | None = None) -> list[dict]:
    """Re 0.1 against Re 100 per particle-step over a developed flow, and the
    Re 100 run from rest to 10 s. With a baseline (another build of the
    package), its timed runs alternate with this build's, from the same
    checkpoints, and get rows of their own."""
    import shutil

    import sphchannel

    t_dev, span, t_long = (0.002, 0.001, 0.003) if quick else (2.0, 1.0, 10.0)
    # The defaults' kernel and h ('auto': the quintic at 1.1 dx below Re 30,
    # the Wendland C2 at 2 dx above), where the case carries the paper's.
    lattice = {"nx": 20, "ny": 40, "reduction": "none", "write_vtk": False,
               "write_profiles": False, "t_end": t_dev, "output_times": [t_dev],
               "kernel": "auto", "h_factor": 0.0}
    path = CASES / SCENES["poiseuille"]
    re100 = sphchannel.load_case(path, **lattice, body_force=0.8, dt=0.0)
    # Re 100's scheme: its kernel and h (the Wendland C2 at 2 dx that 'auto'
    # takes above Re 30), dt and c (so that euler's semi-implicit density,
    # chosen from c^2 dt / nu, is on too), shifting and re-initialisation.
    scheme = {"kernel": re100.derived["kernel"], "h_factor": re100.derived["h_factor"],
              "dt": re100.derived["dt"], "sound_speed": re100.derived["c"],
              "shifting": "on" if re100.derived["shifting"] else "off",
              "density_reinit": re100.derived["density_reinit_interval"]}
    configs = {
        ("Re 100", "defaults (Re 100's scheme)"): {"body_force": 0.8, "dt": 0.0},
        ("Re 0.1", "Re 100's scheme, c and dt"): {"body_force": 8e-4} | scheme,
        ("Re 0.1", "defaults"): {"body_force": 8e-4, "dt": 0.0},
    }
    work = folder / "reynolds"
    shutil.rmtree(work, ignore_errors=True)
    checkpoints = {}
    for k, (key, settings) in enumerate(configs.items()):
        out = work / f"start_{k}"
        sphchannel.run(sphchannel.load_case(path, **(lattice | settings)), out=out)
        checkpoints[key] = out / "checkpoint.sphc"
    builds = {"this build": None} | ({"baseline": baseline} if baseline else {})
    measured: dict = {(name, key): [] for name in builds for key in configs}
    for rep in range(1 if quick else 3):
        for k, key in enumerate(configs):
            for name, build in builds.items():
                run = timed_restart(checkpoints[key], t_dev + span,
                                    work / f"run_{k}_{rep}_{name.replace(' ', '_')}", build)
                measured[(name, key)].append(run)
    rows = []
    for (name, key), runs in measured.items():
        per = statistics.median(r["seconds"] / (r["steps"] * r["n_stepped"]) for r in runs)
        rows.append({"part": "reynolds", "build": name, "reynolds": key[0], "scheme": key[1],
                     "t_from": t_dev, "t_to": t_dev + span, "steps": runs[0]["steps"],
                     "seconds_per_particle_step": per,
                     "builds_per_1000_steps": 1000 * runs[0]["builds"] / runs[0]["steps"],
                     "threads": runs[0]["threads"], "l2": runs[0]["l2"], "runs": len(runs)})
        print(rows[-1], flush=True)
    # The whole Re 100 run, from rest, in a fresh process.
    start = work / "start_0" / "checkpoint.sphc"
    first = json.loads((work / "start_0" / "summary.json").read_text())
    run = timed_restart(start, t_long, work / "long")
    rows.append({"part": "reynolds", "build": "this build", "reynolds": "Re 100",
                 "scheme": "defaults, from rest",
                 "t_from": 0.0, "t_to": t_long, "steps": first["steps"] + run["steps"],
                 "wall_seconds": first["wall_seconds"] + run["seconds"],
                 "seconds_per_particle_step": (first["wall_seconds"] + run["seconds"])
                 / ((first["steps"] + run["steps"]) * run["n_stepped"]),
                 "builds_per_1000_steps": 1000 * (first["neighbour_builds"] + run["builds"])
                 / (first["steps"] + run["steps"]),
                 "threads": run["threads"], "l2": run["l2"], "runs": 1})
    print(rows[-1], flush=True)
    shutil.rmtree(work, ignore_errors=True)
    return rows


def reynolds_lines(rows: list[dict]) -> str:
    """The Reynolds part as Markdown: a table per build (this one, and the
    baseline's if there was one) and the ratios."""
    timed = [r for r in rows if r["scheme"] != "defaults, from rest"]
    builds = list(dict.fromkeys(r.get("build", "this build") for r in timed))
    with_baseline = ", interleaved with the baseline" if "baseline" in builds else ""
    lines = [(f"## Cost per particle-step against Re (Poiseuille 20 x 40, full lattice, "
              f"t = {timed[0]['t_from']:g} to {timed[0]['t_to']:g} s from a checkpoint, median "
              f"of {timed[0]['runs']}{with_baseline})"), "",
             ("| build | Re | scheme | steps | ns per particle-step | neighbour builds per 1000 "
              "steps | L2 % at the end |"), "|---|---|---|---|---|---|---|"]
    for r in timed:
        lines.append(f"| {r.get('build', 'this build')} | {r['reynolds']} | {r['scheme']} "
                     f"| {r['steps']} | {1e9 * r['seconds_per_particle_step']:.1f} "
                     f"| {r['builds_per_1000_steps']:.1f} | {100 * r['l2']:.3f} |")
    lines.append("")
    for build in builds:
        mine = {(r["reynolds"], r["scheme"]): r["seconds_per_particle_step"]
                for r in timed if r.get("build", "this build") == build}
        high = mine[("Re 100", "defaults (Re 100's scheme)")]
        same = high / mine[("Re 0.1", "Re 100's scheme, c and dt")]
        own = high / mine[("Re 0.1", "defaults")]
        lines.append(f"{build}: Re 100 against Re 0.1 per particle-step, {same:.2f}x with the "
                     f"same scheme, c and dt, {own:.2f}x with the defaults of each.")
    if "baseline" in builds:
        def per(build, key):
            return next(r["seconds_per_particle_step"] for r in timed
                        if r.get("build") == build and (r["reynolds"], r["scheme"]) == key)
        keys = list(dict.fromkeys((r["reynolds"], r["scheme"]) for r in timed))
        lines.append("This build against the baseline: " + ", ".join(
            f"{k[0]} {k[1]} {per('this build', k) / per('baseline', k):.2f}x" for k in keys)
            + " (cost per particle-step).")
    long = next((r for r in rows if r["scheme"] == "defaults, from rest"), None)
    if long:
        lines += ["", (f"Re 100 from rest to t = {long['t_to']:g} s (the rows above: from "
                       f"{timed[0]['t_from']:g} s): {long['wall_seconds']:.0f} s wall, "
                       f"{long['steps']} steps, {long['builds_per_1000_steps']:.1f} builds per "
                       f"1000 steps, L2 {100 * long['l2']:.3f} % at the end.")]
    return "\n".join(lines)


def write_reynolds(folder: Path, rows: list[dict]) -> None:
    info = provenance(threads=2)
    write_csv(folder / "reynolds.csv", rows, info)
    text = reynolds_lines(rows) + "\n\n" + provenance_line(info) + "\n"
    (folder / "reynolds.md").write_text(text)
    print(text)


def part_four(quick: bool) -> list[dict]:
    rows = []
    for nx in ((20,) if quick else (20, 40)):
        run = timed_run(SCENES["poiseuille"], nx=nx, ny=2 * nx, dt=0.0,
                        t_end=0.02 if quick else 5.0, output_times=[],
                        output_interval=0.01 if quick else 0.05, steady_tol=1e-3)
        last = run["errors"][-1]
        rows.append({"part": "steady", "resolution": f"{nx}x{2 * nx}", "t_stop": last["t"],
                         "steps": run["steps"], "wall_seconds": run["seconds"], "l2": last["l2"],
                         "linf": last["linf"]})
        print(rows[-1], flush=True)
    return rows


def write_shared_cores(folder: Path, rows: list[dict]) -> None:
    """shared_cores.csv and shared_cores.md: the part of its own, so that it
    can be rerun alone (--only shared-cores)."""
    info = provenance(threads=2)
    write_csv(folder / "shared_cores.csv", rows, info)
    text = shared_cores_lines(rows) + "\n\n" + provenance_line(info) + "\n"
    (folder / "shared_cores.md").write_text(text)
    print(text)


def shared_cores_lines(rows: list[dict]) -> str:
    """The shared-cores part as Markdown."""
    lines = ["## Shared cores: the default thread count against one thread", "",
             (f"Paper case, full lattice, {rows[0]['steps']} steps, median of "
              f"{rows[0]['runs']} interleaved runs; busy neighbour: another process "
              "spinning on one of the 2 cores."), "",
             ("| machine | 1 thread s | default s | default / 1 thread | threads the default "
              "took |"), "|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['load']} | {r['one_thread_seconds']:.2f} "
                     f"| {r['default_seconds']:.2f} | {r['default_over_one']:.2f} "
                     f"| {', '.join(map(str, r['default_threads']))} |")
    return "\n".join(lines)


def plot(rows: list[dict], path: Path, info: dict) -> None:
    plt = pyplot()

    # One scene, so that the errors compare: the Poiseuille case.
    pts = [r for r in rows if r["part"] == "time-vs-error" and r["scene"] == "poiseuille"
           and r["l2_t0_1"] == r["l2_t0_1"]]
    fig, ax = plt.subplots(figsize=(8, 5.5))
    markers = {"20x40": "o", "40x80": "s"}
    colours = {"quintic": "C0", "cubic": "C1", "wendland": "C2"}
    for r in pts:
        ax.scatter(r["wall_seconds_to_1s"], 100 * r["l2_t0_1"], marker=markers[r["resolution"]],
                   color=colours[r["kernel"]], alpha=0.8,
                   facecolors="none" if r["integrator"] == "kdk" else None)
    # Pareto front: no other point is both faster and more accurate.
    front = sorted(pts, key=lambda r: r["wall_seconds_to_1s"])
    best, line = float("inf"), []
    for r in front:
        if r["l2_t0_1"] < best:
            best = r["l2_t0_1"]
            line.append((r["wall_seconds_to_1s"], 100 * r["l2_t0_1"]))
    ax.plot(*zip(*line), "k--", lw=1, label="Pareto front")
    for res, m in markers.items():
        ax.scatter([], [], marker=m, color="0.4", label=res)
    for k, c in colours.items():
        ax.scatter([], [], marker="o", color=c, label=k)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("wall time to t = 1 s [s] (2 threads)")
    ax.set_ylabel("L2 error at t = 0.1 s [% of V_ref]")
    ax.set_title("Poiseuille Re 0.1: run time against error (filled: euler, open: kdk)")
    ax.legend(fontsize=8)
    fig.tight_layout(rect=(0, 0.02, 1, 1))
    sign_figure(fig, info)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    cli = parser(__doc__)
    cli.add_argument("--workers", type=int, default=None,
                     help="points of part 1 at once (default: the sweep file's 1; more "
                          "spoils the timing)")
    cli.add_argument("--baseline", type=Path, default=None,
                     help="a folder holding another build of the sphchannel package (a copy "
                          "of an installed one): the Reynolds part times it too, "
                          "interleaved with this build")
    cli.add_argument("--only", choices=["shared-cores", "reynolds"], default=None,
                     help="run only this part and print it (the other parts' results files untouched)")
    args = cli.parse_args(argv)
    folder = results_folder(args)
    if args.only == "shared-cores":
        rows = part_shared_cores(args.quick)
        write_shared_cores(folder, rows)
        return done(folder, ["shared_cores.csv", "shared_cores.md"])
    if args.only == "reynolds":
        write_reynolds(folder, part_reynolds(folder, args.quick, args.baseline))
        return done(folder, ["reynolds.csv", "reynolds.md"])
    shared = part_shared_cores(args.quick)
    write_shared_cores(folder, shared)
    write_reynolds(folder, part_reynolds(folder, args.quick, args.baseline))
    rows = (part_one(folder, args) + part_one_column(args.quick) + part_two(args.quick)
            + part_three(args.quick) + shared + part_four(args.quick))
    info = provenance(threads=2)
    write_csv(folder / "speed.csv", rows, info)
    plot(rows, folder / "speed.png", info)
    lines = ["## Run time against error (2 threads)", "",
             ("| scene | resolution | kernel | search | dt | integrator | steps to 1 s "
             "| wall s to 1 s | particle-steps/s | L2 / Linf % at 0.1 s | at 1 s |"),
             "|" + "---|" * 11]
    for r in rows:
        if r["part"] in ("time-vs-error", "paper-algorithm"):
            star = " (extrapolated)" if r["extrapolated"] else ""
            lines.append(
                f"| {r['scene']} | {r['resolution']} | {r['kernel']} | {r['search']} "
                f"| {r['dt']} | {r['integrator']} | {r['steps']} "
                f"| {r['wall_seconds_to_1s']:.1f}{star} | {r['particle_steps_per_s']:.3g} "
                f"| {100 * r['l2_t0_1']:.3f} / {100 * r['linf_t0_1']:.3f} "
                f"| {100 * r['l2_t1']:.3f} / {100 * r['linf_t1']:.3f} |")
    paper = {r["search"]: r for r in rows if r["part"] == "paper-algorithm"}
    ratio = paper["all-pair"]["wall_seconds_to_1s"] / paper["cell"]["wall_seconds_to_1s"]
    lines += ["", (f"Paper case per step: all-pair / cell list = {ratio:.0f}x "
              "(same settings, full lattice)."), ""]
    column = {r["reduction"]: r for r in rows if r["part"] == "one-column"}
    lines += [("## The scene skip on the paper case (Poiseuille Re 0.1, 40 x 80, dt = 1e-5 s, "
              f"to t = {column['auto']['t_end']:g} s)"), "",
              ("| reduction | particles stepped | steps | wall s (median of "
              f"{column['auto']['runs']}) | max L2 % | max Linf % |"), "|---|---|---|---|---|---|"]
    for r in column.values():
        lines.append(f"| {r['reduction']} | {r['particles']} | {r['steps']} "
                     f"| {r['wall_seconds']:.2f} | {100 * r['l2_max']:.4f} "
                     f"| {100 * r['linf_max']:.4f} |")
    lines += ["", (f"One column is {column['none']['wall_seconds'] / column['auto']['wall_seconds']:.0f}x "
              "faster than the full lattice (interleaved runs)."), "",
              "## Cost per particle-step (full lattice)", "",
              "| resolution | particles | ns per particle-step | ratio to 40x80 |",
              "|---|---|---|---|"]
    scaling = [r for r in rows if r["part"] == "scaling"]
    ref = next(r for r in scaling if r["resolution"] == "40x80")["seconds_per_particle_step"]
    for r in scaling:
        lines.append(f"| {r['resolution']} | {r['particles']} "
                     f"| {1e9 * r['seconds_per_particle_step']:.1f} "
                     f"| {r['seconds_per_particle_step'] / ref:.2f} |")
    threads = {r["threads"]: r for r in rows if r["part"] == "threads"}
    lines += ["", (f"Threads, paper case, {threads[1]['steps']} steps: 1 thread "
              f"{threads[1]['seconds']:.2f} s, 2 threads {threads[2]['seconds']:.2f} s, "
              f"speed-up {threads[1]['seconds'] / threads[2]['seconds']:.2f}x."), "",
              shared_cores_lines([r for r in rows if r["part"] == "shared-cores"]), "",
              "## Steady state with dt = 0 and steady_tol = 1e-3", "",
              "| resolution | stopped at t | steps | wall s | L2 % | Linf % |",
              "|---|---|---|---|---|---|"]
    for r in rows:
        if r["part"] == "steady":
            lines.append(f"| {r['resolution']} | {r['t_stop']:.2f} | {r['steps']} "
                         f"| {r['wall_seconds']:.2f} | {100 * r['l2']:.3f} "
                         f"| {100 * r['linf']:.3f} |")
    text = "\n".join(lines) + "\n\n" + provenance_line(info) + "\n"
    (folder / "speed.md").write_text(text)
    print(text)
    return done(folder, ["speed.csv", "speed.md", "speed.png", "shared_cores.csv",
                         "shared_cores.md"])


if __name__ == "__main__":
    sys.exit(main())
