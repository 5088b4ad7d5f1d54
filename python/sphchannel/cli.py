"""Command line: ``sphchannel run``, ``plot``, ``sweep``, ``cases``, ``settings`` (see
--help)."""

from __future__ import annotations

import argparse
import contextlib
import sys
import textwrap
from pathlib import Path

from . import __version__
from .case import CaseError, load_case_with_entries, load_restart_with_entries
from .cases import copy_cases, describe, shipped_cases
from .output import OutputFolderError, load_output
from .plots import plot_all, prepare_figures
from .progress import RunProgress
from .runner import (
    OutputError,
    RunInterrupted,
    StopSignal,
    UnstableRun,
    exit_status,
    run,
    stop_signals_stop_runs,
)
from .settings import namelist_groups, settings_listing, settings_markdown

EXIT_OK, EXIT_FAILED_POINTS, EXIT_BAD_INPUT, EXIT_UNSTABLE, EXIT_INTERRUPTED = 0, 1, 2, 3, 130



DESCRIPTION = """\
SPH simulation of viscous flow between parallel plates (Poiseuille, Couette,
shear and any mix), periodic along the flow, checked against the exact
series solution at every output time; and of the flow past cylinders held
in the channel or in a periodic array (their drag, lift and the walls'
friction)."""

#: The run command's epilog; {groups} is the paragraph on the case files.
RUN_EPILOG = """\
{groups}

writes to DIR (default: output_dir of the case, else output/<case name>; with
--restart and no case, the checkpoint's folder):
  summary.json        settings, derived numbers, outcome, timing, and per
                      output time the errors (fractions of V_ref: 0.001 =
                      0.1 %), wall shear stresses and flow rate; with a body
                      the force on each body and K of an array (no exact
                      solution: no errors)
  profiles.csv        t,x,y,u,v,rho,p,u_exact for every fluid particle and
                      output time (no u_exact with a body)
  particles_NNNN.vtu  every particle at t = 0 and each output time, listed
  particles.pvd       with their times: open particles.pvd in ParaView
  forces.csv          the force and torque on every solid (bodies, walls), the
                      flow rate and the fluid's momentum, every force_interval
                      steps and at every output time
  checkpoint.sphc     every checkpoint_interval and at the end; --restart it
  *.png               the figures: profiles, errors, history, particles
                      (with a body: forces, particles); `sphchannel plot
                      DIR` redraws them
  on a blow-up also diagnosis.json and last_good_state.csv.

stopping: Ctrl-C, SIGTERM (a batch scheduler, `timeout`) or SIGHUP stop the
run within a second, with checkpoint.sphc at the current step, the snapshots
so far, the figures and summary.json (outcome "interrupted" and the signal);
`sphchannel run --restart DIR/checkpoint.sphc` continues it bit for bit, and
every file of DIR then covers the run from t = 0 as if it had not stopped.
A restart may change only t_end, the output settings, checkpoint_interval,
steady_tol, skin_factor and the blow-up settings (--set them). No
half-written file is left under its name; the next run in a folder removes
the .part files of a killed one. On a terminal a progress bar shows on
stderr.

exit status: 0 success, 2 bad input (or a file that cannot be written),
3 the run went unstable, 130 Ctrl-C, 143 SIGTERM, 129 SIGHUP.
threads: the run measures which thread count steps fastest on the cores free
now (up to SPHCHANNEL_THREADS, else all cores); OMP_NUM_THREADS fixes it."""


def _paragraph(text: str) -> str:
    """A paragraph of help kept as written (the raw formatters), filled to an
    80-column terminal."""
    return textwrap.fill(text, width=79, break_on_hyphens=False, break_long_words=False)


def run_epilog() -> str:
    """The run command's epilog, its groups from the settings table."""
    groups = ", ".join(f"&{g}" for g in namelist_groups())
    paragraph = _paragraph(
        f"case files are Fortran namelists with the groups {groups} (see "
        "cases/*.nml; `sphchannel settings` lists every setting with its "
        "default). Any setting can be overridden, e.g. --set nx=20 --set ny=40 "
        "--set t_end=0.1 --set kernel=cubic --set dt=0 (0 = the largest stable "
        "step).")
    return RUN_EPILOG.format(groups=paragraph)


def fail(message: str, code: int) -> int:
    """The one line of a refusal or a stop on stderr; the exit status."""
    print(f"sphchannel: {message}", file=sys.stderr)
    return code


def command_run(args: argparse.Namespace) -> int:
    """sphchannel run: a case (or a checkpoint) run to t_end, its files and
    figures written; the exit status."""
    try:
        if args.case is not None:
            case = load_case_with_entries(args.case, args.set)
        elif args.restart is not None:
            case = load_restart_with_entries(args.restart, args.set)
        else:
            return fail("no case file given: sphchannel run CASE [--set KEY=VALUE ...], or "
                        "sphchannel run --restart DIR/checkpoint.sphc", EXIT_BAD_INPUT)
    except CaseError as error:
        return fail(str(error), EXIT_BAD_INPUT)
    if args.out:
        out = Path(args.out)
    elif args.case is None:      # a restart without the case file: the checkpoint's folder
        out = Path(args.restart).parent
    else:
        out = Path(case.derived["output_dir"])
    def report() -> None:
        # Once the core has accepted the run: a refused restart says why first.
        if not args.quiet:
            print(f"case         {case.path}")
            print(case.report, end="", flush=True)
        # The figures are drawn at the end however the run ends: their
        # library loaded now is not loaded after a stop.
        prepare_figures()

    progress = RunProgress(args.quiet, case.derived["n_steps"], case.derived["dt"])
    try:
        result = run(case, out=out, restart=args.restart,
                     snapshot_done=lambda snap, measures, line: progress.say(line),
                     progress=progress.update, warning=progress.warn, started=report)
    except (CaseError, OutputError) as error:
        return fail(str(error), EXIT_BAD_INPUT)
    except UnstableRun as unstable:
        progress.close()
        _draw(out)
        if not args.quiet:
            print(f"wrote {out}/ (diagnosis.json, last_good_state.csv)", file=sys.stderr)
        return fail(unstable.diagnosis["message"], EXIT_UNSTABLE)
    except RunInterrupted as interrupted:
        progress.close()
        _draw(out)
        return fail(interrupted.message, exit_status(interrupted.signal))
    finally:
        progress.close()
    try:
        plot_all(load_output(out), out)
    except (OutputError, OutputFolderError) as error:
        return fail(str(error), EXIT_BAD_INPUT)
    progress.say(result.final_line)
    progress.say(f"wrote {out}/")
    return EXIT_OK


def _draw(out: Path) -> None:
    """The figures of a run that stopped early, from what it wrote (a
    failure to draw them does not hide why it stopped)."""
    with contextlib.suppress(OutputError, OutputFolderError):
        plot_all(load_output(out), out)


def command_plot(args: argparse.Namespace) -> int:
    """sphchannel plot: a run's figures redrawn from its folder."""
    folder = Path(args.folder)
    try:
        written = plot_all(load_output(folder), folder)
    except (OutputFolderError, OutputError) as error:
        return fail(str(error), EXIT_BAD_INPUT)
    except (OSError, ValueError, KeyError) as error:
        return fail(f"{folder}: the run's files cannot be read ({error})", EXIT_BAD_INPUT)
    if not written:
        return fail(f"{folder}: nothing to draw (no output time in its summary.json)",
                    EXIT_BAD_INPUT)
    print("wrote " + ", ".join(str(folder / name) for name in written))
    return EXIT_OK


def command_cases(args: argparse.Namespace) -> int:
    """sphchannel cases: the shipped cases listed, copied, or one's path."""
    try:
        if args.copy:
            for path in copy_cases(Path(args.copy)):
                print(path)
        elif args.path:
            shipped = shipped_cases()
            stem = args.path.removesuffix(".nml")
            if stem not in shipped:
                raise CaseError(f"no shipped case is called {args.path} (shipped: "
                                f"{', '.join(shipped)})", "file")
            print(shipped[stem])
        else:
            for name, path in shipped_cases().items():
                print(textwrap.fill(describe(path), width=79, initial_indent=f"{name:<24}",
                                    subsequent_indent=" " * 24, break_on_hyphens=False))
    except (CaseError, OSError) as error:
        return fail(str(error), EXIT_BAD_INPUT)
    return EXIT_OK


def command_sweep(args: argparse.Namespace) -> int:
    """sphchannel sweep: every point of a sweep file run (or continued)."""
    from .sweep import SweepError, SweepInterrupted, sweep

    try:
        result = sweep(args.file, out=args.out, workers=args.workers, scheduler=args.scheduler,
                       threads=args.threads, force=args.force, skip_invalid=args.skip_invalid,
                       quick=args.quick, quiet=args.quiet)
    except SweepError as error:
        return fail(str(error), EXIT_BAD_INPUT)
    except SweepInterrupted as stopped:
        done = stopped.result
        interrupted = sum(row["outcome"] == "interrupted" for row in done.rows)
        return fail(f"interrupted by {stopped.signal}: {len(done.rows) - interrupted} points "
                    f"done, {interrupted} interrupted (with checkpoints), {done.not_started} "
                    f"not started; wrote {done.out}/sweep.csv; run the sweep again to "
                    "continue", exit_status(stopped.signal))
    for swept, message in result.invalid:
        print(f"skipped invalid point {swept}: {message}", file=sys.stderr)
    outcomes = [row["outcome"] for row in result.rows]
    if not args.quiet:
        counts = ", ".join(f"{outcomes.count(o)} {o}" for o in dict.fromkeys(outcomes))
        print(f"{len(outcomes)} points: {counts or 'none'}")
        print(f"wrote {result.out}/ (sweep.csv, sweep.json, pareto.png, points/)")
    return EXIT_FAILED_POINTS if "failed" in outcomes else EXIT_OK


SWEEP_EPILOG = """the sweep file (TOML):
  case = "poiseuille_re0.1.nml"  # relative to the sweep file, or shipped
  workers = 2                    # optional; --workers wins
  [set]                          # overrides for every point
  t_end = 0.1
  [grid]                         # the product of these lists (6 points)
  kernel = ["quintic", "wendland"]
  resolution = [0.5, 1, 2]       # a factor on nx and ny (square particles)
  [[points]]                     # and/or explicit points (each a table);
  label = "wide kernel"          # with [grid], each is combined with every
  h_factor = 1.3                 # grid point: 6 points with h_factor 1.3
  [quick]                        # overrides with --quick
  t_end = 0.01
Settings go by their namelist names; two keys are not settings: resolution
(above) and label (a name for the point, a column of sweep.csv). case may be
a grid axis too (case = ["a.nml", "b.nml"]), or a key of a point.

Every point is validated by the core before any runs; a point the core
refuses stops the sweep (exit 2) unless --skip-invalid. Each point runs in a
process of its own through the Python API and writes its usual folder
DIR/points/<id>/ (id: a hash of its settings). A point whose folder holds a
finished run (completed, steady or unstable) is not run again: a sweep
stopped and started again runs only what is missing; --force reruns all.

stopping: one Ctrl-C (or SIGTERM, SIGHUP) stops the sweep within 2 s: queued
points do not start, running ones stop with their checkpoints, sweep.csv
lists the points done and the interrupted ones; exit 130 (143, 129). The
same command again continues the interrupted points from their checkpoints
(each point's files then as if never stopped) and runs the rest. On Dask,
Ctrl-C cancels the queued points; a point running on a worker runs on to its
end there: let the workers go idle before running the sweep again.

writes to DIR (default output/<sweep file name>):
  sweep.csv     a row a point: id, the swept settings, outcome (completed,
                steady, unstable, interrupted, failed), message, steps, wall
                seconds, particle-steps/s, L2 and Linf (max, final, at each
                output time every point has; fractions of V_ref, 0.001 =
                0.1 %), largest wall-shear and flow-rate errors
  sweep.json    the same, with the sweep file and the machine
  pareto.png    wall time against L2, the Pareto front marked
  points/<id>/  each point's run

threads: a point may use cores / workers threads (SPHCHANNEL_THREADS; the
core measures how many are faster on a busy machine); --threads T fixes
the count (OMP_NUM_THREADS).

on a Dask cluster: --scheduler tcp://HOST:8786 sends the points as tasks to
its workers (pip install 'sphchannel[dask]' on the client and the workers,
the same sphchannel build on each); every worker writes DIR/points/<id>/, so
on several machines DIR must be on a file system they share (sweep.csv and
sweep.json are written by this command either way). A point's numbers are
bit-identical alone, on the local pool or on Dask with the same build on the
same kind of CPU (a native build on another CPU may differ in the last bits).

exit status: 0 every point ran (unstable ones included), 1 some failed (the
message says why), 2 bad sweep file or points, 130 / 143 / 129 interrupted."""


def command_settings(args: argparse.Namespace) -> int:
    """sphchannel settings: every setting with its default and what it accepts."""
    print(settings_markdown() if args.markdown else settings_listing(), end="")
    return EXIT_OK


def _positive(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"{text!r} is not accepted: expected an integer >= 1")
    return value


class _Parser(argparse.ArgumentParser):
    """argparse, with exit status 2 and a one-line message on bad usage."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(EXIT_BAD_INPUT, f"sphchannel: {message} (see sphchannel --help)\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="sphchannel", description=DESCRIPTION,
                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"sphchannel {__version__}",
                        help="print the version and exit")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    run_parser = commands.add_parser(
        "run", help="run a case file (against the exact solution where there is one)",
        description=_paragraph("Run a case file; a flow with an exact solution is compared "
                               "with it at every output time."),
        epilog=run_epilog(),
        formatter_class=argparse.RawDescriptionHelpFormatter)
    run_parser.add_argument("case", nargs="?",
                            help="namelist case file, or the name of a shipped case "
                                 "(sphchannel cases), e.g. poiseuille_re0.1; may be left out "
                                 "with --restart")
    run_parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                            help="override a setting (repeatable)")
    run_parser.add_argument("--out", metavar="DIR", help="output folder")
    run_parser.add_argument("--restart", metavar="FILE",
                            help="continue from a checkpoint (checkpoint.sphc), which holds "
                                 "the settings: a case given must match them but for t_end, "
                                 "the output settings, checkpoint_interval, steady_tol, "
                                 "skin_factor and the blow-up settings, which --set may change")
    run_parser.add_argument("--quiet", action="store_true", help="print only errors")
    run_parser.set_defaults(handler=command_run)
    plot_parser = commands.add_parser(
        "plot", help="redraw the figures of a run from its output folder",
        description="Redraw a run's figures (profiles.png, errors.png, history.png, "
                    "particles.png; with a body forces.png) from its files (summary.json, "
                    "profiles.csv, the ParaView series), without rerunning.")
    plot_parser.add_argument("folder", metavar="DIR", help="the output folder of a run")
    plot_parser.set_defaults(handler=command_plot)
    cases_parser = commands.add_parser(
        "cases", help="list the case files shipped with sphchannel, copy them, find one",
        description="The paper's cases, two oscillating flows and three scenes with "
                    "cylinders ship with the package: `sphchannel run NAME` runs one by "
                    "name (a file of that name wins).")
    what = cases_parser.add_mutually_exclusive_group()
    what.add_argument("--copy", metavar="DIR", help="copy every shipped case into DIR, to edit")
    what.add_argument("--path", metavar="NAME",
                      help="print the path of a shipped case (for sphchannel-fortran)")
    cases_parser.set_defaults(handler=command_cases)
    sweep_parser = commands.add_parser(
        "sweep", help="run the points of a sweep file (TOML) on a local pool or a Dask cluster",
        description=_paragraph("Run every point of a sweep file (settings on a grid and/or "
                               "listed) and gather their measures in one table."),
        epilog=SWEEP_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    sweep_parser.add_argument("file", metavar="FILE", help="the sweep file (TOML)")
    sweep_parser.add_argument("--out", metavar="DIR", help="results folder")
    sweep_parser.add_argument("--workers", type=_positive, metavar="N",
                              help="points at once on this machine (default: the file's "
                                   "workers, else the number of cores)")
    sweep_parser.add_argument("--threads", type=_positive, metavar="T",
                              help="OpenMP threads a point, fixed (default: at most cores / "
                                   "workers, as many as step fastest; 1 on Dask)")
    sweep_parser.add_argument("--scheduler", metavar="ADDRESS",
                              help="a Dask scheduler, e.g. tcp://10.0.0.5:8786: run the "
                                   "points on its workers")
    sweep_parser.add_argument("--force", action="store_true",
                              help="run every point again, finished or not")
    sweep_parser.add_argument("--skip-invalid", action="store_true",
                              help="run the valid points when the core refuses some")
    sweep_parser.add_argument("--quick", action="store_true",
                              help="apply the file's [quick] overrides")
    sweep_parser.add_argument("--quiet", action="store_true", help="print only errors")
    sweep_parser.set_defaults(handler=command_sweep)
    settings_parser = commands.add_parser(
        "settings", help="list every setting: group, default, accepted values, meaning",
        description="List every setting of a case file, with its default, the values "
                    "accepted and its meaning.")
    settings_parser.add_argument("--markdown", action="store_true",
                                 help="as a Markdown table (the settings page of the documentation)")
    settings_parser.set_defaults(handler=command_settings)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return EXIT_BAD_INPUT
    try:
        with stop_signals_stop_runs():
            return args.handler(args)
    except KeyboardInterrupt as error:  # outside a run (a run handles its own)
        name = error.name if isinstance(error, StopSignal) else "SIGINT"
        return fail(f"interrupted by {name}", exit_status(name))


if __name__ == "__main__":
    sys.exit(main())
