"""The tank's non-inertial frame (theory.md eqs. (15)-(21), the paper's eqs. 8-10).

Body frame: origin at the tank's centre of mass C, axes fixed to the tank, angle phi to
the inertial frame, A(phi) the rotation body -> inertial. For a particle at body position
r' with velocity v_r relative to the body frame (body components):

- transport acceleration a_e = A^T a_C + alpha k x r' - omega^2 r' (theory.md eq. (17));
- Coriolis acceleration a_cor = 2 omega k x v_r (theory.md eq. (18));
- the relative acceleration a_r = f/m + A^T g - a_e - a_cor (theory.md eq. (20), the paper's
  eq. 9), where f/m is the interaction (pressure, viscous, wall) acceleration and the
  inertial force (theory.md eq. (19), the paper's eq. 10) is -m (a_e + a_cor);
  k x (x, y) = (-y, x).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba as nb
import numpy as np


class Kinematics(NamedTuple):
    """The tank's centre-of-mass kinematics in the inertial frame at one instant.

    Positions in m, angle in rad, velocities in m/s and rad/s, accelerations in m/s^2 and
    rad/s^2. These are the slosh FMU's inputs ``x, y, phi, vx, vy, omega, ax, ay, alpha``.
    """

    x: float = 0.0
    y: float = 0.0
    phi: float = 0.0
    vx: float = 0.0
    vy: float = 0.0
    omega: float = 0.0
    ax: float = 0.0
    ay: float = 0.0
    alpha: float = 0.0


KINEMATICS_FIELDS = Kinematics._fields


def rotation(phi: float) -> np.ndarray:
    """A(phi): the 2x2 rotation matrix body -> inertial (theory.md eq. (15))."""
    c, s = math.cos(phi), math.sin(phi)
    return np.array([[c, -s], [s, c]])


def to_body(phi: float, vx: float, vy: float) -> tuple[float, float]:
    """A(phi)^T (vx, vy): inertial components -> body components."""
    c, s = math.cos(phi), math.sin(phi)
    return c * vx + s * vy, -s * vx + c * vy


#: :func:`to_body` compiled (the same arithmetic) for the solver's multi-step loop
to_body_jit = nb.njit(cache=True)(to_body)


def to_inertial(phi: float, vx: float, vy: float) -> tuple[float, float]:
    """A(phi) (vx, vy): body components -> inertial components."""
    c, s = math.cos(phi), math.sin(phi)
    return c * vx - s * vy, s * vx + c * vy


#: :func:`to_inertial` compiled (the same arithmetic) for the solver's multi-step loop
to_inertial_jit = nb.njit(cache=True)(to_inertial)


def frame_terms(kin: Kinematics, gravity: float) -> tuple[float, float, float, float, float, float]:
    """The frame's scalars in body components: (g'x, g'y, a'_Cx, a'_Cy, omega, alpha).

    g' = A^T g with g = (0, -gravity) inertial; a'_C = A^T a_C (theory.md eq. (15)).
    """
    gx, gy = to_body(kin.phi, 0.0, -gravity)
    acx, acy = to_body(kin.phi, kin.ax, kin.ay)
    return gx, gy, acx, acy, kin.omega, kin.alpha


@nb.njit(cache=True, parallel=False)
def relative_acceleration(xb, yb, vx, vy, fx, fy, gx, gy, acx, acy, omega, alpha, ax, ay):
    """a_r = f/m + g' - a_e - a_cor (theory.md eq. (20)) for every particle, written into
    (ax, ay).

    ``xb, yb`` are body coordinates relative to C, ``vx, vy`` relative velocities and
    ``fx, fy`` interaction accelerations (all body components).
    """
    w2 = omega * omega
    for i in range(xb.shape[0]):
        aex = acx - alpha * yb[i] - w2 * xb[i]
        aey = acy + alpha * xb[i] - w2 * yb[i]
        acorx = -2.0 * omega * vy[i]
        acory = 2.0 * omega * vx[i]
        ax[i] = fx[i] + gx - aex - acorx
        ay[i] = fy[i] + gy - aey - acory


@nb.njit(cache=True)
def relative_acceleration_from_rates(x, y, cmx, cmy, vx, vy, rates, gx, gy, acx, acy, omega,
                                     alpha, ax, ay):
    """:func:`relative_acceleration` (theory.md eq. (20)) taking tank coordinates ``x, y``
    (C at ``cmx, cmy``) and the interaction accelerations from columns 0, 1 of the pair
    loops' ``rates``, in one pass. With omega = alpha = 0 the transport and Coriolis terms
    reduce to the uniform -a'_C, and the per-particle rotation terms are skipped."""
    n = x.shape[0]
    if omega == 0.0 and alpha == 0.0:
        bx = gx - acx
        by = gy - acy
        for i in range(n):
            ax[i] = rates[i, 0] + bx
            ay[i] = rates[i, 1] + by
        return
    w2 = omega * omega
    tw = 2.0 * omega
    for i in range(n):
        xb = x[i] - cmx
        yb = y[i] - cmy
        aex = acx - alpha * yb - w2 * xb
        aey = acy + alpha * xb - w2 * yb
        ax[i] = rates[i, 0] + gx - aex + tw * vy[i]
        ay[i] = rates[i, 1] + gy - aey - tw * vx[i]


@nb.njit(cache=True)
def absolute_acceleration_sums(m, xb, yb, vx, vy, ax, ay, acx, acy, omega, alpha):
    """Sums over particles of m a_abs and of the moment of m a_abs about C (theory.md
    eqs. (16), (31)-(32); the paper's eqs. 8, 13-14).

    a_abs = a_e + a_cor + a_r. Returns (Sx, Sy, Sm), body components.
    """
    w2 = omega * omega
    sx = 0.0
    sy = 0.0
    sm = 0.0
    for i in range(m.shape[0]):
        aabx = acx - alpha * yb[i] - w2 * xb[i] - 2.0 * omega * vy[i] + ax[i]
        aaby = acy + alpha * xb[i] - w2 * yb[i] + 2.0 * omega * vx[i] + ay[i]
        sx += m[i] * aabx
        sy += m[i] * aaby
        sm += m[i] * (xb[i] * aaby - yb[i] * aabx)
    return sx, sy, sm
