"""sphchannel: weakly compressible SPH for viscous channel flow.

A Fortran core (neighbour search, kernels, virtual wall particles,
continuity, pressure gradient, Morris viscosity, equation of state, time
stepping, the run driver and the writers of every output file) wrapped with
f2py; this package loads cases through it, runs them, and plots.

>>> import sphchannel
>>> case = sphchannel.load_case("poiseuille_re0.1", nx=20, ny=40, t_end=0.1)
>>> result = sphchannel.run(case)
>>> result.measures[-1]["l2"] < 0.002      # relative L2 error against the exact solution
True
"""

from .case import Case, CaseError, load_case, load_restart
from .exact import exact_velocity, exact_wall_measures, velocity_errors
from .output import OutputFolderError, load_output
from .plots import plot
from .runner import OutputError, Result, RunInterrupted, Snapshot, StopSignal, UnstableRun, run
from .settings import provenance
from .sweep import SweepError, SweepInterrupted, SweepResult, load_sweep, sweep

#: The version meson's project() declares, as the core was built with it.
__version__: str = provenance()["version"]

__all__ = [
    "Case", "CaseError", "OutputError", "OutputFolderError", "Result", "RunInterrupted",
    "Snapshot", "StopSignal", "SweepError", "SweepInterrupted", "SweepResult", "UnstableRun",
    "exact_velocity", "exact_wall_measures", "load_case", "load_output", "load_restart",
    "load_sweep", "plot", "provenance", "run", "sweep", "velocity_errors",
]
