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


#: the Mach number the automatic sound speed aims at (density varies by about Ma^2 = 1 %)
MACH_TARGET = 0.1


def auto_sound_speed(gravity: float, depth: float, length: float, max_accel: float = 0.0,
                     max_speed: float = 0.0, runup_height: float = 0.0,
                     factor: float = 1.0 / MACH_TARGET) -> float:
    """c0 = factor * max(|v_C|max, sqrt(g d), sqrt(|a_C|max L), sqrt(2 g H_r)) (theory.md
    eqs. (10), (78)): the largest speed the liquid can reach at Mach 1/factor.

    ``max_speed`` and ``max_accel`` are the tank's (a prescribed motion's, a coupled scene's
    push); ``runup_height`` the height a liquid thrown up a wall can fall back (the tank's
    height when the tank moves, 0 at rest). Case A at rest 31.3 m/s, tank B at rest 13.7 m/s,
    tank B moving 44.3 m/s.
    """
    return factor * max(max_speed, math.sqrt(gravity * depth), math.sqrt(abs(max_accel) * length),
                        math.sqrt(2.0 * gravity * runup_height))


def needed_sound_speed(c0: float, max_speed_seen: float, density_error_seen: float,
                       density_error_limit: float) -> float:
    """The sound speed the liquid needs from what a run has seen (the Mach watch, theory.md
    eq. (79)): 10 x the largest speed seen, and enough to bring the largest density error
    seen (which scales as 1/c0^2) to a quarter of the limit."""
    by_speed = max_speed_seen / MACH_TARGET
    by_density = c0 * math.sqrt(max(density_error_seen, 0.0) / (0.25 * density_error_limit))
    return max(by_speed, by_density)
