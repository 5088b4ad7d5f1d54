"""Command line: ``sphchannel run CASE.nml [--set key=value ...] [--out DIR]``."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from .case import CaseError, load_case_with_entries
from .output import remove_stale, write_diagnosis, write_profiles, write_state, write_summary
from .plots import plot_profiles
from .runner import Snapshot, UnstableRun, run

EXIT_OK, EXIT_BAD_INPUT, EXIT_UNSTABLE = 0, 2, 3

DESCRIPTION = """\
SPH simulation of viscous flow between parallel plates (Poiseuille, Couette,
shear and any mix), periodic along the flow, checked against the exact
series solution at every output time."""

RUN_EPILOG = """\
case files are Fortran namelists with the groups &domain, &fluid, &walls,
&numerics and &output (see cases/*.nml and the README for every setting).
Any setting can be overridden, e.g. --set nx=20 --set ny=40 --set t_end=0.1
--set kernel=cubic --set dt=0 (0 = the largest stable step).

writes to DIR (default: output_dir of the case, else output/<case name>):
  summary.json   settings, derived numbers, steps, wall time, errors per time
  profiles.csv   t,x,y,u,v,rho,p,u_exact for every fluid particle and time
  profiles.png   SPH against the exact profiles, and the error
  on a blow-up also diagnosis.json and last_good_state.csv.

exit status: 0 success, 2 bad input, 3 the run went unstable.
threads: OMP_NUM_THREADS (default: all cores)."""


def _threads() -> int:
    value = os.environ.get("OMP_NUM_THREADS", "")
    return int(value) if value.isdigit() and int(value) > 0 else (os.cpu_count() or 1)


def _progress_line(snap: Snapshot, errors: dict) -> str:
    # The same format as the Fortran executable's.
    return (f"t = {snap.t:10.5f} s  step {snap.step:8d}  L2 = {100 * errors['l2']:9.5f} %  "
            f"Linf = {100 * errors['linf']:9.5f} %  change {errors['change']:9.2E}")


def command_run(args: argparse.Namespace) -> int:
    try:
        case = load_case_with_entries(args.case, args.set)
    except CaseError as error:
        print(f"sphchannel: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    out = Path(args.out or case.derived["output_dir"])
    print(f"case         {case.path}")
    print(case.report)
    threads = _threads()
    try:
        result = run(case, progress=lambda s, e: print(_progress_line(s, e), flush=True))
    except UnstableRun as unstable:
        out.mkdir(parents=True, exist_ok=True)
        remove_stale(out, "profiles.csv", "profiles.png")
        write_state(out, unstable.last_good)
        write_diagnosis(out, unstable.diagnosis)
        if unstable.result.snapshots:
            write_profiles(out, unstable.result)
        unstable.result.outcome = "unstable"
        write_summary(out, unstable.result, threads)
        print(f"sphchannel: {unstable.diagnosis['message']}", file=sys.stderr)
        print(f"wrote {out}/ (diagnosis.json, last_good_state.csv)", file=sys.stderr)
        return EXIT_UNSTABLE
    if result.outcome == "steady":
        print(f"steady: the velocity changed by less than {case.settings['steady_tol']:.2E}"
              " V_ref over the last output interval")
    out.mkdir(parents=True, exist_ok=True)
    remove_stale(out, "diagnosis.json", "last_good_state.csv", "profiles.png")
    if case.settings["write_profiles"]:
        write_profiles(out, result)
        plot_profiles(result, out / "profiles.png")
    write_summary(out, result, threads)
    print(f"wall time {result.wall_seconds:.3f} s, {result.steps} steps, "
          f"{result.particle_steps_per_second:10.3E} particle-steps/s on {threads} threads")
    print(f"wrote {out}/")
    return EXIT_OK


class _Parser(argparse.ArgumentParser):
    """argparse, with exit status 2 and a one-line message on bad usage."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(EXIT_BAD_INPUT, f"sphchannel: {message} (see sphchannel --help)\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="sphchannel", description=DESCRIPTION,
                     formatter_class=argparse.RawDescriptionHelpFormatter)
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    run_parser = commands.add_parser(
        "run", help="run a case file and compare with the exact solution",
        description="Run a case file and compare with the exact solution.",
        epilog=RUN_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    run_parser.add_argument("case", help="namelist case file, e.g. cases/poiseuille_re0.1.nml")
    run_parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                            help="override a setting (repeatable)")
    run_parser.add_argument("--out", metavar="DIR", help="output folder")
    run_parser.set_defaults(handler=command_run)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return EXIT_BAD_INPUT
    return args.handler(args)


if __name__ == "__main__":
    sys.exit(main())
