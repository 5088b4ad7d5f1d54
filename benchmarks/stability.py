"""The x-varying instability of sheared particle rows: its growth rate.

    .venv/bin/python benchmarks/stability.py [--quick] [--workers 2] [--out DIR]

On the full lattice (reduction = 'none') a flow that starts x-invariant
develops a mode that varies along x, seeded by rounding. Each run records
the largest spread of u along a row (over V_ref) at many times; the growth
rate is the slope of log(spread) against t over the range where the spread
lies between the rounding floor (1e-13) and saturation (1e-3), so a run
need not blow up to be measured. Rates are given in nu / height^2 (for the
paper's channel, 1/s).

Sweeps: the Reynolds number (0.1 to 100) by the body force (Poiseuille)
and by the top wall (Couette), 20 x 40 (and 40 x 80 at Re 1, 10, 30),
shifting off and on (with its density re-initialisation), with the
cases' quintic at 1.1 dx, with the Wendland C2 at 2 dx (and 40 x 80 at
Re 100 shifted) and with the cubic spline at 1.1 dx (to Re 30);
at Re = 10 Poiseuille, one setting at a time: h / dx, sound speed, dt,
integrator, wall rule, density re-initialisation alone; and a seeded
perturbation. Writes stability.csv, stability.md and growth_rates.png;
each point as it finishes to stability_points.jsonl, from which a run
started again resumes (delete it to start afresh).
--quick: Re 1 and 10 at 20 x 40 over 0.5 s.
"""

from __future__ import annotations

import json
import math
import multiprocessing
import os
import sys

import numpy as np
from common import (
    CASES,
    done,
    parser,
    provenance,
    provenance_line,
    pyplot,
    results_folder,
    sign_figure,
    write_csv,
)

FLOWS = {"poiseuille": (CASES / "poiseuille_re0.1.nml", "body_force", 8e-4),
         "couette": (CASES / "couette_re0.1.nml", "u_top", 1e-4)}
REYNOLDS = [0.1, 1.0, 3.0, 10.0, 30.0, 100.0]
VARIATIONS = {
    "defaults": {},
    "h/dx 1.3": {"h_factor": 1.3},
    "c x 2 (kdk)": {"sound_speed": 0.2, "integrator": "kdk"},
    "dt x 0.5": {"dt_factor": 0.5},
    "kdk": {"integrator": "kdk"},
    "mirror walls": {"wall_rule": "mirror", "mirror_beta_max": 1000.0},
    "density re-init alone": {"density_reinit": 20},
    "shifting beta 0.5": {"shifting_coefficient": 0.5},
    "seeded 1e-9": {"perturbation_amplitude": 1e-9},
}
#: The Wendland C2 at its default h = 2 dx, the kernel 'auto' takes above Re 30
#: (the cases carry the paper's quintic at 1.1 dx, the "defaults" rows).
WENDLAND = "wendland C2, h 2 dx"  # (the key of its points in the journal)
CUBIC = "cubic spline, h 1.1 dx"
KERNELS = {WENDLAND: {"kernel": "wendland", "h_factor": 0.0, "wall_layers": 0},
           CUBIC: {"kernel": "cubic"}}


def duration(re: float, nx: int, quick: bool) -> tuple[float, float]:
    """(t_end, output interval) long enough to see the growth."""
    if quick:
        return 0.5, 0.05
    if re >= 30:
        return 1.0, 0.02
    if re >= 10:
        return 3.0, 0.1
    return (6.0 if nx == 20 else 4.0), 0.25


def point(flow: str, re: float, nx: int, shifting: str, variation: str, quick: bool) -> tuple:
    return (flow, re, nx, shifting, variation, quick)


def points(quick: bool) -> list[tuple]:
    if quick:
        return [point("poiseuille", re, 20, s, "defaults", True)
                for re in (1.0, 10.0) for s in ("off", "on")]
    # 40 x 80 at Re 1, 10 and 30: the resolution's effect (Re 100 there: hours).
    out = [point(flow, re, nx, s, "defaults", False) for flow in FLOWS for re in REYNOLDS
           for nx in (20, 40) for s in ("off", "on")
           if nx == 20 or re in (1.0, 10.0, 30.0)]
    out += [point("poiseuille", 10.0, 20, s, v, False) for v in VARIATIONS if v != "defaults"
            for s in ("off", "on")]
    # The Wendland C2 over every Re at 20 x 40, and at 40 x 80 where 'auto' takes it.
    out += [point(flow, re, nx, s, WENDLAND, False) for flow in FLOWS for re in REYNOLDS
            for nx in (20, 40) for s in ("off", "on") if nx == 20 or (re == 100.0 and s == "on")]
    # The cubic spline at 20 x 40, up to Re = 30.
    out += [point(flow, re, 20, s, CUBIC, False) for flow in FLOWS for re in REYNOLDS[:-1]
            for s in ("off", "on")]
    return out


def growth_rate(t: np.ndarray, spread: np.ndarray) -> float:
    """Slope of log(spread) over its exponential range (nan if too few)."""
    usable = (spread > 1e-13) & (spread < 1e-3)
    if usable.sum() < 3:
        usable = spread > 0
        usable[: len(usable) // 2] = False
    if usable.sum() < 3:
        return float("nan")
    return float(np.polyfit(t[usable], np.log(spread[usable]), 1)[0])


def run_point(job: tuple) -> dict:
    flow, re, nx, shifting, variation, quick = job
    os.environ["OMP_NUM_THREADS"] = "1"
    import sphchannel

    path, drive, base_value = FLOWS[flow]
    t_end, interval = duration(re, nx, quick)
    settings = {"nx": nx, "ny": 2 * nx, "dt": 0.0, "t_end": t_end, "output_times": [],
                "output_interval": interval, "reduction": "none", "shifting": shifting,
                drive: base_value * re / 0.1, "max_density_deviation": 0.5,
                "max_speed_factor": 1e6, "allow_unstable": True}
    extra = dict(VARIATIONS[variation] if variation in VARIATIONS else KERNELS[variation])
    dt_factor = extra.pop("dt_factor", 1.0)
    settings |= extra
    case = sphchannel.load_case(path, **settings)
    if dt_factor != 1.0:
        case = case.replace(dt=dt_factor * case.derived["dt"])
    try:
        result = sphchannel.run(case)
        outcome = result.outcome
    except sphchannel.UnstableRun as unstable:
        result, outcome = unstable.result, "unstable: " + unstable.criterion
    t = np.array([e["t"] for e in result.measures])
    spread = np.array([e["spread"] for e in result.measures])
    rate = growth_rate(t, spread)
    scale = case.settings["height"] ** 2 / case.settings["nu"]
    last = result.measures[-1] if result.measures else {"t": 0.0, "l2": math.nan, "spread": math.nan}
    return {"flow": flow, "reynolds": re, "resolution": f"{nx}x{2 * nx}", "shifting": shifting,
            "variation": variation, "outcome": outcome, "t_last": last["t"],
            "growth_rate": rate * scale, "spread_last": last["spread"],
            "l2_last": last["l2"], "wall_seconds": result.wall_seconds,
            "dt": case.derived["dt"], "semi_implicit_density": case.derived["c"] ** 2
            * case.derived["dt"] / case.settings["nu"] > 0.5}


def plot(rows: list[dict], path, info: dict) -> None:
    plt = pyplot()

    fig, ax = plt.subplots(figsize=(8, 5.5))
    styles = {("poiseuille", "off"): ("C3", "o", "-"), ("poiseuille", "on"): ("C2", "o", "--"),
              ("couette", "off"): ("C1", "s", "-"), ("couette", "on"): ("C0", "s", "--")}
    for (flow, shifting), (colour, marker, line) in styles.items():
        for resolution, fill in (("20x40", colour), ("40x80", "none")):
            sel = sorted((r for r in rows if r["variation"] == "defaults" and r["flow"] == flow
                          and r["shifting"] == shifting and r["resolution"] == resolution),
                         key=lambda r: r["reynolds"])
            if not sel:
                continue
            ax.plot([r["reynolds"] for r in sel], [max(r["growth_rate"], 1e-2) for r in sel],
                    line, color=colour, marker=marker, markerfacecolor=fill,
                    label=f"{flow}, shifting {shifting}, {resolution}")
    re = np.array(REYNOLDS)
    ax.plot(re, 0.62 * re, ":", color="0.4", label="0.62 Re")
    ax.axhline(1.15, color="0.6", lw=0.8)
    ax.text(0.11, 1.25, "growth e^11.5 by t = 10 height^2/nu", fontsize=7, color="0.4")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("Re = V_ref height / nu")
    ax.set_ylabel("growth rate of the x-varying mode [nu / height^2]\n(floored at 0.01)")
    ax.set_title("x-varying instability of sheared rows on the full lattice", fontsize=10)
    ax.legend(fontsize=7)
    fig.tight_layout(rect=(0, 0.02, 1, 1))
    sign_figure(fig, info)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def rate_rows(key: dict, variation: str) -> list[str]:
    """A table row, shifting off and on, for each flow, resolution and Re run."""
    lines = []
    for flow in FLOWS:
        for resolution in ("20x40", "40x80"):
            for re in REYNOLDS:
                pair = [key.get((flow, resolution, re, variation, s)) for s in ("off", "on")]
                if pair == [None, None]:
                    continue
                cells = " | ".join("not run | | " if r is None else
                                   f"{r['growth_rate']:.3g} | {r['outcome']} at "
                                   f"{r['t_last']:.3g} s | {100 * r['l2_last']:.3f}"
                                   for r in pair)
                lines.append(f"| {flow} | {resolution} | {re:g} | {cells} |")
    return lines


def main(argv: list[str] | None = None) -> int:
    cli = parser(__doc__)
    cli.add_argument("--workers", type=int, default=2)
    args = cli.parse_args(argv)
    folder = results_folder(args)
    jobs = points(args.quick)
    # Each finished point is appended to a journal, so that a study stopped
    # part-way (it takes about 1.5 hours at 2 workers) resumes where it was.
    journal = folder / "stability_points.jsonl"
    rows = [json.loads(line) for line in journal.read_text().splitlines()] \
        if journal.exists() else []
    finished = {(r["flow"], r["reynolds"], int(r["resolution"].split("x")[0]), r["shifting"],
                 r["variation"]) for r in rows}
    todo = [job for job in jobs if job[:5] not in finished]
    print(f"{len(jobs) - len(todo)} of {len(jobs)} points in {journal.name}; "
          f"running {len(todo)}", flush=True)
    with multiprocessing.get_context("spawn").Pool(args.workers) as pool, \
            journal.open("a") as record:
        for row in pool.imap_unordered(run_point, todo):
            rows.append(row)
            record.write(json.dumps(row) + "\n")
            record.flush()
            print(row, flush=True)
    rows.sort(key=lambda r: (r["variation"] != "defaults", r["variation"], r["flow"],
                             r["resolution"], r["reynolds"], r["shifting"]))
    info = provenance(threads=1)
    write_csv(folder / "stability.csv", rows, info)
    plot(rows, folder / "growth_rates.png", info)
    lines = ["## Growth rate of the x-varying mode, in nu / height^2 (full lattice)", "",
             ("| flow | resolution | Re | shifting off: rate | outcome | L2 % at end "
              "| shifting on: rate | outcome | L2 % at end |"), "|" + "---|" * 9]
    key = {(r["flow"], r["resolution"], r["reynolds"], r["variation"], r["shifting"]): r
           for r in rows}
    lines += rate_rows(key, "defaults")
    for kernel in KERNELS:
        title = kernel[0].upper() + kernel[1:]
        lines += ["", f"## {title} (the rows above: the cases' quintic at 1.1 dx)", "",
                  ("| flow | resolution | Re | shifting off: rate | outcome | L2 % at end "
                   "| shifting on: rate | outcome | L2 % at end |"), "|" + "---|" * 9]
        lines += rate_rows(key, kernel)
    lines += ["", "## Poiseuille, Re = 10, 20 x 40: one setting at a time", "",
              "| variation | shifting off: rate | L2 % | shifting on: rate | L2 % |",
              "|---|---|---|---|---|"]
    for variation in VARIATIONS:
        pair = [key.get(("poiseuille", "20x40", 10.0, variation, s)) for s in ("off", "on")]
        if None in pair:
            continue
        lines.append(f"| {variation} | " + " | ".join(
            f"{r['growth_rate']:.3g} | {100 * r['l2_last']:.3f}" for r in pair) + " |")
    text = "\n".join(lines) + "\n\n" + provenance_line(info) + "\n"
    (folder / "stability.md").write_text(text)
    print(text)
    return done(folder, ["stability.csv", "stability.md", "growth_rates.png"])


if __name__ == "__main__":
    sys.exit(main())
