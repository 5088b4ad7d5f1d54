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
  the lattice represents (benchmarks/fem_radius.py). At this Re an
  off-centre cylinder already carries an inertial lift (1.3e-3 of the drag
  in D, 3e-4 in B: fem_radius.py solves Navier-Stokes at the same F), so the
  lift is compared with that.
- The lift against Re (B and D at 60 x 40, F = 1e-4 to 3e-3 m/s^2, Stokes
  settings): the SPH lift over the drag against steady Navier-Stokes flow at
  the same force; both grow linearly with F.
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

import csv
import json
import tempfile
from pathlib import Path

import numpy as np
import sphchannel
from common import RESULTS, body_force_on_fluid, provenance_line, pyplot, save_figure, write_csv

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
#: The lift against Re: the geometries, the resolution and the body forces
#: (those of fem_radius.py's inertial lift).
LIFT_GEOMETRIES = ("B", "D")
LIFT_RESOLUTION = (60, 40)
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


def inertial_lift(geometry: str, force: float) -> float:
    """The lift over the drag of steady Navier-Stokes flow at this small
    body force (fem_radius.py; NaN where it was not solved)."""
    for r in FEM_RADIUS[geometry].get("inertial_lift", []):
        if np.isclose(r["F"], force, rtol=1e-9):
            return r["lift_over_drag"]
    return float("nan")


def stokes_reference(geometry: str, force: float) -> dict:
    """The Stokes reference at this force (linear in F)."""
    per_f = FEM["geometries"][geometry]["stokes"]["reference"]
    return {key: per_f[f"{key}_per_F"] * force
            for key in ("U", "drag", "lift", "wall_bottom_x", "wall_top_x")}


def run_point(geometry: str, flow: str, nx: int, ny: int, quick: bool,
              keep: Path | None = None, force: float = STOKES_FORCE) -> dict:
    """One run: its means (Stokes: the last snapshot, at the steady stop)
    against the reference, and the fluid particles of its last snapshot
    along the two lines (with keep: the run's folder is kept there). A
    Stokes run takes the body force ``force``."""
    g = FEM["geometries"][geometry]
    if flow == "stokes":
        reference = stokes_reference(geometry, force)
        # A smaller force means a smaller sound speed (c^2 ~ F L) and a
        # slower approach to the steady state (2.4 s at 1e-4).
        t_end, interval = (1.5 if force >= STOKES_FORCE else 4.0), 0.1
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
        window = result.measures[-1:]
    else:
        window = [e for e in result.measures if e["t"] >= RE10_START]

    def mean(key, index=None):
        values = [e[key] if index is None else e[key][0][index] for e in window]
        return float(np.mean(values)), float(np.std(values))

    (q, q_sd), (drag, drag_sd), (lift, lift_sd) = (
        mean("flow_rate"), mean("body_forces", 0), mean("body_forces", 1))
    (bottom, _), (top, _) = mean("wall_friction_bottom"), mean("wall_friction_top")
    pushed = body_force_on_fluid(case)
    row = {"geometry": geometry, "flow": flow, "F": force, "nx": nx, "ny": ny,
           "a_over_dx": g["a"] / d["dx"], "outcome": result.outcome, "t": result.measures[-1]["t"],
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
    lift_columns(row)
    row["lines"] = lines
    return row


def lift_columns(row: dict) -> None:
    """The lift's columns: against the reference's at Re 10 off centre;
    else over the drag, minus the inertial lift over the drag of
    Navier-Stokes flow at the run's force (zero by symmetry in A and C)."""
    row["lift_over_drag"] = row["lift"] / row["drag"]
    row["lift_ns_over_drag"] = (inertial_lift(row["geometry"], row["F"]) if row["flow"] == "stokes"
                                else row["lift_ref"] / row["drag_ref"])
    row["lift_error"] = (row["lift"] / row["lift_ref"] - 1
                         if abs(row["lift_ref"]) > 1e-6 * abs(row["drag"])
                         else row["lift_over_drag"] - row["lift_ns_over_drag"])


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
              f"balance {r['balance']:+.1e}, {r['wall_seconds']:.0f} s", flush=True)
    return rows


def run_lift(quick: bool) -> list[dict]:
    """The lift against Re: Stokes runs at the forces of fem_radius.py's
    inertial lift. A run that goes unstable (the particles streaming past
    the unshifted body before the steady stop) is a row saying so."""
    nx, ny = LIFT_RESOLUTION
    rows = []
    for geometry in LIFT_GEOMETRIES:
        for force in ((STOKES_FORCE,) if quick else
                      [r["F"] for r in FEM_RADIUS[geometry]["inertial_lift"]]):
            try:
                r = run_point(geometry, "stokes", nx, ny, quick, force=force)
                r.pop("lines")
            except sphchannel.UnstableRun as error:
                r = {"geometry": geometry, "flow": "stokes", "F": force, "nx": nx, "ny": ny,
                     "outcome": "unstable", "t": error.diagnosis["time"],
                     "criterion": error.diagnosis["criterion"],
                     "lift_ns_over_drag": inertial_lift(geometry, force)}
            rows.append(r)
            print(f"lift against Re, {geometry} F {force:g}: {r['outcome']} at t = {r['t']:.2f} s, "
                  f"lift / drag {r.get('lift_over_drag', float('nan')):+.2e} "
                  f"(Navier-Stokes {r['lift_ns_over_drag']:+.2e})", flush=True)
    return rows


def write_channel(folder: Path, rows: list[dict] | None, lift: list[dict] | None,
                  info: dict) -> list[str]:
    """The CSV of the runs made (rows: the main table, lift: the lift
    against Re; None: not run, read from the folder's CSV), then the
    markdown and the figures from both."""
    names = []
    if rows is not None:
        table = [{k: v for k, v in r.items() if k != "lines"} for r in rows]
        write_csv(folder / "bodies_channel.csv", table, info)
        (folder / "bodies_channel_lines.json").write_text(json.dumps(
            [{"geometry": r["geometry"], "flow": r["flow"], "nx": r["nx"], "lines": r["lines"]}
             for r in rows if r["geometry"] == LINE_GEOMETRY], indent=0) + "\n")
        names += ["bodies_channel.csv", "bodies_channel_lines.json"]
    if lift is not None:
        write_csv(folder / "bodies_channel_lift.csv", lift, info)
        names.append("bodies_channel_lift.csv")
    (table, main_info), (lift, lift_info) = (read_rows(folder / name) for name in (
        "bodies_channel.csv", "bodies_channel_lift.csv"))
    lines = json.loads((folder / "bodies_channel_lines.json").read_text())
    for row in table:
        row["lines"] = next((entry["lines"] for entry in lines if (
            entry["geometry"], entry["flow"], entry["nx"]) == (row["geometry"], row["flow"],
                                                              row["nx"])), None)
    write_channel_markdown(folder / "bodies_channel.md", table, main_info, lift, lift_info)
    plot_channel(folder / "bodies_channel.png", table, lift, main_info)
    plot_lines(folder / "bodies_channel_lines.png", table, main_info)
    return names + ["bodies_channel.md", "bodies_channel.png", "bodies_channel_lines.png"]


def read_rows(path: Path) -> tuple[list[dict], dict]:
    """The rows of a CSV written by write_csv (numbers as numbers) and its
    provenance; the lift's columns computed again from the references (a
    table written before they existed gets them). Empty if no file."""
    if not path.exists():
        return [], {}
    with open(path, newline="") as stream:
        table = list(csv.DictReader(stream))
    info = {k[4:]: v for k, v in table[0].items() if k.startswith("run_")} if table else {}
    rows = []
    for entry in table:
        row = {}
        for key, value in entry.items():
            if key.startswith("run_") or value == "":
                continue
            try:
                row[key] = int(value) if key in ("nx", "ny", "samples", "particles") else float(value)
            except ValueError:
                row[key] = value
        if "F" not in row:       # a table from before the force was a column
            row["F"] = (STOKES_FORCE if row["flow"] == "stokes"
                        else FEM["geometries"][row["geometry"]]["re10"]["reference"]["F"])
        if "lift" in row:
            lift_columns(row)
        rows.append(row)
    return rows, info


def write_channel_markdown(path: Path, rows: list[dict], info: dict, sweep: list[dict],
                           sweep_info: dict) -> None:
    lines = ["# A cylinder between the channel walls against the finite-element reference", "",
             f"{provenance_line(info)}. Generated by `benchmarks/bodies.py --only channel`.", "",
             ("Errors relative to the finite-element values (results/fem_reference.md); the "
             "lift: relative to the reference's at Re 10 off centre; in the Stokes runs, the "
             "lift over the drag minus that of steady Navier-Stokes flow at the same force "
             "(NS lift: zero by symmetry in A and C; in B and D the inertial lift at the "
             f"runs' Re, F = {STOKES_FORCE:g} m/s^2: results/fem_radius.md). Balance: "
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
             ("| geometry | flow | particles | a/dx | U | drag | lift (Stokes: SPH - NS) "
              "| NS lift | wall bottom "
              "| wall top | balance | n | wall [s] | a_eff / a - 1 | U at a_eff | drag at a_eff "
              "| lift at a_eff |"),
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        spread = ((f" ({100 * r['U_sd'] / r['U']:.1f} %)",
                   f" ({100 * r['drag_sd'] / r['drag']:.1f} %)") if r["samples"] > 1 else ("", ""))
        lift = (f"{100 * r['lift_error']:+.2f} %" if r["flow"] == "re10" and r["geometry"] in "BD"
                else f"{r['lift_error']:+.1e} of drag")
        lines.append(
            f"| {r['geometry']} | {r['flow']} | {r['nx']} x {r['ny']} | {r['a_over_dx']:.1f} "
            f"| {100 * r['U_error']:+.2f} %{spread[0]} | {100 * r['drag_error']:+.2f} %{spread[1]} "
            f"| {lift} | {ns_lift(r)} "
            f"| {100 * r['wall_bottom_error']:+.2f} % | {100 * r['wall_top_error']:+.2f} % "
            f"| {r['balance']:+.1e} | {r['samples']} | {r['wall_seconds']:.0f} "
            f"| {effective_cells(r)} |")
    if sweep:
        lines += ["", "## The lift against Re", "",
                  f"{provenance_line(sweep_info)}.", "",
                  ("The Stokes runs at other body forces, to the steady stop (the smaller "
                   "the force, the smaller Morris's sound speed, c^2 ~ F L, and the slower "
                   "the approach), against steady Navier-Stokes flow at the same force: its "
                   "lift over the drag grows linearly with F, and the SPH lift follows it "
                   "with an excess of 4-7e-4 of the drag, below the 1e-3 of the bar at every "
                   "force. At F = 3e-3 (Re 0.024) the particles stream past the unshifted "
                   "body before the flow is steady, and the run stops (the shifted settings "
                   "of the Re 10 runs hold such flows)."), "",
                  ("| geometry | particles | F [m/s^2] | Re | SPH lift / drag "
                   "| NS lift / drag | difference | t [s] | wall [s] |"),
                  "|---|---|---|---|---|---|---|---|---|"]
        for r in sweep:
            if r["outcome"] == "unstable":
                lines.append(
                    f"| {r['geometry']} | {r['nx']} x {r['ny']} | {r['F']:g} | | | "
                    f"{r['lift_ns_over_drag']:+.2e} | stopped: {r['criterion']} at "
                    f"t = {r['t']:.2f} s, before the steady stop (the particles streaming "
                    "past the unshifted body) | | |")
                continue
            lines.append(
                f"| {r['geometry']} | {r['nx']} x {r['ny']} | {r['F']:g} "
                f"| {r['U'] * 2 * FEM['geometries'][r['geometry']]['a'] / 1.0e-6:.4f} "
                f"| {r['lift_over_drag']:+.2e} | {r['lift_ns_over_drag']:+.2e} "
                f"| {r['lift_error']:+.1e} | {r['t']:.1f} | {r['wall_seconds']:.0f} |")
    path.write_text("\n".join(lines) + "\n")


def ns_lift(r: dict) -> str:
    """The Navier-Stokes lift the run's is compared with."""
    if r["flow"] == "re10":
        return f"{r['lift_ref']:.3e} N/m"
    return f"{r['lift_ns_over_drag']:+.1e} of drag"


def effective_cells(r: dict) -> str:
    """The effective radius and the errors against its reference."""
    if not np.isfinite(r.get("U_eff_error", float("nan"))):
        return "| | |"
    lift = (f"{100 * r['lift_eff_error']:+.2f} %" if np.isfinite(r["lift_eff_error"])
            else "")
    return (f"{100 * (r['a_eff_over_a'] - 1):+.2f} % | {100 * r['U_eff_error']:+.2f} % "
            f"| {100 * r['drag_eff_error']:+.2f} % | {lift}")


def plot_channel(path: Path, rows: list[dict], lift: list[dict], info: dict) -> None:
    plt = pyplot()

    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8))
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
    ax = axes[2]
    for geometry, marker, colour in zip("BD", "s^", ("C1", "C3")):
        sweep = [r for r in lift if r["geometry"] == geometry and r["outcome"] != "unstable"]
        reference = FEM_RADIUS[geometry].get("inertial_lift", [])
        if not sweep or not reference:
            continue
        line, = ax.loglog([r["F"] for r in reference], [r["lift_over_drag"] for r in reference],
                          "-", color=colour, label=f"{geometry}, Navier-Stokes (FEM)")
        ax.loglog([r["F"] for r in sweep], [abs(r["lift_over_drag"]) for r in sweep], marker,
                  color=line.get_color(), mfc="none",
                  label=f"{geometry}, SPH {sweep[0]['nx']} x {sweep[0]['ny']}")
    ax.axhline(1e-3, color="0.6", ls=":", lw=1)
    ax.set_xlabel("body force F [m/s^2] (Re ~ F)")
    ax.set_ylabel("|lift| / drag")
    ax.legend(fontsize=7, title="lift at small Re", title_fontsize=8)
    fig.suptitle("A cylinder between the walls: SPH against the finite-element reference",
                 fontsize=10)
    save_figure(fig, path, info)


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
    save_figure(fig, path, info)
