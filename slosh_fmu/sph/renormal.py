"""The renormalisation pass of the ``delta-sph`` and ``delta-plus`` schemes
(:mod:`slosh_fmu.sph.schemes`): one symmetric pair pass before the interaction pass.

Per fluid slot a, over its fluid and ghost neighbours b (V = m / rho, grad = grad_a W_ab):

- B_a = sum_b V_b r_ba (x) grad (symmetric 2x2; the identity inside a full support),
  L_a = B_a^-1 (Randles & Libersky 1996), lambda_a the smallest eigenvalue of B_a;
- G_a = sum_b V_b (rho_b - rho_a) grad, the renormalised gradient <grad rho>^L = L_a G_a
  (Antuono et al. 2010), exact for a linear density field wherever L_a exists;
- S_a = sum_b V_b [1 + R (W_ab / W(dx))^4] grad and K_a = sum_b V_b grad, Sun et al.
  (2017)'s shifting sum and the kernel-gradient sum whose direction -L_a K_a is the
  outward normal at the free surface (Marrone et al. 2010).

The densities here are the diffusion densities of :func:`slosh_fmu.sph.pair_loop.evaluate`
(a ghost's is its parent's continued hydrostatically). Where B_a is nearly singular
(lambda_a < LAMBDA_MIN: a splash of few particles) L_a = I.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from .kernels import w_and_f
from .schemes import SHIFT_LAMBDA_NEAR, SHIFT_LAMBDA_SURFACE, SHIFT_N, SHIFT_R
from .serial import serial_copy

#: below this smallest eigenvalue of B the renormalisation is not applied (L = I)
LAMBDA_MIN = 0.2
#: accumulators per slot: Bxx, Bxy, Byy, Gx, Gy, Sx, Sy, Kx, Ky
NACC = 9


@nb.njit(cache=True, inline="always")
def _stencil(c0, cx, cy, ncx, ncy, start):
    e_end = start[c0 + 2] if cx + 1 < ncx else start[c0 + 1]
    if cy + 1 < ncy:
        row = (cy + 1) * ncx
        b0 = start[row + max(cx - 1, 0)]
        b1 = start[row + min(cx + 1, ncx - 1) + 1]
    else:
        b0 = 0
        b1 = 0
    return e_end, b0, b1


@nb.njit(cache=True, inline="always")
def _shift_weight(wv, inv_w0):
    q = wv * inv_w0
    q2 = q * q
    return 1.0 + SHIFT_R * q2 * q2 if SHIFT_N == 4 else 1.0 + SHIFT_R * q ** SHIFT_N


@nb.njit(cache=True)
def _renorm_block(xa, xb, xs, ys, rhod, hw, vol, ghost, start, kernel, h, rs2, ncx, ncy,
                  inv_w0, out):
    """Symmetric pass over the cells of columns [xa, xb): adds each pair's terms to both
    fluid sides (ghost-ghost pairs skipped)."""
    for cy in range(ncy):
        for cx in range(xa, xb):
            cc = cy * ncx + cx
            if start[cc] == start[cc + 1]:
                continue
            e_end, b0, b1 = _stencil(cc, cx, cy, ncx, ncy, start)
            for i in range(start[cc], start[cc + 1]):
                gi = ghost[i]
                xi = xs[i]
                yi = ys[i]
                ri = rhod[i]
                hwx = hw[i, 0]
                hwy = hw[i, 1]
                vi = vol[i]
                a0 = 0.0
                a1 = 0.0
                a2 = 0.0
                a3 = 0.0
                a4 = 0.0
                a5 = 0.0
                a6 = 0.0
                a7 = 0.0
                a8 = 0.0
                for part in range(2):
                    if part == 0:
                        j0 = i + 1
                        j1 = e_end
                    else:
                        j0 = b0
                        j1 = b1
                    for j in range(j0, j1):
                        gj = ghost[j]
                        if gi and gj:
                            continue
                        rx = xi - xs[j]
                        ry = yi - ys[j]
                        r2 = rx * rx + ry * ry
                        if r2 >= rs2 or r2 < 1e-24:
                            continue
                        wv, f = w_and_f(kernel, math.sqrt(r2), h)
                        gx = rx * f
                        gy = ry * f
                        bxx = -f * rx * rx
                        bxy = -f * rx * ry
                        byy = -f * ry * ry
                        # the departure from the hydrostatic profile, eq. (85)
                        dr = rhod[j] - ri + (hwx + hw[j, 0]) * rx + (hwy + hw[j, 1]) * ry
                        sw = _shift_weight(wv, inv_w0)
                        if not gi:
                            vj = vol[j]
                            a0 += vj * bxx
                            a1 += vj * bxy
                            a2 += vj * byy
                            a3 += vj * dr * gx
                            a4 += vj * dr * gy
                            a5 += vj * sw * gx
                            a6 += vj * sw * gy
                            a7 += vj * gx
                            a8 += vj * gy
                        if not gj:
                            out[j, 0] += vi * bxx
                            out[j, 1] += vi * bxy
                            out[j, 2] += vi * byy
                            out[j, 3] += vi * dr * gx
                            out[j, 4] += vi * dr * gy
                            out[j, 5] -= vi * sw * gx
                            out[j, 6] -= vi * sw * gy
                            out[j, 7] -= vi * gx
                            out[j, 8] -= vi * gy
                out[i, 0] += a0
                out[i, 1] += a1
                out[i, 2] += a2
                out[i, 3] += a3
                out[i, 4] += a4
                out[i, 5] += a5
                out[i, 6] += a6
                out[i, 7] += a7
                out[i, 8] += a8


def _renorm_sym(xs, ys, rhod, hw, vol, ghost, start, kernel, h, rs, ncx, ncy, inv_w0, bounds,
                out):
    nblk = bounds.shape[0] - 1
    for colour in range(2):
        for b in nb.prange(nblk // 2):
            k = 2 * b + colour
            _renorm_block(bounds[k], bounds[k + 1], xs, ys, rhod, hw, vol, ghost, start, kernel,
                          h, rs * rs, ncx, ncy, inv_w0, out)




@nb.njit(cache=True, inline="always")
def smallest_eigenvalue(bxx, bxy, byy):
    """Smallest eigenvalue of the symmetric 2x2 matrix [[bxx, bxy], [bxy, byy]]."""
    m = 0.5 * (bxx + byy)
    d = 0.5 * (bxx - byy)
    return m - math.sqrt(d * d + bxy * bxy)


@nb.njit(cache=True)
def renorm_finish(acc, ghost, shift_on, grad, shift):
    """Per fluid slot: the renormalised density gradient into ``grad`` (nt, 2), and if
    ``shift_on`` Sun et al. (2017)'s shifting sum with the free-surface treatment into
    ``shift`` (nt, 2): full below the surface band (lambda > 0.75), its tangential part in
    the band (0.4 <= lambda <= 0.75), none at the surface (lambda < 0.4)."""
    for k in range(acc.shape[0]):
        if ghost[k]:
            continue
        bxx = acc[k, 0]
        bxy = acc[k, 1]
        byy = acc[k, 2]
        lam = smallest_eigenvalue(bxx, bxy, byy)
        if lam > LAMBDA_MIN:
            det = bxx * byy - bxy * bxy
            lxx = byy / det
            lxy = -bxy / det
            lyy = bxx / det
        else:
            lxx = 1.0
            lxy = 0.0
            lyy = 1.0
        gx = acc[k, 3]
        gy = acc[k, 4]
        grad[k, 0] = lxx * gx + lxy * gy
        grad[k, 1] = lxy * gx + lyy * gy
        if shift_on:
            sx = acc[k, 5]
            sy = acc[k, 6]
            if lam < SHIFT_LAMBDA_SURFACE:
                sx = 0.0
                sy = 0.0
            elif lam <= SHIFT_LAMBDA_NEAR:
                nx = -(lxx * acc[k, 7] + lxy * acc[k, 8])
                ny = -(lxy * acc[k, 7] + lyy * acc[k, 8])
                nn = math.sqrt(nx * nx + ny * ny)
                if nn > 0.0:
                    nx /= nn
                    ny /= nn
                    sn = sx * nx + sy * ny
                    sx -= sn * nx
                    sy -= sn * ny
            shift[k, 0] = sx
            shift[k, 1] = sy


renorm_sym = nb.njit(cache=True, parallel=True)(_renorm_sym)


renorm_sym_serial = nb.njit(cache=True)(serial_copy(_renorm_sym))


@nb.njit(cache=True)
def ghost_gradients(order, n, grad, gparent, gcode, out):
    """Each ghost slot's density gradient from its parent's (slot order ``grad``): the
    gradients are those of the density's departure from the hydrostatic profile (85), and
    a ghost's diffusion density is its parent's continued hydrostatically through the wall,
    so its departure is the parent's mirrored and its gradient M g_parent, M the mirror
    (code 1: x flipped, 2: y flipped, 3: both)."""
    nt = order.shape[0]
    slot_of = np.empty(n, np.int64)
    for k in range(nt):
        o = order[k]
        if o < n:
            slot_of[o] = k
    for k in range(nt):
        o = order[k]
        if o < n:
            continue
        g = o - n
        p = slot_of[gparent[g]]
        dx = grad[p, 0]
        dy = grad[p, 1]
        code = gcode[g]
        if code == 1 or code == 3:
            dx = -dx
        if code == 2 or code == 3:
            dy = -dy
        out[k, 0] = dx
        out[k, 1] = dy
