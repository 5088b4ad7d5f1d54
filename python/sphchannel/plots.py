"""Velocity profiles against the exact solution, like the paper's Figs. 2-4."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .exact import exact_velocity
from .runner import Result

#: At most this many output times are drawn, spread over the run.
MAX_CURVES = 8


def plot_profiles(result: Result, path: Path) -> None:
    """Left: u(y) of every fluid particle (dots) and the exact profile (line)
    at the output times. Right: the error u - u_exact over V_ref, in %."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    case = result.case
    height, v_ref = case.settings["height"], case.derived["v_ref"]
    snaps = result.snapshots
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
    ax_u.set_ylabel("y / height")
    ax_u.legend(fontsize=8, loc="best")
    ax_e.set_xlabel("(u - u_exact) / V_ref [%]")
    ax_e.axvline(0.0, color="0.6", lw=0.8)
    last = result.errors[-1]
    fig.suptitle(f"{case.name}: {case.derived['n_fluid']} particles, "
                 f"{case.settings['kernel']} kernel, dt = {case.derived['dt']:.3g} s; "
                 f"at t = {last['t']:g} s L2 = {100 * last['l2']:.3f} %, "
                 f"Linf = {100 * last['linf']:.3f} %", fontsize=10)
    fig.tight_layout()
    part = path.with_name(path.stem + ".part.png")
    fig.savefig(part, dpi=120)
    plt.close(fig)
    part.replace(path)
