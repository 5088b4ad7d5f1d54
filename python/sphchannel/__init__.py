"""sphchannel: weakly compressible SPH for viscous channel flow.

A Fortran core (neighbour search, kernels, virtual wall particles,
continuity, pressure gradient, Morris viscosity, equation of state, time
stepping) wrapped with f2py; this package reads case files through it,
runs cases, and writes and plots the results.

>>> import sphchannel
>>> case = sphchannel.load_case("cases/poiseuille_re0.1.nml", nx=20, ny=40, t_end=0.1)
>>> result = sphchannel.run(case)
>>> result.errors[-1]["l2"]          # relative L2 error against the exact solution
"""

from .case import Case, CaseError, load_case
from .exact import exact_velocity, velocity_errors
from .runner import Result, Snapshot, UnstableRun, output_steps, run

__all__ = [
    "Case", "CaseError", "Result", "Snapshot", "UnstableRun", "exact_velocity",
    "load_case", "output_steps", "run", "velocity_errors",
]
