"""The SPH pair loops: continuity, momentum, XSPH, density diffusion (SPEC §2).

All loops run over particle data gathered in cell order (see :mod:`neighbours`) and
compute, for every fluid slot, sums over its fluid and ghost neighbours (a gather loop:
each fluid particle owns its sums, so the loop is parallel over particles without races).

Per fluid particle a, with neighbours b (fluid or ghost), grad = grad_a W_ab:

- continuity, eq. 5: drho_a = sum m_b (v_a - v_b) . grad;
- momentum, eq. 6: f_a = - sum m_b (p_a/rho_a^2 + p_b/rho_b^2 + Pi_ab) grad
  + sum m_b (mu eps_a/rho_a^2 + mu eps_b/rho_b^2) . grad, with pressures clamped at 0 in
  fluid-ghost pairs (SPEC §4);
- Monaghan's artificial viscosity (optional): Pi_ab = -alpha c0 h (v_ab.r_ab) /
  ((r_ab^2 + 0.01 h^2) rho_bar) when v_ab.r_ab < 0;
- delta-SPH density diffusion (optional, Molteni & Colagrossi 2009 with the hydrostatic
  part of the density difference removed, as in Fourtakas et al. 2019):
  drho_a += delta h c0 sum 2 (m_b/rho_b) (rho_a - rho_b - drho_H) (r_ab . grad) / r_ab^2,
  drho_H = rho0 (g' . r_ab) / c0^2 (the linearised hydrostatic density difference);
- XSPH, eq. 11: the drift correction sum (m_b/rho_b) (v_b - v_a) W_ab (times the factor
  varsigma applied by the solver);
- the part of f_a due to ghosts alone, m_a * (...), summed into the wall force (the
  independent check of the d'Alembert slosh force, SPEC §5).
- strain rate, eq. 7 (first pass, only when mu > 0): the velocity gradient
  G_ab = sum (m_b/rho_b) (v_b - v_a)_b d_a W, from which eps = G + G^T - I tr G (2D
  traceless part, SPEC §2).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba as nb
import numpy as np

from .boundaries import count_ghosts, ghost_velocity_gradient, make_ghosts
from .kernels import dwdr, w_and_dwdr
from .neighbours import build_cells, cell_of


class PairParams(NamedTuple):
    """Scalars the pair loops need (SI units). Pass ``tuple(params)`` to the numba
    functions: numba's dispatcher keys named tuples by field types only, so two copies of
    the package in one process (the checkout and an FMU's bundle) would share, and thrash,
    one compiled specialisation; a plain tuple does not have that problem.

    kernel: kernel id; h: smoothing length; rs: support radius; c0, rho0: equation of
    state; mu: dynamic viscosity (Pa s); alpha: artificial viscosity coefficient; delta:
    density-diffusion coefficient; gxb, gyb: gravity in body components; grid: the cell
    grid's xmin, ymin, cell, ncx, ncy.
    """

    kernel: int
    h: float
    rs: float
    c0: float
    rho0: float
    mu: float
    alpha: float
    delta: float
    gxb: float
    gyb: float
    xmin: float
    ymin: float
    cell: float
    ncx: int
    ncy: int


def _velocity_gradient(xs, ys, vxs, vys, rhos, ms, ghost, start, pp, out):
    """First pass (eq. 7): velocity gradient G (n, 4) = (Gxx, Gxy, Gyx, Gyy) per fluid slot."""
    kernel, h, rs, c0, rho0, mu, alpha, delta, gxb, gyb, xmin, ymin, cell, ncx, ncy = pp
    n = xs.shape[0]
    inv = 1.0 / cell
    rs2 = rs * rs
    for i in nb.prange(n):
        if ghost[i]:
            continue
        xi = xs[i]
        yi = ys[i]
        gxx = 0.0
        gxy = 0.0
        gyx = 0.0
        gyy = 0.0
        cx, cy = cell_of(xi, yi, xmin, ymin, inv, ncx, ncy)
        for ny in range(max(cy - 1, 0), min(cy + 2, ncy)):
            for nx in range(max(cx - 1, 0), min(cx + 2, ncx)):
                c = ny * ncx + nx
                for j in range(start[c], start[c + 1]):
                    rx = xi - xs[j]
                    ry = yi - ys[j]
                    r2 = rx * rx + ry * ry
                    if r2 >= rs2 or r2 < 1e-24:
                        continue
                    r = math.sqrt(r2)
                    f = dwdr(kernel, r, h) / r * ms[j] / rhos[j]
                    dvx = vxs[j] - vxs[i]
                    dvy = vys[j] - vys[i]
                    gxx += f * rx * dvx
                    gxy += f * rx * dvy
                    gyx += f * ry * dvx
                    gyy += f * ry * dvy
        out[i, 0] = gxx
        out[i, 1] = gxy
        out[i, 2] = gyx
        out[i, 3] = gyy


def _interactions(xs, ys, vxs, vys, rhos, ps, ms, ghost, eps, start, pp, out):
    # p / rho^2 of every slot once, not once per pair
    prho2 = np.empty(xs.shape[0])
    for k in range(xs.shape[0]):
        prho2[k] = ps[k] / (rhos[k] * rhos[k])
    """Second pass: the rates of every fluid slot, written into ``out`` (n, 7):
    (fx, fy, drho, xsph_x, xsph_y, wall_fx, wall_fy).

    ``fx, fy``: interaction acceleration (body components, gravity and frame terms not
    included); ``wall_f``: force of the ghosts on the particle (N/m); ``eps``: (n, 3)
    strain rate (xx, xy, yy), read only when pp.mu > 0.
    """
    kernel, h, rs, c0, rho0, mu, alpha, delta, gxb, gyb, xmin, ymin, cell, ncx, ncy = pp
    n = xs.shape[0]
    inv = 1.0 / cell
    rs2 = rs * rs
    viscous = mu > 0.0
    use_av = alpha > 0.0
    use_delta = delta > 0.0
    dcoef = 2.0 * delta * h * c0
    hydro = rho0 / (c0 * c0)
    for i in nb.prange(n):
        if ghost[i]:
            continue
        xi = xs[i]
        yi = ys[i]
        vxi = vxs[i]
        vyi = vys[i]
        rhoi = rhos[i]
        pi_ = ps[i]
        pi_pos = max(pi_, 0.0)
        inv_rhoi2 = 1.0 / (rhoi * rhoi)
        mi = ms[i]
        if viscous:
            exxi = mu * eps[i, 0] * inv_rhoi2
            exyi = mu * eps[i, 1] * inv_rhoi2
            eyyi = mu * eps[i, 2] * inv_rhoi2
        fx = 0.0
        fy = 0.0
        drho = 0.0
        xsx = 0.0
        xsy = 0.0
        wfx = 0.0
        wfy = 0.0
        cx, cy = cell_of(xi, yi, xmin, ymin, inv, ncx, ncy)
        for ny in range(max(cy - 1, 0), min(cy + 2, ncy)):
            for nx in range(max(cx - 1, 0), min(cx + 2, ncx)):
                c = ny * ncx + nx
                for j in range(start[c], start[c + 1]):
                    rx = xi - xs[j]
                    ry = yi - ys[j]
                    r2 = rx * rx + ry * ry
                    if r2 >= rs2 or r2 < 1e-24:
                        continue
                    r = math.sqrt(r2)
                    wv, dw = w_and_dwdr(kernel, r, h)
                    dw /= r
                    gx = rx * dw
                    gy = ry * dw
                    mj = ms[j]
                    rhoj = rhos[j]
                    dvx = vxi - vxs[j]
                    dvy = vyi - vys[j]
                    is_g = ghost[j]
                    if is_g:
                        pterm = pi_pos * inv_rhoi2 + max(prho2[j], 0.0)
                    else:
                        pterm = pi_ * inv_rhoi2 + prho2[j]
                    vr = dvx * rx + dvy * ry
                    if use_av and vr < 0.0:
                        mu_ab = h * vr / (r2 + 0.01 * h * h)
                        pterm -= alpha * c0 * mu_ab / (0.5 * (rhoi + rhoj))
                    ax = -mj * pterm * gx
                    ay = -mj * pterm * gy
                    if viscous:
                        inv_rhoj2 = mu / (rhoj * rhoj)
                        txx = exxi + eps[j, 0] * inv_rhoj2
                        txy = exyi + eps[j, 1] * inv_rhoj2
                        tyy = eyyi + eps[j, 2] * inv_rhoj2
                        ax += mj * (txx * gx + txy * gy)
                        ay += mj * (txy * gx + tyy * gy)
                    fx += ax
                    fy += ay
                    if is_g:
                        wfx += ax
                        wfy += ay
                    drho += mj * (dvx * gx + dvy * gy)
                    vj = mj / rhoj
                    if use_delta:
                        drho_h = hydro * (gxb * rx + gyb * ry)
                        drho += dcoef * vj * (rhoi - rhoj - drho_h) * (rx * gx + ry * gy) / r2
                    wij = wv * vj
                    xsx -= wij * dvx
                    xsy -= wij * dvy
        out[i, 0] = fx
        out[i, 1] = fy
        out[i, 2] = drho
        out[i, 3] = xsx
        out[i, 4] = xsy
        out[i, 5] = mi * wfx
        out[i, 6] = mi * wfy


# Each pair loop is compiled twice: threaded (prange over particles) and serial. Below
# PARALLEL_MIN_PARTICLES the threads' start-up and join cost more than they save (and an
# oversubscribed machine stalls them badly), so small problems take the serial one.
PARALLEL_MIN_PARTICLES = 4000
velocity_gradient = nb.njit(cache=True, parallel=True)(_velocity_gradient)
velocity_gradient_serial = nb.njit(cache=True)(_velocity_gradient)
interactions = nb.njit(cache=True, parallel=True)(_interactions)
interactions_serial = nb.njit(cache=True)(_interactions)


@nb.njit(cache=True)
def tait_pressures(rho, rho0, c0, out):
    """Eq. 12 for every particle."""
    b = rho0 * c0 * c0 / 7.0
    for i in range(rho.shape[0]):
        r = rho[i] / rho0
        r2 = r * r
        out[i] = b * (r2 * r2 * r2 * r - 1.0)


@nb.njit(cache=True)
def evaluate(x, y, vx, vy, rho, m, length, height, noslip, pp, parallel):
    """The liquid's right-hand side at one state (SPEC §2, §4): every rate of every fluid
    particle, in input order, as an (n, 7) array (see :func:`interactions`), and the
    number of ghosts made.

    Steps: Tait pressures; mirror ghosts (hydrostatic); cell sort of fluid and ghosts
    together; data gathered in cell order; the strain-rate pass if mu > 0; the
    interaction pass (threaded if ``parallel``); rates scattered back.
    """
    kernel, h, rs, c0, rho0, mu, alpha, delta, gxb, gyb, xmin, ymin, cell, ncx, ncy = pp
    n = x.shape[0]
    p = np.empty(n)
    tait_pressures(rho, rho0, c0, p)
    ng = count_ghosts(x, y, length, height, rs, True)
    gx, gy, gvx, gvy, gp, grho, gm, gparent, gcode = make_ghosts(
        x, y, vx, vy, rho, p, m, length, height, rs, True, noslip, gxb, gyb,
        rho0, c0, ng)
    nt = n + ng
    ax_ = np.empty(nt)
    ay_ = np.empty(nt)
    ax_[:n] = x
    ax_[n:] = gx
    ay_[:n] = y
    ay_[n:] = gy
    order, start = build_cells(ax_, ay_, xmin, ymin, cell, ncx, ncy)
    xs = np.empty(nt)
    ys = np.empty(nt)
    vxs = np.empty(nt)
    vys = np.empty(nt)
    rhos = np.empty(nt)
    ps = np.empty(nt)
    ms = np.empty(nt)
    ghost = np.empty(nt, np.bool_)
    for k in range(nt):
        o = order[k]
        xs[k] = ax_[o]
        ys[k] = ay_[o]
        if o < n:
            vxs[k] = vx[o]
            vys[k] = vy[o]
            rhos[k] = rho[o]
            ps[k] = p[o]
            ms[k] = m[o]
            ghost[k] = False
        else:
            g = o - n
            vxs[k] = gvx[g]
            vys[k] = gvy[g]
            rhos[k] = grho[g]
            ps[k] = gp[g]
            ms[k] = gm[g]
            ghost[k] = True
    eps = np.zeros((nt, 3))
    if mu > 0.0:
        grad_s = np.zeros((nt, 4))
        if parallel:
            velocity_gradient(xs, ys, vxs, vys, rhos, ms, ghost, start, pp, grad_s)
        else:
            velocity_gradient_serial(xs, ys, vxs, vys, rhos, ms, ghost, start, pp, grad_s)
        grad = np.empty((n, 4))
        for k in range(nt):
            o = order[k]
            if o < n:
                grad[o, :] = grad_s[k, :]
        ggrad = np.empty((ng, 4))
        ghost_velocity_gradient(gparent, gcode, noslip, grad[:, 0], grad[:, 1], grad[:, 2],
                                grad[:, 3], ggrad)
        for k in range(nt):
            o = order[k]
            gk = grad[o] if o < n else ggrad[o - n]
            eps[k, 0] = gk[0] - gk[3]
            eps[k, 1] = gk[1] + gk[2]
            eps[k, 2] = gk[3] - gk[0]
    out_s = np.zeros((nt, 7))
    if parallel:
        interactions(xs, ys, vxs, vys, rhos, ps, ms, ghost, eps, start, pp, out_s)
    else:
        interactions_serial(xs, ys, vxs, vys, rhos, ps, ms, ghost, eps, start, pp, out_s)
    out = np.empty((n, 7))
    for k in range(nt):
        o = order[k]
        if o < n:
            out[o, :] = out_s[k, :]
    return out, ng
