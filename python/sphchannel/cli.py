"""Command line: ``sphchannel run CASE.nml [--set key=value ...] [--out DIR]``
and ``sphchannel settings``."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .case import CaseError, load_case_with_entries
from .plots import plot_profiles
from .runner import OutputError, UnstableRun, run
from .settings import settings_listing, settings_markdown

EXIT_OK, EXIT_BAD_INPUT, EXIT_UNSTABLE = 0, 2, 3

DESCRIPTION = """\
SPH simulation of viscous flow between parallel plates (Poiseuille, Couette,
shear and any mix), periodic along the flow, checked against the exact
series solution at every output time."""

RUN_EPILOG = """\
case files are Fortran namelists with the groups &domain, &fluid, &walls,
&numerics and &output (see cases/*.nml; `sphchannel settings` lists every
setting with its default). Any setting can be overridden, e.g. --set nx=20
--set ny=40 --set t_end=0.1 --set kernel=cubic --set dt=0 (0 = the largest
stable step).

writes to DIR (default: output_dir of the case, else output/<case name>):
  summary.json   settings, derived numbers, steps, wall time, errors per time
  profiles.csv   t,x,y,u,v,rho,p,u_exact for every fluid particle and time
  profiles.png   SPH against the exact profiles, and the error
  on a blow-up also diagnosis.json and last_good_state.csv.

exit status: 0 success, 2 bad input (or a file that cannot be written),
3 the run went unstable. threads: OMP_NUM_THREADS (default: all cores)."""


def fail(message: str, code: int) -> int:
    print(f"sphchannel: {message}", file=sys.stderr)
    return code


def command_run(args: argparse.Namespace) -> int:
    try:
        case = load_case_with_entries(args.case, args.set)
    except CaseError as error:
        return fail(str(error), EXIT_BAD_INPUT)
    out = Path(args.out or case.derived["output_dir"])
    print(f"case         {case.path}")
    print(case.report, end="", flush=True)
    try:
        result = run(case, out=out,
                     snapshot_done=lambda snap, errors, line: print(line, flush=True))
    except CaseError as error:  # the output folder cannot be made or written
        return fail(str(error), EXIT_BAD_INPUT)
    except OutputError as error:
        return fail(str(error), EXIT_BAD_INPUT)
    except UnstableRun as unstable:
        print(f"wrote {out}/ (diagnosis.json, last_good_state.csv)", file=sys.stderr)
        return fail(unstable.diagnosis["message"], EXIT_UNSTABLE)
    if case.settings["write_profiles"]:
        plot_profiles(result, out / "profiles.png")
    print(result.final_line)
    print(f"wrote {out}/")
    return EXIT_OK


def command_settings(args: argparse.Namespace) -> int:
    print(settings_markdown() if args.markdown else settings_listing(), end="")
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
    settings_parser = commands.add_parser(
        "settings", help="list every setting: group, default, accepted values, meaning",
        description="List every setting of a case file, with its default, the values "
                    "accepted and its meaning.")
    settings_parser.add_argument("--markdown", action="store_true",
                                 help="as the README's Markdown table")
    settings_parser.set_defaults(handler=command_settings)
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
