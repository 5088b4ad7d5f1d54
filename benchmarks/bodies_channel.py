"""The ``channel`` part of benchmarks/bodies.py: a cylinder between the
channel walls (periodic along x) against this project's finite-element
reference (benchmarks/fem_reference.py, results/fem_reference.json: the
geometries A-D, H = 1 mm, period L = 1.5 mm; blockage 2a/H = 0.5 (A, B) and
0.25 (C, D), centred (A, C) and off centre (B, D)).

- Stokes flow (F = 1e-3 m/s^2, Re = U 2a / nu below 0.01): every geometry
  at 60 x 40, 90 x 60 and 120 x 80 (a = 10, 15, 20 dx for A and B; 5, 7.5,
  10 dx for C and D), from rest to the steady stop (2e-4 over 0.1 s): the
  mean speed U = Q / H, the drag, the lift, the two walls' friction, and
  the force balance (F times the fluid's mass against the drag and the
  walls' friction); U and drag also against the reference at the radius
  the lattice represents (benchmarks/fem_radius.py).
- Re = U 2a / nu = 10 (the F of the reference's secant iteration): the
  off-centre B and D at 60 x 40 and 90 x 60 with the settings that hold the particles
  streaming past a body (shifting on, shifting_coefficient 5, the density
  re-initialised every step, reference_speed about 4 U and 3 U), to t = 1 s,
  snapshots every 0.02 s; the values are the means over t >= 0.5 s (a
  snapshot's forces carry the noise of the weakly compressible pressure,
  a few % at Re 10).
- The velocity along two lines across the channel (x = 0, half a period
  behind the cylinder, and x = L/2 + 1.5 a, just behind it) in geometry B,
  Stokes at 120 x 80 and Re 10 at 60 x 40, against the reference.

Writes bodies_channel.csv, bodies_channel.md, bodies_channel.png (the
errors against resolution) and bodies_channel_lines.png.
"""

from __future__ import annotations

import json
import tempfile
from pathlib import Path

import numpy as np
import sphchannel
from common import RESULTS, body_force_on_fluid, provenance_line, pyplot, sign_figure, write_csv

FEM = json.loads((RESULTS / "fem_reference.json").read_text())["channel"]
#: The Stokes reference at the radius each lattice represents (fem_radius.py).
FEM_RADIUS = json.loads((RESULTS / "fem_radius.json").read_text())["geometries"]
STOKES_FORCE = 1.0e-3
RESOLUTIONS = ((60, 40), (90, 60), (120, 80))
#: Re 10: the geometry, the reference speed (V_ref: the sound speed and the
#: time step follow from it; the largest speed is about 3 U in B and 2 U in D).
RE10 = {"B": 0.08, "D": 0.12}
RE10_SETTINGS = {"shifting": "on", "shifting_coefficient": 5.0, "density_reinit": 1}
RE10_START = 0.5      # the means over t >= this [s]
#: The resolutions of the Re 10 runs (90 x 60 takes 7-12 minutes).
RE10_RESOLUTIONS = {"B": ((60, 40), (90, 60)), "D": ((60, 40), (90, 60))}
LINE_GEOMETRY = "B"


def case_text(geometry: str, force: float, nx: int, ny: int, t_end: float,
              interval: float) -> str:
    g = FEM["geometries"][geometry]
    return ("&domain\n length = 1.5e-3\n height = 1.0e-3\n"
            f" nx = {nx}\n ny = {ny}\n/\n"
            f"&fluid\n nu = 1.0e-6\n body_force = {force!r}\n/\n"
            f"&bodies\n body_x = 7.5e-4\n body_y = {g['y_c']!r}\n"
            f" body_radius = {g['a']!r}\n/\n"
            f"&numerics\n t_end = {t_end!r}\n/\n"
            f"&output\n output_interval = {interval!r}\n/\n")


def run_point(geometry: str, flow: str, nx: int, ny: int, quick: bool,
              keep: Path | None = None) -> dict:
    """One run: its means (Stokes: the last snapshot, at the steady stop)
    against the reference, and the fluid particles of its last snapshot
    along the two lines (with keep: the run's folder is kept there)."""
    g = FEM["geometries"][geometry]
    if flow == "stokes":
        reference = g["stokes"]["reference"]["at_F=1e-3"]
        force, t_end, interval = STOKES_FORCE, 1.5, 0.1
        extra = {"steady_tol": 2.0e-4}
    else:
        reference = g["re10"]["reference"]
        force, t_end, interval = reference["F"], 1.0, 0.02
        extra = dict(RE10_SETTINGS, reference_speed=RE10[geometry])
    if quick:
        t_end, interval = 0.04, 0.02
    with tempfile.TemporaryDirectory() as scratch:
        path = Path(scratch) / f"{geometry}_{flow}.nml"
        path.write_text(case_text(geometry, force, nx, ny, t_end, interval))
        case = sphchannel.load_case(path, write_vtk=False, **extra)
        out = keep or Path(scratch) / "out"
        result = sphchannel.run(case, out=out)
        lines = line_samples(out / "profiles.csv", case.derived["dx"])
    d = case.derived
    if flow == "stokes" or quick:
        window = result.errors[-1:]
    else:
        window = [e for e in result.errors if e["t"] >= RE10_START]

    def mean(key, index=None):
        values = [e[key] if index is None else e[key][0][index] for e in window]
        return float(np.mean(values)), float(np.std(values))

    (q, q_sd), (drag, drag_sd), (lift, lift_sd) = (
        mean("flow_rate"), mean("body_forces", 0), mean("body_forces", 1))
    (bottom, _), (top, _) = mean("wall_friction_bottom"), mean("wall_friction_top")
    pushed = body_force_on_fluid(case)
    row = {"geometry": geometry, "flow": flow, "nx": nx, "ny": ny,
           "a_over_dx": g["a"] / d["dx"], "outcome": result.outcome, "t": result.errors[-1]["t"],
           "samples": len(window), "U": q / 1.0e-3, "U_ref": reference["U"],
           "drag": drag, "drag_ref": reference["drag"], "lift": lift,
           "lift_ref": reference["lift"], "wall_bottom": bottom,
           "wall_bottom_ref": reference["wall_bottom_x"], "wall_top": top,
           "wall_top_ref": reference["wall_top_x"],
           "U_sd": q_sd / 1.0e-3, "drag_sd": drag_sd, "lift_sd": lift_sd,
           "balance": (drag + bottom + top) / pushed - 1,
           "wall_seconds": result.wall_seconds, "particles": d["n_stepped"]}
    for key in ("U", "drag", "wall_bottom", "wall_top"):
        row[f"{key}_error"] = row[key] / row[f"{key}_ref"] - 1
    # Against the reference at the lattice's effective radius (Stokes; the
    # lattice points removed for the body, counted by fem_radius.py too).
    row["U_eff_error"] = row["drag_eff_error"] = row["lift_eff_error"] = float("nan")
    effective = FEM_RADIUS[geometry]["resolutions"].get(f"{nx}x{ny}")
    if effective:
        assert d["n_fluid"] == nx * ny - effective["N_inside"], "the lattice's body differs"
        row["a_eff_over_a"] = effective["a_eff_over_a"]
        if flow == "stokes":
            row["U_eff_error"] = row["U"] / (effective["U_per_F"] * force) - 1
            row["drag_eff_error"] = row["drag"] / (effective["drag_per_F"] * force) - 1
        elif "re10" in effective:
            for key in ("U", "drag", "lift"):
                row[f"{key}_eff_error"] = row[key] / effective["re10"][key] - 1
    # The lift: against the reference's where it is not zero by symmetry,
    # else over the drag.
    row["lift_error"] = (row["lift"] / row["lift_ref"] - 1 if abs(row["lift_ref"]) > 1e-6 * drag
                         else row["lift"] / row["drag"])
    row["lines"] = lines
    return row


def line_samples(profiles: Path, dx: float) -> dict:
    """u at the fluid particles within dx/2 of the lines x = 0 and
    x = L/2 + 1.5 a (geometry B's a), at the last snapshot of profiles.csv."""
    data = np.loadtxt(profiles, delimiter=",", skiprows=1)
    last = data[data[:, 0] == data[-1, 0]]
    length, a = 1.5e-3, FEM["geometries"][LINE_GEOMETRY]["a"]
    samples = {}
    for name, x0 in (("x=0", 0.0), ("x=L/2+1.5a", length / 2 + 1.5 * a)):
        offset = (last[:, 1] - x0 + length / 2) % length - length / 2
        near = np.abs(offset) < dx / 2
        order = np.argsort(last[near, 2])
        samples[name] = {"y": last[near, 2][order].tolist(), "u": last[near, 3][order].tolist()}
    return samples


def run_channel(quick: bool) -> list[dict]:
    points = [(g, "stokes", nx, ny) for g in "ABCD"
              for nx, ny in (((60, 40),) if quick else RESOLUTIONS)]
    points += [(g, "re10", nx, ny) for g in RE10
               for nx, ny in (((60, 40),) if quick else RE10_RESOLUTIONS[g])]
    rows = []
    for geometry, flow, nx, ny in points:
        rows.append(run_point(geometry, flow, nx, ny, quick))
        r = rows[-1]
        print(f"channel {geometry} {flow} {nx} x {ny}: U {100 * r['U_error']:+.2f} %, "
              f"drag {100 * r['drag_error']:+.2f} %, lift {r['lift_error']:+.2e}, "
              f"walls {100 * r['wall_bottom_error']:+.2f} / {100 * r['wall_top_error']:+.2f} %, "
              f"balance {r['balance']:+.1e}, {r['wall_seconds']:.0f} s")
    return rows


def write_channel(folder: Path, rows: list[dict], info: dict) -> list[str]:
    table = [{k: v for k, v in r.items() if k != "lines"} for r in rows]
    write_csv(folder / "bodies_channel.csv", table, info)
    (folder / "bodies_channel_lines.json").write_text(json.dumps(
        [{"geometry": r["geometry"], "flow": r["flow"], "nx": r["nx"], "lines": r["lines"]}
         for r in rows if r["geometry"] == LINE_GEOMETRY], indent=0) + "\n")
    write_channel_markdown(folder / "bodies_channel.md", table, info)
    plot_channel(folder / "bodies_channel.png", table, info)
    plot_lines(folder / "bodies_channel_lines.png", rows, info)
    return ["bodies_channel.csv", "bodies_channel_lines.json", "bodies_channel.md",
            "bodies_channel.png", "bodies_channel_lines.png"]


def write_channel_markdown(path: Path, rows: list[dict], info: dict) -> None:
    lines = ["# A cylinder between the channel walls against the finite-element reference", "",
             f"{provenance_line(info)}. Generated by `benchmarks/bodies.py --only channel`.", "",
             ("Errors relative to the finite-element values (results/fem_reference.md); the "
             "lift: relative to the reference's at Re 10 off centre, else over the drag "
             "(zero by symmetry, and zero in Stokes flow past a fixed cylinder). Balance: "
             "(drag + the walls' friction) / (F times the fluid's mass) - 1. Stokes: the "
             "steady stop's snapshot; Re 10: the mean over t >= "
             f"{RE10_START} s (n snapshots; the standard deviation of one snapshot in brackets)."),
             "",
             ("The lattice represents a cylinder of the area-equivalent radius a_eff (the "
              "lattice points inside it removed: results/fem_radius.md), which wanders with "
              "a / dx; the last columns compare with the reference at "
              "a_eff, which measures the method's error for the body it simulates, the "
              "columns U and drag with the nominal radius, which adds the lattice's error "
              "in the body's size."),
             "",
             ("| geometry | flow | particles | a/dx | U | drag | lift | wall bottom | wall top "
              "| balance | n | wall [s] | a_eff / a - 1 | U at a_eff | drag at a_eff "
              "| lift at a_eff |"),
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        spread = ((f" ({100 * r['U_sd'] / r['U']:.1f} %)",
                   f" ({100 * r['drag_sd'] / r['drag']:.1f} %)") if r["samples"] > 1 else ("", ""))
        lift = (f"{100 * r['lift_error']:+.2f} %" if r["flow"] == "re10" and r["geometry"] in "BD"
                else f"{r['lift_error']:+.1e} of drag")
        lines.append(
            f"| {r['geometry']} | {r['flow']} | {r['nx']} x {r['ny']} | {r['a_over_dx']:.1f} "
            f"| {100 * r['U_error']:+.2f} %{spread[0]} | {100 * r['drag_error']:+.2f} %{spread[1]} "
            f"| {lift} | {100 * r['wall_bottom_error']:+.2f} % | {100 * r['wall_top_error']:+.2f} % "
            f"| {r['balance']:+.1e} | {r['samples']} | {r['wall_seconds']:.0f} "
            f"| {effective_cells(r)} |")
    path.write_text("\n".join(lines) + "\n")


def effective_cells(r: dict) -> str:
    """The effective radius and the errors against its reference."""
    if not np.isfinite(r.get("U_eff_error", float("nan"))):
        return "| | |"
    lift = (f"{100 * r['lift_eff_error']:+.2f} %" if np.isfinite(r["lift_eff_error"])
            else "")
    return (f"{100 * (r['a_eff_over_a'] - 1):+.2f} % | {100 * r['U_eff_error']:+.2f} % "
            f"| {100 * r['drag_eff_error']:+.2f} % | {lift}")


def plot_channel(path: Path, rows: list[dict], info: dict) -> None:
    plt = pyplot()

    fig, axes = plt.subplots(1, 2, figsize=(9, 3.8))
    for geometry, marker in zip("ABCD", "osv^"):
        points = [r for r in rows if r["geometry"] == geometry and r["flow"] == "stokes"]
        if not points:
            continue
        a_dx = [r["a_over_dx"] for r in points]
        for ax, key in zip(axes, ("U", "drag")):
            line, = ax.loglog(a_dx, [abs(r[f"{key}_error"]) for r in points], marker + ":",
                              mfc="none", label=f"{geometry}, nominal a")
            ax.loglog(a_dx, [abs(r[f"{key}_eff_error"]) for r in points], marker + "-",
                      color=line.get_color(), label=f"{geometry}, a_eff")
    for ax, name in zip(axes, ("mean speed U", "drag")):
        ax.set_xlabel("a / dx")
        ax.set_ylabel(f"|error| of the {name}")
        ax.axhline(0.01, color="0.6", ls=":", lw=1)
        ax.legend(fontsize=7, title="Stokes", title_fontsize=8, ncol=2)
    fig.suptitle("A cylinder between the walls: SPH against the finite-element reference",
                 fontsize=10)
    fig.tight_layout(rect=(0, 0.03, 1, 1))
    sign_figure(fig, info)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_lines(path: Path, rows: list[dict], info: dict) -> None:
    plt = pyplot()

    g = FEM["geometries"][LINE_GEOMETRY]
    y_ref = np.array(g["profile_y"])
    stokes = [r for r in rows if r["geometry"] == LINE_GEOMETRY and r["flow"] == "stokes"]
    re10 = [r for r in rows if r["geometry"] == LINE_GEOMETRY and r["flow"] == "re10"]
    fig, axes = plt.subplots(1, 2, figsize=(9, 4))
    for ax, flow, chosen, scale in ((axes[0], "Stokes", stokes[-1:], STOKES_FORCE),
                                    (axes[1], "Re 10", re10[-1:], 1.0)):
        key = "profiles_stokes_per_F" if flow == "Stokes" else "profiles_re10"
        for (name, ref), colour in zip(g[key]["reference"].items(), ("C0", "C3")):
            ax.plot(np.array(ref["u"]) * scale, y_ref * 1e3, "-", color=colour,
                    label=f"finite elements, {name}")
            for r in chosen:
                sample = r["lines"][name]
                ax.plot(sample["u"], np.array(sample["y"]) * 1e3, "o", ms=3, color=colour,
                        mfc="none", label=f"SPH {r['nx']} x {r['ny']}, {name}")
        ax.set_xlabel("u [m/s]")
        ax.set_ylabel("y [mm]")
        ax.set_title(f"geometry {LINE_GEOMETRY}, {flow}", fontsize=9)
        ax.legend(fontsize=7)
    fig.suptitle("u along lines across the channel behind the cylinder", fontsize=10)
    fig.tight_layout(rect=(0, 0.03, 1, 1))
    sign_figure(fig, info)
    fig.savefig(path, dpi=120)
    plt.close(fig)
