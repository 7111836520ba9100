"""Free-surface elevation from the particles (theory.md eq. (36)).

The liquid's colour function c(r) = sum_b (m_b/rho_b) W(|r - r_b|) is about 1 inside the
liquid and falls smoothly to 0 across the surface. Along the vertical line x = x_p the surface
height is the highest y where c = 1/2, found by a coarse downward scan and a bisection; the
images of the particles across the side walls and the floor (the mirror ghosts of theory.md
eq. (22)) make the estimate valid at the walls themselves. Because c is smooth, the height
resolves far below the particle spacing; its bias (the 1/2 level sits about half a spacing
above the top particles) cancels in the elevation, which is measured against the same estimate
at t = 0 (:class:`SurfaceProbes`).
"""

from __future__ import annotations

import numba as nb
import numpy as np

from .kernels import w


@nb.njit(cache=True)
def _colour(xp, yq, cx, cy, cv, kind, h, rs):
    c = 0.0
    rs2 = rs * rs
    for k in range(cx.shape[0]):
        dx = xp - cx[k]
        dy = yq - cy[k]
        r2 = dx * dx + dy * dy
        if r2 < rs2:
            c += cv[k] * w(kind, np.sqrt(r2), h)
    return c


@nb.njit(cache=True)
def surface_height(x, y, vol, xp, length, height, kind, h, rs):
    """The height (m, tank coordinates) of the c = 1/2 level along x = xp.

    ``vol`` is m/rho per particle. Returns -1 if no liquid is found on that line.
    """
    # images across the side walls and the floor (the mirrors of theory.md eq. (22))
    cx = []
    cy = []
    cv = []
    for i in range(x.shape[0]):
        near_col = abs(x[i] - xp) < rs or abs(-x[i] - xp) < rs or abs(2 * length - x[i] - xp) < rs
        if not near_col:
            continue
        for mx in (x[i], -x[i], 2.0 * length - x[i]):
            if abs(mx - xp) < rs:
                cx.append(mx)
                cy.append(y[i])
                cv.append(vol[i])
                if y[i] < rs:
                    cx.append(mx)
                    cy.append(-y[i])
                    cv.append(vol[i])
    if len(cx) == 0:
        return -1.0
    ax = np.array(cx)
    ay = np.array(cy)
    av = np.array(cv)
    step = 0.25 * h
    top = min(np.max(ay) + rs, height + rs)
    hi = top
    lo = hi
    found = False
    while lo > -rs:
        if _colour(xp, lo, ax, ay, av, kind, h, rs) >= 0.5:
            found = True
            break
        hi = lo
        lo -= step
    if not found:
        return -1.0
    for _ in range(48):
        mid = 0.5 * (lo + hi)
        if _colour(xp, mid, ax, ay, av, kind, h, rs) >= 0.5:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


class SurfaceProbes:
    """Elevations above the still level at fixed x positions (m from the left wall),
    measured against the same estimate at t = 0.

    ``still_level`` is the scene's fill depth; ``eta = y_s(t) - y_s(0)`` (m).
    """

    def __init__(self, solver, positions):
        self.positions = np.asarray(positions, dtype=float)
        self.cfg = solver.cfg
        self.reference = self._heights(solver.state)

    def _heights(self, state) -> np.ndarray:
        c = self.cfg
        vol = state.m / state.rho
        return np.array([surface_height(state.x, state.y, vol, xp, c.length, c.height,
                                        c.kernel_id, c.h, c.support_radius)
                         for xp in self.positions])

    def elevations(self, state) -> np.ndarray:
        """eta at each probe (m); NaN where no liquid lies under a probe."""
        hgt = self._heights(state)
        return np.where(hgt < 0, np.nan, hgt - self.reference)


def surface_profile(solver, n_points: int = 97) -> tuple[np.ndarray, np.ndarray]:
    """The whole free-surface line (x, y_s) in tank coordinates, for plots."""
    c = solver.cfg
    xs = np.linspace(0.0, c.length, n_points)
    s = solver.state
    vol = s.m / s.rho
    ys = np.array([surface_height(s.x, s.y, vol, xp, c.length, c.height, c.kernel_id, c.h,
                                  c.support_radius) for xp in xs])
    return xs, np.where(ys < 0, np.nan, ys)
