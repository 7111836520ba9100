"""Independent potential-flow references shared by the tests."""

import numpy as np


def impulsive_mass(length, depth, rho=1000.0, n_terms=200_000):
    """m0 of a rectangular tank (length L, still depth d) from the impulsive potential
    (surface phi = 0, wall velocity 1), expanded in vertical modes sin(mu_j y), mu_j =
    (2j - 1) pi / (2d): m0 = (4 rho / d) sum tanh(mu_j L / 2) / mu_j**3 (kg/m). Independent
    of the horizontal modal series of the equivalent mechanical model (m0 = m_liq - sum m_n)."""
    mu = (2 * np.arange(1, n_terms + 1) - 1) * np.pi / (2 * depth)
    return 4 * rho / depth * np.sum(np.tanh(mu * 0.5 * length) / mu**3)


def modal_tail(liquid_mass, length, depth, n_modes):
    """A bound on the modal masses beyond the first ``n_modes``: m_n ~ 8 m_liq L / (pi^3 d
    (2n-1)^3) for large n, whose tail sum is below 8 m_liq L / (pi^3 d) / (4 N^2) (coarse,
    safe)."""
    return 8 * liquid_mass * length / (np.pi**3 * depth) / (4 * n_modes**2)


def mode1_velocity(x, y, length, depth):
    """Linear theory's first sloshing mode of a rectangular tank, phi ~ cosh(k y) cos(k x),
    k = pi / L: its velocity (u, v) at (x, y) above the floor, scaled so that the surface's
    vertical speed amplitude is 1 (divergence-free, no flow through the walls or floor)."""
    k = np.pi / length
    b = 1.0 / (k * np.sinh(k * depth))
    return -b * k * np.cosh(k * y) * np.sin(k * x), b * k * np.sinh(k * y) * np.cos(k * x)


def mode1_amplitude(state, length, depth):
    """The particles' velocity projected on :func:`mode1_velocity` (mass-weighted, m/s)."""
    u, v = mode1_velocity(state.x, state.y, length, depth)
    m = state.m
    return np.sum(m * (state.vx * u + state.vy * v)) / np.sum(m * (u * u + v * v))
