"""The gather pair loops: the test oracle of :func:`slosh_fmu.sph.pair_loop.evaluate`.

Every fluid particle sums over all its fluid and ghost neighbours, so each pair is
computed twice, from both sides, and no pair's contribution is scattered to a partner.
The solver's symmetric loops visit each pair once and apply Newton's third law: an
independent code path that must give the same rates to round-off (docs/theory.md
eqs. (6)-(8), (11), (16)-(20), (22)-(27); the schemes of docs/liquid.md). The slot
arrays, ghosts and the scheme's per-slot densities are the package's own (their own
tests check them); the sums are written again here.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from slosh_fmu.sph.hydrostatic import apparent_gravity, pair_frame
from slosh_fmu.sph.kernels import dwdr, w_and_dwdr, w_and_f
from slosh_fmu.sph.neighbours import cell_of
from slosh_fmu.sph.pair_loop import (
    _core,
    _ghost_params,
    _scatter_scheme,
    scheme_gradients,
    scheme_slots,
    slot_gradients,
    slots_in_cell_order,
)
from slosh_fmu.sph.renormal import NACC, _shift_weight, renorm_finish
from slosh_fmu.sph.serial import serial_copy
from slosh_fmu.sph.wall_field import add_wall_field


@nb.njit(cache=True)
def hydro_difference(xa, ya, rho_a, xb, yb, rho_b, rx, ry, fr, rho0, c0):
    """rho_H(a) - rho_H(b) by the trapezoidal rule on d rho_H = rho / c(rho)^2 b . dr
    (theory.md eq. (85)), with c(rho)^2 = c0^2 (rho / rho0)^6 and b at each end."""
    tot = 0.0
    for xp, yp, rp in ((xa, ya, rho_a), (xb, yb, rho_b)):
        if fr[6]:
            bx, by = apparent_gravity(fr[0], fr[1], fr[2], fr[3], fr[4], fr[5], xp, yp)
        else:
            bx = fr[0]
            by = fr[1]
        tot += 0.5 * rp / (c0 * c0 * (rp / rho0) ** 6) * (bx * rx + by * ry)
    return tot


@nb.njit(cache=True)
def renorm_gather(xs, ys, rhod, vol, ghost, start, kernel, h, rs, xmin, ymin, cell, ncx, ncy,
                  inv_w0, fr, rho0, c0, out):
    """The reference of the symmetric pass: every fluid slot sums over all its
    neighbours (each pair from both sides); the same sums to round-off."""
    inv = 1.0 / cell
    rs2 = rs * rs
    for i in range(xs.shape[0]):
        if ghost[i]:
            continue
        xi = xs[i]
        yi = ys[i]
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
                    wv, f = w_and_f(kernel, math.sqrt(r2), h)
                    vj = vol[j]
                    gx = rx * f
                    gy = ry * f
                    # the departure from the hydrostatic profile, eq. (85), written out
                    dr = rhod[j] - rhod[i] + hydro_difference(xi, yi, rhod[i], xs[j], ys[j],
                                                              rhod[j], rx, ry, fr, rho0, c0)
                    sw = _shift_weight(wv, inv_w0)
                    out[i, 0] -= vj * f * rx * rx
                    out[i, 1] -= vj * f * rx * ry
                    out[i, 2] -= vj * f * ry * ry
                    out[i, 3] += vj * dr * gx
                    out[i, 4] += vj * dr * gy
                    out[i, 5] += vj * sw * gx
                    out[i, 6] += vj * sw * gy
                    out[i, 7] += vj * gx
                    out[i, 8] += vj * gy



@nb.njit(cache=True)
def _renorm_pass(xs, ys, rhod, vol, ghost, start, pp):
    """The renormalisation sums (nt, NACC) by the gather loop."""
    acc = np.zeros((xs.shape[0], NACC))
    inv_w0 = 1.0 / pp[19] if pp[19] > 0.0 else 0.0
    renorm_gather(xs, ys, rhod, vol, ghost, start, pp[0], pp[1], pp[2], pp[10], pp[11],
                  pp[12], pp[13], pp[14], inv_w0, pair_frame(pp), pp[4], pp[3], acc)
    return acc


def _scheme_gradients(x, y, rho, order, n, xs, ys, rhos, vol, ghost, gparent, gcode, start, pp,
                      field, grad_prev=None):
    """:func:`slosh_fmu.sph.pair_loop.scheme_gradients` with the gather loop's sums: without
    ``grad_prev`` the renormalised gradient at this state comes from :func:`renorm_gather`
    and is handed to the package's function as the gradient to use."""
    one_block = np.zeros(1, np.int64)
    if grad_prev is None and pp[7] > 0.0 and pp[15] == 1:
        rhod = scheme_slots(x, y, rho, order, n, xs, ys, rhos, ghost, gparent, pp, field)[0]
        grd = np.zeros((xs.shape[0], 2))
        renorm_finish(_renorm_pass(xs, ys, rhod, vol, ghost, start, pp), ghost, False, grd,
                      np.zeros((1, 2)))
        # in input order, laid out as the solver's lagged gradient (two columns of the
        # rates), so that the package's function runs the build the solver compiles
        grad_now = np.zeros((n, 9))[:, 7:9]
        fluid = order < n
        grad_now[order[fluid], :] = grd[fluid, :]
        return scheme_gradients(x, y, rho, order, n, xs, ys, rhos, vol, ghost, gparent, gcode,
                                start, pp, field, one_block, False, grad_now)
    return scheme_gradients(x, y, rho, order, n, xs, ys, rhos, vol, ghost, gparent, gcode, start,
                            pp, field, one_block, False, grad_prev)


def _velocity_gradient(xs, ys, vxs, vys, rhos, ms, ghost, start, pp, out):
    """First pass (eq. 7): velocity gradient G (n, 4) = (Gxx, Gxy, Gyx, Gyy) per fluid slot."""
    kernel, h, rs, c0, rho0, mu, alpha, delta, gxb, gyb, xmin, ymin, cell, ncx, ncy = _core(pp)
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


def _interactions(xs, ys, vxs, vys, rhos, ps, ms, ghost, eps, start, pp, out, clip, xt):
    # p / rho^2 of every slot once, not once per pair
    prho2 = np.empty(xs.shape[0])
    for k in range(xs.shape[0]):
        prho2[k] = ps[k] / (rhos[k] * rhos[k])
    """Second pass: the rates of every fluid slot, written into ``out`` (n, 7):
    (fx, fy, drho, xsph_x, xsph_y, wall_fx, wall_fy).

    ``fx, fy``: interaction acceleration (body components, gravity and frame terms not
    included); ``wall_f``: force of the ghosts on the particle (N/m); ``eps``: (n, 3)
    strain rate (xx, xy, yy), read only when pp.mu > 0; ``clip``: fluid-ghost pairs with
    both pressures clamped at 0 (no suction at the walls; not with the wall field);
    ``xt``: the scheme's slot arrays (diffusion densities, Riemann pressures, density
    gradients) of :func:`scheme_slots`.
    """
    kernel, h, rs, c0, rho0, mu, alpha, delta, gxb, gyb, xmin, ymin, cell, ncx, ncy = _core(pp)
    renorm = pp[15] == 1
    use_riemann = pp[16] != 0
    eta = pp[17]
    fr = pair_frame(pp)
    b0x, b0y, om, al, cmx, cmy, rot = fr
    rhod, pd, grd = xt
    n = xs.shape[0]
    inv = 1.0 / cell
    rs2 = rs * rs
    viscous = mu > 0.0 and pp[18] == 0
    laplacian = mu > 0.0 and pp[18] == 1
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
        pi_pos = max(pi_, 0.0) if clip else pi_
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
                    vr = dvx * rx + dvy * ry
                    if use_riemann:
                        pj = max(ps[j], 0.0) if (clip and is_g) else ps[j]
                        pterm = ((pi_pos if is_g else pi_) + pj) / (rhoi * rhoj)
                        if vr < 0.0:
                            du = -vr / r
                            pterm += rho0 * c0 * min(eta * du / c0, 1.0) * du / (rhoi * rhoj)
                    elif is_g:
                        pterm = pi_pos * inv_rhoi2 + (max(prho2[j], 0.0) if clip else prho2[j])
                    else:
                        pterm = pi_ * inv_rhoi2 + prho2[j]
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
                    if laplacian:
                        kv = 2.0 * mu * (rx * gx + ry * gy) / ((r2 + 0.01 * h * h) * rhoi * rhoj)
                        ax += mj * kv * dvx
                        ay += mj * kv * dvy
                    fx += ax
                    fy += ay
                    if is_g:
                        wfx += ax
                        wfy += ay
                    drho += mj * (dvx * gx + dvy * gy)
                    vj = mj / rhoj
                    if rot:
                        bx, by = apparent_gravity(b0x, b0y, om, al, cmx, cmy,
                                                  0.5 * (xi + xs[j]), 0.5 * (yi + ys[j]))
                    else:
                        bx = b0x
                        by = b0y
                    if use_delta:
                        if renorm:
                            drho_h = (hydro_difference(xi, yi, rhod[i], xs[j], ys[j], rhod[j],
                                                       rx, ry, fr, rho0, c0)
                                      + 0.5 * ((grd[i, 0] + grd[j, 0]) * rx
                                               + (grd[i, 1] + grd[j, 1]) * ry))
                        else:
                            drho_h = hydro * (bx * rx + by * ry)
                        drho += dcoef * vj * (rhod[i] - rhod[j] - drho_h) * (rx * gx + ry * gy) / r2
                    if use_riemann:
                        dp = pd[i] - pd[j] - rho0 * (bx * rx + by * ry)
                        drho += vj * rhoi * dp * (rx * gx + ry * gy) / (r * rho0 * c0)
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





velocity_gradient = nb.njit(cache=True, parallel=True)(_velocity_gradient)
velocity_gradient_serial = nb.njit(cache=True)(serial_copy(_velocity_gradient))
interactions = nb.njit(cache=True, parallel=True)(_interactions)
interactions_serial = nb.njit(cache=True)(serial_copy(_interactions))


def evaluate_gather(x, y, vx, vy, rho, m, length, height, noslip, pp, parallel, wall_table=None,
                    grad_prev=None):
    """The reference path of :func:`evaluate` (the gather loops, every pair visited from
    both sides): same arguments, same results to round-off. The liquid's right-hand side
    at one state (theory.md §1, §4): every rate of every fluid particle, in input order, as an
    (n, 7) array (see :func:`interactions`; (n, 11) with the renormalised diffusion or
    shifting, see :func:`evaluate`), and the number of ghosts made.

    Steps: Tait pressures; mirror ghosts (hydrostatic; free-slip velocities but in the
    viscous operator); cell sort of fluid and ghosts
    together; data gathered in cell order; the scheme's renormalisation pass if any; the
    strain-rate pass if mu > 0; the interaction pass (threaded if ``parallel``); rates
    scattered back. Python glue over the compiled passes: numba compiles each pass once
    (and the threaded ones only if asked for), not the whole path again for every
    combination of optional arguments.
    """
    mu = pp[5]
    n = x.shape[0]
    # the ghosts' free-slip velocities for the inviscid terms, the no-slip ones for the
    # viscous operator: each wall ghost's tangential component reversed too (side walls vy,
    # floor and lid vx; corner images are -v either way), written here from theory.md §3
    # apart from the package's viscous_slot_velocities
    ng, order, start, xs, ys, vxs, vys, rhos, ps, ms, ghost, gparent, gcode = slots_in_cell_order(
        x, y, vx, vy, rho, m, length, height, _ghost_params(pp, wall_table))
    vxv, vyv = vxs, vys
    if noslip and mu > 0.0:
        code = np.zeros(order.shape[0], np.int64)
        code[order >= n] = gcode[order[order >= n] - n]
        vxv = np.where(code == 2, -vxs, vxs)
        vyv = np.where(code == 1, -vys, vys)
        if pp[18] == 1:
            vxs, vys = vxv, vyv
    nt = n + ng
    vol = ms / rhos
    rhod, pd, grd, _ = _scheme_gradients(x, y, rho, order, n, xs, ys, rhos, vol, ghost,
                                         gparent, gcode, start, pp, wall_table is not None,
                                         grad_prev)
    eps = np.zeros((nt, 3))
    if mu > 0.0 and pp[18] == 0:
        grad_s = np.zeros((nt, 4))
        gradient = velocity_gradient if parallel else velocity_gradient_serial
        gradient(xs, ys, vxv, vyv, rhos, ms, ghost, start, pp, grad_s)
        gslot = slot_gradients(order, n, grad_s, gparent, gcode, noslip)
        eps[:, 0] = gslot[:, 0] - gslot[:, 3]
        eps[:, 1] = gslot[:, 1] + gslot[:, 2]
        eps[:, 2] = gslot[:, 3] - gslot[:, 0]
    out_s = np.zeros((nt, 7))
    pairs = interactions if parallel else interactions_serial
    pairs(xs, ys, vxs, vys, rhos, ps, ms, ghost, eps, start, pp, out_s, wall_table is None,
          (rhod, pd, grd))
    shift_on = pp[19] > 0.0
    need_acc = (pp[7] > 0.0 and pp[15] == 1) or shift_on
    out = np.zeros((n, 11 if need_acc else 7))
    fluid = order < n
    out[order[fluid], :7] = out_s[fluid, :]
    if need_acc:
        acc = _renorm_pass(xs, ys, rhod, vol, ghost, start, pp)
        _scatter_scheme(acc, ghost, order, n, shift_on, out)
    if wall_table is not None:
        add_wall_field(x, y, m, length, height, pp[8], pp[9], pp[1], pp[2], wall_table, out)
    return out, ng
