"""One point of a sweep, in a process of its own (``python -m
sphchannel._point``): reads {"text", "source", "out", "restart"} as JSON on
stdin, runs the case into ``out`` (from the checkpoint ``restart``, if not
None) and prints {"outcome", "message", "summary"} as JSON on stdout; SIGINT,
SIGTERM and SIGHUP stop the run with its checkpoint (outcome
'interrupted'). The thread count comes from SPHCHANNEL_THREADS or
OMP_NUM_THREADS, set by the caller.
A process per point keeps a crash of one point from stopping the sweep, and
makes a point's numbers the same whichever engine started it."""

from __future__ import annotations

import json
import sys
from pathlib import Path


def main() -> int:
    try:
        return run_spec(json.loads(sys.stdin.read()))
    except KeyboardInterrupt:
        # Stopped before its run began (the sweep's interrupt came first).
        print(json.dumps({"outcome": NOT_STARTED, "message": "", "summary": None}))
        return 0


#: The reply of a point stopped before its run began: the sweep lists it
#: with the points that never started.
NOT_STARTED = "not started"


def run_spec(spec: dict) -> int:
    from .case import CaseError, case_from_text
    from .cli import stop_signals_stop_runs
    from .runner import OutputError, RunInterrupted, UnstableRun, run

    out = Path(spec["out"])
    outcome, message = "failed", ""
    try:
        with stop_signals_stop_runs():
            result = run(case_from_text(spec["text"], spec["source"]), out=out,
                         restart=spec.get("restart"), front_end="sweep")
        outcome = result.outcome
    except UnstableRun as unstable:
        outcome, message = "unstable", unstable.diagnosis["message"]
    except RunInterrupted as interrupted:
        outcome, message = "interrupted", interrupted.message
    except (CaseError, OutputError) as error:
        message = str(error)
    summary_path = out / "summary.json"
    summary = (json.loads(summary_path.read_text(encoding="utf-8"))
               if summary_path.exists() else None)
    print(json.dumps({"outcome": outcome, "message": message, "summary": summary}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
