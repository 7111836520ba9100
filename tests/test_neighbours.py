"""Cell-linked list (docs/theory.md §1) against brute force."""

import numpy as np

from slosh_fmu.sph.neighbours import (
    build_cells,
    grid_for_tank,
    neighbour_pairs_brute,
    neighbour_pairs_cells,
)


def test_cell_list_finds_exactly_the_brute_force_pairs():
    rng = np.random.default_rng(1)
    L, H, rs = 1.0, 0.6, 0.05
    # points inside the tank and in the ghost band around it
    x = rng.uniform(-rs, L + rs, 1500)
    y = rng.uniform(-rs, H + rs, 1500)
    g = grid_for_tank(L, H, rs)
    order, start = build_cells(x, y, g.xmin, g.ymin, g.cell, g.ncx, g.ncy)
    assert sorted(order.tolist()) == list(range(x.size))  # a permutation
    xs, ys = x[order], y[order]
    found = {tuple(sorted((int(order[i]), int(order[j]))))
             for i, j in neighbour_pairs_cells(xs, ys, start, g.xmin, g.ymin, g.cell, g.ncx, g.ncy, rs)}
    assert found == neighbour_pairs_brute(x, y, rs)


def test_cells_are_contiguous_in_sorted_order():
    rng = np.random.default_rng(2)
    x = rng.uniform(0, 1, 500)
    y = rng.uniform(0, 1, 500)
    g = grid_for_tank(1.0, 1.0, 0.1)
    order, start = build_cells(x, y, g.xmin, g.ymin, g.cell, g.ncx, g.ncy)
    cx = ((x[order] - g.xmin) / g.cell).astype(int)
    cy = ((y[order] - g.ymin) / g.cell).astype(int)
    c = cy * g.ncx + cx
    assert np.all(np.diff(c) >= 0)
    assert start[-1] == x.size
