"""Finite-element Stokes reference for bodies of other shapes than the circle
in the periodic channel: an ellipse, a rounded square, a turned rounded
rectangle, a sharp-cornered square and an equilateral triangle, at rest, in
the flow driven by a body force. Independent of sphchannel; for checking the
SPH code's body shapes.

Install as benchmarks/fem_reference.py (NGSolve, optional, only for the
benchmarks); run ``OMP_NUM_THREADS=1 .fem-venv/bin/python
benchmarks/fem_shapes.py [--out DIR] [--levels 1 2 3]``: about 105 s on one
core, at most 6 GB (the largest mesh, 570 000 unknowns in 35 s, is the
square's ungraded level 4; the triangle's finest 17 s); writes fem_shapes.json
and .md (the run time in meta.run_seconds).

The problems
------------
Steady Stokes flow (rho = 1000 kg/m^3, nu = 1e-6 m^2/s, mu = rho nu) between
no-slip walls y = 0 and y = H = 1e-3 m at rest, periodic along x with period
L = 1.5e-3 m, driven by a body force F = 1e-3 m/s^2 (per unit mass) along +x
on the fluid, the pressure periodic. One no-slip body at rest centred at
(L/2, y_c), its own x axis at angle theta (counter-clockwise) from the
channel's (SHAPES): the ellipse (semi-axes a = 3.2e-4 m, b = 1.6e-4 m,
theta = pi/6, y_c = 4e-4 m: cases/ellipse_channel.nml); rounded rectangles
|x| <= a, |y| <= b in the body's frame with each corner replaced by a
quarter circle of radius r tangent to the sides (body_shape = 'rectangle'
and body_corner_radius of the SPH code; area 4 a b - (4 - pi) r^2): the
rounded square (a = b = 2e-4 m, r = 0.5e-4 m, theta = 0, y_c = 5e-4 m), the
turned rectangle (a = 2.6e-4 m, b = 1.7e-4 m, r = 0.6e-4 m, theta = 0.3 rad,
y_c = 4e-4 m), the sharp square (a = b = 2e-4 m, r = 0, y_c = 5e-4 m); the
triangle (body_shape 'polygon', cases/triangle_channel.nml): equilateral,
side 4e-4 m, vertices (2.3094010767585030e-4, 0), (-1.1547005383792515e-4,
+-2e-4) m about its centroid (L/2, 4e-4 m), one pointing along +x.

Definitions and signs as benchmarks/fem_moving.py: sigma = -p I + mu (grad
u + grad u^T); forces (N/m), torque (N m/m) OF THE FLUID ON THE SOLID per
unit depth and period, F_B = int_B sigma . n ds (n out of the solid), T =
int ((r - r_c) x (sigma . n)) . e_z ds about the body's centre (counter-
clockwise); drag = F_x, lift = F_y of the body; mean pressure zero (only
the walls' F_y depend on it). Q = (1/L) int_fluid u_x dA (cross-checked by
Q_section = int_0^H u_x(0, y) dy), U = Q / H. Symmetry: the squares are
fore-aft symmetric (x -> L - x with the velocity reversed maps the problem
onto itself, p -> -p), so their lift and the walls' F_y are zero, and
centred (y -> H - y), so their torque is zero; these are measured against
the drag (forces) or the drag times the half-side a (torque). The triangle
(off the centre line, not fore-aft symmetric) has no such zeros.

Method
------
The solver of fem_reference.py (fem_solver.CellFlow: Taylor-Hood P3/P2 on a
netgen mesh curved to order 3, UMFPACK, lengths over H, velocities over
F H^2 / nu, forces over rho F H^2) with the body in place of the circle (its
boundary keeps the name 'cyl' that CellFlow knows); one factorisation, a
direct solve and REFINE steps of iterative refinement per mesh. The outline
is exact in the CAD description: lines, and for the rounded corners and the
four quarters of the ellipse netgen's rational quadratic splines (exact
conics: the mesh's vertices lie on the ellipse to 1e-15). Forces by the
reaction method: F_B . e = -R(v_B), R the residual of the weak form, v_B = e
at the degrees of freedom of boundary B, 0 elsewhere; the torque with v_T =
e_z x (r - r_c) at the body's; the traction integrals of sigma(u_h, p_h) n
are the cross-check (*_traction).

Mesh sizes halved per level, the rule of fem_reference.py with the
perimeter P for 2 pi a: h_bulk = min(H/8, gap/2) / 2^level (gap the smallest
body-wall gap), h_body = min(h_bulk, P/24 / 2^level) along the body, and
h_curved = min(h_body, 2 pi rho_c/24 / 2^level) on the rounded corners
(rho_c = r) and at the ellipse's tips (rho_c = b^2/a, the smallest radius
of curvature; netgen grades the size away from the two points).

The sharp square's corners are re-entrant corners of the fluid (270
degrees): the stress is singular like rho^(lambda - 1), lambda = 0.5445
(Dean & Montagnon 1949; Moffatt 1964), rho the distance to the corner; the
force stays finite; the triangle's (300 degrees): lambda = 0.5122 (sin(2
alpha lambda) + lambda sin(2 alpha) = 0, 2 alpha the fluid's angle). On the
meshes of the rule above the drag converges at an order of about 2 lambda
(1.09 at best, erratically: the meshes are not nested), so the reference for
both uses meshes graded towards the corners: netgen's RestrictH sets h =
max(h_body (rho/R_GRADE)^(1 - MU_GRADE), rho_min) on rings of points round
each corner (radii rho_min to R_GRADE, RING_STEP apart), and rho_min =
RHO_MIN / 2^level at the corner; netgen's mesh grading (sizes growing by
about 0.3 times the distance) fills in, so near a corner the size is about
the smaller of rho_min + 0.3 rho and the radical law, both halved per level.
The drag per level and the observed order from three successive levels, p =
log2(|d_{n-1} - d_{n-2}| / |d_n - d_{n-1}|), are reported for the graded
meshes (the square's one level coarser than --levels too) and the square's
ungraded ones (one level finer too, with their error against the graded).

Checks (all reported): momentum balance (the x-forces on body and walls add
up to rho F times the fluid's area, the y-forces to zero: the reaction forces
to solver precision on the meshed area; against the exact area, L H minus pi
a b, 4 a b - (4 - pi) r^2 or the polygon's (shoelace), which the meshed body
area is checked against too); Q against Q_section, traction against reaction.
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import platform
import sys
import time
from pathlib import Path

import netgen.meshing as nm
from fem_moving_report import cpu_model
from fem_shapes_report import write_md
from fem_solver import CH_H, CH_L, MU, NU, ORDER, RESULTS, RHO, CellFlow, log, ngs, rel
from netgen.geom2d import SplineGeometry

#: The body force [m/s^2] along +x on the fluid.
F_BODY = 1.0e-3
#: The bodies (metres, radians): kind, half-axes a (own x) and b (own y),
#: corner radius r, angle theta (counter-clockwise), centre (x_c, y_c).
SHAPES = {
    "ellipse": {"kind": "ellipse", "a": 3.2e-4, "b": 1.6e-4, "r": 0.0, "theta": math.pi / 6,
                "centre": (0.5 * CH_L, 4.0e-4)},
    "rounded_square": {"kind": "rounded_rectangle", "a": 2.0e-4, "b": 2.0e-4, "r": 0.5e-4,
                       "theta": 0.0, "centre": (0.5 * CH_L, 5.0e-4)},
    "rounded_rectangle_turned": {"kind": "rounded_rectangle", "a": 2.6e-4, "b": 1.7e-4,
                                 "r": 0.6e-4, "theta": 0.3, "centre": (0.5 * CH_L, 4.0e-4)},
    "square": {"kind": "rounded_rectangle", "a": 2.0e-4, "b": 2.0e-4, "r": 0.0, "theta": 0.0,
               "centre": (0.5 * CH_L, 5.0e-4)},
    "triangle": {"kind": "polygon", "r": 0.0, "theta": 0.0, "centre": (0.5 * CH_L, 4.0e-4),
                 "vertices": [(2.3094010767585030e-4, 0.0), (-1.1547005383792515e-4, 2e-4),
                              (-1.1547005383792515e-4, -2e-4)]},
}
#: Graded towards their sharp corners (the others on the meshes of the rule).
GRADED = ("square", "triangle")
#: Zero by symmetry (see the docstring).
ZERO = {k: {"Fy_body", "T_body", "Fy_bottom", "Fy_top"} if k.endswith("square") else set()
        for k in SHAPES}
#: Mesh rule (fem_reference.CHANNEL_MESH with the perimeter for 2 pi a).
MESH = {"n_bulk": 8, "n_body": 24, "n_gap": 2}
#: The sharp corners' grading (see the docstring).
R_GRADE = 0.1          # over H
MU_GRADE = 0.25
RHO_MIN = 1.0e-6       # over H, the innermost ring at level 0
RING_STEP = 1.25       # ratio of successive ring radii
#: Iterative-refinement steps after the direct solve.
REFINE = 2
#: Reported quantities (reaction method; Q the volume form); the forces'
#: traction cross-checks get a suffix _traction.
FORCES = ("Fx_body", "Fy_body", "T_body", "Fx_bottom", "Fy_bottom", "Fx_top", "Fy_top")
QUANTITIES = ("U", "Q", "Q_section", *FORCES)


# --------------------------------------------------------------------------
# geometry (dimensionless: lengths over H)
# --------------------------------------------------------------------------

def closed_form(sh: dict) -> dict:
    """Area, perimeter and smallest radius of curvature (metres)."""
    if sh["kind"] == "polygon":
        e = list(zip(sh["vertices"], sh["vertices"][1:] + sh["vertices"][:1]))
        return {"area": 0.5 * sum(p[0] * q[1] - q[0] * p[1] for p, q in e),
                "perimeter": sum(math.dist(p, q) for p, q in e), "rho_min": 0.0}
    a, b, r = sh["a"], sh["b"], sh["r"]
    if sh["kind"] == "ellipse":
        h = ((a - b) / (a + b)) ** 2          # Ramanujan's second approximation
        per = math.pi * (a + b) * (1 + 3 * h / (10 + math.sqrt(4 - 3 * h)))
        return {"area": math.pi * a * b, "perimeter": per, "rho_min": b * b / a}
    return {"area": 4 * a * b - (4 - math.pi) * r * r,
            "perimeter": 4 * (a + b) - (8 - 2 * math.pi) * r, "rho_min": r}


def outline(sh: dict) -> tuple[list, list]:
    """The body's outline, counter-clockwise, over H: a list of segments
    ("line", p0, p1) or ("spline3", p0, control, p1) in local coordinates, and
    the special points (local): the sharp corners or the ellipse's tips."""
    if sh["kind"] == "polygon":
        v = [(x / CH_H, y / CH_H) for x, y in sh["vertices"]]
        return [("line", p, q) for p, q in zip(v, v[1:] + v[:1])], v
    a, b, r = sh["a"] / CH_H, sh["b"] / CH_H, sh["r"] / CH_H
    if sh["kind"] == "ellipse":
        q = [(a, 0), (a, b), (0, b), (-a, b), (-a, 0), (-a, -b), (0, -b), (a, -b)]
        return [("spline3", q[2 * i], q[2 * i + 1], q[(2 * i + 2) % 8]) for i in range(4)], \
            [q[0], q[4]]
    corners = [(a, b), (-a, b), (-a, -b), (a, -b)]
    # (arriving, leaving) point of each corner: along a vertical side then a
    # horizontal one at (a, b) and (-a, -b), the other way round at the others
    ends = [((x, y - r * math.copysign(1, y)), (x - r * math.copysign(1, x), y))
            if x * y > 0 else ((x - r * math.copysign(1, x), y), (x, y - r * math.copysign(1, y)))
            for x, y in corners]
    segs = []
    for i, (c, (p_in, p_out)) in enumerate(zip(corners, ends)):
        if r > 0:
            segs.append(("spline3", p_in, c, p_out))
        segs.append(("line", p_out, ends[(i + 1) % 4][0]))
    return segs, ([] if r > 0 else corners)


def to_channel(sh: dict, p: tuple) -> tuple:
    """Local (over H) -> channel coordinates (over H)."""
    c, s = math.cos(sh["theta"]), math.sin(sh["theta"])
    xc, yc = sh["centre"][0] / CH_H, sh["centre"][1] / CH_H
    return (xc + c * p[0] - s * p[1], yc + s * p[0] + c * p[1])


def wall_gap(sh: dict) -> float:
    """Smallest body-wall gap over H (the support function of the outline)."""
    if sh["kind"] == "polygon":
        ys = [to_channel(sh, (x / CH_H, y / CH_H))[1] for x, y in sh["vertices"]]
        return min(min(ys), 1.0 - max(ys))
    a, b, r = sh["a"] / CH_H, sh["b"] / CH_H, sh["r"] / CH_H
    nx, ny = math.sin(sh["theta"]), math.cos(sh["theta"])     # e_y in local axes
    if sh["kind"] == "ellipse":
        ext = math.hypot(a * nx, b * ny)
    else:
        ext = (a - r) * abs(nx) + (b - r) * abs(ny) + r
    yc = sh["centre"][1] / CH_H
    return min(yc - ext, 1.0 - yc - ext)


def mesh_sizes(sh: dict, level: int) -> dict:
    """h_bulk, h_body, h_curved (rounded corners / ellipse tips), over H."""
    cf = closed_form(sh)
    f = 2.0 ** level
    hb = min(1.0 / MESH["n_bulk"], wall_gap(sh) / MESH["n_gap"]) / f
    hbody = min(hb, cf["perimeter"] / CH_H / MESH["n_body"] / f)
    hcurv = min(hbody, 2 * math.pi * cf["rho_min"] / CH_H / MESH["n_body"] / f) \
        if cf["rho_min"] > 0 else hbody
    return {"h_bulk_over_H": hb, "h_body_over_H": hbody, "h_curved_over_H": hcurv}


def grading_points(sh: dict, corners: list, hbody: float, level: int) -> list:
    """(x, y, h) for RestrictH: rings round each sharp corner with
    h = hbody (rho / R_GRADE)^(1 - MU_GRADE), rho from RHO_MIN / 2^level."""
    pts = []
    rho_min = RHO_MIN / 2 ** level
    for c in corners:
        cx, cy = to_channel(sh, c)
        rho = rho_min
        while rho < R_GRADE:
            h = max(hbody * (rho / R_GRADE) ** (1 - MU_GRADE), rho_min)
            n = max(8, math.ceil(2 * math.pi * rho / h))
            pts += [(cx + rho * math.cos(2 * math.pi * k / n),
                     cy + rho * math.sin(2 * math.pi * k / n), h) for k in range(n)]
            rho *= RING_STEP
        pts.append((cx, cy, rho_min))
    return pts


def shape_mesh(sh: dict, level: int, graded: bool):
    """The channel cell [0, L] x [0, H] minus the body, over H, periodic in x,
    walls 'bottom' and 'top', the body 'cyl'; curved to ORDER."""
    sizes = mesh_sizes(sh, level)
    hb, hbody, hcurv = (sizes[k] for k in ("h_bulk_over_H", "h_body_over_H", "h_curved_over_H"))
    lx = CH_L / CH_H
    geo = SplineGeometry()
    p = [geo.AppendPoint(*q) for q in [(0, 0), (lx, 0), (lx, 1), (0, 1)]]
    geo.Append(["line", p[0], p[1]], leftdomain=1, rightdomain=0, bc="bottom")
    right = geo.Append(["line", p[1], p[2]], leftdomain=1, rightdomain=0, bc="right")
    geo.Append(["line", p[2], p[3]], leftdomain=1, rightdomain=0, bc="top")
    geo.Append(["line", p[0], p[3]], leftdomain=0, rightdomain=1, bc="left", copy=right)
    segs, special = outline(sh)
    idx = {}

    def point(q):
        key = (round(q[0], 12), round(q[1], 12))
        if key not in idx:
            h = hcurv if (sh["kind"] == "ellipse" and q in special) else 1e99
            idx[key] = geo.AppendPoint(*to_channel(sh, q), maxh=h)
        return idx[key]

    for s in segs:
        ids = [point(q) for q in s[1:]]
        h = hcurv if (s[0] == "spline3" and sh["kind"] != "ellipse") else hbody
        geo.Append([s[0], *ids], leftdomain=0, rightdomain=1, bc="cyl", maxh=h)
    mp = nm.MeshingParameters(maxh=hb)
    pts = grading_points(sh, special, hbody, level) if graded and sh["kind"] != "ellipse" else []
    for x, y, h in pts:
        mp.RestrictH(x, y, 0.0, h)
    mesh = ngs.Mesh(geo.GenerateMesh(mp=mp))
    mesh.Curve(ORDER)
    sizes["restrict_points"] = len(pts)
    return mesh, sizes


# --------------------------------------------------------------------------
# one mesh: solve and post-process
# --------------------------------------------------------------------------

def min_edge(mesh) -> float:
    """The shortest element edge (over H)."""
    pts = [v.point for v in mesh.vertices]
    return min(math.dist(pts[e.vertices[0].nr], pts[e.vertices[1].nr]) for e in mesh.edges)


def solve_mesh(name: str, level: int, graded: bool) -> dict:
    """The body-force Stokes flow past body `name` on one mesh; dimensional
    results at F = F_BODY."""
    t0 = time.perf_counter()
    sh = SHAPES[name]
    mesh, sizes = shape_mesh(sh, level, graded)
    xc, yc = sh["centre"][0] / CH_H, sh["centre"][1] / CH_H
    s = CellFlow(mesh, ["cyl", "bottom", "top"], (xc, yc))
    x, y = ngs.x, ngs.y
    gt = ngs.GridFunction(s.X)
    gt.components[0].Set(ngs.CF((-(y - yc), x - xc)), definedon=mesh.Boundaries("cyl"))
    v_torque = gt.vec.CreateVector()
    v_torque.data = gt.vec
    s.G.Set(0.0)
    s.a.AssembleLinearization(s.gf.vec)
    inv = s.a.mat.Inverse(s.freedofs, inverse="umfpack")
    t_factor = time.perf_counter() - t0
    s.gf.vec[:] = 0.0
    step = None
    for _ in range(1 + REFINE):
        du = s.gf.vec.CreateVector()
        du.data = inv * s.residual()
        s.gf.vec.data -= du
        step = ngs.Norm(du) / max(ngs.Norm(s.gf.vec), 1e-300)
    u_h, p_h = s.gf.components[0], s.gf.components[1]
    p_h.vec.data -= ngs.Integrate(p_h, mesh) / s.fluid_area * s.one.vec
    r = s.residual()
    rf, tf = s.reaction_forces(), s.traction_forces()
    torque = -ngs.InnerProduct(r, v_torque)
    nrm = ngs.specialcf.normal(2)
    gu = ngs.BoundaryFromVolumeCF(ngs.Grad(u_h))
    sig = -p_h * ngs.Id(2) + (gu + gu.trans)
    t_body = -(sig * (s.nsign["cyl"] * nrm))          # sigma . n_into_fluid
    torque_tr = ngs.Integrate((x - xc) * t_body[1] - (y - yc) * t_body[0], mesh,
                              definedon=mesh.Boundaries("cyl"), order=2 * ORDER + 4)
    V = F_BODY * CH_H ** 2 / NU                # velocity scale
    fs, ts = RHO * F_BODY * CH_H ** 2, RHO * F_BODY * CH_H ** 3
    Q = V * CH_H * s.flux() / (CH_L / CH_H)
    names = {"cyl": "body", "bottom": "bottom", "top": "top"}
    q = {"U": Q / CH_H, "Q": Q,
         "Q_section": V * CH_H * ngs.Integrate(u_h[0], mesh, definedon=mesh.Boundaries("left")),
         "T_body": ts * torque, "T_body_traction": ts * torque_tr}
    for (b, comp), val in rf.items():
        q[f"F{comp}_{names[b]}"] = fs * val
        q[f"F{comp}_{names[b]}_traction"] = fs * tf[(b, comp)]
    cf = closed_form(sh)
    area_fluid = s.fluid_area * CH_H ** 2
    out = {"level": level, "graded": graded, "ndof": s.ndof, "nel": s.nel, **sizes, **q,
           "body_area_mesh": CH_L * CH_H - area_fluid, "body_area_exact": cf["area"],
           "body_area_relerr": rel(CH_L * CH_H - area_fluid, cf["area"]),
           "fluid_area_mesh": area_fluid, "body_force_total": RHO * F_BODY * area_fluid,
           "body_force_total_exact_area": RHO * F_BODY * (CH_L * CH_H - cf["area"]),
           "last_refinement_step": step, "h_min_over_H": min_edge(mesh),
           "seconds": 0.0, "factor_seconds": t_factor}
    out["seconds"] = time.perf_counter() - t0
    return out


# --------------------------------------------------------------------------
# per problem: checks, mesh differences, orders
# --------------------------------------------------------------------------

def scale_of(k: str, fine: dict, name: str) -> float:
    """Scale of a quantity zero by symmetry: |drag|, or |drag| a for a torque."""
    return abs(fine["Fx_body"]) * (SHAPES[name]["a"] if k.startswith("T") else 1.0)


def differences(coarse: dict, fine: dict, name: str, keys) -> dict:
    """|coarse - fine| / |fine|, or / the scale for a quantity zero by symmetry."""
    return {k: abs(coarse[k] - fine[k]) / scale_of(k, fine, name)
            if k.removesuffix("_traction") in ZERO[name] else rel(coarse[k], fine[k])
            for k in keys}


def checks(q: dict, name: str) -> dict:
    """Momentum balance, Q two ways, traction against reaction, the area."""
    c = {}
    for suffix, how in (("", "reaction"), ("_traction", "traction")):
        fx = q["Fx_body" + suffix] + q["Fx_bottom" + suffix] + q["Fx_top" + suffix]
        fy = q["Fy_body" + suffix] + q["Fy_bottom" + suffix] + q["Fy_top" + suffix]
        c[f"balance_x_{how}"] = fx / q["body_force_total"] - 1
        c[f"balance_y_{how}_over_drag"] = fy / abs(q["Fx_body"])
    c["balance_x_reaction_exact_area"] = (q["Fx_body"] + q["Fx_bottom"] + q["Fx_top"]) \
        / q["body_force_total_exact_area"] - 1
    c["body_area_relerr"] = q["body_area_relerr"]
    c["Q_section_vs_Q"] = rel(q["Q_section"], q["Q"])
    for k in FORCES:
        c[f"{k}_traction_vs_reaction"] = abs(q[k + "_traction"] - q[k]) / scale_of(k, q, name) \
            if k in ZERO[name] else rel(q[k + "_traction"], q[k])
    return c


def orders(values: list) -> list:
    """Observed orders p = log2(|d_{n-1} - d_{n-2}| / |d_n - d_{n-1}|)."""
    return [math.log2(abs(d1 - d0) / abs(d2 - d1)) if d1 != d0 and d2 != d1 else None
            for d0, d1, d2 in zip(values, values[1:], values[2:])]


def problem_entry(name: str, rows: list) -> dict:
    sh = SHAPES[name]
    fine, coarse = rows[-1], rows[-2]
    keys = list(QUANTITIES) + [k + "_traction" for k in FORCES]
    return {"kind": sh["kind"], **{k: sh[k] for k in ("a", "b", "r", "theta", "vertices")
                                   if k in sh},
            "x_c": sh["centre"][0], "y_c": sh["centre"][1], "closed_form": closed_form(sh),
            "wall_gap": wall_gap(sh) * CH_H, "levels": rows,
            "reference": {k: fine[k] for k in keys},
            "diff_two_finest": differences(coarse, fine, name, keys),
            "diff_two_finest_kind": {k: "relative" if k.removesuffix("_traction") not in ZERO[name]
                                     else "absolute / (|drag| a)" if k.startswith("T")
                                     else "absolute / |drag|" for k in keys},
            "zero_by_symmetry": sorted(ZERO[name]),
            "zero_over_scale": {k: abs(fine[k]) / scale_of(k, fine, name)
                                for k in sorted(ZERO[name])},
            "checks_finest": checks(fine, name),
            "checks_levels": [dict(level=r["level"], **checks(r, name)) for r in rows]}


def convergence(rows: list, ref: dict | None = None) -> dict:
    """Drag (and U) per level, successive differences and observed orders; with
    ref (the graded finest) also the errors against it and their orders."""
    out = {"levels": [r["level"] for r in rows], "ndof": [r["ndof"] for r in rows]}
    for k in ("Fx_body", "U", "Fx_body_traction"):
        v = [r[k] for r in rows]
        out[k] = v
        out[k + "_diff_successive"] = [rel(a, b) for a, b in itertools.pairwise(v)]
        out[k + "_order"] = orders(v)
        if ref is not None:
            e = [rel(x, ref[k]) for x in v]
            out[k + "_error_vs_graded"] = e
            out[k + "_error_order"] = [math.log2(a / b) if a > 0 and b > 0 else None
                                       for a, b in itertools.pairwise(e)]
    return out


# --------------------------------------------------------------------------
# main
# --------------------------------------------------------------------------

def run_levels(name: str, levels: list, graded: bool) -> list:
    rows = []
    for level in levels:
        m = solve_mesh(name, level, graded)
        rows.append(m)
        log(f"{name}{' graded' if graded else ''} level {level}: ndof {m['ndof']}, "
            f"{m['seconds']:.1f} s; U = {m['U']:.10e}, drag = {m['Fx_body']:.10e}, "
            f"lift = {m['Fy_body']:.6e}, T = {m['T_body']:.6e}, "
            f"balance {checks(m, name)['balance_x_reaction']:+.1e}")
    return rows


def main(argv=None) -> int:
    cli = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    cli.add_argument("--out", type=Path, default=RESULTS, help="results folder")
    cli.add_argument("--levels", type=int, nargs="+", default=[1, 2, 3],
                     help="mesh levels (the sharp square one coarser too, graded; its "
                          "ungraded series one finer too; the triangle graded)")
    args = cli.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    levels = sorted(set(args.levels))
    if len(levels) < 2:
        cli.error("need at least two mesh levels")
    sq_levels = ([levels[0] - 1] if levels[0] > 0 else []) + levels
    start = time.perf_counter()
    res = {}
    meshes = {}
    for name in SHAPES:
        graded = name in GRADED
        rows = run_levels(name, sq_levels if name == "square" else levels, graded)
        res[name] = problem_entry(name, rows)
        meshes[name] = [{k: r[k] for k in ("level", "graded", "ndof", "nel", "h_bulk_over_H",
                                           "h_body_over_H", "h_curved_over_H", "h_min_over_H",
                                           "restrict_points", "seconds", "factor_seconds")}
                        for r in rows]
    sq = res["square"]
    uni = run_levels("square", sq_levels + [sq_levels[-1] + 1], graded=False)
    for name in GRADED:
        res[name]["convergence_graded"] = convergence(res[name]["levels"])
    sq["convergence_uniform"] = convergence(uni, ref=sq["reference"])
    sq["uniform_levels"] = uni
    meshes["square_uniform"] = [{k: r[k] for k in meshes["square"][0]} for r in uni]
    res["meta"] = {
        "script": "benchmarks/fem_shapes.py", "command": " ".join(sys.argv),
        "levels": levels, "square_levels_graded": sq_levels, "graded": list(GRADED),
        "square_levels_uniform": [r["level"] for r in uni], "order": ORDER,
        "rho": RHO, "nu": NU, "mu": MU, "H": CH_H, "L": CH_L, "F": F_BODY,
        "shapes": {k: {**v, "centre": list(v["centre"])} for k, v in SHAPES.items()},
        "mesh_parameters": dict(MESH, rule="h_bulk = min(H/n_bulk, gap/n_gap)/2^level, "
                                "h_body = min(h_bulk, P/n_body/2^level) (P the perimeter), "
                                "h_curved = min(h_body, 2 pi rho_c/n_body/2^level) on rounded "
                                "corners (rho_c = r) and at the ellipse's tips (rho_c = b^2/a); the "
                                "ellipse's P by Ramanujan's second approximation"),
        "grading": {"R_GRADE_over_H": R_GRADE, "MU_GRADE": MU_GRADE,
                    "RHO_MIN_over_H_level_0": RHO_MIN, "RING_STEP": RING_STEP,
                    "rule": "h = max(h_body (rho/R)^(1-mu), rho_min) on rings, rho_min at "
                            "the corner, rho_min = RHO_MIN/2^level; netgen grading 0.3"},
        "refinement_steps": REFINE, "meshes": meshes,
        "conventions": "as fem_moving.json; F_x, F_y, T of the fluid on the solid, n out "
                       "of the solid; torque about the body's centre, counter-clockwise; "
                       "U = Q/H, Q = (1/L) int_fluid u_x dA; mean pressure zero",
        "ngsolve_version": ngs.__version__, "python": platform.python_version(),
        "threads": 1, "machine": platform.machine(), "cpu": cpu_model(),
        "run_seconds": time.perf_counter() - start}
    (args.out / "fem_shapes.json").write_text(json.dumps(res, indent=1))
    write_md(res, args.out / "fem_shapes.md", zero=ZERO)
    log(f"wrote {args.out / 'fem_shapes.json'} and .md in {res['meta']['run_seconds']:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
