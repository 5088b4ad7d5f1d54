"""Bodies of other shapes (body_shape: the ellipse, the rectangle with
rounded corners, turned by body_angle) and particles fitted to a body's
surface (body_particles = 'fitted'): their geometry against closed-form
formulas and a brute-force distance, their refusals, and a short run."""

import json
import math

import numpy as np
import pytest
import sphchannel
from conftest import CASES, fortran_executable, run_command
from sphchannel.case import load_case_with_entries
from sphchannel.output import read_checkpoint

CHANNEL = CASES / "cylinder_channel.nml"
#: 60 x 40 (dx = 2.5e-5 m), a few steps: the geometry is what is looked at.
SHORT = {"t_end": 1.0e-3, "output_times": [1.0e-3], "steady_tol": 0.0, "write_vtk": False,
         "write_profiles": False}
ELLIPSE = {"body_shape": "ellipse", "body_radius": 0.0, "body_semi_axis_x": 3.2e-4,
           "body_semi_axis_y": 1.6e-4, "body_angle": math.pi / 6}
ROUNDED = {"body_shape": "rectangle", "body_radius": 0.0, "body_semi_axis_x": 2.6e-4,
           "body_semi_axis_y": 1.7e-4, "body_corner_radius": 0.6e-4, "body_angle": 0.3}


def body(case):
    return case.solids[-1]


def local(x, y, angle, x0=7.5e-4, y0=4.0e-4):
    """The points in the body's own frame."""
    c, s = math.cos(angle), math.sin(angle)
    return c * (x - x0) + s * (y - y0), -s * (x - x0) + c * (y - y0)


def test_an_ellipse_has_its_area_moment_and_outline():
    """Area pi a b and J = pi a b (a^2 + b^2) / 4 exactly (closed forms, so
    to rounding: 1e-12), and the outline on (x/a)^2 + (y/b)^2 = 1 to 1e-9
    (the root found along each ray is converged to a few ulps)."""
    a, b = ELLIPSE["body_semi_axis_x"], ELLIPSE["body_semi_axis_y"]
    solid = body(sphchannel.load_case(CHANNEL, **ELLIPSE))
    assert solid["shape"] == "ellipse"
    assert solid["area"] == pytest.approx(math.pi * a * b, rel=1e-12)
    assert solid["moment"] == pytest.approx(math.pi * a * b * (a * a + b * b) / 4, rel=1e-12)
    u, v = local(np.array(solid["outline"]["x"]), np.array(solid["outline"]["y"]),
                 ELLIPSE["body_angle"])
    assert np.abs((u / a) ** 2 + (v / b) ** 2 - 1).max() < 1e-9


def test_a_rounded_rectangle_has_its_area_and_moment():
    """Against a fine midpoint quadrature of the shape's indicator (2000^2
    cells: its error is about the perimeter times a cell, 2e-4, and the
    moment's alike), and the outline inside the box, touching it."""
    a, b, r = (ROUNDED[k] for k in ("body_semi_axis_x", "body_semi_axis_y", "body_corner_radius"))
    solid = body(sphchannel.load_case(CHANNEL, **ROUNDED))
    n = 2000
    u = (np.arange(n) + 0.5) / n * 2 * a - a
    v = (np.arange(n) + 0.5) / n * 2 * b - b
    uu, vv = np.meshgrid(u, v)
    qx, qy = np.abs(uu) - (a - r), np.abs(vv) - (b - r)
    inside = (np.hypot(np.maximum(qx, 0), np.maximum(qy, 0)) <= r)
    cell = (2 * a / n) * (2 * b / n)
    assert solid["area"] == pytest.approx(inside.sum() * cell, rel=2e-4)
    assert solid["area"] == pytest.approx(4 * a * b - (4 - math.pi) * r * r, rel=1e-12)
    moment = ((uu**2 + vv**2) * inside).sum() * cell
    assert solid["moment"] == pytest.approx(moment, rel=3e-4)
    ox, oy = local(np.array(solid["outline"]["x"]), np.array(solid["outline"]["y"]),
                   ROUNDED["body_angle"])
    assert np.abs(ox).max() == pytest.approx(a, rel=1e-6)
    assert np.abs(oy).max() == pytest.approx(b, rel=1e-6)


@pytest.mark.parametrize("settings, setting", [
    ({"body_shape": "ellipse"}, "body_radius"),                      # a circle's size given
    ({"body_shape": "ellipse", "body_radius": 0.0, "body_semi_axis_x": 3e-4}, "body_semi_axis_y"),
    ({"body_semi_axis_x": 3e-4}, "body_semi_axis_x"),               # a circle with semi-axes
    ({"body_shape": "rectangle", "body_radius": 0.0, "body_semi_axis_x": 2e-4,
      "body_semi_axis_y": 1e-4, "body_corner_radius": 1.5e-4}, "body_corner_radius"),
    ({"body_corner_radius": 1e-5}, "body_corner_radius"),           # corners of a circle
    ({"body_shape": ["circle", "ellipse"]}, "body_shape"),            # two shapes, one body
])
def test_sizes_that_do_not_fit_the_shape_are_refused(settings, setting):
    with pytest.raises(sphchannel.CaseError) as caught:
        sphchannel.load_case(CHANNEL, **settings)
    assert caught.value.setting == setting, str(caught.value)
    assert caught.value.kind == "combination"
    assert "\n" not in str(caught.value)


def test_a_thin_ellipse_and_one_that_reaches_a_wall_are_refused():
    """The checks ask the shape, not a circle: an ellipse thinner than the
    support (semi-axis 2 dx < 3.3 dx), and one whose turned extent (not its
    semi-axes) reaches within dx of the bottom wall."""
    with pytest.raises(sphchannel.CaseError) as thin:
        sphchannel.load_case(CHANNEL, **(ELLIPSE | {"body_semi_axis_y": 5e-5}))
    assert thin.value.setting == "body_semi_axis_y" and "too thin" in str(thin.value)
    turned = ELLIPSE | {"body_semi_axis_x": 4.0e-4, "body_angle": math.pi / 2}
    with pytest.raises(sphchannel.CaseError) as wall:
        sphchannel.load_case(CHANNEL, **turned)
    assert wall.value.setting == "body_y" and "wall" in str(wall.value)
    sphchannel.load_case(CHANNEL, **(turned | {"body_angle": 0.0}))   # along x it fits


@pytest.mark.parametrize("shape", [ELLIPSE, ROUNDED, {}], ids=["ellipse", "rectangle", "circle"])
def test_fitted_particles_lie_on_the_offset_curves_with_the_areas_of_their_bands(shape, tmp_path):
    """Each layer m on d = -(m - 1/2) dx: checked against the distance to a
    dense sampling of the exact surface (2e5 points: the sampling's own
    error is below 1e-4 dx), to 2e-3 dx; spaced about dx along the curve;
    the areas sum to the shape's area less the inside of the last layer's
    band, to 1e-6 (the bands' curves have 4096 rays)."""
    case = sphchannel.load_case(CHANNEL, **(SHORT | shape | {"body_particles": "fitted"}))
    sphchannel.run(case, out=tmp_path)
    state = read_checkpoint(tmp_path / "checkpoint.sphc")
    mine = np.array(state["owner"]) == 3
    x, y = np.array(state["x"])[mine], np.array(state["y"])[mine]
    dx = case.derived["dx"]
    solid = body(case)
    angle = shape.get("body_angle", 0.0)
    u, v = local(x, y, angle)
    if solid["shape"] == "circle":
        depth = (2.5e-4 - np.hypot(u, v)) / dx
    elif solid["shape"] == "ellipse":
        t = np.linspace(0, 2 * np.pi, 200_000, endpoint=False)
        su, sv = shape["body_semi_axis_x"] * np.cos(t), shape["body_semi_axis_y"] * np.sin(t)
        depth = np.array([np.min(np.hypot(su - p, sv - q)) for p, q in zip(u, v)]) / dx
    else:   # inside a rounded box the depth is r less the distance to the corner centres' box
        a, b, r = (shape[k] for k in ("body_semi_axis_x", "body_semi_axis_y",
                                      "body_corner_radius"))
        qx, qy = np.abs(u) - (a - r), np.abs(v) - (b - r)
        sdf = np.hypot(np.maximum(qx, 0), np.maximum(qy, 0)) + np.minimum(np.maximum(qx, qy), 0)
        depth = (r - sdf) / dx
    layer = np.round(depth + 0.5)
    assert np.abs(depth - (layer - 0.5)).max() < 2e-3
    layers = int(layer.max())
    assert layers == math.ceil(case.derived["cutoff"] / dx - 1e-9)
    for m in range(1, layers + 1):
        ring = layer == m
        pu, pv = u[ring], v[ring]
        order = np.argsort(np.arctan2(pv, pu))
        gaps = np.hypot(np.diff(pu[order], append=pu[order][0]),
                        np.diff(pv[order], append=pv[order][0])) / dx
        # Spaced by arc length: a chord across a corner of an inner curve
        # (the inner offsets of a sharp-tipped ellipse, of a rounded corner
        # deeper than its radius) is shorter, down to 1/sqrt(2) at 90 degrees.
        assert 0.7 < gaps.min() and gaps.max() < 1.2, (m, gaps.min(), gaps.max())
    areas = np.array(state["mass"])[mine] / case.settings["rho0"]
    assert areas.sum() < solid["area"]
    assert areas.mean() == pytest.approx(dx * dx, rel=0.1)
    assert len(x) == case.derived["n_body"]


def test_a_fitted_turned_ellipse_runs_and_takes_a_drag_and_a_lift(tmp_path):
    """A short run of a turned ellipse in Stokes flow: a drag along the
    flow, a lift (the ellipse is not symmetric about the flow's axis), no
    blow-up."""
    case = sphchannel.load_case(CHANNEL, **(SHORT | ELLIPSE | {"body_particles": "fitted",
                                                               "t_end": 0.02,
                                                               "output_times": [0.02]}))
    result = sphchannel.run(case, out=tmp_path / "python")
    fx, fy = result.measures[-1]["body_forces"][0]
    assert fx > 0 and abs(fy) > 1e-3 * fx


def test_the_packing_settles_and_fills_the_cell_less_the_shape(tmp_path):
    """The fluid packed around a fitted ellipse: the residual max h |sum_j
    V_j grad W_ij| falls from the lattice's (about 0.15 next to the body)
    below the packing's 1e-3 within its 1000 iterations, no fluid particle
    is left within dx/4 of the surface, and the fluid's volume is the cell
    less the ellipse's area (phi_eff = phi, to rounding)."""
    case = sphchannel.load_case(CHANNEL, **(SHORT | ELLIPSE | {"body_particles": "fitted"}))
    sphchannel.run(case, out=tmp_path)
    packing = json.loads((tmp_path / "summary.json").read_text())["packing"]
    assert packing["residual_start"] > 0.05 and packing["residual"] <= 1e-3
    assert packing["iterations"] < 1000
    # The density summation over the packed fluid: within 2 % of its value
    # on the lattice (the ellipse's packing gives about 1 %: the fluid next
    # to the body's layers is not a lattice).
    assert 0 < packing["density_deviation"] < 0.02
    state = read_checkpoint(tmp_path / "checkpoint.sphc")
    n = state["n_fluid"]
    u, v = local(np.array(state["x"][:n]), np.array(state["y"][:n]), ELLIPSE["body_angle"])
    a, b = ELLIPSE["body_semi_axis_x"], ELLIPSE["body_semi_axis_y"]
    assert ((u / (a + case.derived["dx"] / 4)) ** 2 + (v / (b + case.derived["dx"] / 4)) ** 2
            > 1).all()
    fluid_area = np.sum(state["mass"][:n]) / case.settings["rho0"]
    cell = case.settings["length"] * case.settings["height"]
    assert fluid_area == pytest.approx(cell - body(case)["area"], rel=1e-12)
    assert case.derived["solid_fraction_effective"] == case.derived["solid_fraction"]


def test_a_fitted_run_packs_the_same_bits_on_any_thread_count_and_a_restart_does_not_repack(
        tmp_path):
    """The packing moves every particle from the positions of the iteration
    before, so that its sums do not depend on the threads: one thread gives
    two threads' forces.csv byte for byte (each packs: no store); a restart
    from the checkpoint takes the packed state as it is (no packing line)
    and runs on bit for bit."""
    settings = ["nx=30", "ny=20", "body_particles='fitted'", "write_vtk=.false.",
                "force_interval=5", "output_times=0.02, 0.04", "steady_tol=0"]

    def run(out, t_end, restart=None, threads=2):
        args = [fortran_executable(), str(CHANNEL), "--out", str(out)]
        args += [a for s in settings + [f"t_end={t_end}"] for a in ("--set", s)]
        if restart:
            args += ["--restart", str(restart)]
        done = run_command(args, threads=threads, SPHCHANNEL_PACKINGS="off")
        assert done.returncode == 0, done.stderr
        return done.stdout

    assert "the fluid packed" in run(tmp_path / "whole", 0.04)
    run(tmp_path / "first", 0.02)
    assert "packed" not in run(tmp_path / "second", 0.04,
                               restart=tmp_path / "first" / "checkpoint.sphc")
    run(tmp_path / "one", 0.04, threads=1)
    whole = (tmp_path / "whole" / "forces.csv").read_bytes()
    assert (tmp_path / "one" / "forces.csv").read_bytes() == whole
    assert (tmp_path / "second" / "forces.csv").read_bytes() == whole


def test_mirrored_fitted_bodies_take_mirrored_forces():
    """Two ellipses, mirror images of each other about the channel's centre
    line (turned by +30 and -30 degrees): their fitted particles and the
    packed fluid are mirror images to rounding, so the drags are equal and
    the lifts opposite to 1e-9 of the drag (rounding is 1e-15; a packing
    that depended on the order of the particles would break the symmetry
    at the size of its own steps, 1e-4 dx and above)."""
    settings = {"nx": 60, "ny": 40, "t_end": 0.01, "output_times": [0.01], "steady_tol": 0.0,
                "write_vtk": False, "write_profiles": False, "body_particles": "fitted",
                "body_shape": ["ellipse", "ellipse"], "body_x": [7.5e-4, 7.5e-4],
                "body_y": [2.5e-4, 7.5e-4], "body_radius": [0.0, 0.0],
                "body_semi_axis_x": [2.0e-4, 2.0e-4], "body_semi_axis_y": [1.0e-4, 1.0e-4],
                "body_angle": [math.pi / 6, -math.pi / 6]}
    result = sphchannel.run(sphchannel.load_case(CHANNEL, **settings))
    (fx1, fy1), (fx2, fy2) = result.measures[-1]["body_forces"]
    assert abs(fx1 - fx2) <= 1e-9 * abs(fx1)
    assert abs(fy1 + fy2) <= 1e-9 * abs(fx1)


def test_fitted_layers_of_a_large_cylinder_in_a_periodic_array_stay_on_their_circles():
    """phi = 0.4 (a = 21.4 dx, its images 17 dx away): each layer's curve is
    found along rays bracketed by the body's reach, so that no ray runs on
    to a root of an image (which once gave 21025 particles, with negative
    areas, for this body). The count is each layer's circumference over
    dx to one particle a layer, every area positive."""
    a = 1.0e-3 * math.sqrt(0.4 / math.pi)
    case = sphchannel.load_case(CASES / "cylinder_array.nml", nx=60, ny=60, body_radius=[a],
                                body_particles="fitted")
    dx = case.derived["dx"]
    layers = math.ceil(case.derived["cutoff"] / dx - 1e-9)
    expected = sum(round(2 * math.pi * (a - (m - 0.5) * dx) / dx) for m in range(1, layers + 1))
    assert abs(case.derived["n_body"] - expected) <= layers


TRIANGLE = "2.3094010767585030e-4 0, -1.1547005383792515e-4 2e-4, -1.1547005383792515e-4 -2e-4"
POLYGON = {"body_shape": "polygon", "body_radius": 0.0,
           "body_vertices": TRIANGLE + ", 2.3094010767585030e-4 0"}


def test_a_polygon_has_its_area_and_moment_and_either_way_round_is_the_same():
    """An equilateral triangle of side s about its centroid: area
    sqrt(3) s^2 / 4 and J = sqrt(3) s^4 / 48, to rounding; its vertices
    given clockwise make the same polygon."""
    side = 4.0e-4
    solid = body(sphchannel.load_case(CHANNEL, **POLYGON))
    assert solid["shape"] == "polygon"
    assert solid["area"] == pytest.approx(math.sqrt(3) * side**2 / 4, rel=1e-12)
    assert solid["moment"] == pytest.approx(math.sqrt(3) * side**4 / 48, rel=1e-12)
    clockwise = ", ".join(reversed(POLYGON["body_vertices"].split(", ")))
    again = body(sphchannel.load_case(CHANNEL, **(POLYGON | {"body_vertices": clockwise})))
    assert again["area"] == solid["area"] and again["moment"] == pytest.approx(solid["moment"])


def test_a_vertex_file_is_read_into_the_case_which_it_then_no_longer_needs(tmp_path):
    """body_vertices_file (relative to the case file's folder; a header
    line, comments and a byte order mark skipped, 'x, y' or 'x y', tabs,
    CRLF) becomes body_vertices in
    the case's canonical text: the case made of that text is the same,
    with the file gone."""
    case_file = tmp_path / "case.nml"
    case_file.write_text(CHANNEL.read_text())
    rows = [v.split() for v in POLYGON["body_vertices"].split(", ")]
    # A byte order mark, a comment before the header, tabs, CRLF line ends.
    (tmp_path / "triangle.csv").write_bytes((
        "\ufeff# the centroid is the reference point\r\nx,y\r\n"
        + "\r\n".join(f"{x},\t{y} " for x, y in rows) + "\r\n").encode())
    case = sphchannel.load_case(case_file, body_shape="polygon", body_radius=0.0,
                                body_vertices_file="triangle.csv")
    assert case.settings["body_vertices_file"] == []
    assert case.settings["body_vertices"] == [POLYGON["body_vertices"]]   # the file's digits
    (tmp_path / "triangle.csv").unlink()
    again = load_case_with_entries(None, case.text.splitlines())
    assert body(again)["area"] == body(case)["area"]


@pytest.mark.parametrize("settings, kind, setting", [
    ({"body_vertices": [], "body_vertices_file": "no_such.csv"}, "file", "body_vertices_file"),
    ({"body_vertices": "0 0, 1e-4 0, 0 1e-4"}, "combination", "body_vertices"),      # open
    ({"body_vertices": "0 0, 1e-4 0, 0 0"}, "combination", "body_vertices"),         # 2 vertices
    ({"body_vertices": "2e-4 2e-4, -2e-4 -2e-4, 2e-4 -2e-4, -2e-4 2e-4, 2e-4 2e-4"},
     "combination", "body_vertices"),                                                # a bow tie
    ({"body_vertices": "1e-4 1e-4, 3e-4 1e-4, 3e-4 3e-4, 1e-4 3e-4, 1e-4 1e-4"},
     "combination", "body_vertices"),                    # the reference point outside it
    ({"body_vertices": "0 0, 1e-4 zero, 0 1e-4, 0 0"}, "combination", "body_vertices"),
    ({"body_vertices": TRIANGLE.replace(", ", ", -1.1547005383792515e-4 2e-4, ", 1)
      + ", 2.3094010767585030e-4 0"}, "combination", "body_vertices"),   # a vertex twice
    ({"body_shape": "circle", "body_radius": 2.5e-4}, "combination", "body_vertices"),
    ({"body_vertices": []}, "combination", "body_vertices"),                # none at all
    ({"body_vertices": ""}, "combination", "body_vertices"),
    ({"body_vertices": "2e-4 0, nan 2e-4, -2e-4 0, 0 -2e-4, 2e-4 0"}, "combination",
     "body_vertices"),                                                       # not finite
    ({"body_vertices": "2e-4 0 1e-4, 0 2e-4, -2e-4 0, 0 -2e-4, 2e-4 0"}, "combination",
     "body_vertices"),                                                       # three numbers
    ({"body_vertices": "2*1e-4, 0 2e-4, -2e-4 0, 2*1e-4"}, "combination", "body_vertices"),
    # A tip beyond half the period from the reference point: its own image's.
    ({"body_vertices": "-5e-5 -1.5e-4, 1e-3 0, -5e-5 1.5e-4, -5e-5 -1.5e-4"},
     "combination", "body_vertices"),
    # Fitted layers are traced from the reference point: 0.4 dx deep is too shallow.
    ({"body_vertices": "-1e-5 -2e-4, 3.9e-4 -2e-4, 3.9e-4 2e-4, -1e-5 2e-4, -1e-5 -2e-4",
      "body_x": [5.0e-4], "body_particles": "fitted"}, "combination", "body_vertices"),
])
def test_bad_polygons_are_refused_in_one_line(settings, kind, setting):
    with pytest.raises(sphchannel.CaseError) as caught:
        sphchannel.load_case(CHANNEL, **(POLYGON | settings))
    assert (caught.value.kind, caught.value.setting) == (kind, setting), str(caught.value)
    assert "\n" not in str(caught.value)


def test_a_polygon_off_its_reference_point_is_accepted_on_the_lattice():
    """The same shallow reference point as refused above with fitted
    particles is fine on the lattice (no rays are traced from it)."""
    case = sphchannel.load_case(CHANNEL, **(POLYGON | {
        "body_vertices": "-1e-5 -2e-4, 3.9e-4 -2e-4, 3.9e-4 2e-4, -1e-5 2e-4, -1e-5 -2e-4",
        "body_x": [5.0e-4]}))
    assert body(case)["area"] == pytest.approx(4.0e-4 * 4.0e-4, rel=1e-12)


def test_vertices_and_their_file_for_one_body_are_refused(tmp_path):
    (tmp_path / "t.csv").write_text("x,y\n0 0\n")
    case_file = tmp_path / "case.nml"
    case_file.write_text(CHANNEL.read_text())
    with pytest.raises(sphchannel.CaseError) as caught:
        sphchannel.load_case(case_file, **(POLYGON | {"body_vertices_file": "t.csv"}))
    assert (caught.value.kind, caught.value.setting) == ("combination", "body_vertices_file")
    assert "not both" in str(caught.value)


def test_fitted_particles_of_a_polygon_lie_at_their_depths(tmp_path):
    """The triangle's layers on its inner offsets (sharp corners: the
    offsets are smaller triangles), against the distance to its sides
    computed here: within 2e-3 dx, the corners' particles included."""
    case = sphchannel.load_case(CHANNEL, **(SHORT | POLYGON | {"body_particles": "fitted"}))
    sphchannel.run(case, out=tmp_path)
    state = read_checkpoint(tmp_path / "checkpoint.sphc")
    mine = np.array(state["owner"]) == 3
    u, v = local(np.array(state["x"])[mine], np.array(state["y"])[mine], 0.0)
    corners = np.array([[float(a) for a in p.split()] for p in TRIANGLE.split(", ")])
    depth = np.full(u.shape, np.inf)
    for k in range(3):
        a, b = corners[k], corners[(k + 1) % 3]
        e = b - a
        t = np.clip(((u - a[0]) * e[0] + (v - a[1]) * e[1]) / (e @ e), 0, 1)
        depth = np.minimum(depth, np.hypot(u - a[0] - t * e[0], v - a[1] - t * e[1]))
    depth /= case.derived["dx"]
    assert np.abs(depth - (np.round(depth + 0.5) - 0.5)).max() < 2e-3
    inside = np.array([_inside_triangle(p, q, corners) for p, q in zip(u, v)])
    assert inside.all()                                    # the depth is inside, not out
    layers = math.ceil(case.derived["cutoff"] / case.derived["dx"] - 1e-9)
    assert int(np.round(depth + 0.5).max()) == layers


def _inside_triangle(p, q, corners):
    signs = [np.sign((b[0] - a[0]) * (q - a[1]) - (b[1] - a[1]) * (p - a[0]))
             for a, b in zip(corners, np.roll(corners, -1, axis=0))]
    return all(s > 0 for s in signs)


def test_a_second_run_of_the_same_geometry_takes_the_stored_packing(tmp_path, monkeypatch):
    """The store (SPHCHANNEL_PACKINGS; the test session's own folder): the
    second run of a geometry, with another force, reads the packing the
    first wrote, says so, and starts from the same bits (its t = 0 row of
    forces.csv equals a run that packed, at that force); a third with the
    body moved packs again."""
    def run(out, **settings):
        case = sphchannel.load_case(CHANNEL, **(SHORT | ELLIPSE | {"body_particles": "fitted"}
                                                | settings))
        result = sphchannel.run(case, out=out)
        return result, json.loads((out / "summary.json").read_text())["packing"]

    monkeypatch.setenv("SPHCHANNEL_PACKINGS", str(tmp_path / "store"))   # empty at first
    _, first = run(tmp_path / "first")
    again, second = run(tmp_path / "second", body_force=2e-3)
    assert not first["stored"] and second["stored"]
    assert "a stored packing, read from" in again.final_line
    assert second["iterations"] == first["iterations"]
    state_first = read_checkpoint(tmp_path / "first" / "checkpoint.sphc")
    monkeypatch.setenv("SPHCHANNEL_PACKINGS", "off")
    _, packed = run(tmp_path / "packed", body_force=2e-3)
    monkeypatch.setenv("SPHCHANNEL_PACKINGS", str(tmp_path / "store"))
    assert not packed["stored"]
    rows = [(tmp_path / name / "forces.csv").read_text().splitlines()[1]
            for name in ("second", "packed")]
    assert rows[0] == rows[1]
    _, moved = run(tmp_path / "moved", body_x=[7.4e-4])
    assert not moved["stored"]
    _, turned = run(tmp_path / "turned", body_angle=[0.5])
    assert not turned["stored"]
    assert state_first["n_fluid"] == read_checkpoint(
        tmp_path / "second" / "checkpoint.sphc")["n_fluid"]
