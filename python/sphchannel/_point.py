"""One point of a sweep, in a process of its own (``python -m
sphchannel._point``): reads {"text", "source", "out", "restart"} as JSON on
stdin, runs the case into ``out`` (from the checkpoint ``restart``, if not
None) and prints {"outcome", "message", "summary"} as JSON on stdout; SIGINT,
SIGTERM and SIGHUP stop the run with its checkpoint (outcome
'interrupted'), and so does the end of the process that started it (a
sweep killed outright leaves no point running on, unseen). The thread
count comes from SPHCHANNEL_THREADS or OMP_NUM_THREADS, set by the caller.
A process per point keeps a crash of one point from stopping the sweep, and
makes a point's numbers the same whichever engine started it."""

from __future__ import annotations

import contextlib
import json
import os
import signal
import sys
import threading
import time
from pathlib import Path

#: Seconds between two looks at whether the sweep's process is still there.
PARENT_POLL_SECONDS = 1.0


def main() -> int:
    # The sweep stops its points with SIGINT: a sweep started in the
    # background of a script inherits SIGINT ignored, and so would its points.
    signal.signal(signal.SIGINT, signal.default_int_handler)
    stop_when_orphaned(os.getppid())
    try:
        return run_spec(json.loads(sys.stdin.read()))
    except KeyboardInterrupt:
        # Stopped before its run began (the sweep's interrupt came first).
        reply({"outcome": NOT_STARTED, "message": "", "summary": None})
        return 0


def stop_when_orphaned(parent: int) -> None:
    """SIGTERM to this process once its parent is gone (killed with SIGKILL,
    or by a signal it does not catch): the run stops as on any SIGTERM,
    with its checkpoint, and the sweep run again continues it."""
    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(PARENT_POLL_SECONDS)
        os.kill(os.getpid(), signal.SIGTERM)

    threading.Thread(target=watch, name="parent watch", daemon=True).start()


def reply(document: dict) -> None:
    """The point's reply on stdout; nobody to read it (the sweep is gone)
    is not an error: the point's files say the same."""
    with contextlib.suppress(BrokenPipeError):
        print(json.dumps(document), flush=True)


#: The reply of a point stopped before its run began: the sweep lists it
#: with the points that never started.
NOT_STARTED = "not started"


def run_spec(spec: dict) -> int:
    from .case import CaseError, case_from_text
    from .runner import OutputError, RunInterrupted, UnstableRun, run, stop_signals_stop_runs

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
    reply({"outcome": outcome, "message": message, "summary": summary})
    return 0


if __name__ == "__main__":
    sys.exit(main())
