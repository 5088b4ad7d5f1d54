"""Running a case: the state arrays live here, the stepping in Fortran.

The caller (this module) owns every particle array and passes them to the
core's ``advance`` once per output time, so two runs can share a process.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from . import _core
from .case import Case, CaseError, _text
from .exact import exact_velocity, velocity_errors

_api = _core.sph_api

#: Status codes of the core's API.
STATUS_OK, STATUS_BAD_INPUT, STATUS_UNSTABLE = 0, 2, 3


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


@dataclass
class Result:
    """What a run produced.

    ``errors`` holds one dict per snapshot: t, step, l2, linf (relative to
    V_ref, PHYSICS.md) and change (max velocity change over the interval
    before it, over V_ref). ``outcome`` is 'completed' or 'steady'.
    """

    case: Case
    snapshots: list[Snapshot] = field(default_factory=list)
    errors: list[dict[str, float]] = field(default_factory=list)
    steps: int = 0
    wall_seconds: float = 0.0
    rebuilds: int = 0
    outcome: str = "completed"

    @property
    def particle_steps_per_second(self) -> float:
        return self.steps * self.case.derived["n_total"] / max(self.wall_seconds, 1e-9)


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


class _State:
    """The particle arrays of one run (fluid first, then virtual particles)."""

    def __init__(self, case: Case):
        n = case.derived["n_total"]
        self.n_fluid = case.derived["n_fluid"]
        self.arrays = {name: np.zeros(n) for name in
                       ("x", "y", "u", "v", "rho", "p", "mass", "drho", "ax", "ay")}
        self.kind = np.zeros(n, dtype=np.int32)
        self.step = np.array(0, dtype=np.int32)
        a = self.arrays
        status, message = _api.initial_state(*case.spec, a["x"], a["y"], a["u"], a["v"],
                                             a["rho"], a["p"], a["mass"], self.kind)
        if status != STATUS_OK:
            raise CaseError(_text(message))

    def advance(self, case: Case, target_step: int) -> tuple[int, str, float, int]:
        a = self.arrays
        status, message, diagnosis, change, rebuilds = _api.advance(
            *case.spec, a["x"], a["y"], a["u"], a["v"], a["rho"], a["p"], a["mass"],
            self.kind, a["drho"], a["ax"], a["ay"], self.step, target_step)
        if status == STATUS_BAD_INPUT:
            raise CaseError(_text(message))
        return status, _text(diagnosis), float(change), int(rebuilds)

    def snapshot(self, case: Case) -> Snapshot:
        nf = self.n_fluid
        step = int(self.step)
        return Snapshot(t=step * case.derived["dt"], step=step,
                        **{k: self.arrays[k][:nf].copy()
                           for k in ("x", "y", "u", "v", "rho", "p")})


def output_steps(case: Case) -> list[int]:
    """The steps at which a run takes snapshots (the last is t_end)."""
    n_max = 64 + int(case.settings["t_end"] / case.settings["output_interval"]) + 2
    steps, n_out, status, message = _api.output_steps(*case.spec, n_max)
    if status != STATUS_OK:
        raise CaseError(_text(message))
    return [int(s) for s in steps[:n_out]]


def run(case: Case, progress: Callable[[Snapshot, dict], None] | None = None) -> Result:
    """Run a case from rest to t_end (or to steady state, if steady_tol > 0).

    Parameters
    ----------
    case : Case
        From :func:`sphchannel.load_case`.
    progress : callable, optional
        Called as ``progress(snapshot, errors)`` after each output time.

    Raises
    ------
    UnstableRun
        When a blow-up check fails (see ``fortran/sph_stability.f90``).
    """
    state = _State(case)
    result = Result(case=case)
    steady_tol = case.settings["steady_tol"]
    schedule = output_steps(case)
    start = time.perf_counter()
    for k, target in enumerate(schedule):
        status, diagnosis, change, rebuilds = state.advance(case, target)
        result.wall_seconds = time.perf_counter() - start
        result.steps = int(state.step)
        result.rebuilds += rebuilds
        if status == STATUS_UNSTABLE:
            raise UnstableRun(json.loads(diagnosis), state.snapshot(case), result)
        snap = state.snapshot(case)
        l2, linf = velocity_errors(case, snap.y, snap.u, snap.t)
        errors = {"t": snap.t, "step": snap.step, "l2": l2, "linf": linf, "change": change}
        result.snapshots.append(snap)
        result.errors.append(errors)
        if progress is not None:
            progress(snap, errors)
        if steady_tol > 0 and change < steady_tol and k < len(schedule) - 1:
            result.outcome = "steady"
            break
    return result


def exact_profile(case: Case, snap: Snapshot) -> np.ndarray:
    """The exact u at the snapshot's particles."""
    return exact_velocity(case, snap.y, snap.t)
