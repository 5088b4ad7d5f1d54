"""The finite-element solver of the reference (benchmarks/fem_reference.py
runs it): the meshes of a periodic cell with a cylinder, with or without
channel walls, and the Taylor-Hood P3/P2 Stokes and Navier-Stokes solver
on them. The method, the definitions and the checks are in
fem_reference.py's docstring.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

for _v in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import ngsolve as ngs
from netgen.geom2d import SplineGeometry

ngs.SetNumThreads(1)

RHO = 1000.0          # kg/m^3
NU = 1.0e-6           # m^2/s
MU = RHO * NU         # Pa s

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"

# Sangani & Acrivos (1982), square array, Stokes: phi -> K
SANGANI_ACRIVOS = {0.05: 15.56, 0.1: 24.83, 0.2: 51.53, 0.3: 102.9,
                   0.4: 217.89, 0.5: 532.55}

# Channel: H, L and the four cylinder geometries (metres)
CH_H = 1.0e-3
CH_L = 1.5e-3
CHANNEL_GEOMS = {
    "A": {"a": 0.25e-3, "yc": 0.5e-3, "note": "blockage 0.5, centred; = Ellero & Adams"
              " (2011) / PySPH periodic_cylinders shape (H = 4a, L = 6a)"},
    "B": {"a": 0.25e-3, "yc": 0.4e-3, "note": "blockage 0.5, off-centre"},
    "C": {"a": 0.125e-3, "yc": 0.5e-3, "note": "blockage 0.25, centred"},
    "D": {"a": 0.125e-3, "yc": 0.3e-3, "note": "blockage 0.25, off-centre"},
}

ORDER = 3             # Taylor-Hood P3/P2, boundary curved with order 3


def log(*args):
    print(*args, flush=True)


# --------------------------------------------------------------------------
# meshes (dimensionless: lengths in units of l)
# --------------------------------------------------------------------------

def mesh_sizes(level, r, gap, n_bulk, n_circ, n_gap):
    """Bulk and cylinder-boundary mesh sizes at a refinement level (halved per
    level): bulk h = min(1/n_bulk, gap/n_gap), cylinder h = min(bulk h, 2 pi r / n_circ)."""
    hb = min(1.0 / n_bulk, gap / n_gap) / 2 ** level
    hc = min(hb, 2 * math.pi * r / n_circ / 2 ** level)
    return hb, hc


def periodic_cell_mesh(lx, ly, xc, yc, r, hb, hc, walls, order):
    """Rectangle [0,lx]x[0,ly] minus the disc |x-(xc,yc)| < r.  Periodic in x
    (left edge identified with right); walls=False also periodic in y, walls=True
    no-slip boundaries 'bottom' (y=0) and 'top' (y=ly)."""
    geo = SplineGeometry()
    p = [geo.AppendPoint(*q) for q in [(0, 0), (lx, 0), (lx, ly), (0, ly)]]
    if walls:
        geo.Append(["line", p[0], p[1]], leftdomain=1, rightdomain=0, bc="bottom")
        right = geo.Append(["line", p[1], p[2]], leftdomain=1, rightdomain=0, bc="right")
        geo.Append(["line", p[2], p[3]], leftdomain=1, rightdomain=0, bc="top")
        geo.Append(["line", p[0], p[3]], leftdomain=0, rightdomain=1, bc="left", copy=right)
    else:
        bottom = geo.Append(["line", p[0], p[1]], leftdomain=1, rightdomain=0, bc="bottom")
        right = geo.Append(["line", p[1], p[2]], leftdomain=1, rightdomain=0, bc="right")
        geo.Append(["line", p[3], p[2]], leftdomain=0, rightdomain=1, bc="top", copy=bottom)
        geo.Append(["line", p[0], p[3]], leftdomain=0, rightdomain=1, bc="left", copy=right)
    geo.AddCircle((xc, yc), r, leftdomain=0, rightdomain=1, bc="cyl", maxh=hc)
    mesh = ngs.Mesh(geo.GenerateMesh(maxh=hb))
    mesh.Curve(order)
    return mesh


# --------------------------------------------------------------------------
# solver
# --------------------------------------------------------------------------

class CellFlow:
    """Taylor-Hood solver on one periodic cell (dimensionless).  no_slip: the
    boundary names with u = 0 ('cyl', and 'bottom', 'top' for the channel)."""

    def __init__(self, mesh, no_slip, cyl_centre, order=ORDER, convection="divergence"):
        self.mesh = mesh
        self.no_slip = list(no_slip)
        self.cyl_centre = cyl_centre
        V = ngs.Periodic(ngs.VectorH1(mesh, order=order, dirichlet="|".join(no_slip)))
        Q = ngs.Periodic(ngs.H1(mesh, order=order - 1))
        self.X = X = V * Q
        self.G = ngs.Parameter(0.0)
        (u, p), (v, q) = X.TnT()
        stokes = (2 * ngs.InnerProduct(ngs.Sym(ngs.grad(u)), ngs.Sym(ngs.grad(v)))
                  - ngs.div(v) * p - ngs.div(u) * q)
        if convection == "divergence":
            conv = -ngs.InnerProduct(ngs.grad(v) * u, u)       # -(u(x)u):grad v
        elif convection == "advective":
            conv = ngs.InnerProduct(ngs.grad(u) * u, v)        # (u.grad)u . v
        else:
            raise ValueError(convection)
        self.a = ngs.BilinearForm(X, symmetric=False)
        self.a += (stokes + self.G * conv) * ngs.dx
        self.f = ngs.LinearForm(X)
        self.f += v[0] * ngs.dx
        self.f.Assemble()
        self.gf = ngs.GridFunction(X)
        # p is fixed only up to a constant: pin the pressure at one interior
        # vertex (the dropped continuity equation is the sum of the others,
        # since int div u_h = 0 for every admissible u_h) and shift p to mean 0
        # after each solve.  (A Lagrange multiplier would add a dense row.)
        self.freedofs = X.FreeDofs()
        bnd_vertices = set()
        for el in mesh.Elements(ngs.BND):
            bnd_vertices.update(v.nr for v in el.vertices)
        vpin = next(v.nr for v in mesh.vertices if v.nr not in bnd_vertices)
        pin = X.Range(1).start + X.components[1].GetDofNrs(ngs.NodeId(ngs.VERTEX, vpin))[0]
        self.freedofs.Clear(pin)
        self.ndof = X.ndof
        self.nel = mesh.ne
        self.fluid_area = ngs.Integrate(ngs.CF(1.0), mesh)
        self.one = ngs.GridFunction(Q)
        self.one.Set(ngs.CF(1.0))
        # reaction test functions: e on the dofs of one boundary, 0 elsewhere
        self.tests = {}
        for b in no_slip:
            for comp, e in (("x", (1, 0)), ("y", (0, 1))):
                g = ngs.GridFunction(X)
                g.components[0].Set(ngs.CF(e), definedon=mesh.Boundaries(b))
                self.tests[(b, comp)] = g.vec.CreateVector()
                self.tests[(b, comp)].data = g.vec
        # orientation of netgen's boundary normal relative to the outward
        # normal of the fluid (into the cylinder / out through the walls)
        nrm = ngs.specialcf.normal(2)
        self.nsign = {}
        for b in no_slip:
            if b == "cyl":
                xc, yc = cyl_centre
                s = ngs.Integrate(nrm[0] * (ngs.x - xc) + nrm[1] * (ngs.y - yc),
                                  mesh, definedon=mesh.Boundaries(b))
                self.nsign[b] = -1.0 if s > 0 else 1.0
            else:
                s = ngs.Integrate(nrm[1], mesh, definedon=mesh.Boundaries(b))
                want = -1.0 if b == "bottom" else 1.0
                self.nsign[b] = 1.0 if s * want > 0 else -1.0

    def residual(self):
        r = self.gf.vec.CreateVector()
        self.a.Apply(self.gf.vec, r)
        r.data -= self.f.vec
        return r

    def solve(self, G, tol=1e-12, maxit=30):
        """Newton from the current state; G = 0 is Stokes (one step)."""
        self.G.Set(G)
        x = self.gf.vec
        for it in range(maxit):
            r = self.residual()
            self.a.AssembleLinearization(x)
            inv = self.a.mat.Inverse(self.freedofs, inverse="umfpack")
            du = x.CreateVector()
            du.data = inv * r
            x.data -= du
            nd, nx = ngs.Norm(du), ngs.Norm(x)
            if G == 0.0 or nd <= tol * max(nx, 1e-300):
                p = self.gf.components[1]
                p.vec.data -= ngs.Integrate(p, self.mesh) / self.fluid_area * self.one.vec
                return it + 1
        raise RuntimeError(f"Newton did not converge (G={G}, |du|/|u|={nd / nx:.3e})")

    # ---- post-processing (dimensionless) ----
    def flux(self):
        return ngs.Integrate(self.gf.components[0][0], self.mesh)

    def reaction_forces(self):
        """Force of the fluid on each no-slip boundary, by the residual method."""
        r = self.residual()
        return {k: -ngs.InnerProduct(r, v) for k, v in self.tests.items()}

    def traction_forces(self):
        """Force of the fluid on each no-slip boundary: -int sigma n_fluid ds."""
        u, p = self.gf.components[0], self.gf.components[1]
        gu = ngs.BoundaryFromVolumeCF(ngs.Grad(u))
        sig = -p * ngs.Id(2) + (gu + gu.trans)
        nrm = ngs.specialcf.normal(2)
        out = {}
        for b in self.no_slip:
            t = sig * (self.nsign[b] * nrm)
            for i, comp in enumerate("xy"):
                out[(b, comp)] = -ngs.Integrate(t[i], self.mesh, definedon=self.mesh.Boundaries(b),
                                                order=2 * ORDER + 4)
        return out

    def u_at(self, pts):
        u = self.gf.components[0]
        out = []
        for (px, py) in pts:
            try:
                val = u(self.mesh(px, py))
            except Exception:  # noqa: BLE001 - NGSolve raises a bare Exception off the mesh
                val = None
            if val is None or not all(map(math.isfinite, val)):
                raise RuntimeError(f"point ({px},{py}) not in mesh")
            out.append(val)
        return out


def rel(a, b):
    """|a - b| / |b| (b the reference)."""
    return abs(a - b) / abs(b) if b != 0 else abs(a - b)
