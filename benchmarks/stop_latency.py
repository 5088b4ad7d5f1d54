"""How soon a stop ends a run: SIGINT (Ctrl-C) sent to each command line
running the paper's case on the full lattice (40 x 80, with its files),
and the time from the signal to the line that says the run was
interrupted, and to the process's exit. The Python command line draws the
figures in between; the executable draws none.

    .venv/bin/python benchmarks/stop_latency.py [--rounds 7] [--loads 0 4]

Each round starts the run, waits a second after its report, sends
SIGINT, and reads the line from stderr as it comes. A load of N runs N
busy Python processes beside it (on 2 cores, load 4 leaves the run about
a third of a core). The figures are the medians over the rounds. Writes
stop_latency.csv and stop_latency.md. --quick: one round at load 0.
"""

from __future__ import annotations

import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from common import ROOT, done, parser, provenance, provenance_line, results_folder, write_csv

#: The runs stopped: the paper's case on all its columns, long enough not
#: to end before the signal.
SETTINGS = ["reduction=none", "t_end=50"]
#: Seconds the run steps before the signal.
STEPPING = 1.0


def front_ends() -> dict[str, list[str]]:
    python = Path(sys.executable)
    fortran = python.parent / "sphchannel-fortran"
    return {"python (sphchannel run)": [str(python), "-m", "sphchannel", "run"],
            "fortran (sphchannel-fortran)": [str(fortran)]}


def stop_once(command: list[str], out: Path) -> dict:
    """One run stopped by SIGINT: seconds to the line and to the exit."""
    args = command + [str(ROOT / "cases" / "poiseuille_re0.1.nml"), "--out", str(out)]
    for entry in SETTINGS:
        args += ["--set", entry]
    child = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    for line in child.stdout:            # the report: the core has accepted the run
        if line.startswith("case"):
            break
    time.sleep(STEPPING)
    sent = time.monotonic()
    child.send_signal(signal.SIGINT)
    line_seconds = None
    for line in child.stderr:
        if "interrupted" in line and line_seconds is None:
            line_seconds = time.monotonic() - sent
    child.wait()
    exit_seconds = time.monotonic() - sent
    if child.returncode != 130 or line_seconds is None:
        raise SystemExit(f"{' '.join(args)}: exit {child.returncode}, no stop line")
    return {"line_seconds": line_seconds, "exit_seconds": exit_seconds}


def measure(rounds: int, loads: list[int]) -> list[dict]:
    rows = []
    for load in loads:
        hogs = [subprocess.Popen([sys.executable, "-c", "while True: pass"])
                for _ in range(load)]
        try:
            for name, command in front_ends().items():
                stops = []
                for k in range(rounds):
                    with tempfile.TemporaryDirectory() as scratch:
                        stops.append(stop_once(command, Path(scratch) / "out"))
                    print(f"load {load}, {name}, round {k + 1}: line "
                          f"{stops[-1]['line_seconds']:.2f} s, exit "
                          f"{stops[-1]['exit_seconds']:.2f} s", flush=True)
                rows.append({
                    "front_end": name, "load": load, "rounds": rounds,
                    "line_seconds": statistics.median(s["line_seconds"] for s in stops),
                    "exit_seconds": statistics.median(s["exit_seconds"] for s in stops),
                    "exit_seconds_max": max(s["exit_seconds"] for s in stops)})
        finally:
            for hog in hogs:
                hog.kill()
                hog.wait()
    return rows


def main(argv: list[str] | None = None) -> int:
    cli = parser(__doc__)
    cli.add_argument("--rounds", type=int, default=7, help="rounds (default 7)")
    cli.add_argument("--loads", type=int, nargs="+", default=[0, 4],
                     help="busy processes beside the run (default 0 4)")
    args = cli.parse_args(argv)
    folder = results_folder(args)
    rows = measure(1 if args.quick else args.rounds, [0] if args.quick else args.loads)
    info = provenance(threads=0)
    info["threads"] = "the run's own choice of"
    write_csv(folder / "stop_latency.csv", rows, info)
    lines = [f"## From SIGINT to the stop, median of {rows[0]['rounds']} rounds", "",
             ("| front end | busy processes beside | to the line [s] | to the exit [s] "
              "| longest exit [s] |"), "|---|---|---|---|---|"]
    lines += [f"| {r['front_end']} | {r['load']} | {r['line_seconds']:.2f} "
              f"| {r['exit_seconds']:.2f} | {r['exit_seconds_max']:.2f} |" for r in rows]
    text = "\n".join(lines) + "\n\n" + provenance_line(info) + "\n"
    (folder / "stop_latency.md").write_text(text)
    print(text)
    return done(folder, ["stop_latency.csv", "stop_latency.md"])


if __name__ == "__main__":
    sys.exit(main())
