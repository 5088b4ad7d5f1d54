"""Bodies of other shapes and particles fitted to their surfaces: the drag,
lift and flow rate of each shape between the walls against the
finite-element Stokes reference (benchmarks/fem_shapes.py), and the square
array's K against Sangani & Acrivos at the nominal phi, with the body's
particles on the lattice (the staircase) and fitted (with the fluid packed
around them), at three resolutions each.

    .venv/bin/python benchmarks/fitted.py [--quick] [--out DIR]

Parts:

- ``shapes``: the ellipse (aspect ratio 2, turned 30 degrees), the
  rounded square, the turned rounded rectangle and the sharp square of
  fem_shapes.json, between the walls of cylinder_channel.nml (Stokes flow,
  F = 1e-3 m/s^2), at 60 x 40, 90 x 60, 120 x 80, run to the steady stop.
  Errors: the flow rate Q, the drag F_x, the lift F_y (relative to the
  drag) and the torque about the body's centre (where it is not zero by
  symmetry) against the reference's finest level (its two finest levels
  agree to 1e-7).
- ``array``: cases/cylinder_array.nml at phi = 0.2 and 0.4 (the radius
  a = L sqrt(phi / pi): not a whole number of dx) at 40, 60, 80 a side.
- ``cylinders``: a cylinder between the walls in the four geometries of
  fem_reference.json (A, B: blockage 0.5, centred and 0.1 H below; C, D:
  0.25, centred and 0.2 H below) at 60 x 40, 90 x 60, 120 x 80, the mean
  speed U and the drag against its Stokes reference at the nominal radius.
  About 8 minutes.
- ``pysph``: cases/pysph_lattice_cylinders.nml (PySPH's example, Re about
  2, to t = 2500 s) at 60 x 60 and as shipped (100 x 100) with fitted
  particles, K against the finite-element spin-up at that time (the
  lattice's rows and PySPH's own run: bodies.md). About 4 minutes.

``--part`` runs one part and writes fitted_<part>.csv and .md beside the
others.

Writes fitted.csv, fitted.md, fitted.png (the errors against resolution)
and fitted_particles.png (the ellipse's particles on the lattice and
fitted, with the packed fluid) to benchmarks/results (about 11 minutes on
2 cores). --quick runs each point for 0.02 s at the coarsest
resolution (checks the script).
"""

from __future__ import annotations

import json
import math
import tempfile
from pathlib import Path

import sphchannel
from bodies import SANGANI_ACRIVOS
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
from sphchannel.output import read_checkpoint

FEM = json.loads((RESULTS / "fem_shapes.json").read_text())
CHANNEL_SIZES = ((60, 40), (90, 60), (120, 80))
ARRAY_SIZES = (40, 60, 80)
#: The array's solid fractions, against bodies.py's Sangani & Acrivos table.
ARRAY_PHIS = (0.2, 0.4)
MODES = ("lattice", "fitted")
STEADY = {"steady_tol": 2e-4, "output_interval": 0.1, "write_vtk": False,
          "write_profiles": False}


def shape_settings(problem: dict) -> dict:
    """The &bodies settings of a problem of fem_shapes.json."""
    if problem["kind"] == "polygon":   # its vertices, the first again at the end
        vertices = problem["vertices"] + problem["vertices"][:1]
        return {"body_shape": ["polygon"], "body_x": [problem["x_c"]],
                "body_y": [problem["y_c"]], "body_radius": [0.0],
                "body_vertices": [", ".join(f"{x!r} {y!r}" for x, y in vertices)],
                "body_angle": [problem["theta"]]}
    kind = "ellipse" if problem["kind"] == "ellipse" else "rectangle"
    out = {"body_shape": [kind], "body_x": [problem["x_c"]], "body_y": [problem["y_c"]],
           "body_radius": [0.0], "body_semi_axis_x": [problem["a"]],
           "body_semi_axis_y": [problem["b"]], "body_angle": [problem["theta"]]}
    if kind == "rectangle":
        out["body_corner_radius"] = [problem["r"]]
    return out


def run_shape(name: str, nx: int, ny: int, mode: str, quick: bool) -> dict:
    problem = FEM[name]
    settings = STEADY | shape_settings(problem) | {"nx": nx, "ny": ny, "body_particles": mode}
    if quick:
        settings |= {"t_end": 0.02, "output_interval": 0.01}
    case = sphchannel.load_case(CASES / "cylinder_channel.nml", **settings)
    with tempfile.TemporaryDirectory() as folder:
        result = sphchannel.run(case, out=folder)
        summary = json.loads((Path(folder) / "summary.json").read_text())
    last = result.measures[-1]
    ref = problem["reference"]
    fx, fy = last["body_forces"][0]
    return {"part": "shapes", "problem": name, "mode": mode, "nx": nx, "ny": ny,
            "t": last["t"], "Q_error": last["flow_rate"] / ref["Q"] - 1,
            "drag_error": fx / ref["Fx_body"] - 1,
            "lift_error_over_drag": (fy - ref["Fy_body"]) / abs(ref["Fx_body"]),
            "torque_error": (last["body_torques"][0] / ref["T_body"] - 1
                             if abs(ref["T_body"]) > 1e-6 * abs(ref["Fx_body"]) * 1e-4
                             else None),   # (zero by symmetry: |T| ~ 1e-19 N m/m)
            "wall_seconds": result.wall_seconds,
            "packing_seconds": summary.get("packing", {}).get("seconds", 0.0)}


def run_array(phi: float, n: int, mode: str, quick: bool) -> dict:
    length = 1.0e-3
    settings = STEADY | {"nx": n, "ny": n, "body_radius": [length * math.sqrt(phi / math.pi)],
                         "body_particles": mode, "steady_tol": 5e-4}
    if quick:
        settings |= {"t_end": 0.02, "output_interval": 0.01}
    case = sphchannel.load_case(CASES / "cylinder_array.nml", **settings)
    with tempfile.TemporaryDirectory() as folder:
        result = sphchannel.run(case, out=folder)
        summary = json.loads((Path(folder) / "summary.json").read_text())
    last = result.measures[-1]
    return {"part": "array", "problem": f"phi {phi}", "mode": mode, "nx": n, "ny": n,
            "t": last["t"], "a_over_dx": settings["body_radius"][0] / case.derived["dx"],
            "K_error": last["drag_coefficient"] / SANGANI_ACRIVOS[phi] - 1,
            "wall_seconds": result.wall_seconds,
            "packing_seconds": summary.get("packing", {}).get("seconds", 0.0)}


def run_cylinder(geometry: str, nx: int, ny: int, mode: str, quick: bool) -> dict:
    from bodies_channel import FEM as CHANNEL_FEM
    from bodies_channel import stokes_reference

    g = CHANNEL_FEM["geometries"][geometry]
    settings = STEADY | {"nx": nx, "ny": ny, "body_y": [g["y_c"]], "body_radius": [g["a"]],
                         "body_particles": mode}
    if quick:
        settings |= {"t_end": 0.02, "output_interval": 0.01}
    case = sphchannel.load_case(CASES / "cylinder_channel.nml", **settings)
    with tempfile.TemporaryDirectory() as folder:
        result = sphchannel.run(case, out=folder)
    last = result.measures[-1]
    ref = stokes_reference(geometry, case.settings["body_force"])
    return {"part": "cylinders", "problem": geometry, "mode": mode, "nx": nx, "ny": ny,
            "t": last["t"], "a_over_dx": g["a"] / case.derived["dx"],
            "U_error": last["flow_rate"] / case.settings["height"] / ref["U"] - 1,
            "drag_error": last["body_forces"][0][0] / ref["drag"] - 1,
            "wall_seconds": result.wall_seconds}


def run_pysph(n: int, quick: bool) -> dict:
    from bodies import PYSPH, exact_k, fem_spin_up

    settings = {"nx": n, "ny": n, "body_particles": "fitted", "write_vtk": False,
                "write_profiles": False}
    if quick:
        settings |= {"t_end": 200.0, "output_interval": 100.0}
    case = sphchannel.load_case(CASES / "pysph_lattice_cylinders.nml", **settings)
    with tempfile.TemporaryDirectory() as folder:
        result = sphchannel.run(case, out=folder)
    last = result.measures[-1]
    k_exact = exact_k(fem_spin_up(), last["t"])
    return {"part": "pysph", "problem": "lattice_cylinders", "mode": "fitted", "nx": n, "ny": n,
            "t": last["t"], "K_error": last["drag_coefficient"] / k_exact - 1,
            "wall_seconds": result.wall_seconds, "pysph_K_error": PYSPH["K"] / k_exact - 1,
            "pysph_wall_seconds": PYSPH["wall_seconds"]}


def percent(value) -> str:
    return "" if value is None else f"{100 * value:+.2f} %"


def write_markdown(path, rows, info) -> None:
    lines = ["# Bodies of other shapes, their particles fitted", "",
             f"Run by `benchmarks/fitted.py` with {provenance_line(info)}."]
    if any(r["part"] == "shapes" for r in rows):
        lines += ["", "## Shapes between the walls, Stokes flow, against fem_shapes.json", "",
                  ("| problem | particles | nx x ny | t (s) | Q | drag | lift / drag | torque "
                   "| wall s | packing s |"), "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if r["part"] == "shapes":
            lines.append(f"| {r['problem']} | {r['mode']} | {r['nx']} x {r['ny']} | {r['t']:.2f} "
                         f"| {percent(r['Q_error'])} | {percent(r['drag_error'])} "
                         f"| {percent(r['lift_error_over_drag'])} | {percent(r['torque_error'])} "
                         f"| {r['wall_seconds']:.1f} "
                         f"| {r['packing_seconds']:.2f} |")
    if any(r["part"] == "array" for r in rows):
        lines += ["", "## Square array against Sangani & Acrivos at the nominal phi", "",
                  "| phi | particles | n | a / dx | t (s) | K | wall s | packing s |",
                  "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if r["part"] == "array":
            lines.append(f"| {r['problem'][4:]} | {r['mode']} | {r['nx']} | {r['a_over_dx']:.2f} "
                         f"| {r['t']:.2f} | {percent(r['K_error'])} | {r['wall_seconds']:.1f} "
                         f"| {r['packing_seconds']:.2f} |")
    if any(r["part"] == "cylinders" for r in rows):
        lines += ["", "## A cylinder between the walls (fem_reference.json), Stokes flow", "",
                  "| geometry | particles | nx x ny | a / dx | t (s) | U | drag | wall s |",
                  "|---|---|---|---|---|---|---|---|"]
        for r in rows:
            if r["part"] == "cylinders":
                lines.append(f"| {r['problem']} | {r['mode']} | {r['nx']} x {r['ny']} "
                             f"| {r['a_over_dx']:.2f} | {r['t']:.2f} | {percent(r['U_error'])} "
                             f"| {percent(r['drag_error'])} | {r['wall_seconds']:.1f} |")
    if any(r["part"] == "pysph" for r in rows):
        lines += ["", "## PySPH's lattice_cylinders, fitted, against the exact K(t)", "",
                  "| n | t (s) | K | wall s | PySPH's K (100 x 100) | PySPH's wall s |",
                  "|---|---|---|---|---|---|"]
        for r in rows:
            if r["part"] == "pysph":
                lines.append(f"| {r['nx']} | {r['t']:.0f} | {percent(r['K_error'])} "
                             f"| {r['wall_seconds']:.0f} | {percent(r['pysph_K_error'])} "
                             f"| {r['pysph_wall_seconds']:.0f} |")
    path.write_text("\n".join(lines) + "\n")


def plot(path, rows, info) -> None:
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for r_part, ax, key, title in (("shapes", axes[0], "drag_error", "drag between the walls"),
                                   ("array", axes[1], "K_error", "array K (Sangani & Acrivos)")):
        groups = sorted({(r["problem"], r["mode"]) for r in rows if r["part"] == r_part})
        for problem, mode in groups:
            pts = [r for r in rows if r["part"] == r_part and r["problem"] == problem
                   and r["mode"] == mode]
            ax.plot([r["nx"] for r in pts], [100 * abs(r[key]) for r in pts],
                    "o-" if mode == "fitted" else "s--", label=f"{problem}, {mode}")
        ax.set_xlabel("particles along x")
        ax.set_ylabel("|error| (%)")
        ax.set_yscale("log")
        ax.set_title(title)
        ax.legend(fontsize=7)
    save_figure(fig, path, info)


def plot_particles(path, info) -> None:
    """The ellipse of fem_shapes.json at 60 x 40: its particles on the
    lattice and fitted, and the fluid around them at t = 0 (packed for the
    fitted one)."""
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.6))
    problem = FEM["ellipse"]
    for ax, mode in zip(axes, MODES):
        settings = shape_settings(problem) | {"nx": 60, "ny": 40, "body_particles": mode,
                                              "t_end": 1e-5, "output_times": [1e-5],
                                              "write_vtk": False, "write_profiles": False}
        case = sphchannel.load_case(CASES / "cylinder_channel.nml", **settings)
        with tempfile.TemporaryDirectory() as folder:
            sphchannel.run(case, out=folder)
            state = read_checkpoint(Path(folder) / "checkpoint.sphc")
        n = state["n_fluid"]
        owner = state["owner"]
        body = [k for k in range(len(owner)) if owner[k] == 3]
        ax.plot(state["x"][:n], state["y"][:n], ".", ms=3, color="tab:blue", label="fluid")
        ax.plot([state["x"][k] for k in body], [state["y"][k] for k in body], ".", ms=3,
                color="tab:red", label="body")
        outline = case.solids[-1]["outline"]
        ax.plot(outline["x"] + outline["x"][:1], outline["y"] + outline["y"][:1], "k-", lw=0.8)
        ax.set_xlim(problem["x_c"] - 4.2e-4, problem["x_c"] + 4.2e-4)
        ax.set_ylim(problem["y_c"] - 2.8e-4, problem["y_c"] + 2.8e-4)
        ax.set_aspect("equal")
        ax.set_title(f"body_particles = '{mode}'" + (" (the fluid packed)" if mode == "fitted"
                                                      else " (a staircase)"))
        ax.legend(loc="upper right", fontsize=7)
    save_figure(fig, path, info)


def main() -> int:
    cli = parser(__doc__.split("\n\n")[0])
    cli.add_argument("--particles", action="store_true",
                     help="draw fitted_particles.png only (seconds)")
    cli.add_argument("--part", choices=("shapes", "array", "cylinders", "pysph"),
                     help="run one part only (fitted_<part>.csv and .md)")
    args = cli.parse_args()
    folder = results_folder(args)
    info = provenance(threads=2)
    if args.particles:
        plot_particles(folder / "fitted_particles.png", info)
        return done(folder, ["fitted_particles.png"])
    rows = []
    parts = [args.part] if args.part else ["shapes", "array", "cylinders", "pysph"]
    sizes = CHANNEL_SIZES[:1] if args.quick else CHANNEL_SIZES
    for name in ("ellipse", "rounded_square", "rounded_rectangle_turned", "square", "triangle"):
        for nx, ny in sizes if "shapes" in parts else ():
            for mode in MODES:
                rows.append(run_shape(name, nx, ny, mode, args.quick))
                print(rows[-1], flush=True)
    for phi in ARRAY_PHIS:
        for n in (ARRAY_SIZES[:1] if args.quick else ARRAY_SIZES) if "array" in parts else ():
            for mode in MODES:
                rows.append(run_array(phi, n, mode, args.quick))
                print(rows[-1], flush=True)
    for geometry in ("A", "B", "C", "D") if "cylinders" in parts else ():
        for nx, ny in sizes:
            for mode in MODES:
                rows.append(run_cylinder(geometry, nx, ny, mode, args.quick))
                print(rows[-1], flush=True)
    for n in ((30,) if args.quick else (60, 100)) if "pysph" in parts else ():
        rows.append(run_pysph(n, args.quick))
        print(rows[-1], flush=True)
    if args.part:
        write_csv(folder / f"fitted_{args.part}.csv", rows, info)
        write_markdown(folder / f"fitted_{args.part}.md", rows, info)
        return done(folder, [f"fitted_{args.part}.csv", f"fitted_{args.part}.md"])
    write_csv(folder / "fitted.csv", rows, info)
    write_markdown(folder / "fitted.md", rows, info)
    plot(folder / "fitted.png", rows, info)
    plot_particles(folder / "fitted_particles.png", info)
    return done(folder, ["fitted.csv", "fitted.md", "fitted.png", "fitted_particles.png"])


if __name__ == "__main__":
    raise SystemExit(main())
