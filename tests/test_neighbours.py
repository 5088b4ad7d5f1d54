"""The paper's all-pair search and the cell-linked list find the same
neighbours, and both agree with a brute-force NumPy count, periodic in x."""

import numpy as np
import pytest
import sphchannel
from conftest import CASES
from sphchannel import _core


def fluid_first(x, y, solid):
    """The points with the fluid ones (solid False) first, as the state
    lays them out, and how many are fluid."""
    order = np.argsort(solid, kind="stable")
    return x[order], y[order], int(np.count_nonzero(~solid))


def neighbour_sets(all_pair, length, reach, x, y, n_fluid, length_y=0.0):
    n = x.size
    start, index, _n_index, status = _core.sph_api.neighbours(
        all_pair, length, length_y, reach, x, y, n_fluid, 200 * n)
    assert status == 0
    return [set(index[start[i] - 1:start[i + 1] - 1].tolist()) for i in range(n)]


def brute_force(length, reach, x, y, n_fluid, length_y=0.0):
    dx = x[:, None] - x[None, :]
    dx -= length * np.round(dx / length)
    dy = y[:, None] - y[None, :]
    if length_y > 0:
        dy -= length_y * np.round(dy / length_y)
    close = dx**2 + dy**2 < reach**2
    np.fill_diagonal(close, False)
    # Solid particles (after the fluid) list only fluid neighbours.
    solid = np.arange(x.size) >= n_fluid
    close &= ~(solid[:, None] & solid[None, :])
    return [set((np.nonzero(row)[0] + 1).tolist()) for row in close]


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("length", [1.0, 0.35])
def test_all_pair_and_cell_list_find_the_same_neighbours(seed, length):
    rng = np.random.default_rng(seed)
    n = 600
    x = rng.uniform(0.0, length, n)
    y = rng.uniform(-0.1, 1.1, n)
    x, y, n_fluid = fluid_first(x, y, (y < 0) | (y > 1))
    reach = 0.11
    cell = neighbour_sets(False, length, reach, x, y, n_fluid)
    pair = neighbour_sets(True, length, reach, x, y, n_fluid)
    assert cell == pair
    assert cell == brute_force(length, reach, x, y, n_fluid)


@pytest.mark.parametrize("seed", [0, 1])
@pytest.mark.parametrize("length_y", [1.0, 0.3])
def test_the_lists_wrap_across_y_when_it_is_periodic(seed, length_y):
    """A periodic y (the bodies' arrays) finds neighbours across the period,
    in both searches, as a brute-force count with the minimum image in y."""
    rng = np.random.default_rng(seed)
    n = 500
    x = rng.uniform(0.0, 0.7, n)
    y = rng.uniform(0.0, length_y, n)
    x, y, n_fluid = fluid_first(x, y, rng.uniform(size=n) < 0.1)
    reach = 0.11
    cell = neighbour_sets(False, 0.7, reach, x, y, n_fluid, length_y)
    pair = neighbour_sets(True, 0.7, reach, x, y, n_fluid, length_y)
    assert cell == pair
    assert cell == brute_force(0.7, reach, x, y, n_fluid, length_y)
    assert any(abs(y[i] - y[j - 1]) > length_y / 2 for i in range(n) for j in cell[i])
    assert sum(map(len, cell)) > 5 * n  # not a vacuous comparison


def test_neighbours_wrap_across_the_periodic_boundary():
    x = np.array([0.01, 0.99, 0.5])
    y = np.array([0.5, 0.5, 0.5])
    for all_pair in (True, False):
        sets = neighbour_sets(all_pair, 1.0, 0.05, x, y, 3)
        assert sets == [{2}, {1}, set()]



def lattice_with_walls(nx, ny, layers):
    """The channel's initial lattice on [0, 1] across (dx = 1 / ny), with
    `layers` rows of virtual particles beyond each wall."""
    dx = 1.0 / ny
    rows = np.arange(-layers, ny + layers)
    x0, y0 = np.meshgrid((np.arange(nx) + 0.5) * dx, (rows + 0.5) * dx)
    x0, y0, n_fluid = fluid_first(x0.ravel(), y0.ravel(), (y0.ravel() < 0) | (y0.ravel() > 1))
    return dx, nx * dx, x0, y0, n_fluid


def min_image(d, period):
    return d - period * np.round(d / period) if period > 0 else d


def skin_used(length, length_y, cutoff, dx, x0, y0, n_fluid, dx_moved, dy_moved):
    """The skin used by moving (x0, y0) by (dx_moved, dy_moved), and the
    pairs' distances at the build and now (the nearest images)."""
    x, y = x0 + dx_moved, y0 + dy_moved
    wraps = np.floor(x / length).astype(np.int32)
    wraps_y = np.floor(y / length_y).astype(np.int32) if length_y > 0 else 0 * wraps
    used = _core.sph_api.list_skin_used(length, length_y, cutoff, dx, x0, y0, n_fluid,
                                       x - wraps * length, y - wraps_y * length_y,
                                       wraps, wraps_y)

    def distances(px, py):
        return np.hypot(min_image(px[:, None] - px[None, :], length),
                        min_image(py[:, None] - py[None, :], length_y))
    return float(used), distances(x0, y0), distances(x, y)


# The list holds every pair within reach = cutoff + skin at its build and is
# kept while the skin used stays below the skin: every pair now within the
# cutoff must have been within cutoff + skin used at the build. Checked by
# brute force over all pairs: rows sheared as in Poiseuille flow (the bound
# uses how far apart in y the rows are: rows a cutoff apart slide the most
# but must come level to be neighbours), the same rows with random jitter,
# and scattered points periodic in y (the bodies' arrays).
@pytest.mark.parametrize("scene", ["sheared rows", "jittered rows", "periodic y"])
def test_the_skin_used_bounds_the_build_distance_of_every_new_neighbour(scene):
    rng = np.random.default_rng(7)
    cutoff_in_dx = 4.0
    if scene == "periodic y":
        n, length, length_y, dx = 900, 0.5, 0.6, 0.02
        x0, y0, n_fluid = fluid_first(rng.uniform(0, length, n), rng.uniform(0, length_y, n),
                                      rng.uniform(size=n) < 0.1)
        moved_x, moved_y = rng.normal(0, 0.3 * dx, n), rng.normal(0, 0.3 * dx, n)
        moved_x += 2 * dx * np.sin(2 * np.pi * y0 / length_y)   # a shear, wrapping in y
    else:
        dx, length, x0, y0, n_fluid = lattice_with_walls(20, 40, 4)
        length_y = 0.0
        # Poiseuille's profile, 3 dx at the centre, 0 at the walls (and beyond).
        across = np.clip(y0, 0, 1)
        moved_x, moved_y = 12 * dx * across * (1 - across), 0 * y0
        moved_x[n_fluid:] = 0
        if scene == "jittered rows":
            moved_x += rng.normal(0, 0.05 * dx, x0.size)
            moved_y += rng.normal(0, 0.05 * dx, x0.size)
    cutoff = cutoff_in_dx * dx
    used, before, now = skin_used(length, length_y, cutoff, dx, x0, y0, n_fluid, moved_x,
                                  moved_y)
    fluid = np.arange(x0.size) < n_fluid
    either_fluid = fluid[:, None] | fluid[None, :]
    close_now = (now < cutoff) & either_fluid
    np.fill_diagonal(close_now, False)
    assert before[close_now].max() <= cutoff + used + 1e-12 * cutoff
    # Not vacuous: some pair now within the cutoff was beyond it at the build.
    assert before[close_now].max() > cutoff
    if scene == "sheared rows":
        # Tighter than the relative displacement of the pairs that may be
        # neighbours (the rows a cutoff apart slide about twice as far).
        relative = np.hypot(moved_x[:, None] - moved_x[None, :], 0 * before)
        sliding = relative[(before < cutoff + dx) & either_fluid].max()
        assert used < 0.7 * sliding, (used, sliding)

# The Verlet list is rebuilt only when particles that may be neighbours have
# moved by more than the skin relative to each other. A missed neighbour
# would change the numbers; the paper's all-pair search, rebuilt every step
# with no skin, is the truth. Pairs in the skin add exact zeros, so the two
# agree to the bit. Re = 100 (Poiseuille with the case's quintic and with
# the defaults' Wendland C2, shifting and the semi-implicit density;
# Couette with the top wall moving and its particles wrapping), where the
# rows slide by many particle
# spacings between rebuilds, and a jittered lattice at Re = 10 (rows that
# do not move as wholes).
SHEARED = {
    "poiseuille Re 100, lattice": ("cases/poiseuille_re0.1.nml",
                                   {"body_force": 0.8, "reduction": "none"}),
    "poiseuille Re 100, the defaults": ("cases/poiseuille_re0.1.nml",
                                        {"body_force": 0.8, "reduction": "none",
                                         "kernel": "auto", "h_factor": 0.0}),
    "couette Re 100, lattice": ("cases/couette_re0.1.nml", {"u_top": 0.1, "reduction": "none"}),
    "couette Re 100, one column": ("cases/couette_re0.1.nml", {"u_top": 0.1}),
    "jittered poiseuille Re 10": ("cases/poiseuille_re0.1.nml",
                                  {"body_force": 0.08, "jitter": 0.02, "shifting": "on",
                                   "t_end": 0.3, "output_times": [0.1, 0.3]}),
}


@pytest.mark.parametrize("scene", [s if "one column" in s else pytest.param(s, marks=pytest.mark.slow)
                                   for s in SHEARED])
def test_the_verlet_list_misses_no_neighbour_in_a_sheared_flow(scene):
    path, drive = SHEARED[scene]
    case = sphchannel.load_case(path, **({"nx": 10, "ny": 20, "dt": 0.0, "t_end": 0.04,
                                          "output_times": [0.01, 0.04]} | drive))
    cell = sphchannel.run(case)
    truth = sphchannel.run(case.replace(neighbour_search="all-pair"))
    assert cell.steps == truth.steps > 1500
    # The tuned skin (the default) and fixed ones, thin and wide: the skin
    # decides when the list is rebuilt, never a number.
    fixed = [sphchannel.run(case.replace(skin_factor=skin)) for skin in (0.02, 1.0)]
    for run in [cell] + fixed:
        for a, b in zip(run.snapshots, truth.snapshots):
            for name in ("x", "y", "u", "v", "rho", "p"):
                np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    assert fixed[0].neighbour_builds > cell.neighbour_builds > fixed[1].neighbour_builds
    # The rows travel tens of particle spacings (V_ref t_end / dx = 80 at
    # Re 100), yet the list lasts several steps: a bound on each particle's
    # own displacement (half the skin) would rebuild it every 2 steps here.
    # (Couette's impulsive start slides the wall past fluid at rest: there
    # the relative displacement is the wall's own, and the list lasts 6.)
    assert truth.neighbour_builds == truth.steps + 1
    assert cell.neighbour_builds < cell.steps / 4, cell.neighbour_builds


def test_kdk_takes_its_rates_with_the_list_of_the_drifted_positions():
    """kdk drifts the particles a whole step before it takes the rates: the
    list must be made valid there, not only after the step, or the all-pair
    search (no skin) misses every pair the drift brings within the support.
    Sheared rows at Re 100 on the full lattice (the nearest image taken
    near the periodic boundary only): the list with the tuned skin, a wide
    fixed skin and the all-pair search give the same bits."""
    case = sphchannel.load_case(
        CASES / "poiseuille_re0.1.nml", nx=10, ny=20, dt=0.0, t_end=0.04,
        output_times=[0.01, 0.04], body_force=0.8, reduction="none", integrator="kdk")
    truth = sphchannel.run(case.replace(neighbour_search="all-pair"))
    for run in (sphchannel.run(case), sphchannel.run(case.replace(skin_factor=1.0))):
        assert run.steps == truth.steps > 2000
        for a, b in zip(run.snapshots, truth.snapshots, strict=True):
            for name in ("x", "y", "u", "v", "rho", "p"):
                np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)


def test_a_run_going_unstable_does_not_depend_on_the_search():
    """Past the viscous limit particles jump many periods of the one-column
    scene in a step; they are wrapped all the way back, so the search keeps
    its assumptions (positions within the period) and the skin or the
    all-pair search still change no number up to the blow-up."""
    case = sphchannel.load_case(
        CASES / "poiseuille_re0.1.nml", nx=12, ny=24, t_end=1.0, output_times=[1.0],
        allow_unstable=True, dt=5 * 2.6259e-4, check_interval=1,
        max_density_deviation=1e3, max_speed_factor=1e30)
    diagnoses = []
    for change in ({}, {"skin_factor": 0.1}, {"skin_factor": 1.0},
                   {"neighbour_search": "all-pair"}):
        with pytest.raises(sphchannel.UnstableRun) as caught:
            sphchannel.run(case.replace(**change))
        diagnoses.append(caught.value.diagnosis)
    assert diagnoses[0]["criterion"] == "outside"
    for other in diagnoses[1:]:
        assert other == diagnoses[0]
