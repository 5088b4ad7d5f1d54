"""Running a case: the core runs it (``fortran/run/sph_run.f90``, the driver the
executable uses too), this module steers it and collects the snapshots.

The core advances a run in chunks of bounded wall time, so that Python can
report progress between them; where a run is cut changes no number.
"""

from __future__ import annotations

import contextlib
import json
import signal as signals
import threading
import warnings
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import _native
from .case import Case, load_case
from .settings import measure_names

#: Wall time of one chunk of stepping [s].
CHUNK_SECONDS = 0.25



@dataclass(frozen=True)
class Snapshot:
    """The fluid particles at one output time (arrays of n_fluid)."""

    t: float
    step: int
    x: np.ndarray
    y: np.ndarray
    u: np.ndarray
    v: np.ndarray
    rho: np.ndarray
    p: np.ndarray


@dataclass(repr=False)
class Result:
    """What a run produced.

    ``measures`` holds one dict per snapshot, as in summary.json, with the
    measures of ``fortran/tables/measures.toml``
    (``sphchannel.settings.measures_schema()`` lists them with units and meanings): t, t_output,
    step, l2, linf (relative to V_ref, docs/physics.md), change, spread,
    the wall shear stresses and the flow rate with their exact values and
    errors, the kinetic energy; with a body, ``body_forces`` ([F_x, F_y] a
    body, N/m), ``drag_coefficient`` (K of a periodic array) and, between
    walls, ``wall_friction_bottom`` and ``wall_friction_top`` (N/m), the errors
    None (no exact solution). ``outcome`` is 'completed' or 'steady'
    ('unstable' on the result an :class:`UnstableRun` carries).
    ``wall_seconds`` counts the stepping, ``write_seconds`` the files,
    ``neighbour_builds`` the builds of the neighbour list (this run's);
    ``final_line`` is the timing line the command line prints;
    ``stepped_particles`` the particles the core stepped at the end;
    ``checkpoint`` the last checkpoint written (with ``out``); ``start_step``
    the step the run started from (a restart's checkpoint). ``warnings``
    holds the text of each warning; ``early_warning`` the numbers of the
    early warning of an x-varying mode (None if it was not given):
    rate_per_second, rate_nu_per_height2, and the time at which the spread
    of u along a row passed ``spread`` (1e-9 V_ref). (``errors`` was the
    name of ``measures`` until 0.2: it still works, with a
    DeprecationWarning, for one release.)
    """

    case: Case
    snapshots: list[Snapshot] = field(default_factory=list)
    measures: list[dict[str, float]] = field(default_factory=list)
    steps: int = 0
    wall_seconds: float = 0.0
    write_seconds: float = 0.0
    threads: int = 1
    neighbour_builds: int = 0
    outcome: str = "completed"
    out: Path | None = None
    final_line: str = ""
    checkpoint: Path | None = None
    restarted_from: Path | None = None
    start_step: int = 0
    warnings: list[str] = field(default_factory=list)
    early_warning: dict[str, float] | None = None
    stepped_particles: int = 0

    @property
    def errors(self) -> list[dict[str, float]]:
        """Deprecated: ``measures`` (it holds every measure, not only the errors)."""
        warnings.warn("Result.errors is now Result.measures (every measure of a snapshot, "
                      "not only the errors); errors goes in the next release",
                      DeprecationWarning, stacklevel=2)
        return self.measures

    @property
    def particle_steps_per_second(self) -> float:
        """Of this run only: the steps after its start (a restart's after its
        checkpoint), times the particles stepped, over the stepping's wall time."""
        steps = self.steps - self.start_step
        if steps <= 0:
            return 0.0
        return steps * self.stepped_particles / max(self.wall_seconds, 1e-9)

    def __repr__(self) -> str:
        times = [e["t"] for e in self.measures]
        shown = (f"{len(times)} output times {times[0]:g}..{times[-1]:g} s" if times
                 else "no output times")
        return (f"Result({self.case.name!r}, {self.case.derived['n_fluid']} fluid particles, "
                f"outcome={self.outcome!r}, {shown}, steps={self.steps})")


class UnstableRun(RuntimeError):
    """The run blew up. Carries the diagnosis (criterion, step, time,
    particle, x, y, u, v, rho, p, value, threshold, message), the last
    state that passed the checks and the result up to then."""

    def __init__(self, diagnosis: dict, last_good: Snapshot, result: Result):
        super().__init__(diagnosis["message"])
        self.diagnosis = diagnosis
        self.last_good = last_good
        self.result = result
        for key, value in diagnosis.items():
            setattr(self, key, value)


#: The signals that stop a run (Ctrl-C; StopSignal's, where a handler turns
#: them into one).
STOP_SIGNALS = {signals.SIGINT, signals.SIGTERM, signals.SIGHUP}


class RunInterrupted(KeyboardInterrupt):
    """The run was interrupted (Ctrl-C, or a signal the command line turns
    into a :class:`StopSignal`). With an output folder, the core wrote a
    checkpoint at the current step (``checkpoint``), the snapshots so far and
    summary.json (outcome 'interrupted', and ``signal``); ``run(case,
    restart=checkpoint)`` continues it, bit for bit."""

    def __init__(self, message: str, result: Result, signal: str = ""):
        super().__init__(message)
        self.message = message
        self.result = result
        self.checkpoint = result.checkpoint
        self.signal = signal


class StopSignal(KeyboardInterrupt):
    """Raised by a signal handler (the command line's, for SIGTERM and
    SIGHUP) to stop a run as Ctrl-C does; ``name`` is the signal's name,
    which the summary records."""

    def __init__(self, name: str):
        super().__init__(name)
        self.name = name


class OutputError(OSError):
    """A file of the run could not be written (the message says which and
    why); nothing half-written is left under its name."""


#: Called between chunks as progress(step, n_steps, result) and after each
#: snapshot as snapshot_done(snapshot, measures, line).
ProgressCallback = Callable[[int, int, Result], None]
SnapshotCallback = Callable[[Snapshot, dict, str], None]


class _Run:
    """One run in the core, by handle."""

    def __init__(self, case: Case, out: Path | None, restart: Path | None, front_end: str):
        handle, step, status, n_reply = _native.api.run_create(
            _native.encode(case.text), _native.encode(case.path),
            _native.encode(str(out) if out is not None else ""), _native.encode(front_end),
            _native.encode(str(restart) if restart is not None else ""), out is not None)
        if status != _native.STATUS_OK:
            raise _native.refusal(status, n_reply)
        self.handle = handle
        self.start_step = step
        self.dt = case.derived["dt"]

    def step(self, max_seconds: float) -> dict:
        _, _, n_reply = _native.api.run_step(self.handle, max_seconds)
        return json.loads(_native.reply(n_reply))

    def interrupt(self, signal: str = "") -> dict:
        _, n_reply = _native.api.run_interrupt(self.handle, _native.encode(signal))
        return json.loads(_native.reply(n_reply))

    def fluid(self, step: int, n_fluid: int) -> Snapshot:
        x, y, u, v, rho, p, status = _native.api.run_fluid(self.handle, n_fluid)
        if status != _native.STATUS_OK:
            raise RuntimeError("the core has no such run")
        return Snapshot(t=step * self.dt, step=step, x=x, y=y, u=u, v=v, rho=rho, p=p)

    def close(self) -> None:
        _native.api.run_free(self.handle)


def run(case: Case | str | Path, out: str | Path | None = None,
        restart: str | Path | None = None,
        snapshot_done: SnapshotCallback | None = None,
        progress: ProgressCallback | None = None,
        warning: Callable[[str], None] | None = None,
        chunk_seconds: float = CHUNK_SECONDS, front_end: str = "python",
        started: Callable[[], None] | None = None) -> Result:
    """Run a case from rest (or from a checkpoint) to t_end, or to steady
    state if steady_tol > 0.

    Parameters
    ----------
    case : Case, or a case file's path
        From :func:`sphchannel.load_case` (a path is loaded with it, without
        overrides).
    out : str or Path, optional
        Write the run's files there (summary.json, profiles.csv, the
        ParaView series, checkpoint.sphc, ...), as the command line does.
        Without it no file is written.
    restart : str or Path, optional
        A checkpoint to continue from; the case's settings must be the
        checkpoint's but for those a restart may change (t_end, the output
        settings, checkpoint_interval, steady_tol, skin_factor and the
        blow-up settings; :func:`sphchannel.load_restart` makes the case of a
        checkpoint). Default: the checkpoint the case was read from
        (``case.checkpoint``), else none (from rest). With ``out``, the files
        continue the record of the checkpoint's run, from t = 0.
    snapshot_done : callable, optional
        Called as ``snapshot_done(snapshot, measures, line)`` after each output
        time; ``line`` is what the command line prints for it.
    progress : callable, optional
        Called as ``progress(step, n_steps, result)`` after each chunk of
        stepping (about ``chunk_seconds`` of wall time).
    warning : callable, optional
        Called with the text of a warning the core raises during the run
        (the early warning of an x-varying mode); result.warnings keeps them.
    started : callable, optional
        Called once the core has accepted the run (its output folder made,
        a restart's checkpoint checked), before the first step: the command
        line prints the case's report there, after any refusal.

    Raises
    ------
    UnstableRun
        When a blow-up check fails (see ``fortran/physics/sph_stability.f90``).
    RunInterrupted
        On Ctrl-C (a KeyboardInterrupt, or a :class:`StopSignal`), after the
        core has written a checkpoint and the summary (with ``out``).
    OutputError
        When a file cannot be written (a full disk, say).
    CaseError
        When the output folder cannot be made or written, or the checkpoint
        cannot be read or does not match the case.

    Examples
    --------
    >>> import sphchannel
    >>> case = sphchannel.load_case("couette_re0.1", nx=20, ny=40, t_end=0.1,
    ...                             output_times=[0.01, 0.1])
    >>> result = sphchannel.run(case)
    >>> [round(e["t"], 6) for e in result.measures]
    [0.01, 0.1]
    >>> result.measures[-1]["l2"] < 0.002      # L2 error over V_ref, against the exact solution
    True
    """
    if isinstance(case, (str, Path)):
        case = load_case(case)
    elif not isinstance(case, Case):
        raise TypeError(f"run() takes a Case (sphchannel.load_case) or a case file's path, "
                        f"not {type(case).__name__}")
    out_path = Path(out) if out is not None else None
    if restart is None and case.checkpoint:
        restart = case.checkpoint     # the case of a checkpoint continues it
    restart_path = Path(restart) if restart is not None else None
    result = Result(case=case, out=out_path, restarted_from=restart_path)
    # Ctrl-C and the stop signals only note their name while the run is in
    # the core's hands (stop_noting): the loop below takes it once the reply
    # in hand is fully recorded (no snapshot half taken), and the core stops
    # the run where it is. A stop while the core sets the run up (its output
    # files already open) is taken at the first reply: the run ends at its
    # first step with a checkpoint, like any stop, and leaves no .part file.
    stop: list[str] = []
    with stop_noting(stop):
        core = _Run(case, out_path, restart_path, front_end)
        try:
            if started is not None:
                started()
            result.start_step = result.steps = core.start_step
            n_steps = case.derived["n_steps"]
            while True:
                try:
                    # A second stop only asks again.
                    reply = core.step(chunk_seconds) if not stop else core.interrupt(stop[0])
                    if _take(reply, core, result, n_steps, snapshot_done, progress, warning,
                             stop[0] if stop else ""):
                        return result
                except KeyboardInterrupt as error:
                    # Off the main thread (no handler of ours), or from a callback.
                    if isinstance(error, RunInterrupted):
                        raise
                    if not stop:
                        stop.append(error.name if isinstance(error, StopSignal) else "SIGINT")
        finally:
            core.close()


@contextlib.contextmanager
def stop_noting(stop: list[str]) -> Iterator[None]:
    """Within it, Ctrl-C and the stop signals (STOP_SIGNALS) append their
    name to stop instead of raising (once: a second adds nothing); the
    handlers before are restored on leaving. Off the main thread, where
    Python runs no signal handler, it changes nothing."""
    def note(number: int, frame: object) -> None:
        if not stop:
            stop.append(signals.Signals(number).name)

    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {number: signals.signal(number, note) for number in STOP_SIGNALS}
    try:
        yield
    finally:
        for number, old in previous.items():
            signals.signal(number, old)


@contextlib.contextmanager
def stop_signals_stop_runs() -> Iterator[None]:
    """SIGTERM and SIGHUP raise :class:`StopSignal` (a KeyboardInterrupt,
    as Ctrl-C raises) outside a run too (while the figures are drawn, or
    between the points of a sweep), so that a program stops with its
    files; the handlers before are restored on leaving."""
    def handler(number: int, frame: object) -> None:
        raise StopSignal(signals.Signals(number).name)

    previous = {number: signals.signal(number, handler)
                for number in (signals.SIGTERM, signals.SIGHUP)}
    try:
        yield
    finally:
        for number, old in previous.items():
            signals.signal(number, old)


def exit_status(name: str) -> int:
    """128 + the number of the signal of that name (130 for Ctrl-C), as a
    shell reports a process the signal killed; the signals that stop a run
    are STOP_SIGNALS."""
    return 128 + int(getattr(signals, name or "SIGINT"))


def _take(reply: dict, core: _Run, result: Result, n_steps: int,
          snapshot_done: SnapshotCallback | None, progress: ProgressCallback | None,
          warning: Callable[[str], None] | None, signal: str) -> bool:
    """Records what the core replied; True when the run is over."""
    result.steps = reply["steps"]
    result.wall_seconds = reply["wall_seconds"]
    result.write_seconds = reply["write_seconds"]
    result.threads = reply["threads"]
    result.neighbour_builds = reply["neighbour_builds"]
    result.stepped_particles = reply["n_stepped"]
    result.checkpoint = Path(reply["checkpoint"]) if reply["checkpoint"] else None
    event = reply["event"]
    result.early_warning = reply["early_warning"]
    for text in filter(None, reply["warning"].split("\n")):
        result.warnings.append(text)
        if warning is not None:
            warning(text)
    if event == "chunk":
        if progress is not None:
            progress(result.steps, n_steps, result)
    elif event == "snapshot":
        snap = core.fluid(reply["step"], reply["n_fluid"])
        measures = {k: reply[k] for k in measure_names()}
        result.snapshots.append(snap)
        result.measures.append(measures)
        if progress is not None:
            progress(result.steps, n_steps, result)
        if snapshot_done is not None:
            snapshot_done(snap, measures, reply["line"])
    elif event == "finished":
        result.outcome = reply["outcome"]
        result.final_line = reply["line"]
        return True
    elif event == "unstable":
        # The core keeps the last state that passed the checks.
        result.outcome = "unstable"
        raise UnstableRun(reply["diagnosis"], core.fluid(reply["steps"], reply["n_fluid"]),
                          result)
    elif event == "interrupted":
        result.outcome = "interrupted"
        raise RunInterrupted(reply["line"], result, signal)
    else:
        raise OutputError(reply["line"])
    return False
