"""Parameter sweeps: the points of a TOML sweep file, run on a local pool of
processes or on a Dask cluster (``sphchannel sweep --help``; README,
"Sweeps").

A sweep file names a case and the settings to vary::

    case = "poiseuille_re0.1.nml"     # relative to the sweep file, or a shipped case
    workers = 2                       # optional; --workers wins
    [set]                             # overrides for every point
    t_end = 0.1
    [grid]                            # the Cartesian product of these lists
    kernel = ["quintic", "wendland"]
    resolution = [0.5, 1, 2]          # a factor on the case's nx and ny
    [[points]]                        # and/or explicit points, each a table
    label = "wide kernel"             # optional: a name, a column of sweep.csv
    h_factor = 1.3
    [quick]                           # overrides with --quick
    t_end = 0.01

Every point is ``set``, then one combination of the grid, then one of the
``points`` (the product of the two when both are given); ``case`` and
``label`` may also be grid axes or a point's keys. Each is validated by the core before any
runs. A point's id is a hash of its validated settings (the output folder
left out), so a sweep started again skips what it has done.
"""

from __future__ import annotations

import contextlib
import hashlib
import itertools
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
from .case import Case, CaseError, load_case
from .settings import measures_schema

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

#: Top-level keys of a sweep file.
SWEEP_KEYS = {"case", "workers", "set", "grid", "points", "quick"}
#: Outcomes after which a point is not run again.
FINISHED = {"completed", "steady", "unstable"}
#: The columns of sweep.csv before the swept settings', and after them the
#: run's; then the measures' (measures.toml: sweep_columns, sweep_at).
LEADING_COLUMNS = ["id"]
RUN_COLUMNS = ["outcome", "message", "steps", "wall_seconds", "particle_steps_per_second"]


def result_columns() -> list[str]:
    """The columns of a row after the swept settings, but for those at each time."""
    return RUN_COLUMNS + measures_schema()["sweep_columns"]


def is_at_column(key: str) -> bool:
    """A column of a measure at one output time (<measure>_at_<t>)."""
    return key.startswith(tuple(f"{m}_at_" for m in measures_schema()["sweep_at"]))


class SweepError(ValueError):
    """A sweep file or one of its points was rejected, or its results folder
    cannot be written; the message says what."""


@dataclass(frozen=True)
class Point:
    """One validated point: its id, the settings it sets (the sweep's
    columns) and the case the core made of them."""

    id: str
    swept: dict[str, Any]
    case: Case


@dataclass
class Sweep:
    """A sweep file read and every point validated."""

    path: Path
    text: str
    points: list[Point]
    invalid: list[tuple[dict[str, Any], str]]
    workers: int | None
    columns: list[str]                       # the swept settings, in file order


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


def point_id(case: Case) -> str:
    """12 hex digits of the SHA-256 of the canonical settings, the output
    folder left out."""
    text = "".join(line + "\n" for line in case.text.splitlines()
                   if not line.startswith("output_dir="))
    return hashlib.sha256(text.encode()).hexdigest()[:12]


def _as_list(name: str, value: Any) -> list:
    if not isinstance(value, list) or not value:
        raise SweepError(f"grid.{name} = {value!r} is not accepted: expected a non-empty list")
    return value


def load_sweep(path: str | Path, quick: bool = False) -> Sweep:
    """Read a sweep file and validate every point with the core.

    Raises
    ------
    SweepError
        For a file that cannot be read or parsed, or a key it does not know.
        Points the core refuses are listed in ``Sweep.invalid``.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
        data = tomllib.loads(text)
    except OSError as error:
        raise SweepError(f"sweep file {path} cannot be read ({error.strerror or error})") \
            from error
    except tomllib.TOMLDecodeError as error:
        raise SweepError(f"sweep file {path} is not valid TOML: {error}") from error
    unknown = sorted(set(data) - SWEEP_KEYS)
    if unknown:
        raise SweepError(f"sweep file {path}: key {unknown[0]} is not accepted: expected "
                         + ", ".join(sorted(SWEEP_KEYS)))
    for name in ("set", "grid", "quick"):
        if not isinstance(data.get(name, {}), dict):
            raise SweepError(f"sweep file {path}: {name} must be a table")
    workers = data.get("workers")
    if workers is not None and (not isinstance(workers, int) or workers < 1):
        raise SweepError(f"sweep file {path}: workers = {workers!r} is not accepted: "
                         "expected an integer >= 1")
    explicit = data.get("points", [{}])
    if not isinstance(explicit, list) or not all(isinstance(p, dict) for p in explicit):
        raise SweepError(f"sweep file {path}: points must be an array of tables ([[points]])")
    grid = {name: _as_list(name, values) for name, values in data.get("grid", {}).items()}
    base = dict(data.get("set", {}))
    quick_settings = dict(data.get("quick", {})) if quick else {}
    if "case" not in data and "case" not in grid and not all("case" in p for p in explicit):
        raise SweepError(f"sweep file {path}: case is missing: expected the case file to sweep")
    combos = [dict(zip(grid, values)) for values in itertools.product(*grid.values())]
    columns = list(dict.fromkeys([*grid, *(k for p in explicit for k in p)]))
    points, invalid = [], []
    for combo, extra in itertools.product(combos, explicit):
        swept = combo | extra
        # --quick's overrides win: they shorten every point alike.
        settings = base | swept | quick_settings
        case_file = settings.pop("case", data.get("case"))
        settings.pop("label", None)            # a name for the point, not a setting
        try:
            case = _point_case(path.parent, case_file, settings)
        except CaseError as error:
            invalid.append((swept, str(error)))
            continue
        points.append(Point(id=point_id(case), swept=swept, case=case))
    return Sweep(path=path, text=text, points=points, invalid=invalid, workers=workers,
                 columns=columns)


def _point_case(folder: Path, case_file: Any, settings: dict) -> Case:
    if not isinstance(case_file, str):
        raise CaseError(f"case = {case_file!r} is not accepted: expected a case file name")
    local = folder / case_file
    source = local if local.exists() else case_file       # else a shipped case
    resolution = settings.pop("resolution", None)
    if resolution is not None:
        # A factor on nx and ny (the case's, or the point's own), so that
        # the particles stay square.
        base = load_case(source, **{k: v for k, v in settings.items()
                                    if k in ("nx", "ny", "length", "height")})
        if not isinstance(resolution, (int, float)) or isinstance(resolution, bool) \
                or resolution <= 0:
            raise CaseError(f"setting resolution = {resolution!r} is not accepted: "
                            "expected a factor > 0 on nx and ny")
        for name in ("nx", "ny"):
            scaled = base.settings[name] * resolution
            if abs(scaled - round(scaled)) > 1e-9 or round(scaled) < 1:
                raise CaseError(f"setting resolution = {resolution!r} is not accepted: "
                                f"{name} = {base.settings[name]} x {resolution} = {scaled:g} "
                                "is not a whole number of particles")
            settings[name] = round(scaled)
    return load_case(source, **settings)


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
    if snaps:
        for column in measures_schema()["sweep_columns"]:
            measure, _, aggregate = column.rpartition("_")
            values = [s[measure] for s in snaps if s.get(measure) is not None]
            if not values:
                continue                 # null in every snapshot: an empty cell
            row[column] = max(values) if aggregate == "max" else snaps[-1][measure]
        for s in snaps:   # by the output time asked for (t is the step's)
            for measure in measures_schema()["sweep_at"]:
                row[f"{measure}_at_{s['t_output']:g}"] = s[measure]
    return row


class _Progress:
    """A bar over the points on a terminal, else a line a point."""

    def __init__(self, total: int, quiet: bool):
        self.total, self.quiet = total, quiet
        self.done = self.failed = self.running = 0
        self.lock = threading.Lock()
        self.bar = None
        if not quiet and sys.stderr.isatty():
            from tqdm import tqdm

            self.bar = tqdm(total=total, unit="point", file=sys.stderr, ncols=100)

    def started(self) -> None:
        with self.lock:
            self.running += 1
            self._show()

    def finished(self, row: dict, reused: bool) -> None:
        with self.lock:
            self.running -= 0 if reused else 1
            self.done += 1
            self.failed += row["outcome"] == "failed"
            if self.bar is not None:
                self.bar.update(1)
                self._show()
            elif not self.quiet:
                swept = " ".join(f"{k}={v}" for k, v in row.items()
                                 if k not in ("id", *result_columns()) and not is_at_column(k))
                error = f"  L2 max {100 * row['l2_max']:.4f} %" if "l2_max" in row else ""
                note = " (done before)" if reused else ""
                print(f"[{self.done}/{self.total}] {row['id']} {swept}: {row['outcome']}"
                      f"{error}{note} {row['message']}".rstrip(), file=sys.stderr, flush=True)

    def _show(self) -> None:
        if self.bar is not None:
            self.bar.set_postfix_str(f"failed {self.failed}, running {self.running}")

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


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
    progress = _Progress(len(unique), quiet)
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


def _started_then_run(spec: dict, progress: _Progress) -> dict:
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
    import csv

    from .settings import provenance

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
        plot_pareto(rows, plan.columns, out / "pareto.png", title=plan.path.name)
    else:
        (out / "pareto.png").unlink(missing_ok=True)


def _csv_value(value: Any) -> Any:
    return json.dumps(value) if isinstance(value, (list, dict)) else value


def pareto_front(rows: list[dict], error: str = "l2_max") -> list[dict]:
    """The points no other beats in both wall time and error, fastest first."""
    done = sorted((r for r in rows if r["outcome"] in ("completed", "steady") and error in r),
                  key=lambda r: (r["wall_seconds"], r[error]))
    front, best = [], float("inf")
    for row in done:
        if row[error] < best:
            front.append(row)
            best = row[error]
    return front


def _point_text(row: dict, columns: list[str]) -> str:
    """The settings that tell a point apart, a case file by its name."""
    parts = []
    for key in columns:
        if key not in row:
            continue
        value = row[key]
        if key == "case" and isinstance(value, str):
            value = Path(value).stem
        parts.append(str(value) if key == "label" else f"{key}={value}")
    return ", ".join(parts)


def plot_pareto(rows: list[dict], columns: list[str], path: Path,
                error: str = "l2_max", title: str = "") -> None:
    """Wall time against error, every finished point, the front joined and
    numbered, its points' settings listed below the axes."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import LogLocator, NullFormatter

    done = [r for r in rows if r["outcome"] in ("completed", "steady") and error in r]
    front = pareto_front(rows, error) if done else []
    # Only the settings that vary between the points name them.
    varying = [k for k in columns if len({json.dumps(r.get(k), default=str) for r in rows}) > 1]
    legend_lines = [f"{n}: {_point_text(r, varying)}" for n, r in enumerate(front, 1)]
    height = 5 + 0.16 * len(legend_lines)
    fig = plt.figure(figsize=(7.5, height))
    bottom = (0.16 * len(legend_lines) + 0.7) / height
    ax = fig.add_axes((0.14, bottom + 0.04, 0.82, 0.86 - bottom - 0.04))
    if done:
        ax.scatter([r["wall_seconds"] for r in done], [100 * r[error] for r in done], s=18,
                   color="0.55", label="points")
        ax.plot([r["wall_seconds"] for r in front], [100 * r[error] for r in front], "o-",
                color="C3", ms=6, label="Pareto front")
        for n, r in enumerate(front, 1):
            ax.annotate(str(n), (r["wall_seconds"], 100 * r[error]), fontsize=7,
                        xytext=(4, 3), textcoords="offset points", color="C3")
        ax.set_xscale("log")
        ax.set_yscale("log")
        # Labels on the decades only: a narrow range would print its minor
        # ticks over each other.
        for axis in (ax.xaxis, ax.yaxis):
            axis.set_minor_formatter(NullFormatter())
            axis.set_major_locator(LogLocator(base=10, numticks=8))
        ax.legend(fontsize=8)
    ax.set_xlabel("wall time of the stepping [s]")
    ax.set_ylabel(f"{error.replace('_', ' ')} [% of V_ref]")
    ax.grid(True, which="both", alpha=0.3)
    ax.set_title(f"{title or 'sweep'}: {len(done)} points finished", fontsize=10)
    fig.text(0.02, 0.01, "\n".join(legend_lines), fontsize=6.5, va="bottom", ha="left",
             family="monospace")
    part = path.with_name(path.stem + ".part.png")
    fig.savefig(part, dpi=120)
    plt.close(fig)
    part.replace(path)
