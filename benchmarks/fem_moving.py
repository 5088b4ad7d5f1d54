"""Finite-element Stokes reference for a cylinder that moves against the
fluid in the periodic channel: a cylinder spinning between walls at rest, and
a cylinder at rest in the shear of a sliding top wall. Independent of
sphchannel; for checking the SPH code's moving-solid wall rule.

Install and run as benchmarks/fem_reference.py (NGSolve, optional, only for
the benchmarks; ``python3 -m venv .fem-venv && .fem-venv/bin/pip install
ngsolve``)::

    OMP_NUM_THREADS=1 .fem-venv/bin/python benchmarks/fem_moving.py [--out DIR] [--levels 1 2 3]

About two minutes on one core (fem_solver.py sets one thread; the finest
mesh, 350 000 unknowns, takes 25 s); --levels 0 1 2 (fem_reference.py's
levels) takes 20 s. Writes fem_moving.json and fem_moving.md; the run time is
in meta.run_seconds.

The problems
------------
Steady Stokes flow (rho = 1000 kg/m^3, nu = 1e-6 m^2/s, mu = rho nu) between
no-slip walls y = 0 and y = H = 1e-3 m, periodic along x with period
L = 1.5e-3 m, no body force and the pressure periodic along x (no mean
pressure gradient). One circular cylinder of radius a = 0.25e-3 m centred at
(x_c, y_c) = (L/2, y_c):

    spin_B     y_c = 0.4e-3 m (geometry B of fem_reference.py: 0.1 H below the
               centre line); the cylinder spins counter-clockwise at
               Omega = 0.4 rad/s, its surface velocity Omega e_z x (r - r_c):
               u = -Omega (y - y_c), v = Omega (x - x_c); both walls at rest.
    spin_A     the same, y_c = 0.5e-3 m (geometry A, centred).
    couette_B  y_c = 0.4e-3 m, the cylinder at rest; the bottom wall at rest,
               the top wall sliding at U = 1e-4 m/s along +x.
    couette_A  the same, y_c = 0.5e-3 m.

Each is also solved at the radius the SPH lattice represents, a_eff =
a (1 + 0.00293) (a = 10 dx and 20 dx) and a (1 + 0.00645) (a = 15 dx);
see benchmarks/fem_radius.py. (The lattice values themselves are
dx sqrt(N_inside / pi) = a (1 + 0.0029253) and a (1 + 0.0064456); the
rounded ones are used; the 5e-6 difference in radius moves the results by
at most 2e-5 relative (the steepest, spin_B's F_x on the cylinder, changes
3.1 times as fast as the radius), far below the SPH code's errors.)

Definitions and signs
---------------------
sigma = -p I + mu (grad u + grad u^T). All forces and torques are those OF
THE FLUID ON THE SOLID, per unit depth and per period L:

    F_B = int_B sigma . n ds,   n the unit normal of the boundary B pointing
                                INTO THE FLUID (out of the body or wall),

in N/m; the torque on the cylinder about its own centre r_c, counter-clockwise
(+e_z) positive, in N m/m:

    T = int_cyl ((r - r_c) x (sigma . n)) . e_z ds.

So a cylinder spinning counter-clockwise feels T < 0 (unbounded fluid:
T = -4 pi mu Omega a^2), and a wall feels F_x of the sign of the fluid's
velocity next to it (the sliding top wall: F_x < 0). The pressure is fixed only up to a constant (no boundary fixes it); it
is reported with its mean over the fluid equal to zero. Only the walls' F_y
depends on that constant (adding c to p adds -c L to the bottom wall's F_y
and +c L to the top wall's); F_x and the cylinder's force and torque do not.

The flow rate per unit depth Q [m^2/s] is given two ways:

    Q         = (1/L) int_fluid u dA   (the SPH code's estimate, sum m u /(rho L)),
    Q_section = int_0^H u(x = 0, y) dy (the section through the periodic
                                        boundary, half a period from the body).

They are equal for the exact solution: int u dy over a section is the same
at every x (div u = 0, u.n = 0 on the walls), and a section through the body
carries its rigid velocity, whose integral over the disc is zero when it spins
about its centre (and when it rests). Note that Q is (1/L) times the integral
over the fluid: the mean of u over the fluid alone times H is Q L H / (LH -
pi a^2), 15 % larger here.

Fore-aft symmetry: reflecting x -> 2 x_c - x and reversing the velocity maps
each problem onto itself (with p -> -p), so in Stokes flow the cylinder's F_y
and the walls' F_y (with the mean-zero pressure) are zero in all four
problems. In spin_A the reflection y -> H - y with reversed velocity also maps
the problem onto itself, so there F_x on the cylinder and Q are zero too (the
walls' F_x are then equal and opposite). A quantity zero by symmetry is
reported against a scale instead of relatively: a force against
|T| / a (spin) or |F_x of the cylinder| (couette), Q against Omega a^2.

Method
------
The solver and the meshes are those of fem_reference.py (channel_solver:
Taylor-Hood P3/P2 on a netgen mesh curved to order 3, mesh sizes halved per
level, UMFPACK; the levels 1, 2, 3 used here are fem_reference.py's two
finest and one finer, since the run is cheap), in dimensionless form: lengths
over H, velocities over a scale V, stresses over mu V / H, so forces are mu V
times the dimensionless ones, torques mu V H times and Q V H times (V = Omega H
for spin, U for couette). The body force is switched off (right-hand side zero)
and the velocity set on the moving boundary: interpolated into the P3 space,
the rigid rotation is exact on the order-3 curved boundary (u_h . n
integrates to zero round the cylinder: checked) and so is the sliding wall's.
The Stokes matrix is factored once per mesh; each problem is one solve plus two
steps of iterative refinement.

Forces by the reaction (variationally consistent) method, as fem_reference.py:
for the test function v_B equal to e at the degrees of freedom of boundary B
and zero elsewhere, the residual of the weak form R(v_B) = int_B (sigma
n_out of fluid) . e ds, so F_B . e = -R(v_B); the torque likewise with v_T =
e_z x (r - r_c) at the cylinder's degrees of freedom (rigid rotation), T =
-R(v_T). The direct traction integrals of sigma(u_h, p_h) n are the
cross-check (*_traction in the JSON).

Checks (all reported)
---------------------
* Momentum balance: with no body force and a periodic pressure the x-forces
  of the fluid on the cylinder and the two walls add up to zero (and so do the
  y-forces). With the reaction forces it holds to solver precision (their test
  functions and the interior ones add up to a constant); with the traction
  integrals it is a discretisation check. Reported over the force scale
  max |F_x|.
* Q against Q_section.
* Lorentz's reciprocal theorem between the problems on the same mesh (the
  companion body-force problem is fem_reference.py's Stokes problem, cylinder
  and walls at rest, driven by a body force F e_x per unit mass):
      Omega T(couette)   = U F_x,top(spin),
      rho F L Q(spin)    = Omega T(body force),
      rho F L Q(couette) = U F_x,top(body force).
  With the reaction forces these hold to solver precision (the discrete
  Stokes form is symmetric), so they check the signs and the boundary data;
  with the traction integrals they check the discretisation.
* The body-force problem on each nominal mesh against fem_reference.json
  (same solver, same mesh: should agree to rounding).
* Mesh convergence: three mesh levels (1, 2, 3 by default) at the nominal
  radius, the two finest at a_eff; |coarser - finest| / |finest| of the two
  finest levels for every quantity.

Derived: the rotation rate at which the cylinder in the Couette flow would
spin freely (zero torque), Omega_free = -T(couette) Omega / T(spin), by
linearity (unbounded shear: -U / (2 H), half the vorticity).
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import sys
import time
from pathlib import Path

from fem_moving_report import cpu_model, write_md
from fem_reference import CHANNEL_MESH, channel_solver
from fem_solver import CH_H, CH_L, CHANNEL_GEOMS, MU, NU, ORDER, RESULTS, RHO, log, ngs, rel

#: The cylinder's nominal radius and its centre along x (half a period).
A_NOM = 0.25e-3
X_C = 0.5 * CH_L
#: The spin rate [rad/s] and the top wall's speed [m/s].
OMEGA = 0.4
U_TOP = 1.0e-4
#: The problems: (kind, geometry of fem_solver.CHANNEL_GEOMS).
PROBLEMS = {"spin_B": ("spin", "B"), "spin_A": ("spin", "A"),
            "couette_B": ("couette", "B"), "couette_A": ("couette", "A")}
#: The radii: a (1 + eps); the effective radii of benchmarks/fem_radius.py.
RADII = {"nominal": 0.0, "a_eff=+0.293%": 0.00293, "a_eff=+0.645%": 0.00645}
#: Reported quantities (reaction method; Q the volume form); the traction
#: cross-checks get a suffix _traction.
QUANTITIES = ("Fx_cyl", "Fy_cyl", "T_cyl", "Fx_bottom", "Fy_bottom", "Fx_top", "Fy_top",
              "Q", "Q_section")
TRACTION = ("Fx_cyl", "Fy_cyl", "T_cyl", "Fx_bottom", "Fy_bottom", "Fx_top", "Fy_top")
UNITS = {"F": "N/m", "T": "N m/m", "Q": "m^2/s"}
#: Zero by symmetry (see the docstring), per problem.
ZERO = {"spin_B": {"Fy_cyl", "Fy_bottom", "Fy_top"},
        "spin_A": {"Fy_cyl", "Fy_bottom", "Fy_top", "Fx_cyl", "Q", "Q_section"},
        "couette_B": {"Fy_cyl", "Fy_bottom", "Fy_top"},
        "couette_A": {"Fy_cyl", "Fy_bottom", "Fy_top"}}
#: Iterative-refinement steps after the direct solve.
REFINE = 2

assert math.isclose(CHANNEL_GEOMS["A"]["a"], A_NOM) and math.isclose(CHANNEL_GEOMS["B"]["a"], A_NOM)


# --------------------------------------------------------------------------
# one mesh: the three problems (spin, couette, body force) with one factorisation
# --------------------------------------------------------------------------

def solve_mesh(geometry: str, radius: float, level: int) -> dict:
    """Spin, Couette and body-force Stokes flow on one mesh of fem_reference.py
    (cylinder radius changed to `radius`). Returns the dimensional results."""
    t0 = time.perf_counter()
    g = dict(CHANNEL_GEOMS[geometry], a=radius)
    s, sizes = channel_solver(g, level)       # CellFlow, no-slip on cyl, bottom, top
    mesh, X = s.mesh, s.X
    xc, yc = s.cyl_centre                      # dimensionless (over H)
    x, y = ngs.x, ngs.y
    rot = ngs.CF((-(y - yc), x - xc))          # e_z x (r - r_c), unit spin rate
    # the reaction test function of the torque: rigid rotation at the cylinder's dofs
    gt = ngs.GridFunction(X)
    gt.components[0].Set(rot, definedon=mesh.Boundaries("cyl"))
    v_torque = gt.vec.CreateVector()
    v_torque.data = gt.vec
    f_body = s.f.vec.CreateVector()            # the body force e_x of fem_reference.py
    f_body.data = s.f.vec
    f_zero = s.f.vec.CreateVector()
    f_zero[:] = 0.0
    # G = 0: the linearisation is the (symmetric) Stokes matrix, as in CellFlow.solve
    s.G.Set(0.0)
    s.a.AssembleLinearization(s.gf.vec)
    inv = s.a.mat.Inverse(s.freedofs, inverse="umfpack")
    t_factor = time.perf_counter() - t0

    nrm = ngs.specialcf.normal(2)
    u_h, p_h = s.gf.components[0], s.gf.components[1]
    lx = CH_L / CH_H
    # velocity scale V of each problem; force mu V, torque mu V H, Q V H.
    # The body-force problem is per unit F: V = F H^2 / nu with F = 1 m/s^2.
    problems = {"spin": ({"cyl": rot}, f_zero, OMEGA * CH_H),
                "couette": ({"top": ngs.CF((1.0, 0.0))}, f_zero, U_TOP),
                "body_force": ({}, f_body, CH_H ** 2 / NU)}
    out = {"level": level, "ndof": s.ndof, "nel": s.nel, **sizes, "a": radius,
           "fluid_area_mesh": s.fluid_area * CH_H ** 2,
           "fluid_area_exact": CH_L * CH_H - math.pi * radius ** 2}
    for kind, (bc, f, V) in problems.items():
        s.f.vec.data = f
        s.gf.vec[:] = 0.0
        if bc:
            s.gf.components[0].Set(mesh.BoundaryCF(bc, default=ngs.CF((0.0, 0.0))),
                                   definedon=mesh.Boundaries("|".join(bc)))
        bc_flux = ngs.Integrate(u_h * nrm, mesh, definedon=mesh.Boundaries("cyl"))
        # direct solve (free dofs; the Dirichlet values stay), then refinement
        step = None
        for _ in range(1 + REFINE):
            du = s.gf.vec.CreateVector()
            du.data = inv * s.residual()
            s.gf.vec.data -= du
            step = ngs.Norm(du) / max(ngs.Norm(s.gf.vec), 1e-300)
        # pressure to mean zero over the fluid (as CellFlow.solve); this moves
        # only the walls' F_y
        p_h.vec.data -= ngs.Integrate(p_h, mesh) / s.fluid_area * s.one.vec
        p_mean = ngs.Integrate(p_h, mesh) / s.fluid_area
        r = s.residual()
        rf = s.reaction_forces()
        torque = -ngs.InnerProduct(r, v_torque)
        tf = s.traction_forces()
        gu = ngs.BoundaryFromVolumeCF(ngs.Grad(u_h))
        sig = -p_h * ngs.Id(2) + (gu + gu.trans)
        t_body = -(sig * (s.nsign["cyl"] * nrm))          # sigma . n_into_fluid
        torque_tr = ngs.Integrate((x - xc) * t_body[1] - (y - yc) * t_body[0], mesh,
                                  definedon=mesh.Boundaries("cyl"), order=2 * ORDER + 4)
        fs, ts, qs = MU * V, MU * V * CH_H, V * CH_H
        q = {"Fx_cyl": fs * rf[("cyl", "x")], "Fy_cyl": fs * rf[("cyl", "y")],
             "T_cyl": ts * torque,
             "Fx_bottom": fs * rf[("bottom", "x")], "Fy_bottom": fs * rf[("bottom", "y")],
             "Fx_top": fs * rf[("top", "x")], "Fy_top": fs * rf[("top", "y")],
             "Q": qs * s.flux() / lx,
             "Q_section": qs * ngs.Integrate(u_h[0], mesh, definedon=mesh.Boundaries("left")),
             "Fx_cyl_traction": fs * tf[("cyl", "x")], "Fy_cyl_traction": fs * tf[("cyl", "y")],
             "T_cyl_traction": ts * torque_tr,
             "Fx_bottom_traction": fs * tf[("bottom", "x")],
             "Fy_bottom_traction": fs * tf[("bottom", "y")],
             "Fx_top_traction": fs * tf[("top", "x")], "Fy_top_traction": fs * tf[("top", "y")],
             # solver diagnostics (dimensionless)
             "last_refinement_step": step, "pressure_mean_after_shift": p_mean,
             "cyl_bc_flux_over_V_times_H": bc_flux}
        out[kind] = q
    out["seconds"] = time.perf_counter() - t0
    out["factor_seconds"] = t_factor
    return out


# --------------------------------------------------------------------------
# per problem: checks, mesh differences
# --------------------------------------------------------------------------

def scales(kind: str, q: dict, radius: float) -> dict:
    """The scales zero-by-symmetry quantities are measured against."""
    if kind == "spin":
        return {"force": abs(q["T_cyl"]) / radius, "force_name": "|T| / a",
                "Q": OMEGA * radius ** 2, "Q_name": "Omega a^2"}
    return {"force": abs(q["Fx_cyl"]), "force_name": "|Fx_cyl|",
            "Q": U_TOP * CH_H / 2, "Q_name": "U H / 2"}


def checks(q: dict, sc: dict, zero: set) -> dict:
    """Momentum balance, Q two ways, traction against reaction (one level)."""
    fs = max(abs(q["Fx_cyl"]), abs(q["Fx_bottom"]), abs(q["Fx_top"]))
    c = {"force_scale_balance": fs}
    for suffix, name in (("", "reaction"), ("_traction", "traction")):
        c[f"balance_x_{name}"] = (q["Fx_cyl" + suffix] + q["Fx_bottom" + suffix]
                                  + q["Fx_top" + suffix]) / fs
        c[f"balance_y_{name}"] = (q["Fy_cyl" + suffix] + q["Fy_bottom" + suffix]
                                  + q["Fy_top" + suffix]) / fs
    if "Q" in zero:
        c["Q_section_vs_Q"] = abs(q["Q_section"] - q["Q"]) / sc["Q"]
        c["Q_section_vs_Q_kind"] = "absolute / " + sc["Q_name"]
    else:
        c["Q_section_vs_Q"] = rel(q["Q_section"], q["Q"])
        c["Q_section_vs_Q_kind"] = "relative"
    for k in TRACTION:
        if k in zero:
            c[f"{k}_traction_vs_reaction"] = abs(q[k + "_traction"] - q[k]) / sc["force"]
        else:
            c[f"{k}_traction_vs_reaction"] = rel(q[k + "_traction"], q[k])
    return c


def differences(coarse: dict, fine: dict, sc: dict, zero: set, keys) -> dict:
    """|coarse - fine| / |fine|, or / the scale for a quantity zero by symmetry."""
    d = {}
    for k in keys:
        base = k.removesuffix("_traction")
        if base in zero:
            s = sc["Q"] if base.startswith("Q") else sc["force"]
            d[k] = abs(coarse[k] - fine[k]) / s
        else:
            d[k] = rel(coarse[k], fine[k])
    return d


def reciprocity(mesh_result: dict, geometry: str) -> dict:
    """Lorentz reciprocity between the spin, Couette and body-force flows on one
    mesh (see the docstring): the two sides and their relative difference."""
    sp, co, bf = mesh_result["spin"], mesh_result["couette"], mesh_result["body_force"]
    out = {}
    for suffix, name in (("", "reaction"), ("_traction", "traction")):
        pairs = {
            "Omega T(couette) = U Fx_top(spin)":
                (OMEGA * co["T_cyl" + suffix], U_TOP * sp["Fx_top" + suffix]),
            "rho F L Q(spin) = Omega T(body force)":
                (RHO * 1.0 * CH_L * sp["Q"], OMEGA * bf["T_cyl" + suffix]),
            "rho F L Q(couette) = U Fx_top(body force)":
                (RHO * 1.0 * CH_L * co["Q"], U_TOP * bf["Fx_top" + suffix]),
        }
        out[name] = {}
        for k, (a, b) in pairs.items():
            if geometry == "A" and "Q(spin)" in k:
                # both sides zero by symmetry (centred): against rho F L Omega a^2
                sc = RHO * CH_L * OMEGA * mesh_result["a"] ** 2
                out[name][k] = {"left": a, "right": b, "relerr": abs(a - b) / sc,
                                "kind": "absolute / (rho F L Omega a^2)"}
            else:
                out[name][k] = {"left": a, "right": b, "relerr": rel(a, b), "kind": "relative"}
    return out


def body_force_vs_reference(mesh_result: dict, geometry: str, ref: dict | None) -> dict | None:
    """The body-force flow against fem_reference.json at the same level."""
    if ref is None:
        return None
    rows = {r["level"]: r for r in ref["channel"]["geometries"][geometry]["stokes"]["levels"]}
    r = rows.get(mesh_result["level"])
    if r is None:
        return None
    bf = mesh_result["body_force"]
    return {"U_per_F_relerr": rel(bf["Q"] / CH_H, r["U_per_F"]),
            "drag_per_F_relerr": rel(bf["Fx_cyl"], r["drag_per_F"]),
            "wall_top_x_per_F_relerr": rel(bf["Fx_top"], r["wall_top_x_per_F"])}


def problem_entry(problem: str, radius: float, eps: float, meshes: list) -> dict:
    kind, geometry = PROBLEMS[problem]
    zero = ZERO[problem]
    rows = []
    for m in meshes:
        q = m[kind]
        rows.append({"level": m["level"], "ndof": m["ndof"], "nel": m["nel"],
                     "h_bulk_over_H": m["h_bulk_over_H"], "h_cyl_over_H": m["h_cyl_over_H"],
                     **q})
    fine, coarse = rows[-1], rows[-2]
    sc = scales(kind, fine, radius)
    keys = list(QUANTITIES) + [k + "_traction" for k in TRACTION]
    entry = {"kind": kind, "geometry": geometry, "a": radius, "a_over_a_nominal_minus_1": eps,
             "y_c": CHANNEL_GEOMS[geometry]["yc"], "x_c": X_C,
             "levels": rows,
             "reference": {k: fine[k] for k in keys},
             "diff_two_finest": differences(coarse, fine, sc, zero, keys),
             "diff_two_finest_kind": {k: ("absolute / " + (sc["Q_name"] if k.startswith("Q")
                                                           else sc["force_name"]))
                                      if k.removesuffix("_traction") in zero else "relative"
                                      for k in keys},
             "zero_by_symmetry": sorted(zero),
             "zero_over_scale": {k: abs(fine[k]) / (sc["Q"] if k.startswith("Q") else sc["force"])
                                 for k in sorted(zero)},
             "scales": sc,
             "checks_finest": checks(fine, sc, zero),
             "checks_levels": [dict(level=r["level"], **checks(r, sc, zero)) for r in rows]}
    return entry


# --------------------------------------------------------------------------
# main
# --------------------------------------------------------------------------

def main(argv=None) -> int:
    cli = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    cli.add_argument("--out", type=Path, default=RESULTS, help="results folder")
    cli.add_argument("--levels", type=int, nargs="+", default=[1, 2, 3],
                     help="mesh levels at the nominal radius (the two finest at a_eff)")
    args = cli.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    levels = sorted(args.levels)
    if len(levels) < 2:
        cli.error("need at least two mesh levels")
    aeff_levels = levels[-2:]
    start = time.perf_counter()
    ref_path = RESULTS / "fem_reference.json"
    ref = json.loads(ref_path.read_text()) if ref_path.exists() else None
    res = {p: {} for p in PROBLEMS}
    res["reciprocity"] = {}
    res["derived"] = {}
    res["body_force_vs_fem_reference"] = {}
    meshes_meta = {}
    for geometry in ("B", "A"):
        for rk, eps in RADII.items():
            radius = A_NOM * (1 + eps)
            lv = levels if rk == "nominal" else aeff_levels
            meshes = []
            for level in lv:
                m = solve_mesh(geometry, radius, level)
                meshes.append(m)
                log(f"{geometry} {rk} level {level}: ndof {m['ndof']}, {m['seconds']:.1f} s; "
                    f"spin T = {m['spin']['T_cyl']:.9e}, Q = {m['spin']['Q']:.9e}; couette "
                    f"Fx = {m['couette']['Fx_cyl']:.9e}, T = {m['couette']['T_cyl']:.9e}, "
                    f"Q = {m['couette']['Q']:.9e}")
                if rk == "nominal":
                    chk = body_force_vs_reference(m, geometry, ref)
                    if chk:
                        res["body_force_vs_fem_reference"].setdefault(geometry, {})[level] = chk
            meshes_meta.setdefault(geometry, {})[rk] = [
                {k: m[k] for k in ("level", "ndof", "nel", "h_bulk_over_H", "h_cyl_over_H",
                                   "seconds", "factor_seconds", "fluid_area_mesh",
                                   "fluid_area_exact")} for m in meshes]
            for p, (kind, gp) in PROBLEMS.items():
                if gp == geometry:
                    res[p][rk] = problem_entry(p, radius, eps, meshes)
            fine = meshes[-1]
            res["reciprocity"].setdefault(geometry, {})[rk] = reciprocity(fine, geometry)
            res["reciprocity"][geometry][rk]["levels_two_finest"] = {
                "reaction": {k: v["relerr"] for k, v in reciprocity(meshes[-2], geometry)["reaction"].items()}}
            t_spin, t_co = fine["spin"]["T_cyl"], fine["couette"]["T_cyl"]
            om_free = -t_co * OMEGA / t_spin
            om_free_c = -meshes[-2]["couette"]["T_cyl"] * OMEGA / meshes[-2]["spin"]["T_cyl"]
            res["derived"].setdefault(geometry, {})[rk] = {
                "Omega_free": om_free, "Omega_free_diff_two_finest": rel(om_free_c, om_free),
                "Omega_free_over_half_shear": om_free / (-U_TOP / (2 * CH_H)),
                "T_spin_over_unbounded": t_spin / (-4 * math.pi * MU * OMEGA * radius ** 2),
                "body_force_per_F": {k: fine["body_force"][k] for k in
                                     ("Fx_cyl", "T_cyl", "Fx_bottom", "Fx_top", "Q")}}
    res["meta"] = {"script": "benchmarks/fem_moving.py", "command": " ".join(sys.argv),
                   "levels": levels, "aeff_levels": aeff_levels, "order": ORDER,
                   "rho": RHO, "nu": NU, "mu": MU, "H": CH_H, "L": CH_L, "a": A_NOM, "x_c": X_C,
                   "Omega": OMEGA, "U_top": U_TOP, "radii_eps": RADII,
                   "mesh_parameters": dict(CHANNEL_MESH, rule="h_bulk = min(H/n_bulk, gap/n_gap)"
                                           "/2^level, h_cyl = min(h_bulk, 2 pi a/n_circ/2^level), "
                                           "gap = smallest cylinder-wall gap (fem_reference.py)"),
                   "meshes": meshes_meta,
                   "conventions": {
                       "force": "of the fluid on the solid, int sigma.n ds, n out of the solid "
                                "into the fluid, sigma = -p I + mu (grad u + grad u^T); per unit "
                                "depth and per period L; reaction method (traction integral "
                                "as *_traction)",
                       "torque": "about the cylinder's centre, counter-clockwise (+e_z) positive",
                       "pressure": "mean over the fluid zero",
                       "Q": "(1/L) int_fluid u dA; Q_section = int_0^H u(0, y) dy",
                       "spin": "u = -Omega (y - y_c), v = Omega (x - x_c) on the cylinder",
                       "couette": "u = U, v = 0 on the top wall y = H; bottom wall and cylinder at rest"},
                   "ngsolve_version": ngs.__version__, "python": platform.python_version(),
                   "threads": 1, "machine": platform.machine(), "cpu": cpu_model(),
                   "run_seconds": time.perf_counter() - start}
    out = {k: res[k] for k in (*PROBLEMS, "reciprocity", "derived", "body_force_vs_fem_reference",
                               "meta")}
    (args.out / "fem_moving.json").write_text(json.dumps(out, indent=1))
    write_md(out, args.out / "fem_moving.md", omega=OMEGA, u_top=U_TOP, problems=PROBLEMS,
             radii=RADII, zero=ZERO)
    log(f"wrote {args.out / 'fem_moving.json'} and .md in {out['meta']['run_seconds']:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
