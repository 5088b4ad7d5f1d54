"""The paper's all-pair search and the cell-linked list find the same
neighbours, and both agree with a brute-force NumPy count, periodic in x."""

import numpy as np
import pytest
from sphchannel import _core


def neighbour_sets(all_pair, length, reach, x, y, kind):
    n = x.size
    start, index, _n_index, status = _core.sph_api.neighbours(
        all_pair, length, reach, x, y, kind.astype(np.int32), 200 * n)
    assert status == 0
    return [set(index[start[i] - 1:start[i + 1] - 1].tolist()) for i in range(n)]


def brute_force(length, reach, x, y, kind):
    dx = x[:, None] - x[None, :]
    dx -= length * np.round(dx / length)
    close = dx**2 + (y[:, None] - y[None, :]) ** 2 < reach**2
    np.fill_diagonal(close, False)
    # Virtual particles (kind > 0) list only fluid neighbours.
    close &= ~((kind[:, None] > 0) & (kind[None, :] > 0))
    return [set((np.nonzero(row)[0] + 1).tolist()) for row in close]


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("length", [1.0, 0.35])
def test_all_pair_and_cell_list_find_the_same_neighbours(seed, length):
    rng = np.random.default_rng(seed)
    n = 600
    x = rng.uniform(0.0, length, n)
    y = rng.uniform(-0.1, 1.1, n)
    kind = np.where(y < 0, 1, np.where(y > 1, 2, 0))
    reach = 0.11
    cell = neighbour_sets(False, length, reach, x, y, kind)
    pair = neighbour_sets(True, length, reach, x, y, kind)
    assert cell == pair
    assert cell == brute_force(length, reach, x, y, kind)
    assert sum(map(len, cell)) > 5 * n  # not a vacuous comparison


def test_neighbours_wrap_across_the_periodic_boundary():
    x = np.array([0.01, 0.99, 0.5])
    y = np.array([0.5, 0.5, 0.5])
    kind = np.zeros(3, dtype=np.int32)
    for all_pair in (True, False):
        sets = neighbour_sets(all_pair, 1.0, 0.05, x, y, kind)
        assert sets == [{2}, {1}, set()]
