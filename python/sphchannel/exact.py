"""The exact solution of start-up channel flow (Morris et al. 1997;
docs/physics.md, "Exact solution").

Evaluated by the Fortran core (``fortran/physics/sph_exact.f90``), the same
code the runs use for their error figures.
"""

from __future__ import annotations

import numpy as np

from . import _native
from .case import Case


def exact_velocity(case: Case, y: np.ndarray | float, t: np.ndarray | float) -> np.ndarray:
    """u(y, t) for the case's body force and wall speeds.

    ``y`` is measured from the bottom wall (walls at 0 and ``height``);
    the fluid is at rest at t = 0. ``y`` and ``t`` broadcast against each
    other (NumPy's rules): a profile at one time, the history of one
    height, or a grid.

    Examples
    --------
    Poiseuille flow at steady state peaks at V_ref = F height^2 / (8 nu)
    midway between the walls:

    >>> import sphchannel
    >>> case = sphchannel.load_case("poiseuille_re0.1")
    >>> u = exact_velocity(case, [0.0, 0.5e-3, 1e-3], t=50.0)
    >>> [abs(round(float(value), 9)) for value in u / case.derived["v_ref"]]
    [0.0, 1.0, 0.0]
    """
    y_b, t_b = np.broadcast_arrays(np.asarray(y, dtype=np.float64),
                                   np.asarray(t, dtype=np.float64))
    y_arr = np.ascontiguousarray(y_b).ravel()
    t_arr = np.ascontiguousarray(t_b).ravel()
    u, status, n_reply = _native.api.exact_profile(_native.encode(case.text), y_arr, t_arr)
    if status != _native.STATUS_OK:
        raise _native.refusal(status, n_reply)
    return u.reshape(y_b.shape) if y_b.ndim else u


def velocity_errors(case: Case, y: np.ndarray, u: np.ndarray, t: float) -> tuple[float, float]:
    """Relative (L2, Linf) errors of u(y) at time t, divided by V_ref
    (docs/physics.md, "Error norms")."""
    y_arr = np.ascontiguousarray(y, dtype=np.float64)
    u_arr = np.ascontiguousarray(u, dtype=np.float64)
    l2, linf, status, n_reply = _native.api.profile_errors(_native.encode(case.text), y_arr,
                                                            u_arr, float(t))
    if status != _native.STATUS_OK:
        raise _native.refusal(status, n_reply)
    return float(l2), float(linf)


def exact_wall_measures(case: Case, t: np.ndarray | float) -> dict[str, np.ndarray]:
    """The exact wall shear stresses ``tau_bottom``, ``tau_top`` [Pa] (rho0 nu
    du/dy at y = 0 and y = height) and the flow rate per unit depth
    ``flow_rate`` [m^2/s] at the times t (docs/physics.md, "Wall shear
    stress and flow rate")."""
    t_arr = np.ascontiguousarray(np.atleast_1d(t), dtype=np.float64).ravel()
    tau_bottom, tau_top, flow_rate, status, n_reply = _native.api.exact_wall_measures(
        _native.encode(case.text), t_arr)
    if status != _native.STATUS_OK:
        raise _native.refusal(status, n_reply)
    shape = np.shape(t)
    return {"tau_bottom": tau_bottom.reshape(shape), "tau_top": tau_top.reshape(shape),
            "flow_rate": flow_rate.reshape(shape)}
