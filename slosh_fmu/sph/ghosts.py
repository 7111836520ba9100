"""Walls by mirror ghost particles, and the kinematic wall guard (theory.md §3).

The tank's inner walls, in tank coordinates (origin at the inner bottom-left corner):
left x = 0, right x = L, floor y = 0, lid y = H. For each fluid particle within the
support radius r_s of a wall a ghost is placed at its mirror image with the same mass;
a particle near two walls also gets the doubly mirrored corner ghost.

- Velocity: free-slip mirrors the normal component, no-slip reverses both; a corner ghost
  has -v for either wall type (theory.md §3).
- Pressure, the hydrostatic mirror: p_g = p_a - 2 rho_a delta_a (g'.n) summed over the
  walls mirrored, with delta_a the distance to the wall, n the inward normal and g' the
  gravity in body components (gravity only, not the frame's acceleration, so that the
  slosh force has no direct feedthrough of the tank's acceleration). rho_g from the
  inverse of theory.md eq. (9).
- Each ghost records its parent and a mirror code (bit 0: mirrored across a side wall,
  bit 1: across the floor or lid), from which the ghost's velocity gradient follows
  (needed by the viscous term of eqs. 6-7).

The lid's ghosts are made only when ``lid`` is set and a particle is within r_s of it,
so a tank whose liquid stays low pays nothing for it.

:func:`wall_guard` reflects a particle that a drift carried through a wall (position and
relative velocity), counts the reflections and returns the impulse it applied, which the
solver adds to the slosh force so that no momentum goes missing.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from .eos import GAMMA, density


@nb.njit(cache=True, inline="always")
def _near(x, y, length, height, rs, lid):
    left = x < rs
    right = x > length - rs
    floor = y < rs
    top = lid and (y > height - rs)
    return left, right, floor, top


@nb.njit(cache=True)
def count_ghosts(x, y, length, height, rs, lid):
    """Number of ghosts :func:`make_ghosts` will create."""
    n = 0
    for i in range(x.shape[0]):
        left, right, floor, top = _near(x[i], y[i], length, height, rs, lid)
        nside = int(left) + int(right)
        nend = int(floor) + int(top)
        n += nside + nend + nside * nend
    return n


@nb.njit(cache=True, inline="always")
def _put(k, gx, gy, gvx, gvy, gp, grho, gm, gparent, gcode, x, y, vx, vy, p, m, parent, code,
         rho0, c0):
    gx[k] = x
    gy[k] = y
    gvx[k] = vx
    gvy[k] = vy
    gp[k] = p
    grho[k] = density(max(p, -0.99 * rho0 * c0 * c0 / GAMMA), rho0, c0)
    gm[k] = m
    gparent[k] = parent
    gcode[k] = code


@nb.njit(cache=True)
def make_ghosts(x, y, vx, vy, rho, p, m, length, height, rs, lid, gxb, gyb, rho0, c0, n_ghost):
    """Build the mirror ghosts of theory.md §3 for the fluid particles (tank coordinates),
    with the free-slip mirror velocity (the normal component reversed: impermeable walls);
    the no-slip image the viscous operator takes is
    :func:`slosh_fmu.sph.pair_loop.viscous_slot_velocities`'s.

    ``gxb, gyb``: gravity in body components. Returns arrays
    (x, y, vx, vy, p, rho, m, parent, code) of length ``n_ghost`` (from :func:`count_ghosts`).
    """
    gx = np.empty(n_ghost)
    gy = np.empty(n_ghost)
    gvx = np.empty(n_ghost)
    gvy = np.empty(n_ghost)
    gp = np.empty(n_ghost)
    grho = np.empty(n_ghost)
    gm = np.empty(n_ghost)
    gparent = np.empty(n_ghost, np.int64)
    gcode = np.empty(n_ghost, np.int64)
    k = 0
    for i in range(x.shape[0]):
        xi = x[i]
        yi = y[i]
        left, right, floor, top = _near(xi, yi, length, height, rs, lid)
        if not (left or right or floor or top):
            continue
        two_rho = 2.0 * rho[i]
        # side walls: mirror across x = 0 (n = +x) or x = L (n = -x)
        for side in range(2):
            if side == 0 and not left:
                continue
            if side == 1 and not right:
                continue
            if side == 0:
                mx = -xi
                dpx = -two_rho * xi * gxb
            else:
                mx = 2.0 * length - xi
                dpx = two_rho * (length - xi) * gxb
            _put(k, gx, gy, gvx, gvy, gp, grho, gm, gparent, gcode,
                 mx, yi, -vx[i], vy[i], p[i] + dpx, m[i], i, 1, rho0, c0)
            k += 1
            # corner ghosts with the floor or the lid
            for end in range(2):
                if end == 0 and not floor:
                    continue
                if end == 1 and not top:
                    continue
                if end == 0:
                    my = -yi
                    dpy = -two_rho * yi * gyb
                else:
                    my = 2.0 * height - yi
                    dpy = two_rho * (height - yi) * gyb
                _put(k, gx, gy, gvx, gvy, gp, grho, gm, gparent, gcode,
                     mx, my, -vx[i], -vy[i], p[i] + dpx + dpy, m[i], i, 3, rho0, c0)
                k += 1
        # floor (n = +y) and lid (n = -y)
        for end in range(2):
            if end == 0 and not floor:
                continue
            if end == 1 and not top:
                continue
            if end == 0:
                my = -yi
                dpy = -two_rho * yi * gyb
            else:
                my = 2.0 * height - yi
                dpy = two_rho * (height - yi) * gyb
            _put(k, gx, gy, gvx, gvy, gp, grho, gm, gparent, gcode,
                 xi, my, vx[i], -vy[i], p[i] + dpy, m[i], i, 2, rho0, c0)
            k += 1
    return gx, gy, gvx, gvy, gp, grho, gm, gparent, gcode


@nb.njit(cache=True)
def ghost_velocity_gradient(gparent, gcode, noslip, gxx, gxy, gyx, gyy, out):
    """The ghosts' velocity gradients G_ab = d v_b / d x_a from their parents' (eqs. 6-7).

    Free-slip mirror M: G' = M G M; no-slip: G' = -M G; corner: G' = G. ``out`` has
    shape (n_ghost, 4) holding (Gxx, Gxy, Gyx, Gyy).
    """
    for k in range(gparent.shape[0]):
        i = gparent[k]
        a = gxx[i]
        b = gxy[i]
        c = gyx[i]
        d = gyy[i]
        code = gcode[k]
        if code == 3:
            out[k, 0] = a
            out[k, 1] = b
            out[k, 2] = c
            out[k, 3] = d
        elif code == 1:  # M = diag(-1, 1)
            if noslip:
                out[k, 0] = a
                out[k, 1] = b
                out[k, 2] = -c
                out[k, 3] = -d
            else:
                out[k, 0] = a
                out[k, 1] = -b
                out[k, 2] = -c
                out[k, 3] = d
        else:  # M = diag(1, -1)
            if noslip:
                out[k, 0] = -a
                out[k, 1] = -b
                out[k, 2] = c
                out[k, 3] = d
            else:
                out[k, 0] = a
                out[k, 1] = -b
                out[k, 2] = -c
                out[k, 3] = d


@nb.njit(cache=True)
def wall_guard(x, y, vx, vy, m, length, height, cmx, cmy, margin):
    """Reflect any particle a drift carried through a wall (theory.md §3 kinematic guard).

    Position and relative velocity are mirrored; a particle ends at least ``margin``
    inside. Returns (count, Jx, Jy, Jm): reflections, and the impulse m dv applied to the
    liquid with its moment about C (body components), which the tank must feel as -J.
    """
    count = 0
    jx = 0.0
    jy = 0.0
    jm = 0.0
    for i in range(x.shape[0]):
        dvx = 0.0
        dvy = 0.0
        if x[i] < margin:
            x[i] = min(max(2.0 * margin - x[i], margin), length - margin)
            if vx[i] < 0.0:
                dvx = -2.0 * vx[i]
            count += 1
        elif x[i] > length - margin:
            x[i] = max(min(2.0 * (length - margin) - x[i], length - margin), margin)
            if vx[i] > 0.0:
                dvx = -2.0 * vx[i]
            count += 1
        if y[i] < margin:
            y[i] = min(max(2.0 * margin - y[i], margin), height - margin)
            if vy[i] < 0.0:
                dvy = -2.0 * vy[i]
            count += 1
        elif y[i] > height - margin:
            y[i] = max(min(2.0 * (height - margin) - y[i], height - margin), margin)
            if vy[i] > 0.0:
                dvy = -2.0 * vy[i]
            count += 1
        if dvx != 0.0 or dvy != 0.0:
            vx[i] += dvx
            vy[i] += dvy
            jx += m[i] * dvx
            jy += m[i] * dvy
            jm += m[i] * ((x[i] - cmx) * dvy - (y[i] - cmy) * dvx)
    return count, jx, jy, jm
