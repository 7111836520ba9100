"""The liquid's hydrostatic state in the tank frame (theory.md §2, eqs. (85), (86)): the
apparent gravity b = g' - a_e at a tank point, and the hydrostatic density difference that
the renormalised density diffusion (80) leaves alone.

In hydrostatic equilibrium dp = rho b . dr; with Tait's equation (9), dp = c(rho)^2 drho,
c(rho)^2 = c0^2 (rho/rho0)^(gamma - 1), so d rho_H = phi(rho) b . dr with
phi(rho) = rho / c(rho)^2 = (rho0 / c0^2) (rho0 / rho)^(gamma - 2). Between two particles
the trapezoidal rule gives

    rho_H(a) - rho_H(b) = (psi_a + psi_b) . r_ab + O(r_ab^3),   psi = phi(rho) b / 2     (85)

(exact for the quadratic part of Tait's hydrostatic profile: the linearised form
rho0 (b . r_ab) / c0^2 misses that curvature, which the diffusion then treats as a
disturbance, and a still liquid slowly settles). Along a uniform b the profile itself is
exact: d(rho^6)/ds = 6 rho0^6 (b . s) / c0^2 for gamma = 7, so a point displaced by dr from
a particle of density rho_k has

    rho = rho0 ((rho_k / rho0)^6 + 6 b . dr / c0^2)^(1/6)                               (86)

(the ghosts' diffusion densities).
"""

from __future__ import annotations

import numba as nb
import numpy as np

from .eos import GAMMA

assert GAMMA == 7.0, "phi and eq. (86) are written out for gamma = 7"


@nb.njit(cache=True, inline="always")
def pair_frame(pp):
    """(b0x, b0y, omega, alpha, cmx, cmy, rot) from the pair parameters: the apparent
    gravity's uniform part g' - A^T a_C and the rotation terms of a_e (rot: omega or alpha
    nonzero)."""
    om = pp[22]
    al = pp[23]
    return pp[8] - pp[20], pp[9] - pp[21], om, al, pp[24], pp[25], om != 0.0 or al != 0.0


@nb.njit(cache=True, inline="always")
def apparent_gravity(b0x, b0y, om, al, cmx, cmy, xm, ym):
    """b = g' - a_e at tank point (xm, ym): a_e = A^T a_C + alpha k x r' - omega^2 r'."""
    rx = xm - cmx
    ry = ym - cmy
    w2 = om * om
    return b0x + al * ry + w2 * rx, b0y - al * rx + w2 * ry


@nb.njit(cache=True)
def hydrostatic_weights(rhod, xs, ys, pp):
    """psi (nt, 2) of eq. (85) per slot: phi(rho) b / 2 at the slot's density and point."""
    b0x, b0y, om, al, cmx, cmy, rot = pair_frame(pp)
    c0 = pp[3]
    rho0 = pp[4]
    half = 0.5 * rho0 / (c0 * c0)
    nt = rhod.shape[0]
    psi = np.empty((nt, 2))
    for k in range(nt):
        q = rho0 / rhod[k]
        q2 = q * q
        f = half * q2 * q2 * q
        if rot:
            bx, by = apparent_gravity(b0x, b0y, om, al, cmx, cmy, xs[k], ys[k])
        else:
            bx = b0x
            by = b0y
        psi[k, 0] = f * bx
        psi[k, 1] = f * by
    return psi


#: the floor of (rho/rho0)^6 in eq. (86): the density whose Tait pressure is -0.99 P0, the
#: floor of the ghosts' own pressure (theory.md eq. (24))
RHO6_MIN = 0.01 ** (6.0 / 7.0)


@nb.njit(cache=True, inline="always")
def tait_continued(rho_k, b_dot_dr, rho0, c0):
    """Eq. (86): the hydrostatic density at a point displaced by dr from a particle of
    density ``rho_k`` (b . dr = ``b_dot_dr``), floored as the ghosts' pressure is."""
    r = rho_k / rho0
    r2 = r * r
    s = r2 * r2 * r2 + 6.0 * b_dot_dr / (c0 * c0)
    return rho0 * max(s, RHO6_MIN) ** (1.0 / 6.0)
