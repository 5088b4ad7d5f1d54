"""Parameter sweeps: the points of a sweep file (read by
:mod:`sphchannel.sweep_file`) run on a local pool of processes or on a Dask
cluster, their rows written to sweep.csv and sweep.json, the Pareto front
of wall time against error drawn (``sphchannel sweep --help``; the user
guide, "Sweeps")."""

from __future__ import annotations

import contextlib
import csv
import json
import os
import signal
import subprocess
import sys
import threading
import uuid
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ._point import NOT_STARTED
from .progress import SweepProgress
from .settings import measures_schema, provenance
from .sweep_file import Point, Sweep, SweepError, load_sweep, point_id

__all__ = ["SweepError", "SweepInterrupted", "SweepResult", "load_sweep", "point_id", "sweep"]

#: Outcomes after which a point is not run again.
FINISHED = {"completed", "steady", "unstable"}
#: The columns of sweep.csv before the swept settings', and after them the
#: run's; then the measures' (measures.toml: sweep_columns, sweep_at).
LEADING_COLUMNS = ["id"]
RUN_COLUMNS = ["outcome", "message", "steps", "wall_seconds", "particle_steps_per_second"]
#: The columns of what the core chose where a setting may say 'auto' or 0,
#: with their keys in summary.json's "derived": the kernel, h / dx, the
#: columns stepped and whether shifting is on.
CHOSEN_COLUMNS = {"kernel_used": "kernel", "h_factor_used": "h_factor", "columns": "columns",
                  "shifting_used": "shifting"}


def result_columns() -> list[str]:
    """The columns of a row after the swept settings, but for those at each time."""
    return RUN_COLUMNS + list(CHOSEN_COLUMNS) + measures_schema()["sweep_columns"]


def is_at_column(key: str) -> bool:
    """A column of a measure at one output time (<measure>_at_<t>)."""
    return key.startswith(tuple(f"{m}_at_" for m in measures_schema()["sweep_at"]))


@dataclass
class SweepResult:
    """The rows of sweep.csv (one a point, in the file's order), and the
    points refused by the core (with --skip-invalid). After an interrupt,
    the rows are those of the points done and of those interrupted (outcome
    'interrupted'); ``not_started`` counts the points that never ran."""

    rows: list[dict[str, Any]]
    invalid: list[tuple[dict[str, Any], str]] = field(default_factory=list)
    out: Path | None = None
    not_started: int = 0


class SweepInterrupted(KeyboardInterrupt):
    """The sweep was stopped (Ctrl-C, SIGTERM or SIGHUP): the points that
    were running stopped with their checkpoints, the queued ones did not
    start, and sweep.csv lists the points done and the interrupted ones
    (``result``). Running the sweep again continues the interrupted points
    from their checkpoints and runs the rest."""

    def __init__(self, result: SweepResult, signal_name: str):
        super().__init__(signal_name)
        self.result = result
        self.signal = signal_name


def _threads_each(workers: int) -> int:
    return max(1, (os.cpu_count() or 1) // workers)


#: The point processes running on this machine's pool, so that an interrupt
#: of the sweep can stop them (each is in a session of its own, away from
#: the terminal's Ctrl-C, so that it gets one SIGINT, from the sweep).
_RUNNING: set[subprocess.Popen] = set()
_RUNNING_LOCK = threading.Lock()


def run_point(spec: dict) -> dict:
    """Run one point in a process of its own; the task of both engines.

    ``spec``: text, source, out (the point's folder), threads (the most a
    point may use: SPHCHANNEL_THREADS; the core picks within it), optional
    restart (a checkpoint to continue from). Returns {"outcome", "message",
    "summary"} (summary.json's content, or None).
    """
    env = dict(os.environ, SPHCHANNEL_THREADS=str(spec["threads"]))
    if spec.get("fixed_threads"):
        env["OMP_NUM_THREADS"] = str(spec["threads"])
    try:
        process = subprocess.Popen([sys.executable, "-m", "sphchannel._point"],
                                   stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                   stderr=subprocess.PIPE, text=True, env=env,
                                   start_new_session=True)
    except OSError as error:
        return {"outcome": "failed", "message": f"the point's process did not start ({error})",
                "summary": None}
    with _RUNNING_LOCK:
        _RUNNING.add(process)
    try:
        stdout, stderr = process.communicate(json.dumps(spec))
    finally:
        with _RUNNING_LOCK:
            _RUNNING.discard(process)
    if process.returncode == -signal.SIGINT:
        # The sweep's interrupt reached the process before Python could
        # catch it: the point never began.
        return {"outcome": NOT_STARTED, "message": "", "summary": None}
    if process.returncode != 0:
        why = (f"signal {-process.returncode}" if process.returncode < 0
               else f"exit status {process.returncode}")
        last = (stderr.strip().splitlines() or [""])[-1]
        return {"outcome": "failed", "message": f"the point's process died ({why}) {last}"
                .strip(), "summary": None}
    return json.loads(stdout.strip().splitlines()[-1])


def _interrupt_running() -> None:
    """SIGINT to every point process of this machine's pool: each stops its
    run with a checkpoint and its summary, and replies 'interrupted'."""
    with _RUNNING_LOCK:
        for process in _RUNNING:
            with contextlib.suppress(ProcessLookupError):
                process.send_signal(signal.SIGINT)


def _finished(folder: Path) -> dict | None:
    """The reply of a point already run to the end in folder, else None."""
    try:
        summary = json.loads((folder / "summary.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if summary.get("outcome") not in FINISHED:
        return None
    message = ""
    if summary["outcome"] == "unstable":
        try:
            message = json.loads((folder / "diagnosis.json").read_text())["message"]
        except (OSError, ValueError, KeyError):
            message = "unstable"
    return {"outcome": summary["outcome"], "message": message, "summary": summary}


def _checkpoint_of_interrupted(folder: Path) -> str | None:
    """The checkpoint of a point interrupted in folder (to continue it), else None."""
    try:
        summary = json.loads((folder / "summary.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    checkpoint = folder / "checkpoint.sphc"
    if summary.get("outcome") != "interrupted" or not checkpoint.exists():
        return None
    return str(checkpoint)


def _row(point: Point, reply: dict) -> dict[str, Any]:
    row: dict[str, Any] = {"id": point.id, **point.swept, "outcome": reply["outcome"],
                           "message": reply["message"]}
    summary = reply["summary"]
    snaps = summary["snapshots"] if summary else []
    row |= {"steps": summary["steps"] if summary else 0,
            "wall_seconds": summary["wall_seconds"] if summary else 0.0,
            "particle_steps_per_second": summary["particle_steps_per_second"] if summary
            else 0.0}
    if summary:
        row |= {column: summary["derived"][key] for column, key in CHOSEN_COLUMNS.items()}
    if snaps:
        for column in measures_schema()["sweep_columns"]:
            measure, _, aggregate = column.rpartition("_")
            values = [s[measure] for s in snaps if s.get(measure) is not None]
            if not values:
                continue                 # null in every snapshot: an empty cell
            value = max(values) if aggregate == "max" else snaps[-1][measure]
            if isinstance(value, list):
                if not value:
                    continue             # the body forces of a scene without a body
                value = json.dumps(value)    # [[F_x, F_y], ...] in one cell
            row[column] = value
        for s in snaps:   # by the output time asked for (t is the step's)
            for measure in measures_schema()["sweep_at"]:
                row[f"{measure}_at_{s['t_output']:g}"] = s[measure]
    return row


def sweep(path: str | Path, out: str | Path | None = None, workers: int | None = None,
          scheduler: str | None = None, threads: int | None = None, force: bool = False,
          skip_invalid: bool = False, quick: bool = False, quiet: bool = True,
          on_point: Callable[[dict], None] | None = None) -> SweepResult:
    """Run every point of a sweep file; write sweep.csv, sweep.json,
    pareto.png and each point's folder points/<id>/ under ``out``.

    Parameters
    ----------
    path : the sweep file.
    out : the results folder (default output/<sweep file name>).
    workers : points at once on the local pool (default: the file's
        ``workers``, else the number of cores); ignored with ``scheduler``.
    scheduler : a Dask scheduler's address (tcp://host:port): the points
        become tasks of that cluster (needs the ``dask`` extra).
    threads : OpenMP threads a point (default: cores / workers locally, 1 on
        Dask).
    force : run points again even when their folder holds a finished run.
    skip_invalid : run the valid points when some are refused (else raise).
    quiet : no progress output.
    on_point : called with each point's row as it finishes.

    Raises
    ------
    SweepError
        A bad sweep file, or points the core refuses (without skip_invalid).
    """
    plan = load_sweep(path, quick=quick)
    if plan.invalid and not skip_invalid:
        raise SweepError("; ".join(f"point {swept}: {message}" for swept, message
                                   in plan.invalid[:5])
                         + (f" (and {len(plan.invalid) - 5} more)" if len(plan.invalid) > 5
                            else "") + "; fix them or pass --skip-invalid")
    out = Path(out) if out is not None else Path("output") / plan.path.stem
    points_folder = out / "points"
    try:
        points_folder.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise SweepError(f"results folder {out} cannot be made ({error.strerror or error})") \
            from None
    if workers is None:
        workers = plan.workers or os.cpu_count() or 1
    fixed_threads = threads is not None
    if threads is None:
        threads = 1 if scheduler else _threads_each(workers)
    unique = list({p.id: p for p in plan.points}.values())
    replies: dict[str, dict] = {}
    todo = []
    for point in unique:
        previous = None if force else _finished(points_folder / point.id)
        if previous is not None:
            replies[point.id] = previous
        else:
            todo.append(point)
    progress = SweepProgress(len(unique), quiet, plan.columns)
    rows_by_id: dict[str, dict] = {}

    def record(point: Point, reply: dict, reused: bool) -> None:
        if reply["outcome"] == NOT_STARTED:
            return
        row = _row(point, reply)
        rows_by_id[point.id] = row
        progress.finished(row, reused)
        if on_point is not None:
            on_point(row)

    stopped = None
    try:
        for point in unique:
            if point.id in replies:
                record(point, replies[point.id], reused=True)
        specs = {}
        for p in todo:
            folder = points_folder / p.id
            specs[p.id] = {"text": p.case.text, "source": p.case.path,
                           "out": str(folder.resolve()), "threads": threads,
                           "fixed_threads": fixed_threads,
                           "restart": None if force else _checkpoint_of_interrupted(folder)}
        by_id = {p.id: p for p in todo}
        if scheduler:
            _run_on_dask(scheduler, specs, by_id, record, progress)
        else:
            _run_locally(workers, specs, by_id, record, progress)
    except _Stopped as stop:
        stopped = stop.signal
    finally:
        progress.close()
    rows = [rows_by_id[p.id] for p in unique if p.id in rows_by_id]
    try:
        # After an interrupt the figure waits for the rerun (drawing it
        # would delay the stop by the time matplotlib takes to load).
        _write_results(out, plan, rows, figure=stopped is None)
    except OSError as error:
        raise SweepError(f"results folder {out} cannot be written ({error.strerror or error})") \
            from None
    result = SweepResult(rows=rows, invalid=plan.invalid, out=out,
                         not_started=len(unique) - len(rows))
    if stopped is not None:
        raise SweepInterrupted(result, stopped)
    return result


class _Stopped(Exception):
    """An engine was interrupted, after it stopped its points."""

    def __init__(self, signal_name: str):
        super().__init__(signal_name)
        self.signal = signal_name


def _stop_name(error: KeyboardInterrupt) -> str:
    return getattr(error, "name", "") or "SIGINT"


def _run_locally(workers, specs, by_id, record, progress) -> None:
    pool = ThreadPoolExecutor(max_workers=workers)
    futures = {pool.submit(_started_then_run, spec, progress): point_id
               for point_id, spec in specs.items()}
    recorded: set = set()

    def take(future) -> None:
        recorded.add(future)
        record(by_id[futures[future]], future.result(), reused=False)

    try:
        for future in as_completed(futures):
            take(future)
    except KeyboardInterrupt as error:
        # Queued points do not start; running ones stop with a checkpoint
        # and reply 'interrupted' (their summaries are written).
        for future in futures:
            future.cancel()
        _interrupt_running()
        left = [f for f in futures if not f.cancelled() and f not in recorded]
        while left:
            try:
                for future in as_completed(left):
                    take(future)
            except KeyboardInterrupt:       # a further Ctrl-C asks them again
                _interrupt_running()
            left = [f for f in left if f not in recorded]
        raise _Stopped(_stop_name(error)) from None
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def _started_then_run(spec: dict, progress: SweepProgress) -> dict:
    progress.started()
    return run_point(spec)


def _run_on_dask(scheduler, specs, by_id, record, progress) -> None:
    try:
        from dask.distributed import Client
        from dask.distributed import as_completed as dask_completed
    except ImportError as error:
        raise SweepError("--scheduler needs Dask: pip install 'sphchannel[dask]'") from error
    try:
        client = Client(scheduler, timeout="10s")
    except (OSError, TimeoutError) as error:
        raise SweepError(f"scheduler {scheduler} cannot be reached ({error})") from error
    try:
        keys = list(specs)
        # A fresh key a task: a scheduler that ran this point before must
        # not hand back its old result.
        tag = uuid.uuid4().hex[:8]
        futures = client.map(run_point, [specs[k] for k in keys],
                             key=[f"sphchannel-point-{k}-{tag}" for k in keys], pure=False,
                             retries=0)
        ids = {future.key: point_id for future, point_id in zip(futures, keys)}
        for _ in futures:
            progress.started()
        try:
            for future in dask_completed(futures):
                try:
                    reply = future.result()
                except Exception as error:  # noqa: BLE001 - a worker lost, or any task error
                    reply = {"outcome": "failed", "message": f"on Dask: {error!r}",
                             "summary": None}
                record(by_id[ids[future.key]], reply, reused=False)
        except KeyboardInterrupt as error:
            # The queued tasks are cancelled; a point already running on a
            # worker runs on to its end there (Dask cannot stop it).
            client.cancel(futures)
            raise _Stopped(_stop_name(error)) from None
    finally:
        client.close()


def _write_results(out: Path, plan: Sweep, rows: list[dict], figure: bool = True) -> None:
    """sweep.csv, sweep.json and pareto.png (without figure: an old one
    removed), each under a temporary name renamed when complete."""
    shared_times = None
    for row in rows:
        times = {k for k in row if is_at_column(k)}
        shared_times = times if shared_times is None else shared_times & times
    at_columns = sorted(shared_times or set(), key=lambda k: (float(k.split("_at_")[1]), k))
    columns = LEADING_COLUMNS + plan.columns + result_columns() + at_columns
    part = out / "sweep.csv.part"
    with open(part, "w", newline="", encoding="utf-8") as stream:
        writer = csv.DictWriter(stream, fieldnames=columns, extrasaction="ignore")
        writer.writeheader()
        for row in rows:
            writer.writerow({k: _csv_value(row.get(k, "")) for k in columns})
    part.replace(out / "sweep.csv")
    document = {"sweep_file": str(plan.path), "sweep_text": plan.text, "machine": provenance(),
                "invalid": [{"point": swept, "message": message}
                            for swept, message in plan.invalid],
                "rows": rows}
    part = out / "sweep.json.part"
    part.write_text(json.dumps(document, indent=1, default=str) + "\n", encoding="utf-8")
    part.replace(out / "sweep.json")
    if figure:
        from .plots import plot_pareto

        plot_pareto(rows, plan.columns, out / "pareto.png", title=plan.path.name)
    else:
        (out / "pareto.png").unlink(missing_ok=True)


def _csv_value(value: Any) -> Any:
    return json.dumps(value) if isinstance(value, (list, dict)) else value
