"""What every benchmark shares: the command line (--quick, --out), where the
results go, running its sweep file (benchmarks/sweeps/), and the provenance
every results file carries (version, commit, and with a dirty build the
files changed from it, native or portable build, compiler, CPU model,
threads)."""

from __future__ import annotations

import argparse
import csv
import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"
CASES = ROOT / "cases"
SWEEPS = ROOT / "benchmarks" / "sweeps"


def parser(doc: str) -> argparse.ArgumentParser:
    out = argparse.ArgumentParser(description=doc,
                                  formatter_class=argparse.RawDescriptionHelpFormatter)
    out.add_argument("--quick", action="store_true",
                     help="shorten every part (seconds; checks that the script runs)")
    out.add_argument("--out", type=Path, default=None,
                     help=f"results folder (default {RESULTS.relative_to(ROOT)}; with "
                          "--quick, a 'quick' folder inside it)")
    return out


def results_folder(args: argparse.Namespace) -> Path:
    folder = args.out or (RESULTS / "quick" if args.quick else RESULTS)
    folder.mkdir(parents=True, exist_ok=True)
    return folder


def run_sweep(name: str, folder: Path, args: argparse.Namespace) -> list[dict]:
    """The rows of benchmarks/sweeps/<name>.toml, run (or resumed: points
    already finished are not run again) into <folder>/sweeps/<name>/, with
    --quick's overrides and --workers if given. SIGTERM and SIGHUP stop it
    as Ctrl-C does (the command line's handlers): the running points end
    with their checkpoints, and running the script again continues them."""
    import sphchannel
    from sphchannel.runner import exit_status, stop_signals_stop_runs
    from sphchannel.sweep import SweepInterrupted

    try:
        with stop_signals_stop_runs():
            result = sphchannel.sweep(SWEEPS / f"{name}.toml", out=folder / "sweeps" / name,
                                      workers=getattr(args, "workers", None),
                                      quick=args.quick, quiet=False)
    except SweepInterrupted as stop:
        print(f"{name}: stopped ({stop.signal or 'SIGINT'}); the running points left their "
              "checkpoints: run the script again to continue", file=sys.stderr)
        raise SystemExit(exit_status(stop.signal)) from None
    failed = [row for row in result.rows if row["outcome"] == "failed"]
    if failed:
        raise SystemExit(f"{len(failed)} points of {name} failed: {failed[0]['message']}")
    return result.rows


def timed_run(case_name: str, threads: int | None = 2, build: Path | None = None,
              **overrides) -> dict:
    """One run of cases/<case_name> in a fresh process (so OMP_NUM_THREADS
    takes effect; None: unset, the core picks the count), on the full
    lattice unless the overrides say otherwise. build: a folder holding
    another build of the sphchannel package, run in place of this one
    (PYTHONPATH)."""
    overrides = {"reduction": "none", "write_vtk": False} | overrides
    code = (
        "import json, sys, sphchannel\n"
        "case = sphchannel.load_case(sys.argv[1], **json.loads(sys.argv[2]))\n"
        "r = sphchannel.run(case)\n"
        "print(json.dumps(dict(steps=r.steps, seconds=r.wall_seconds,"
        " n=case.derived['n_total'], n_stepped=case.derived['n_stepped'],"
        " dt=case.derived['dt'], threads=r.threads,"
        # (A build before Result.measures named them Result.errors.)
        " errors=getattr(r, 'measures', None) or r.errors)))\n")
    finished = subprocess.run([sys.executable, "-c", code, str(CASES / case_name),
                               json.dumps(overrides)], capture_output=True, text=True,
                              env=run_environment(threads, build), check=True)
    return json.loads(finished.stdout.strip().splitlines()[-1])


def timed_restart(checkpoint: Path, t_end: float, out: Path, build: Path | None = None) -> dict:
    """A restart from a checkpoint to t_end, in a fresh process (the core
    picks the threads), timed by the core: the steps after the checkpoint.
    build: as for timed_run."""
    code = (
        "import json, sys, sphchannel\n"
        "case = sphchannel.load_restart(sys.argv[1], t_end=float(sys.argv[2]))\n"
        "r = sphchannel.run(case, out=sys.argv[3])\n"
        "print(json.dumps(dict(steps=r.steps - r.start_step, seconds=r.wall_seconds,"
        " n_stepped=case.derived['n_stepped'], builds=r.neighbour_builds,"
        " threads=r.threads,"
        " l2=(getattr(r, 'measures', None) or r.errors)[-1]['l2'])))\n")
    finished = subprocess.run([sys.executable, "-c", code, str(checkpoint), repr(t_end),
                               str(out)], capture_output=True, text=True,
                              env=run_environment(None, build), check=True)
    return json.loads(finished.stdout.strip().splitlines()[-1])


def run_environment(threads: int | None, build: Path | None) -> dict:
    """The environment of a timed run: OMP_NUM_THREADS as given (None:
    unset), and another build's package first on the path."""
    env = dict(os.environ)
    env.pop("OMP_NUM_THREADS", None)
    if threads is not None:
        env["OMP_NUM_THREADS"] = str(threads)
    if build is not None:
        env["PYTHONPATH"] = str(build)
    return env


def provenance(threads: int) -> dict:
    """The build and machine, with the thread count the timed runs used. A
    build from a tree with changes (commit ...-dirty) also records which
    files of the repository differ from that commit now ("changed"), and
    says so on stderr: a result to commit comes from a clean build."""
    import sphchannel.settings

    info = dict(sphchannel.settings.provenance())
    info["threads"] = threads
    info["build"] = "native" if info.pop("native") else "portable"
    if info["commit"].endswith("-dirty"):
        info["changed"] = " ".join(changed_files(info["commit"].removesuffix("-dirty")))
        print(f"note: a build with uncommitted changes ({info['commit']}); files changed "
              f"now: {info['changed'] or 'none'}", file=sys.stderr)
    return info


def changed_files(commit: str) -> list[str]:
    """The repository's files that differ from commit (tracked or not),
    as git names them; [] where git cannot tell."""
    try:
        done = subprocess.run(["git", "-C", str(ROOT), "status", "--porcelain",
                               "--untracked-files=normal"], capture_output=True, text=True,
                              check=True)
        moved = subprocess.run(["git", "-C", str(ROOT), "diff", "--name-only", commit, "HEAD"],
                               capture_output=True, text=True, check=True)
    except (OSError, subprocess.CalledProcessError):
        return []
    names = [line[3:] for line in done.stdout.splitlines() if line.strip()]
    return sorted(set(names) | set(moved.stdout.split()))


def provenance_line(info: dict) -> str:
    changed = f"; changed from it: {info['changed']}" if info.get("changed") else ""
    return (f"sphchannel {info['version']} (commit {info['commit']}{changed}, {info['build']} "
            f"build, {info['compiler']}), {info['cpu']}, {info['threads']} threads")


def write_csv(path: Path, rows: list[dict], info: dict) -> None:
    """Rows with the provenance in columns of their own."""
    keys = list(dict.fromkeys(k for r in rows for k in r)) + [f"run_{k}" for k in info]
    with open(path, "w", newline="") as stream:
        writer = csv.DictWriter(stream, fieldnames=keys)
        writer.writeheader()
        for row in rows:
            writer.writerow(row | {f"run_{k}": v for k, v in info.items()})


def sign_figure(fig, info: dict) -> None:
    """The provenance in small print at the foot of a figure."""
    fig.text(0.005, 0.003, provenance_line(info), fontsize=6, color="0.45", ha="left",
             va="bottom")


def save_figure(fig, path: Path, info: dict) -> None:
    """Lay the figure out above its provenance line, sign it, write it at
    120 dpi and close it."""
    import matplotlib.pyplot as plt

    fig.tight_layout(rect=(0, 0.03, 1, 1))
    sign_figure(fig, info)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def done(folder: Path, names: list[str]) -> int:
    print("wrote " + ", ".join(str(folder / n) for n in names), file=sys.stderr)
    return 0


def pyplot():
    """matplotlib.pyplot on the file-only Agg backend (no screen here)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def body_force_on_fluid(case) -> float:
    """F times the fluid's mass per unit depth [N/m], which the forces on
    the bodies (and the walls) balance at steady state."""
    d = case.derived
    return case.settings["body_force"] * case.settings["rho0"] * d["n_fluid"] * d["dx"] ** 2
