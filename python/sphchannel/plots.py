"""The figures of a run, like the paper's: velocity profiles against the
exact solution (Figs. 2-4), the particle distributions (Fig. 1), the
errors against time, and the history of the velocity at three heights, the
wall shear stresses and the flow rate against their exact values; and a
sweep's wall time against error with its Pareto front. Each is written
under a temporary name and renamed."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .case import Case
from .exact import exact_velocity, exact_wall_measures
from .runner import OutputError, Result

#: At most this many output times are drawn, spread over the run.
MAX_CURVES = 8


def _pyplot():
    """matplotlib's pyplot on the file backend (imported on first use: the
    package loads without it; the command line loads it as a run starts,
    prepare_figures)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def prepare_figures() -> None:
    """Load the figure library now (about 0.2 s on a free core), so that a
    run that is stopped draws its figures and exits sooner."""
    _pyplot()


def _save(fig, path: Path) -> None:
    plt = _pyplot()
    part = path.with_name(path.stem + ".part.png")
    try:
        fig.savefig(part, dpi=120)
        part.replace(path)
    except OSError as error:
        part.unlink(missing_ok=True)
        raise OutputError(f"{path} cannot be written ({error.strerror or error})") from error
    finally:
        plt.close(fig)


def plot_profiles(result: Result, path: Path) -> None:
    """Left: u(y) of every fluid particle (dots) and the exact profile (line)
    at the output times. Right: the error u - u_exact over V_ref, in %."""
    plt = _pyplot()
    case = result.case
    height, v_ref = case.settings["height"], case.derived["v_ref"]
    snaps = result.snapshots
    frequency = case.settings["oscillation_frequency"]
    if case.derived["womersley_number"] > 0 and snaps:
        # An oscillating drive: the phases of the last period.
        snaps = [snap for snap in snaps if snap.t > snaps[-1].t - 1 / frequency * (1 - 1e-9)]
    if len(snaps) > MAX_CURVES:
        picks = np.unique(np.linspace(0, len(snaps) - 1, MAX_CURVES).round().astype(int))
        snaps = [snaps[k] for k in picks]
    fig, (ax_u, ax_e) = plt.subplots(1, 2, figsize=(10, 5), sharey=True,
                                     gridspec_kw={"width_ratios": [3, 2]})
    y_line = np.linspace(0.0, height, 401)
    colours = plt.cm.viridis(np.linspace(0, 0.9, len(snaps)))
    for snap, colour in zip(snaps, colours):
        u_exact = exact_velocity(case, snap.y, snap.t)
        ax_u.plot(exact_velocity(case, y_line, snap.t), y_line / height, "-",
                  color=colour, lw=1.2)
        ax_u.plot(snap.u, snap.y / height, ".", color=colour, ms=2.5,
                  label=f"t = {snap.t:g} s")
        ax_e.plot(100 * (snap.u - u_exact) / v_ref, snap.y / height, ".", color=colour, ms=2)
    ax_u.set_xlabel("u [m/s]  (dots: SPH particles, lines: exact)")
    ax_u.ticklabel_format(axis="x", style="sci", scilimits=(0, 0))
    ax_u.set_ylabel("y / height")
    # Below the axes: inside, the legend of many output times (an
    # oscillating drive's phases) covers the curves.
    ax_u.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.13),
                ncol=min(4, max(1, len(snaps))), frameon=False)
    ax_e.set_xlabel("(u - u_exact) / V_ref [%]")
    ax_e.axvline(0.0, color="0.6", lw=0.8)
    title = (f"{case.name}: {case.derived['n_fluid']} particles, "
             f"{case.derived['kernel']} kernel, dt = {case.derived['dt']:.3g} s")
    if result.measures:
        last = result.measures[-1]
        title += (f"; at t = {last['t']:g} s L2 = {100 * last['l2']:.3f} %, "
                  f"Linf = {100 * last['linf']:.3f} %")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    _save(fig, path)


#: Colours of the particle kinds in particles.png (the VTK files' kind:
#: fluid 0, then the solid's, fortran/physics/sph_solids.f90: bottom wall 1,
#: top wall 2, body 3).
KIND_COLOURS = {0: "0.55", 1: "C0", 2: "C3", 3: "C1"}
KIND_NAMES = {0: "fluid", 1: "bottom wall (virtual)", 2: "top wall (virtual)",
              3: "body (virtual)"}


def draw_solids(ax, case: Case) -> None:
    """The solids' outlines as the core gives them (``case.solids``), in mm:
    each wall's line, each body's closed outline, with its periodic images
    where it crosses the cell's edges."""
    length = case.settings["length"]
    height = case.settings["height"] if case.settings.get("periodic_y", False) else 0.0
    for solid in case.solids:
        x = np.asarray(solid["outline"]["x"])
        y = np.asarray(solid["outline"]["y"])
        if x.size > 2:
            x, y = np.append(x, x[0]), np.append(y, y[0])
        for shift_x in (-length, 0.0, length):
            for shift_y in ((-height, 0.0, height) if height else (0.0,)):
                moved_x, moved_y = x + shift_x, y + shift_y
                if x.size > 2 and not (np.any((moved_x > 0) & (moved_x < length))
                                       and (not height or np.any((moved_y > 0)
                                                                 & (moved_y < height)))):
                    continue
                ax.plot(1e3 * moved_x, 1e3 * moved_y, color="k", lw=0.8)
    ax.set_xlim(0, 1e3 * length)


def plot_particles(first: dict, last: dict, result: Result, path: Path) -> None:
    """The particle distributions (the paper's Fig. 1): left, the initial
    lattice by kind (fluid and each wall's virtual layers); right, the last
    output time coloured by u, the virtual particles as squares. first and
    last are particles_NNNN.vtu files as :func:`sphchannel.output.read_vtu`
    reads them."""
    plt = _pyplot()
    case = result.case
    size = float(np.clip(8000 / first["x"].size, 0.5, 12))
    fig, axes = plt.subplots(1, 2, figsize=(10, 7), sharey=True)
    for kind, colour in KIND_COLOURS.items():
        mask = first["kind"] == kind
        if np.any(mask):
            axes[0].scatter(1e3 * first["x"][mask], 1e3 * first["y"][mask], s=size,
                            color=colour, marker="o" if kind == 0 else "s", linewidths=0,
                            label=KIND_NAMES[kind])
    axes[0].legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.08), ncol=3,
                   frameon=False, markerscale=max(1.0, 4 / size))
    axes[0].set_title(f"initial lattice, t = {first['t']:g} s", fontsize=9)
    u = last["velocity"][:, 0]
    fluid = last["kind"] == 0
    low, high = float(np.min(u)), float(np.max(u))
    if high <= low:
        high = low + max(abs(low), 1e-300)
    for mask, marker in ((fluid, "o"), (~fluid, "s")):
        shown = axes[1].scatter(1e3 * last["x"][mask], 1e3 * last["y"][mask], c=u[mask],
                                cmap="viridis", vmin=low, vmax=high, marker=marker,
                                linewidths=0, s=size)
    axes[1].set_title(f"t = {last['t']:g} s, coloured by u (squares: virtual particles)",
                      fontsize=9)
    for ax in axes:
        draw_solids(ax, case)
        ax.set_xlabel("x [mm]")
        ax.set_aspect("equal")
    axes[0].set_ylabel("y [mm]")
    fig.colorbar(shown, ax=axes[1], label="u [m/s]", shrink=0.8)
    fig.suptitle(f"{case.name}: particle distributions", fontsize=10)
    _save(fig, path)


def plot_errors(result: Result, path: Path) -> None:
    """L2 and Linf against the exact solution at every output time."""
    plt = _pyplot()
    t = np.array([e["t"] for e in result.measures])
    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.plot(t, [100 * e["l2"] for e in result.measures], "o-", label="L2")
    ax.plot(t, [100 * e["linf"] for e in result.measures], "s-", label="Linf")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("error [% of V_ref]")
    if len(t) and np.min(t) > 0 and np.max(t) / np.min(t) > 20:
        ax.set_xscale("log")
    ax.set_yscale("log")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    ax.set_title(f"{result.case.name}: error against the exact solution", fontsize=10)
    fig.tight_layout()
    _save(fig, path)


#: Heights (over the channel's) at which the history shows u.
HISTORY_HEIGHTS = (0.1, 0.5, 0.9)


def plot_history(result: Result, path: Path) -> None:
    """Against time, SPH (markers) and exact (lines): u at three heights
    (the particles of the row nearest each), the wall shear stress at both
    walls and the flow rate per unit depth. Heights or walls whose curves
    coincide (a symmetric flow) keep their own marker and line style, so
    that each stays visible."""
    plt = _pyplot()
    case = result.case
    height = case.settings["height"]
    t = np.array([e["t"] for e in result.measures])
    t_line = np.linspace(0.0, t.max(), 300)
    exact = exact_wall_measures(case, t_line[1:])
    fig, (ax_u, ax_tau, ax_q) = plt.subplots(3, 1, figsize=(8, 9), sharex=True)
    colours = plt.cm.viridis(np.linspace(0, 0.85, len(HISTORY_HEIGHTS)))
    styles = (("o", "-", 5), ("x", "--", 7), ("^", ":", 4))
    for share, colour, (marker, line, size) in zip(HISTORY_HEIGHTS, colours, styles):
        y0 = share * height
        label = f"y = {share:g} height"
        if result.snapshots:
            # The row of particles nearest the height, and the exact u there.
            first = result.snapshots[0]
            y0 = first.y[np.argmin(np.abs(first.y - y0))]
            u_snap = [np.mean(snap.u[np.abs(snap.y - y0) < 0.25 * height / case.settings["ny"]])
                      for snap in result.snapshots]
            label = f"y = {y0 / height:.4g} height"
            ax_u.plot([snap.t for snap in result.snapshots], u_snap, marker, color=colour,
                      ms=size, mfc="none" if marker == "^" else colour)
        ax_u.plot(t_line, exact_velocity(case, y0, t_line), line, color=colour,
                  lw=1.2, label=label)
    ax_u.set_ylabel("u [m/s]")
    ax_u.legend(fontsize=8)
    for wall, marker, line, colour in (("bottom", "o", "-", "C0"), ("top", "x", "--", "C3")):
        ax_tau.plot(t_line[1:], exact[f"tau_{wall}"], line, color=colour, lw=1.2,
                    label=f"{wall} wall")
        ax_tau.plot(t, [e[f"tau_{wall}"] for e in result.measures], marker, color=colour, ms=5)
    ax_tau.set_ylabel("wall shear stress [Pa]")
    ax_tau.legend(fontsize=8)
    ax_q.plot(t_line[1:], exact["flow_rate"], "-", color="C2", lw=1.2)
    ax_q.plot(t, [e["flow_rate"] for e in result.measures], "o", color="C2", ms=4)
    ax_q.set_ylabel("flow rate [m^2/s]")
    ax_q.set_xlabel("t [s]  (markers: SPH, lines: exact)")
    for ax in (ax_u, ax_tau, ax_q):
        ax.grid(True, alpha=0.3)
    worst = max(result.measures, key=lambda e: e["tau_error"])
    fig.suptitle(f"{case.name}: largest errors tau_w {100 * worst['tau_error']:.2f} % "
                 f"(t = {worst['t']:g} s), flow rate "
                 f"{100 * max(e['flow_rate_error'] for e in result.measures):.3f} %", fontsize=10)
    fig.tight_layout()
    _save(fig, path)


def _measure(result: Result, name: str) -> np.ndarray:
    """A nullable measure at every snapshot, NaN where it is null."""
    return np.array([np.nan if e[name] is None else e[name] for e in result.measures], dtype=float)


def plot_forces(result: Result, path: Path) -> None:
    """A scene with bodies (no exact solution): against time, the flow rate,
    the drag coefficient K of an array, each body's force and, where one
    turns or feels a torque, each body's torque."""
    plt = _pyplot()
    t = np.array([e["t"] for e in result.measures])
    k = _measure(result, "drag_coefficient")
    forces = np.array([e["body_forces"] for e in result.measures])    # (times, bodies, 2)
    # (A summary written before the torques were measured has none.)
    torques = np.array([e.get("body_torques") or [0.0] * forces.shape[1]
                        for e in result.measures])                   # (times, bodies)
    with_k, with_torque = np.any(np.isfinite(k)), np.any(torques != 0)
    panels = 2 + int(with_k) + int(with_torque)
    fig, axes = plt.subplots(1, panels, figsize=(4 * panels, 3.6))
    axes[0].plot(t, [e["flow_rate"] for e in result.measures], "o-", ms=3)
    axes[0].set_ylabel("flow rate Q [m^2/s]")
    for body in range(forces.shape[1]):
        axes[1].plot(t, forces[:, body, 0], "o-", ms=3, label=f"F_x, body {body + 1}")
        axes[1].plot(t, forces[:, body, 1], "s--", ms=3, label=f"F_y, body {body + 1}")
    for wall, marker in (("bottom", "v:"), ("top", "^:")):
        friction = _measure(result, f"wall_friction_{wall}")
        if np.any(np.isfinite(friction)):
            axes[1].plot(t, friction, marker, ms=3, label=f"F_x, {wall} wall")
    axes[1].set_ylabel("force on the body (walls) [N/m]")
    axes[1].legend(fontsize=7)
    if with_k:
        axes[2].plot(t, k, "o-", ms=3)
        axes[2].set_ylabel("K = F length height / (nu U)")
    if with_torque:
        for body in range(torques.shape[1]):
            axes[-1].plot(t, torques[:, body], "o-", ms=3, label=f"body {body + 1}")
        axes[-1].set_ylabel("torque on the body [N m/m]")
        axes[-1].legend(fontsize=7)
    for ax in axes:
        ax.set_xlabel("t [s]")
    fig.suptitle(f"{result.case.name}: flow rate and forces (no exact solution)", fontsize=10)
    fig.tight_layout()
    _save(fig, path)


#: Every figure a run's folder may hold (the core removes them before a new
#: run of the folder: ``figure_names`` in fortran/run/sph_run.f90).
FIGURES = ("profiles.png", "errors.png", "history.png", "particles.png", "forces.png")


def plot(source: Result | str | Path, out: str | Path | None = None) -> list[Path]:
    """Draw the figures the command line writes for a run: profiles.png,
    errors.png, history.png and particles.png, as far as the record allows
    (with a body, no exact solution: forces.png and particles.png).

    Parameters
    ----------
    source : Result or str or Path
        A run's output folder, or a :class:`Result`. A result that wrote a
        folder (``run(case, out=...)``) is drawn from that folder's files,
        which hold the whole record (a restart's too); one without files is
        drawn from its snapshots (no particles.png: it needs the VTK files).
    out : str or Path, optional
        The folder for the figures; default the run's folder.

    Returns
    -------
    list of Path
        The figures written. A figure the record cannot give (history.png
        with fewer than two output times) is removed from ``out`` if an
        earlier run left one there.
    """
    from .output import load_output

    if isinstance(source, Result):
        folder = source.out
        result = load_output(folder) if folder is not None else source
    else:
        folder = Path(source)
        result = load_output(folder)
    target = Path(out) if out is not None else folder
    if target is None:
        raise ValueError("plot() of a result without files needs out=FOLDER")
    target.mkdir(parents=True, exist_ok=True)
    return [target / name for name in plot_all(result, target, series_folder=folder)]


def plot_all(result: Result, folder: Path, series_folder: Path | None = None) -> list[str]:
    """Every figure the record allows, into folder; returns the names
    written. A figure this record cannot give (history.png with fewer than
    two output times, say) is removed if an earlier run left one. The VTK
    series is read from series_folder (default folder)."""
    from .output import read_pvd, read_vtu

    series_folder = folder if series_folder is None else series_folder
    written = []
    bodies = result.case.derived.get("n_bodies", 0) > 0   # (0 in runs before bodies)
    if bodies:
        if result.measures:
            plot_forces(result, folder / "forces.png")
            written.append("forces.png")
    elif result.snapshots and result.case.settings["write_profiles"]:
        plot_profiles(result, folder / "profiles.png")
        written.append("profiles.png")
    if result.measures and not bodies:
        plot_errors(result, folder / "errors.png")
        written.append("errors.png")
    if len(result.measures) >= 2 and not bodies:
        plot_history(result, folder / "history.png")
        written.append("history.png")
    pvd = series_folder / "particles.pvd"
    series = read_pvd(pvd) if pvd.exists() else []
    if series and (series_folder / "particles_0000.vtu").exists():
        plot_particles(read_vtu(series_folder / "particles_0000.vtu"),
                       read_vtu(series[-1][1]), result, folder / "particles.png")
        written.append("particles.png")
    for name in FIGURES:
        if name not in written:
            (folder / name).unlink(missing_ok=True)
    return written


def pareto_front(rows: list[dict], error: str = "l2_max") -> list[dict]:
    """The points no other beats in both wall time and error, fastest first."""
    done = sorted((r for r in rows if r["outcome"] in ("completed", "steady") and error in r),
                  key=lambda r: (r["wall_seconds"], r[error]))
    front, best = [], float("inf")
    for row in done:
        if row[error] < best:
            front.append(row)
            best = row[error]
    return front


def _point_text(row: dict, columns: list[str]) -> str:
    """The settings that tell a point apart, a case file by its name."""
    parts = []
    for key in columns:
        if key not in row:
            continue
        value = row[key]
        if key == "case" and isinstance(value, str):
            value = Path(value).stem
        parts.append(str(value) if key == "label" else f"{key}={value}")
    return ", ".join(parts)


def plot_pareto(rows: list[dict], columns: list[str], path: Path,
                error: str = "l2_max", title: str = "") -> None:
    """Wall time against error, every finished point, the front joined and
    numbered, its points' settings listed below the axes."""
    plt = _pyplot()
    from matplotlib.ticker import LogLocator, NullFormatter

    done = [r for r in rows if r["outcome"] in ("completed", "steady") and error in r]
    front = pareto_front(rows, error) if done else []
    # Only the settings that vary between the points name them.
    varying = [k for k in columns if len({json.dumps(r.get(k), default=str) for r in rows}) > 1]
    legend_lines = [f"{n}: {_point_text(r, varying)}" for n, r in enumerate(front, 1)]
    height = 5 + 0.16 * len(legend_lines)
    fig = plt.figure(figsize=(7.5, height))
    bottom = (0.16 * len(legend_lines) + 0.7) / height
    ax = fig.add_axes((0.14, bottom + 0.04, 0.82, 0.86 - bottom - 0.04))
    if done:
        ax.scatter([r["wall_seconds"] for r in done], [100 * r[error] for r in done], s=18,
                   color="0.55", label="points")
        ax.plot([r["wall_seconds"] for r in front], [100 * r[error] for r in front], "o-",
                color="C3", ms=6, label="Pareto front")
        for n, r in enumerate(front, 1):
            ax.annotate(str(n), (r["wall_seconds"], 100 * r[error]), fontsize=7,
                        xytext=(4, 3), textcoords="offset points", color="C3")
        ax.set_xscale("log")
        ax.set_yscale("log")
        # Labels on the decades only: a narrow range would print its minor
        # ticks over each other.
        for axis in (ax.xaxis, ax.yaxis):
            axis.set_minor_formatter(NullFormatter())
            axis.set_major_locator(LogLocator(base=10, numticks=8))
        ax.legend(fontsize=8)
    ax.set_xlabel("wall time of the stepping [s]")
    ax.set_ylabel(f"{error.replace('_', ' ')} [% of V_ref]")
    ax.grid(True, which="both", alpha=0.3)
    ax.set_title(f"{title or 'sweep'}: {len(done)} points finished", fontsize=10)
    fig.text(0.02, 0.01, "\n".join(legend_lines), fontsize=6.5, va="bottom", ha="left",
             family="monospace")
    _save(fig, path)
