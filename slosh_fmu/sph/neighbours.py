"""Cell-linked-list neighbour search (theory.md §1.5: O(N), not the paper's all pairs).

Particles (fluid and ghosts together) are binned into square cells whose side is the
kernel support radius k h, so every neighbour of a particle lies in its own or one of the
eight adjacent cells. :func:`build_cells` returns a counting-sort permutation ``order``
(cell-major) and ``start`` (``start[c]:start[c+1]`` are the sorted slots of cell ``c``);
the pair loops then run over particle data gathered into that order, so the candidates
of a cell are contiguous in memory.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba as nb
import numpy as np


class CellGrid(NamedTuple):
    """A uniform grid of square cells of side ``cell`` covering [xmin, xmin + ncx*cell] x
    [ymin, ymin + ncy*cell]."""

    xmin: float
    ymin: float
    cell: float
    ncx: int
    ncy: int


def grid_for_tank(length: float, height: float, support_radius: float) -> CellGrid:
    """The grid that covers the tank and one support radius of ghosts around it."""
    cell = support_radius
    ncx = int(math.ceil((length + 2.0 * cell) / cell)) + 1
    ncy = int(math.ceil((height + 2.0 * cell) / cell)) + 1
    return CellGrid(-cell, -cell, cell, ncx, ncy)


@nb.njit(cache=True, inline="always")
def cell_of(x: float, y: float, xmin: float, ymin: float, inv_cell: float, ncx: int, ncy: int):
    """(cx, cy) of the cell holding (x, y), clipped to the grid."""
    cx = int((x - xmin) * inv_cell)
    cy = int((y - ymin) * inv_cell)
    cx = min(max(cx, 0), ncx - 1)
    cy = min(max(cy, 0), ncy - 1)
    return cx, cy


@nb.njit(cache=True)
def build_cells(x, y, xmin, ymin, cell, ncx, ncy):
    """Counting sort of the points (x, y) into cells.

    Returns ``(order, start)``: ``order[k]`` is the original index of sorted slot k;
    cell ``c = cy * ncx + cx`` holds slots ``start[c]`` to ``start[c + 1] - 1``.
    """
    n = x.shape[0]
    nc = ncx * ncy
    inv = 1.0 / cell
    cells = np.empty(n, np.int64)
    start = np.zeros(nc + 1, np.int64)
    for i in range(n):
        cx, cy = cell_of(x[i], y[i], xmin, ymin, inv, ncx, ncy)
        c = cy * ncx + cx
        cells[i] = c
        start[c + 1] += 1
    for c in range(nc):
        start[c + 1] += start[c]
    fill = start[:-1].copy()
    order = np.empty(n, np.int64)
    for i in range(n):
        c = cells[i]
        order[fill[c]] = i
        fill[c] += 1
    return order, start


def neighbour_pairs_brute(x: np.ndarray, y: np.ndarray, radius: float) -> set[tuple[int, int]]:
    """All pairs (i < j) closer than ``radius``, by brute force: the tests' reference."""
    dx = x[:, None] - x[None, :]
    dy = y[:, None] - y[None, :]
    i, j = np.nonzero(np.triu(dx * dx + dy * dy < radius * radius, k=1))
    return set(zip(i.tolist(), j.tolist()))


@nb.njit(cache=True)
def neighbour_pairs_cells(xs, ys, start, xmin, ymin, cell, ncx, ncy, radius):
    """All pairs (sorted slots i < j) closer than ``radius`` via the cell list (tests)."""
    inv = 1.0 / cell
    r2max = radius * radius
    out = []
    for i in range(xs.shape[0]):
        cx, cy = cell_of(xs[i], ys[i], xmin, ymin, inv, ncx, ncy)
        for ny in range(max(cy - 1, 0), min(cy + 2, ncy)):
            for nx in range(max(cx - 1, 0), min(cx + 2, ncx)):
                c = ny * ncx + nx
                for j in range(start[c], start[c + 1]):
                    if j <= i:
                        continue
                    ddx = xs[i] - xs[j]
                    ddy = ys[i] - ys[j]
                    if ddx * ddx + ddy * ddy < r2max:
                        out.append((i, j))
    return out
