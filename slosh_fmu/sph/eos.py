"""Tait equation of state (theory.md §1, eq. 12) and the automatic sound speed.

p = P0 [(rho/rho0)^gamma - 1], gamma = 7, P0 = rho0 c0^2 / gamma.
"""

from __future__ import annotations

import math

import numba as nb

GAMMA = 7.0


@nb.njit(cache=True, inline="always")
def pressure(rho: float, rho0: float, c0: float) -> float:
    """Tait pressure (eq. 12) in Pa for density ``rho``."""
    b = rho0 * c0 * c0 / GAMMA
    r = rho / rho0
    r2 = r * r
    return b * (r2 * r2 * r2 * r - 1.0)


@nb.njit(cache=True, inline="always")
def density(p: float, rho0: float, c0: float) -> float:
    """Inverse of theory.md eq. (9): the density whose Tait pressure is ``p`` (p > -P0)."""
    b = rho0 * c0 * c0 / GAMMA
    return rho0 * (1.0 + p / b) ** (1.0 / GAMMA)


def auto_sound_speed(gravity: float, depth: float, length: float, max_accel: float = 0.0,
                     max_speed: float = 0.0, factor: float = 10.0) -> float:
    """c0 = factor * max(|v|max, sqrt(g d), sqrt(|a_C| L)) (theory.md §1): density varies ~1 %.

    Case A gives 31.3 m/s, tank B 13.7 m/s.
    """
    return factor * max(max_speed, math.sqrt(gravity * depth), math.sqrt(abs(max_accel) * length))
