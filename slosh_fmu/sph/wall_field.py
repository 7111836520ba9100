"""A conservative wall field: the hydrostatic wall correction from a potential.

theory.md §3 gives each mirror ghost the hydrostatic pressure p_g = p_a - 2 rho_a delta_a
(g' . n): without it the plain mirror (p_g = p_a) leaves the layers next to a wall with
a spurious acceleration, about -0.6 g at the floor. That correction is attached to the
ghost of each particle and acts on its neighbours, whose ghosts carry other corrections,
so it is not derived from a potential: in an inviscid run without XSPH it does work
W_nc that no energy accounts for (the pendulum: 6.7 % of the swing energy at dx = 20 mm,
:mod:`slosh_fmu.simulation.energy`).

``wall_pressure = "field"`` replaces it by a body force near each wall that depends on
the particle's distance delta_w to the wall only, and keeps the ghosts' pressures as they
are where theory.md §3's ghosts clamp them at zero (the clamp, against suction at the walls,
does work too: at dx = 10 mm it fed the inviscid pendulum's spurious flow, W_nc 109 % of
the swing energy with the clamp, 0.9 % without). In the continuum, the plain mirror
misses, at a particle a distance delta from a wall with inward normal n, the pull of
the images' hydrostatic excess 2 rho g_n delta' (delta' the image's depth, g_n = -g'.n):

    (F1) f_w(delta) = g_n Gt(delta / h) n,   Gt(s) = 2 int_s^inf W1(u) du,

W1 the kernel projected on the wall's normal (W1(u) = int W(sqrt(x^2 + u^2)) dx, h = 1),
so Gt(0) = 1 (the image half of the kernel) and Gt(s) = 0 beyond the support; at the
first layer (delta = dx/2, Gaussian h = 1.3 dx) Gt = 0.59. It is the gradient of

    (F2) V = sum_a m_a sum_w g_n,w Psi(delta_a,w / h) h,   Psi(s) = int_s^inf Gt(u) du,

summed over the four walls (the lid's field vanishes unless liquid is near it). V depends
on the particles' tank coordinates and, through g' = A^T g, on the tank's angle phi: the
liquid feels -grad V (added to its interaction forces and, as a wall force, to the
ghost-summed load of theory.md §4), and the tank feels in addition the torque

    (F3) M_phi = -dV/dphi,   dg'/dphi = (g'_y, -g'_x),

which the slosh torque carries. With (F1)-(F3) the tank-liquid system conserves
E + V (measured on the pendulum: W_nc 0.2 % of the swing energy at 20 mm instead of
6.7 %; benchmarks/validate_coupled.py).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..mechanics.frame import to_body
from .kernels import KERNELS, w

#: samples of the tables over s = delta / h in [0, support]
TABLE_POINTS = 801

_TABLES: dict[int, np.ndarray] = {}


def field_table(kernel_id: int) -> np.ndarray:
    """(2, TABLE_POINTS) array: Gt(s) of (F1) and Psi(s) of (F2) on s = 0 ... support
    (uniform), for the kernel ``kernel_id`` at h = 1 (computed once per kernel by the
    trapezoidal rule on the kernel itself)."""
    if kernel_id not in _TABLES:
        support = next(k.support for k in KERNELS.values() if k.id == kernel_id)
        s = np.linspace(0.0, support, TABLE_POINTS)
        w1 = _projected_kernel(kernel_id, s, np.linspace(-support, support, 2 * TABLE_POINTS - 1))
        ds = np.diff(s)
        cum = np.concatenate([[0.0], np.cumsum(0.5 * (w1[1:] + w1[:-1]) * ds)])
        gt = 2.0 * (cum[-1] - cum)
        cum_g = np.concatenate([[0.0], np.cumsum(0.5 * (gt[1:] + gt[:-1]) * ds)])
        psi = cum_g[-1] - cum_g
        _TABLES[kernel_id] = np.vstack([gt, psi])
    return _TABLES[kernel_id]


@nb.njit(cache=True)
def _projected_kernel(kernel_id, s, xs):
    """W1(s) = int W(sqrt(x^2 + s^2), h = 1) dx by the trapezoidal rule on ``xs``."""
    out = np.empty(s.shape[0])
    dx = xs[1] - xs[0]
    for i in range(s.shape[0]):
        acc = 0.0
        for j in range(xs.shape[0]):
            v = w(kernel_id, math.sqrt(xs[j] * xs[j] + s[i] * s[i]), 1.0)
            acc += 0.5 * v if (j == 0 or j == xs.shape[0] - 1) else v
        out[i] = acc * dx
    return out


@nb.njit(cache=True, inline="always")
def _lookup(table, row, s, ds):
    """Linear interpolation of table[row] at s >= 0 (0 beyond the table)."""
    k = s / ds
    i = int(k)
    if i >= table.shape[1] - 1:
        return 0.0
    f = k - i
    return (1.0 - f) * table[row, i] + f * table[row, i + 1]


@nb.njit(cache=True)
def add_wall_field(x, y, m, length, height, gxb, gyb, h, rs, table, out):
    """Add (F1) to the rates ``out`` of :func:`slosh_fmu.sph.pair_loop.evaluate` (columns 0, 1:
    the acceleration; 5, 6: the wall's force on the particle, m times it) for every
    particle within the support radius ``rs`` of a wall; ``gxb, gyb`` gravity in body
    components, ``table`` from :func:`field_table` (sampled on s = 0 ... rs / h)."""
    ds = (rs / h) / (table.shape[1] - 1)
    for i in range(x.shape[0]):
        ax = 0.0
        ay = 0.0
        d = x[i]                       # left wall, n = +x, g_n = -gxb
        if d < rs:
            ax -= gxb * _lookup(table, 0, d / h, ds)
        d = length - x[i]              # right wall, n = -x, g_n = +gxb
        if d < rs:
            ax -= gxb * _lookup(table, 0, d / h, ds)
        d = y[i]                       # floor, n = +y, g_n = -gyb
        if d < rs:
            ay -= gyb * _lookup(table, 0, d / h, ds)
        d = height - y[i]              # lid, n = -y, g_n = +gyb
        if d < rs:
            ay -= gyb * _lookup(table, 0, d / h, ds)
        out[i, 0] += ax
        out[i, 1] += ay
        out[i, 5] += m[i] * ax
        out[i, 6] += m[i] * ay


def _wall_terms(x, y, cfg, row):
    """Gt (row 0) or Psi (row 1) at each particle's distance to the left wall, the right
    wall, the floor and the lid. Gt is interpolated linearly (as :func:`add_wall_field`),
    Psi as its exact integral (piecewise quadratic), so that -dPsi/ds = Gt holds exactly
    and the energy of (F2) is the potential of the force of (F1)."""
    table = field_table(cfg.kernel_id)
    n = table.shape[1]
    s_max = cfg.support_radius / cfg.h
    ds = s_max / (n - 1)
    grid = np.linspace(0.0, s_max, n)

    def f(d):
        sv = np.clip(np.asarray(d, dtype=float) / cfg.h, 0.0, None)
        gt = np.interp(sv, grid, table[0], right=0.0)
        if row == 0:
            return gt
        i = np.minimum((sv / ds).astype(np.int64), n - 2)
        psi = table[1, i + 1] + (grid[i + 1] - sv) * 0.5 * (gt + table[0, i + 1])
        return np.where(sv < s_max, psi, 0.0)

    return f(x), f(cfg.length - x), f(y), f(cfg.height - y)


def _potential(x, y, m, cfg, gxb, gyb) -> float:
    """sum_a m_a h sum_w g_n,w Psi(delta_a,w / h) of (F2) for body-frame gravity
    (gxb, gyb); V is linear in it."""
    left, right, floor, lid = _wall_terms(x, y, cfg, 1)
    return float(np.sum(m * cfg.h * (-gxb * left + gxb * right - gyb * floor + gyb * lid)))


def wall_field_energy(x, y, m, cfg, phi: float) -> float:
    """V of (F2) (J per unit width) at tank angle ``phi``."""
    return _potential(x, y, m, cfg, *_gravity_body(cfg.gravity, phi))


def wall_field_torque(x, y, m, cfg, phi: float) -> float:
    """M_phi = -dV/dphi of (F3) (N m per unit width): V is linear in g', and
    dg'/dphi = (g'_y, -g'_x)."""
    gxb, gyb = _gravity_body(cfg.gravity, phi)
    return -_potential(x, y, m, cfg, gyb, -gxb)


def wall_field_acceleration(x, y, cfg, phi: float):
    """(F1) per particle as arrays (ax, ay) (m/s^2), the numpy twin of
    :func:`add_wall_field` (the energy ledger's and the tests' path)."""
    gxb, gyb = _gravity_body(cfg.gravity, phi)
    left, right, floor, lid = _wall_terms(x, y, cfg, 0)
    return -gxb * left - gxb * right, -gyb * floor - gyb * lid


def _gravity_body(g: float, phi: float):
    return to_body(phi, 0.0, -g)
