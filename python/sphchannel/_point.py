"""One point of a sweep, in a process of its own (``python -m
sphchannel._point``): reads {"text", "source", "out"} as JSON on stdin, runs
the case into ``out`` and prints {"outcome", "message", "summary"} as JSON
on stdout. The thread count comes from OMP_NUM_THREADS, set by the caller.
A process per point keeps a crash of one point from stopping the sweep, and
makes a point's numbers the same whichever engine started it."""

from __future__ import annotations

import json
import sys
from pathlib import Path


def main() -> int:
    spec = json.loads(sys.stdin.read())
    from .case import CaseError, case_from_text
    from .runner import OutputError, UnstableRun, run

    out = Path(spec["out"])
    outcome, message = "failed", ""
    try:
        result = run(case_from_text(spec["text"], spec["source"]), out=out, front_end="sweep")
        outcome = result.outcome
    except UnstableRun as unstable:
        outcome, message = "unstable", unstable.diagnosis["message"]
    except (CaseError, OutputError) as error:
        message = str(error)
    summary_path = out / "summary.json"
    summary = (json.loads(summary_path.read_text(encoding="utf-8"))
               if summary_path.exists() else None)
    print(json.dumps({"outcome": outcome, "message": message, "summary": summary}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
