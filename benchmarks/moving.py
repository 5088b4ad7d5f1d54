"""Solids that move, against this project's finite-element Stokes solutions
(benchmarks/fem_moving.py, results/fem_moving.json): a cylinder between
the channel walls (H = 1 mm, period L = 1.5 mm, radius a = H/4, centred
(A) or 0.1 H below the centre line (B)), with nothing driving the fluid but

- spin: the cylinder turning counter-clockwise at 0.04 rad/s (a tenth of
  the reference's Omega; Stokes flow is linear in it), the walls at rest;
- couette: the cylinder held, the top wall sliding at 1e-5 m/s (a tenth of
  the reference's U),

at 60 x 40, 90 x 60 and 120 x 80 particles (a = 10, 15, 20 dx), c = 0.01
m/s (10 times Morris's: at his c the lubrication pressure in the gaps moves
the density by about 4 %), from rest to the steady stop (1e-4 over 0.1 s)
or t = 3 s: the torque, the cylinder's force, each wall's F_x and the flow
rate against the reference at the nominal radius and at the radius the
lattice represents (a_eff, benchmarks/fem_radius.py); and the towed
cylinder against the fixed one with the walls and the fluid moving
(Galilean invariance, the largest difference of the force histories).
About 8 minutes on 2 cores.

    .venv/bin/python benchmarks/moving.py [--quick] [--out DIR]

Writes moving.csv, moving.md and moving.png (the errors against
resolution).
"""

from __future__ import annotations

import csv
import json
import math
import sys
import tempfile
from pathlib import Path

import numpy as np
import sphchannel
from common import (
    CASES,
    RESULTS,
    done,
    parser,
    provenance,
    provenance_line,
    pyplot,
    results_folder,
    save_figure,
    write_csv,
)

FEM = json.loads((RESULTS / "fem_moving.json").read_text())
RESOLUTIONS = ((60, 40), (90, 60), (120, 80))
#: The reference's key at the radius each lattice represents.
A_EFF = {40: "a_eff=+0.293%", 60: "a_eff=+0.645%", 80: "a_eff=+0.293%"}
#: A tenth of the reference's spin and wall speed (the reference is linear in them).
SCALE = 0.1
CENTRE_Y = {"A": 5.0e-4, "B": 4.0e-4}
QUANTITIES = ("T_cyl", "Fx_cyl", "Fx_bottom", "Fx_top", "Q")
COMMON = {"body_force": 0.0, "sound_speed": 0.01, "steady_tol": 1e-4, "output_interval": 0.1,
          "write_vtk": False, "write_profiles": False, "output_times": []}


def run_point(flow: str, geometry: str, nx: int, ny: int, quick: bool) -> dict:
    problem = f"{flow}_{geometry}"
    overrides = COMMON | {"nx": nx, "ny": ny, "body_y": [CENTRE_Y[geometry]],
                          "t_end": 0.05 if quick else 3.0}
    if flow == "spin":
        overrides["body_spin"] = [0.4 * SCALE]
    else:
        overrides["u_top"] = 1.0e-4 * SCALE
    case = sphchannel.load_case(CASES / "cylinder_channel.nml", **overrides)
    result = sphchannel.run(case)
    last = result.measures[-1]
    sph = {"T_cyl": last["body_torques"][0], "Fx_cyl": last["body_forces"][0][0],
           "Fy_cyl": last["body_forces"][0][1], "Fx_bottom": last["wall_forces"][0][0],
           "Fx_top": last["wall_forces"][1][0], "Q": last["flow_rate"]}
    nominal = FEM[problem]["nominal"]["reference"]
    effective = FEM[problem].get(A_EFF.get(ny, ""), {}).get("reference")
    row = {"flow": flow, "geometry": geometry, "nx": nx, "ny": ny, "a_over_dx": 2.5e-4 / (1e-3 / ny),
           "outcome": result.outcome, "t": last["t"], "wall_seconds": result.wall_seconds}
    for key, value in sph.items():
        row[key] = value
        row[f"{key}_ref"] = SCALE * nominal[key]
    for key in QUANTITIES:
        reference = SCALE * nominal[key]
        zero = abs(reference) < 1e-9 * abs(SCALE * nominal["Fx_bottom"])
        row[f"{key}_error"] = float("nan") if zero else sph[key] / reference - 1
        row[f"{key}_eff_error"] = (float("nan") if zero or effective is None
                                   else sph[key] / (SCALE * effective[key]) - 1)
    # Lift (zero in Stokes flow by symmetry), over the walls' force scale.
    row["Fy_over_walls"] = sph["Fy_cyl"] / abs(SCALE * nominal["Fx_bottom"])
    return row


def galilean(quick: bool) -> dict:
    """The towed cylinder against the fixed one seen from it (geometry B,
    U = 1e-5 m/s, 60 x 40, to 0.2 s): the largest difference of each force
    history over the largest drag."""
    speed = 1.0e-5
    common = {"t_end": 0.02 if quick else 0.2, "force_interval": 1, "body_force": 0.0,
              "write_vtk": False, "write_profiles": False, "output_times": []}
    histories = {}
    with tempfile.TemporaryDirectory() as scratch:
        for name, extra in (("towed", {"body_u": [speed]}),
                            ("fixed", {"u_bottom": -speed, "u_top": -speed,
                                       "initial_u": -speed})):
            case = sphchannel.load_case(CASES / "cylinder_channel.nml", **common, **extra)
            sphchannel.run(case, out=Path(scratch) / name)
            with open(Path(scratch) / name / "forces.csv") as stream:
                rows = list(csv.DictReader(stream))
            histories[name] = {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}
    a, b = histories["towed"], histories["fixed"]
    drag = np.max(np.abs(a["body_1_fx"]))
    return {key: float(np.max(np.abs(a[key] - b[key])) / drag)
            for key in ("body_1_fx", "body_1_fy", "bottom_wall_fx", "top_wall_fx")} | {
        "steps": len(a["step"]) - 1, "drag": float(a["body_1_fx"][-1])}


def percent(value: float) -> str:
    return "" if math.isnan(value) else f"{100 * value:+.2f} %"


def write_table(folder: Path, rows: list[dict], still: dict, info: dict) -> None:
    lines = ["# Solids that move against the finite-element Stokes reference", "",
             provenance_line(info) + ". Generated by `benchmarks/moving.py`.", "",
             ("Errors relative to results/fem_moving.json at the nominal radius and, in "
              "brackets, at the radius the lattice represents (a_eff). Lift: the cylinder's "
              "F_y over the walls' |F_x| (zero in Stokes flow)."), "",
             ("| flow | geometry | particles | a/dx | torque | cylinder F_x | wall bottom F_x "
              "| wall top F_x | Q | lift | t [s] | wall [s] |"),
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        cells = [f"{percent(r[f'{k}_error'])} ({percent(r[f'{k}_eff_error'])})"
                 if not math.isnan(r[f"{k}_error"]) else "(0 by symmetry)"
                 for k in QUANTITIES]
        lines.append(f"| {r['flow']} | {r['geometry']} | {r['nx']} x {r['ny']} "
                     f"| {r['a_over_dx']:.0f} | " + " | ".join(cells)
                     + f" | {r['Fy_over_walls']:+.1e} | {r['t']:.2f} | {r['wall_seconds']:.0f} |")
    lines += ["", "## Galilean invariance", "",
              (f"The towed cylinder (U = 1e-5 m/s through fluid at rest, walls at rest) "
               f"against the fixed one with the walls and the fluid at -U, {still['steps']} "
               f"steps at 60 x 40: the largest difference of each force history over the "
               f"largest drag ({still['drag']:.4e} N/m): cylinder F_x {still['body_1_fx']:.1e}, "
               f"F_y {still['body_1_fy']:.1e}, walls {still['bottom_wall_fx']:.1e} and "
               f"{still['top_wall_fx']:.1e}."), ""]
    (folder / "moving.md").write_text("\n".join(lines))


def plot(folder: Path, rows: list[dict], info: dict) -> None:
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, flow in zip(axes, ("spin", "couette")):
        for geometry, marker in (("A", "o"), ("B", "s")):
            chosen = [r for r in rows if r["flow"] == flow and r["geometry"] == geometry]
            if not chosen:
                continue
            ny = [r["ny"] for r in chosen]
            for key, style in (("T_cyl", "-"), ("Fx_top", ":")):
                errors = [abs(r[f"{key}_eff_error"]) for r in chosen]
                if all(math.isnan(e) for e in errors):
                    continue
                ax.plot(ny, [100 * e for e in errors], marker + style,
                        label=f"{geometry}: {'torque' if key == 'T_cyl' else 'top wall F_x'}")
        ax.set_xlabel("ny (particles across)")
        ax.set_ylabel("|error| at a_eff [%]")
        ax.set_title(f"{flow}: against the finite-element Stokes flow")
        ax.legend(fontsize=7)
    save_figure(fig, folder / "moving.png", info)


def main(argv: list[str] | None = None) -> int:
    args = parser(__doc__).parse_args(argv)
    folder = results_folder(args)
    points = [(flow, geometry, nx, ny) for flow in ("spin", "couette") for geometry in "BA"
              for nx, ny in (RESOLUTIONS[:1] if args.quick else RESOLUTIONS)]
    rows = []
    for flow, geometry, nx, ny in points:
        rows.append(run_point(flow, geometry, nx, ny, args.quick))
        r = rows[-1]
        print(f"{flow} {geometry} {nx} x {ny}: torque {percent(r['T_cyl_error'])}, "
              f"walls {percent(r['Fx_bottom_error'])} {percent(r['Fx_top_error'])}, "
              f"{r['wall_seconds']:.0f} s", flush=True)
    still = galilean(args.quick)
    info = provenance(threads=2)
    write_csv(folder / "moving.csv", rows, info)
    write_table(folder, rows, still, info)
    plot(folder, rows, info)
    print((folder / "moving.md").read_text())
    return done(folder, ["moving.csv", "moving.md", "moving.png"])


if __name__ == "__main__":
    sys.exit(main())
