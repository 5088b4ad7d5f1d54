"""Finite-element reference for 2D Stokes / steady Navier-Stokes flow past fixed
cylinders, independent of sphchannel, used to validate the SPH code.

Install (optional dependency, only for this script; never a dependency of the
sphchannel package)::

    python3 -m venv .fem-venv && .fem-venv/bin/pip install ngsolve

Run (regenerates benchmarks/results/fem_reference.json and .md and prints a
summary; --quick uses two coarse meshes and writes to results/quick/)::

    OMP_NUM_THREADS=1 .fem-venv/bin/python benchmarks/fem_reference.py [--quick] [--out DIR]

The full run takes about 15 minutes on one core (about 2 minutes with --quick);
the run time is recorded in the results (meta.run_seconds).

Equations
---------
Incompressible fluid (rho = 1000 kg/m^3, nu = 1e-6 m^2/s, mu = rho nu) in a
periodic cell, driven by a uniform body force F (m/s^2, per unit mass) along x:

    -div sigma + rho (u . grad) u = rho F e_x,   div u = 0,
    sigma = -p I + 2 mu D(u),   D(u) = (grad u + grad u^T) / 2,

u = 0 on the cylinder (and on the walls y = 0, y = H in the channel case);
u and p periodic in x with period L (and in y with period L for the square
array).  The body force replaces a mean pressure gradient, so p is periodic and
fixed only up to a constant (reported with mean p = 0 over the fluid).

Everything is solved in dimensionless form with a length scale l (l = L for the
array, l = H for the channel), velocity scale V = F l^2 / nu, stress scale
rho F l and force-per-depth scale rho F l^2:

    -div sigma' + G div(u' (x) u') = e_x,   div u' = 0,   G = F l^3 / nu^2.

Stokes is G = 0 (linear in F: results are given per unit F); Navier-Stokes at a
prescribed Reynolds number Re = U 2a / nu = G U' (2a/l) is found by a secant
iteration on G (i.e. on F).

Discretisation and weak form
----------------------------
Taylor-Hood elements of order k (default k = 3: continuous P3 velocity, P2
pressure) on a netgen triangulation whose boundary is curved with polynomials of
order k (mesh.Curve(k)); the circle is exact in the CAD description.  Find
(u, p) in V_h x Q_h (both periodic), u = 0 on the no-slip boundaries, with

    A(u,p; v,q) = int 2 D(u):D(v) - p div v - q div u - G (u (x) u) : grad v  dx
                = int v_x dx                       for all (v,q), v = 0 on no-slip.

The pressure constant is fixed by pinning p at one interior vertex (that
continuity equation is the sum of the others, as int div u_h = 0 for every
admissible u_h) and p is then shifted to zero mean.

The convective term is used in divergence (conservative) form,
int div(u (x) u).v = -int (u (x) u):grad v (no boundary term since u = 0 on
no-slip boundaries and the rest is periodic).  It is equal to the advective form
rho (u.grad)u for div u = 0, and it makes the discrete global momentum balance
exact (a constant test function sees no convective flux).  At the finest mesh the
Re-10 channel cases are also solved once with the advective form
int (grad u u).v as an extra discretisation-error check.  Newton's method (exact
Jacobian by automatic linearisation, UMFPACK direct solves) starting from the
Stokes solution or from the previous secant iterate.

Forces
------
Reaction ('variationally consistent') force: for a boundary B and direction e,
let v_B be the finite-element function equal to e at the degrees of freedom of B
and 0 at all others.  Integrating the weak form by parts, the residual
R(v_B) = A(u_h, p_h; v_B) - int (v_B . e_x) dx = int_B (sigma n_fluid) . e ds,
so the force of the fluid on B is F_B . e = -R(v_B) (times rho F l^2).
Because the functions v_B of all boundaries plus an interior function add up to
the constant e_x, the global balance
    rho F |fluid area| = drag on cylinder + x-force on the walls
holds to solver precision (checked, reported as balance_relerr).  The cross-check
is the direct traction integral F_B = -int_B sigma(u_h,p_h) n_fluid ds (with the
volume gradient traced on the boundary), which converges more slowly.

Quantities
----------
U = (1/|cell|) int_fluid u_x dA (cell area including the cylinder; u = 0 inside);
in the channel U = Q/H with Q = (1/L) int_fluid u_x dA.  Square array: K =
rho F L^2 / (mu U) (Sangani & Acrivos 1982; drag including the pressure force
over the cylinder area, since a body force on the fluid is a mean pressure
gradient rho F; the drag from the fluid alone is rho F (L^2 - pi a^2)).
Forces are per unit depth and per cylinder (= per period L), in N/m.

Every number is computed on several meshes (mesh level 0, 1, 2: sizes halved at
each level); the finest is the reference, and relative differences between the
two finest are reported.
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import sys
import time
from pathlib import Path

from fem_report import write_md
from fem_solver import (
    CH_H,
    CH_L,
    CHANNEL_GEOMS,
    MU,
    NU,
    ORDER,
    RESULTS,
    RHO,
    SANGANI_ACRIVOS,
    CellFlow,
    log,
    mesh_sizes,
    ngs,
    periodic_cell_mesh,
    rel,
)

# --------------------------------------------------------------------------
# Part 1: periodic square array
# --------------------------------------------------------------------------

ARRAY_MESH = {"n_bulk": 10, "n_circ": 32, "n_gap": 3}


def array_solver(phi, level):
    r = math.sqrt(phi / math.pi)       # a / L
    hb, hc = mesh_sizes(level, r, 1.0 - 2 * r, **ARRAY_MESH)
    mesh = periodic_cell_mesh(1.0, 1.0, 0.5, 0.5, r, hb, hc, walls=False, order=ORDER)
    return CellFlow(mesh, ["cyl"], (0.5, 0.5)), {"h_bulk_over_L": hb, "h_cyl_over_L": hc}


def array_quantities(s, r):
    """K and checks for the unit cell (l = L)."""
    U = s.flux()                         # cell area 1
    rf, tf = s.reaction_forces(), s.traction_forces()
    drag = rf[("cyl", "x")]
    return {"K": 1.0 / U, "U_dimless": U,
                "drag_reaction_dimless": drag, "drag_traction_dimless": tf[("cyl", "x")],
                "lift_reaction_dimless": rf[("cyl", "y")], "lift_traction_dimless": tf[("cyl", "y")],
                "fluid_area_mesh": s.fluid_area, "fluid_area_exact": 1.0 - math.pi * r * r,
                "balance_relerr": rel(drag, s.fluid_area),
                "traction_vs_reaction_relerr": rel(tf[("cyl", "x")], drag)}


def array_stokes(phi, level):
    s, sizes = array_solver(phi, level)
    s.solve(0.0)
    q = array_quantities(s, math.sqrt(phi / math.pi))
    q.update(level=level, ndof=s.ndof, nel=s.nel, **sizes)
    return q, s


def part1(levels, dense_step, log_every=10):
    out = {"description": "Square array of cylinders, periodic in x and y, cell L x L, "
                          "one cylinder of radius a at the centre. K = rho F L^2/(mu U), "
                          "U = mean of u over the whole cell (u = 0 inside the cylinder).",
           "mesh_parameters": dict(ARRAY_MESH, rule="h_bulk = min(L/n_bulk, gap/n_gap)/2^level,"
                                   " h_cyl = min(h_bulk, 2 pi a/n_circ/2^level), gap = L - 2a"),
           "sangani_acrivos": []}
    finest = levels[-1]
    for phi, Ksa in SANGANI_ACRIVOS.items():
        rows = [array_stokes(phi, lev)[0] for lev in levels]
        ref = rows[-1]
        out["sangani_acrivos"].append({
            "phi": phi, "a_over_L": math.sqrt(phi / math.pi), "K_sangani_acrivos": Ksa,
            "levels": rows, "K_reference": ref["K"],
            "K_relerr_two_finest": rel(rows[-2]["K"], ref["K"]),
            "K_relerr_vs_sangani_acrivos": rel(ref["K"], Ksa)})
        log(f"  array phi={phi:.2f}: K = " + ", ".join(f"{r['K']:.6f}" for r in rows)
            + f"  (S&A {Ksa})")
    # dense grid on the finest mesh, spot checks on the two finest
    phis = [round(0.02 + dense_step * i, 6) for i in range(int((0.56 - 0.02) / dense_step + 1e-9) + 1)]
    Ks, drag_tr = [], []
    t0 = time.perf_counter()
    for i, phi in enumerate(phis):
        q, _ = array_stokes(phi, finest)
        Ks.append(q["K"])
        drag_tr.append(q["traction_vs_reaction_relerr"])
        if i % log_every == 0:
            log(f"  dense phi={phi:.3f}: K = {q['K']:.6f}")
    spots = []
    for phi in (0.02, 0.125, 0.275, 0.455, 0.56):
        rows = [array_stokes(phi, lev)[0] for lev in levels[-2:]]
        spots.append({"phi": phi, "levels": [{"level": r["level"], "ndof": r["ndof"], "K": r["K"]} for r in rows],
                          "K_relerr_two_finest": rel(rows[0]["K"], rows[1]["K"])})
    out["dense_grid"] = {"level": finest, "phi": phis, "K": Ks, "max_traction_vs_reaction_relerr": max(drag_tr),
                             "spot_checks": spots, "seconds": time.perf_counter() - t0}
    # PySPH lattice_cylinders
    Lc, ac, Fc = 0.1, 0.02, 1.5e-7
    phi = math.pi * ac * ac / Lc ** 2
    G = Fc * Lc ** 3 / NU ** 2
    rows = []
    for lev in levels:
        q, s = array_stokes(phi, lev)
        V = Fc * Lc ** 2 / NU
        row = {"level": lev, "ndof": s.ndof, "K_stokes": q["K"], "U_stokes": V * q["U_dimless"]}
        row["Re_stokes"] = row["U_stokes"] * 2 * ac / NU
        nit = s.solve(G)
        qn = array_quantities(s, ac / Lc)
        row.update(K_navier_stokes=qn["K"], U_navier_stokes=V * qn["U_dimless"],
                   Re_navier_stokes=V * qn["U_dimless"] * 2 * ac / NU,
                   drag_navier_stokes_N_per_m=RHO * Fc * Lc ** 2 * qn["drag_reaction_dimless"],
                   drag_traction_navier_stokes_N_per_m=RHO * Fc * Lc ** 2 * qn["drag_traction_dimless"],
                   lift_navier_stokes_N_per_m=RHO * Fc * Lc ** 2 * qn["lift_reaction_dimless"],
                   balance_relerr_navier_stokes=qn["balance_relerr"], newton_iterations=nit)
        rows.append(row)
        log(f"  lattice_cylinders level {lev}: K_stokes={row['K_stokes']:.6f} "
            f"K_NS={row['K_navier_stokes']:.6f} Re={row['Re_navier_stokes']:.5f}")
    ref = rows[-1]
    out["lattice_cylinders"] = {
        "description": "PySPH lattice_cylinders: L = 0.1 m, a = 0.02 m, nu = 1e-6 m^2/s, F = 1.5e-7 m/s^2",
        "L": Lc, "a": ac, "F": Fc, "phi": phi, "G": G, "levels": rows,
        "reference": {k: v for k, v in ref.items() if k not in ("level", "ndof")},
        "relerr_two_finest": {k: rel(rows[-2][k], ref[k]) for k in
                           ("K_stokes", "K_navier_stokes", "Re_navier_stokes")}}
    return out


# --------------------------------------------------------------------------
# Part 2: cylinder in a periodic channel
# --------------------------------------------------------------------------

CHANNEL_MESH = {"n_bulk": 8, "n_circ": 24, "n_gap": 2}


def channel_solver(g, level, convection="divergence"):
    lx, r, yc = CH_L / CH_H, g["a"] / CH_H, g["yc"] / CH_H
    gap = min(yc - r, 1.0 - yc - r)
    hb, hc = mesh_sizes(level, r, gap, **CHANNEL_MESH)
    mesh = periodic_cell_mesh(lx, 1.0, 0.5 * lx, yc, r, hb, hc, walls=True, order=ORDER)
    s = CellFlow(mesh, ["cyl", "bottom", "top"], (0.5 * lx, yc), convection=convection)
    return s, {"h_bulk_over_H": hb, "h_cyl_over_H": hc}


def channel_quantities(s, g, F):
    """Dimensional results at body force F (l = H).  With F = 1 for Stokes they
    are the per-unit-F values."""
    lx = CH_L / CH_H
    V = F * CH_H ** 2 / NU                    # velocity scale
    Fs = RHO * F * CH_H ** 2                  # force-per-depth scale
    U = V * s.flux() / lx                     # U = Q/H, cell area lx * 1
    rf, tf = s.reaction_forces(), s.traction_forces()
    tot = rf[("cyl", "x")] + rf[("bottom", "x")] + rf[("top", "x")]
    out = {"F": F, "G": F * CH_H ** 3 / NU ** 2, "U": U, "Q": U * CH_H, "Re": U * 2 * g["a"] / NU,
               "drag": Fs * rf[("cyl", "x")], "lift": Fs * rf[("cyl", "y")],
               "wall_bottom_x": Fs * rf[("bottom", "x")], "wall_top_x": Fs * rf[("top", "x")],
               "wall_bottom_y": Fs * rf[("bottom", "y")], "wall_top_y": Fs * rf[("top", "y")],
               "drag_traction": Fs * tf[("cyl", "x")], "lift_traction": Fs * tf[("cyl", "y")],
               "wall_bottom_x_traction": Fs * tf[("bottom", "x")],
               "wall_top_x_traction": Fs * tf[("top", "x")],
               "body_force_total": Fs * s.fluid_area,
               "body_force_total_exact_area": RHO * F * (CH_L * CH_H - math.pi * g["a"] ** 2),
               "balance_relerr": rel(tot, s.fluid_area)}
    return out


CH_KEYS = ("U", "drag", "lift", "wall_bottom_x", "wall_top_x")


def find_re(s, g, Re_target, G_guess, tol=1e-11, maxit=30):
    """Secant iteration on G (i.e. on F) for Re = U 2a/nu = Re_target."""
    def re_of(G):
        s.solve(G)
        return G * s.flux() / (CH_L / CH_H) * 2 * g["a"] / CH_H

    G0 = G_guess
    R0 = re_of(G0)
    if abs(R0 - Re_target) <= tol * Re_target:
        return G0, 1
    G1 = G0 * Re_target / R0
    R1 = re_of(G1)
    for it in range(maxit):
        if abs(R1 - Re_target) <= tol * Re_target:
            return G1, it + 2
        G2 = G1 + (Re_target - R1) * (G1 - G0) / (R1 - R0)
        G0, R0 = G1, R1
        G1 = G2
        R1 = re_of(G1)
    raise RuntimeError("secant on F did not converge")


def profile_points(g, n=101):
    ys = [CH_H * i / (n - 1) for i in range(n)]
    x2 = CH_L / 2 + 1.5 * g["a"]
    return ys, {"x=0": 0.0, "x=L/2+1.5a": x2}


def eval_profiles(s, g, F):
    """u_x(y) [m/s] at F along the two vertical lines (l = H: dimensionless coords)."""
    ys, lines = profile_points(g)
    V = F * CH_H ** 2 / NU
    out = {}
    for name, xl in lines.items():
        pts = [(xl / CH_H, min(max(y / CH_H, 0.0), 1.0)) for y in ys]
        vals = s.u_at(pts)
        out[name] = {"x": xl, "u": [V * v[0] for v in vals], "v": [V * v[1] for v in vals]}
    return ys, out


def part2(levels, with_profiles=True):
    out = {"description": "One cylinder between no-slip walls y = 0 and y = H, periodic in x "
                          "with period L, cylinder radius a centred at (L/2, y_c). U = Q/H, "
                          "Q = (1/L) int_fluid u dA. drag/lift = force of the fluid on the "
                          "cylinder, wall_*_x = x-force of the fluid on that wall, per unit "
                          "depth and per period (N/m). Reaction-force values; *_traction = "
                          "direct traction integral. wall_*_y (normal force on a wall) "
                          "depends on the pressure level: mean pressure over the fluid = 0.",
           "H": CH_H, "L": CH_L, "rho": RHO, "nu": NU,
           "mesh_parameters": dict(CHANNEL_MESH, rule="h_bulk = min(H/n_bulk, gap/n_gap)/2^level,"
                                   " h_cyl = min(h_bulk, 2 pi a/n_circ/2^level), "
                                   "gap = smallest cylinder-wall gap"),
           "geometries": {}}
    finest = levels[-1]
    for name, g in CHANNEL_GEOMS.items():
        res = {"a": g["a"], "y_c": g["yc"], "blockage": 2 * g["a"] / CH_H, "note": g["note"],
                   "stokes": {"levels": []}, "re10": {"levels": []}}
        re_targets = {"re10": 10.0}
        if name == "B":
            res["re1"] = {"levels": []}
            re_targets["re1"] = 1.0
        for lev in levels:
            t0 = time.perf_counter()
            s, sizes = channel_solver(g, lev)
            s.solve(0.0)
            st = channel_quantities(s, g, 1.0)       # per unit F
            per_unit = {k + "_per_F": st[k] for k in ("U", "Q", "drag", "lift", "wall_bottom_x",
                                                      "wall_top_x", "wall_bottom_y", "wall_top_y",
                                                      "drag_traction", "lift_traction",
                                                      "wall_bottom_x_traction",
                                                      "wall_top_x_traction")}
            per_unit["Re_per_F"] = st["Re"]
            at1e3 = {k: st[k] * 1e-3 for k in CH_KEYS}
            at1e3.update(F=1e-3, Re=st["Re"] * 1e-3)
            res["stokes"]["levels"].append(dict(level=lev, ndof=s.ndof, nel=s.nel, **sizes,
                                                balance_relerr=st["balance_relerr"],
                                                **per_unit, **{"at_F=1e-3": at1e3}))
            if with_profiles and name == "B" and lev >= levels[-2]:
                ys, prof = eval_profiles(s, g, 1.0)
                res.setdefault("profiles_stokes_per_F", {})[lev] = prof
                res["profile_y"] = ys
            # Re per unit G in Stokes flow: first guess for the lowest target Re;
            # higher targets continue from the previous converged state
            re_per_G = s.flux() / (CH_L / CH_H) * 2 * g["a"] / CH_H
            prev = None
            for key, Re_t in sorted(re_targets.items(), key=lambda kv: kv[1]):
                if res[key]["levels"]:           # the coarser mesh's answer
                    Gg = res[key]["levels"][-1]["G"]
                elif prev is None:
                    Gg = Re_t / re_per_G
                else:
                    Gg = prev[0] * Re_t / prev[1]
                G, nsec = find_re(s, g, Re_t, Gg)
                prev = (G, Re_t)
                F = G * NU ** 2 / CH_H ** 3
                q = channel_quantities(s, g, F)
                q.update(level=lev, ndof=s.ndof, secant_iterations=nsec)
                if key == "re10" and lev == finest:
                    # extra check: advective form of the convective term, same F
                    sa, _ = channel_solver(g, lev, convection="advective")
                    sa.gf.vec.data = s.gf.vec
                    sa.solve(G)
                    qa = channel_quantities(sa, g, F)
                    q["advective_form_check"] = {k: qa[k] for k in CH_KEYS + ("Re", "balance_relerr")}
                    q["advective_form_check"]["relerr_vs_divergence_form"] = {
                        k: rel(qa[k], q[k]) for k in ("U", "drag", "wall_bottom_x", "wall_top_x")}
                    q["advective_form_check"]["lift_diff_over_drag"] = abs(qa["lift"] - q["lift"]) / abs(q["drag"])
                if with_profiles and name == "B" and key == "re10" and lev >= levels[-2]:
                    _, prof = eval_profiles(s, g, F)
                    res.setdefault("profiles_re10", {})[lev] = prof
                res[key]["levels"].append(q)
            log(f"  channel {name} level {lev} (ndof {s.ndof}, {time.perf_counter() - t0:.1f} s): "
                f"U/F={per_unit['U_per_F']:.8e} drag/F={per_unit['drag_per_F']:.8e} | Re10: "
                f"F={res['re10']['levels'][-1]['F']:.8e} drag={res['re10']['levels'][-1]['drag']:.8e} "
                f"lift={res['re10']['levels'][-1]['lift']:.4e}")
        # references and relative differences
        st_keys = [k for k in res["stokes"]["levels"][-1] if k.endswith("_per_F")]
        lv = res["stokes"]["levels"]
        res["stokes"]["reference"] = {k: lv[-1][k] for k in st_keys}
        res["stokes"]["reference"]["at_F=1e-3"] = lv[-1]["at_F=1e-3"]
        res["stokes"]["relerr_two_finest"] = {k: rel(lv[-2][k], lv[-1][k]) for k in st_keys}
        for k in ("lift_per_F", "lift_traction_per_F"):      # lift ~ 0: relative to drag
            res["stokes"]["relerr_two_finest"][k] = abs(lv[-2][k] - lv[-1][k]) / abs(lv[-1]["drag_per_F"])
        for key in re_targets:
            lv = res[key]["levels"]
            keys = ("F", "U", "Re", "drag", "lift", "wall_bottom_x", "wall_top_x",
                    "wall_bottom_y", "wall_top_y", "drag_traction", "lift_traction")
            res[key]["reference"] = {k: lv[-1][k] for k in keys}
            res[key]["relerr_two_finest"] = {k: rel(lv[-2][k], lv[-1][k]) for k in keys}
            if abs(lv[-1]["lift"]) < 1e-6 * abs(lv[-1]["drag"]):   # symmetric: lift ~ 0
                for k in ("lift", "lift_traction"):
                    res[key]["relerr_two_finest"][k] = abs(lv[-2][k] - lv[-1][k]) / abs(lv[-1]["drag"])
            res[key]["lift_diff_two_finest_over_drag"] = abs(lv[-2]["lift"] - lv[-1]["lift"]) / abs(lv[-1]["drag"])
        for pk in ("profiles_stokes_per_F", "profiles_re10"):
            if pk in res:
                pl = res[pk]
                l1, l2 = sorted(pl)[-2:]
                diffs = {}
                for line in pl[l2]:
                    a1, a2 = pl[l1][line]["u"], pl[l2][line]["u"]
                    diffs[line] = max(abs(x - y) for x, y in zip(a1, a2)) / max(abs(y) for y in a2)
                res[pk] = {"reference": pl[l2], "max_diff_two_finest_over_max_u": diffs,
                               "levels_compared": [l1, l2]}
        out["geometries"][name] = res
    # PySPH periodic_cylinders (Ellero & Adams 2011 setup): geometry A scaled
    out["pysph_periodic_cylinders"] = pysph_periodic_cylinders(levels)
    return out


def pysph_periodic_cylinders(levels):
    """PySPH examples periodic_cylinders (Ellero & Adams 2011; Adami et al. 2013):
    a = 0.02, H = 4a, L = 6a, nu = 1e-4, F = 2.5e-4 -- geometry A scaled by 80."""
    a, H, L, nu, F = 0.02, 0.08, 0.12, 1e-4, 2.5e-4
    g = CHANNEL_GEOMS["A"]
    rows = []
    for lev in levels:
        s, _ = channel_solver(g, lev)
        G = F * H ** 3 / nu ** 2
        s.solve(0.0)
        s.solve(G)
        lx = L / H
        V, Fs = F * H ** 2 / nu, RHO * F * H ** 2
        rf = s.reaction_forces()
        U = V * s.flux() / lx
        umax = max(V * v[0] for v in s.u_at([(0.0, i / 200) for i in range(201)]))
        rows.append({"level": lev, "ndof": s.ndof, "G": G, "U": U, "u_max_at_x0": umax, "Re_a_umax": a * umax / nu,
                         "Re_2a_U": U * 2 * a / nu, "drag": Fs * rf[("cyl", "x")],
                         "wall_bottom_x": Fs * rf[("bottom", "x")], "wall_top_x": Fs * rf[("top", "x")]})
    keys = ("U", "u_max_at_x0", "drag", "wall_bottom_x")
    return {"description": "PySPH periodic_cylinders / Ellero & Adams (2011): a = 0.02 m, "
                            "H = 4a, L = 6a, rho = 1000, nu = 1e-4 m^2/s, F = 2.5e-4 m/s^2, "
                            "cylinder centred (geometry A scaled by 80). u_max_at_x0 = max of "
                            "u on x = 0 (sampled at 201 points).",
                "a": a, "H": H, "L": L, "nu": nu, "F": F, "levels": rows, "reference": rows[-1],
                "relerr_two_finest": {k: rel(rows[-2][k], rows[-1][k]) for k in keys}}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="two coarse meshes, coarse phi grid")
    ap.add_argument("--out", type=Path, default=None,
                    help="results folder (default benchmarks/results; with --quick results/quick)")
    args = ap.parse_args(argv)
    folder = args.out or (RESULTS / "quick" if args.quick else RESULTS)
    folder.mkdir(parents=True, exist_ok=True)
    levels = [0, 1] if args.quick else [0, 1, 2]
    dense_step = 0.06 if args.quick else 0.005
    t0 = time.perf_counter()
    res = {"meta": {"script": "benchmarks/fem_reference.py", "command": " ".join(sys.argv),
                        "quick": args.quick, "levels": levels,
                        "order": ORDER, "convection": "divergence", "rho": RHO, "nu": NU, "mu": MU,
                        "ngsolve_version": ngs.__version__, "python": platform.python_version(),
                        "threads": 1, "machine": platform.machine()}}
    log("Part 1: square array")
    t1 = time.perf_counter()
    res["array"] = part1(levels, dense_step)
    res["meta"]["array_seconds"] = time.perf_counter() - t1
    log("Part 2: channel")
    t1 = time.perf_counter()
    res["channel"] = part2(levels)
    res["meta"]["channel_seconds"] = time.perf_counter() - t1
    res["meta"]["run_seconds"] = time.perf_counter() - t0
    (folder / "fem_reference.json").write_text(json.dumps(res, indent=1))
    write_md(res, folder / "fem_reference.md")
    log(f"\nwrote {folder / 'fem_reference.json'} and .md in {res['meta']['run_seconds']:.1f} s")
    log("\nSummary (finest level):")
    for r in res["array"]["sangani_acrivos"]:
        log(f"  array phi={r['phi']:.2f}: K = {r['K_reference']:.6f} (S&A {r['K_sangani_acrivos']}, "
            f"mesh rel. diff {r['K_relerr_two_finest']:.1e})")
    lc = res["array"]["lattice_cylinders"]["reference"]
    log(f"  lattice_cylinders: K Stokes = {lc['K_stokes']:.6f}, K NS = {lc['K_navier_stokes']:.6f}, "
        f"Re = {lc['Re_navier_stokes']:.6f}")
    for n, g in res["channel"]["geometries"].items():
        s, r10 = g["stokes"]["reference"], g["re10"]["reference"]
        log(f"  channel {n}: Stokes U/F = {s['U_per_F']:.7e} s, drag/F = {s['drag_per_F']:.7e} kg/m; "
            f"Re10: F = {r10['F']:.7e}, U = {r10['U']:.7e}, drag = {r10['drag']:.7e}, "
            f"lift = {r10['lift']:.4e}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
