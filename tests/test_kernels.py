"""The kernels' moments by quadrature, as PySPH checks them: W integrates to
1 and the gradient's first moment is -1 (int x dW/dx dA = -1); the second
moment (the kernel's width) matches the closed form of each kernel's formula.
Also the table the force loops read, and Morris's
lattice sums quoted in docs/physics.md."""

import itertools

import numpy as np
import pytest
from sphchannel import _core, load_case

KERNELS = {"quintic": 3.0, "cubic": 2.0, "wendland": 2.0}


def kernel(name, h, r):
    w, f, status = _core.sph_api.kernel(name, h, np.ascontiguousarray(r, dtype=float))
    assert status == 0
    return w, f


def radial_nodes(support, n=4000):
    """Gauss-Legendre nodes on [0, support] split at the spline knots, so
    the piecewise polynomials are integrated exactly (to rounding)."""
    edges = np.arange(0.0, support + 0.5, 1.0)
    x, wts = np.polynomial.legendre.leggauss(12)
    r, weight = [], []
    for a, b in itertools.pairwise(edges):
        r.append(0.5 * (b - a) * x + 0.5 * (a + b))
        weight.append(0.5 * (b - a) * wts)
    return np.concatenate(r), np.concatenate(weight)


@pytest.mark.parametrize("name", KERNELS)
@pytest.mark.parametrize("h", [1.0, 1.375e-5])
def test_kernel_integrates_to_one_and_gradient_moment_is_minus_one(name, h):
    q, wq = radial_nodes(KERNELS[name])
    r, wr = q * h, wq * h
    w, f = kernel(name, h, r)
    # Rounding only: Gauss-Legendre of order 12 is exact on each polynomial piece.
    assert 2 * np.pi * np.sum(w * r * wr) == pytest.approx(1.0, abs=1e-12)
    # int x (x F) dA = pi int r^3 F dr
    assert np.pi * np.sum(r**3 * f * wr) == pytest.approx(-1.0, abs=1e-12)


#: The kernels as the literature writes them, W(q) h^2 with q = r / h, as
#: (normalisation, [(power, coefficient, knot)]) of sum c (knot - q)_+^p, and
#: Wendland's (1 - q/2)_+^4 (2q + 1) written out the same way below.
SPLINES = {
    "quintic": (7 / (478 * np.pi), [(5, 1.0, 3.0), (5, -6.0, 2.0), (5, 15.0, 1.0)]),
    "cubic": (10 / (7 * np.pi) / 4, [(3, 1.0, 2.0), (3, -4.0, 1.0)]),
}


def second_moment_closed_form(name):
    """int r^2 W dA / h^2, by exact polynomial integration of the formula."""
    from numpy.polynomial import Polynomial as P

    q = P([0.0, 1.0])
    if name == "wendland":
        w = (7 / (4 * np.pi)) * (1 - q / 2) ** 4 * (2 * q + 1)
        integrand = (2 * np.pi * q**3 * w).integ()
        return integrand(2.0) - integrand(0.0)
    sigma, terms = SPLINES[name]
    total = 0.0
    for power, coefficient, knot in terms:
        integrand = (2 * np.pi * sigma * coefficient * q**3 * (knot - q) ** power).integ()
        total += integrand(knot) - integrand(0.0)
    return total


@pytest.mark.parametrize("name", KERNELS)
@pytest.mark.parametrize("h", [1.0, 1.375e-5])
def test_kernel_width_matches_the_closed_form_and_support_is_compact(name, h):
    # The second moment int r^2 W dA = h^2 * (a number of the kernel's
    # shape): it fails for a wrong exponent, knot or coefficient even where
    # the normalisation holds. Gauss-Legendre of order 12 on each piece is
    # exact for these polynomials, to rounding.
    q, wq = radial_nodes(KERNELS[name])
    r, wr = q * h, wq * h
    w, _ = kernel(name, h, r)
    moment = 2 * np.pi * np.sum(w * r**3 * wr)
    assert moment == pytest.approx(h * h * second_moment_closed_form(name), rel=1e-12)
    support = KERNELS[name] * h
    w_out, f_out = kernel(name, h, np.array([support * 1.001, support * 1.01, 10 * support]))
    assert np.all(w_out == 0) and np.all(f_out == 0)


def test_quintic_peak_matches_the_normalisation_constant():
    # W(0) = 7 / (478 pi h^2) (3^5 - 6 * 2^5 + 15) exactly; also checks that
    # doubles cross the f2py boundary unchanged (the real(dp) -> float trap).
    h = 1.375e-5
    w, _ = kernel("quintic", h, np.array([0.0]))
    assert w[0] == pytest.approx(7 / (478 * np.pi * h * h) * 66, rel=1e-15)


@pytest.mark.parametrize("name", ["gaussian", "auto"])
def test_unknown_kernel_is_refused(name):
    # 'auto' is the case's rule for choosing a kernel, not a kernel.
    _, _, status = _core.sph_api.kernel(name, 1.0, np.array([0.5]))
    assert status == 2
    *_, status = _core.sph_api.kernel_table(name, 1.0, 0.01, np.array([0.5]))
    assert status == 2


@pytest.mark.parametrize(("kernel_name", "h_factor", "eta_factor", "expected"), [
    # docs/physics.md, "Lattice sums": Morris's operator on u = y^2 over the exact Laplacian.
    ("quintic", 1.1, 0.1, 0.9922),
    ("quintic", 1.1, 0.01, 0.9994),
    ("quintic", 1.1, 0.0, 0.9995),
    ("quintic", 1.0, 0.1, 0.9940),
    ("quintic", 1.0, 0.01, 1.0007),
    ("quintic", 1.0, 0.0, 1.0008),
])
def test_viscous_lattice_sum_matches_physics_notes(kernel_name, h_factor, eta_factor, expected):
    case = load_case(None, kernel=kernel_name, h_factor=h_factor, eta_factor=eta_factor,
                     body_force=8e-4)
    # The notes quote four decimals.
    assert case.derived["viscous_lattice_sum"] == pytest.approx(expected, abs=6e-5)


@pytest.mark.parametrize("name", KERNELS)
def test_force_table_matches_the_exact_kernel(name):
    # The force loops read W, F and G = r^2 F / (r^2 + eta^2) from a table in
    # r^2 with linear interpolation; it must stay within 1e-7 of each
    # function's peak (measured: 4e-8 at worst) so that it changes no result
    # at the 1e-4 level. From r = 0.3 h: closer pairs (0.33 dx at h = 1.1 dx)
    # do not occur in a sound particle distribution, and there F and G vary
    # like sqrt(r^2), which the table follows to only 1e-4.
    h, eta_factor = 1.375e-5, 0.01
    r = np.linspace(0.3, KERNELS[name] * 1.1, 3001) * h
    w_exact, f_exact = kernel(name, h, r)
    g_exact = r**2 * f_exact / (r**2 + (eta_factor * h) ** 2)
    w, f, g, status = _core.sph_api.kernel_table(name, h, eta_factor, r)
    assert status == 0
    for table, exact in ((w, w_exact), (f, f_exact), (g, g_exact)):
        assert np.max(np.abs(table - exact)) <= 1e-7 * np.max(np.abs(exact))
    assert np.all(w[r >= KERNELS[name] * h] == 0) and np.all(f[r >= KERNELS[name] * h] == 0)
