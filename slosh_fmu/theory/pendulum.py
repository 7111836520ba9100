"""Small oscillations of a liquid-filled tank on a pivot: coupled linear modal theory.

The reference of the pendulum scene (theory.md §7.5, eq. (68)): a rectangular 2D tank
(length L = 2 l, liquid depth d) hangs from a fixed pivot (the joint ``revolute``, theory.md
eq. (49)) and swings by a small angle theta. The liquid is inviscid and irrotational; its
linear motion in the tank frame is the multimodal potential-flow solution of theory.md §7.1
extended to pitch (Faltinsen & Timokha, *Sloshing*, 2009, ch. 5; Ibrahim 2005, ch. 1).

Coordinates in the tank: xi from mid-tank, z up from the mean free surface (z = -d is the
floor); the pivot sits at (0, z_O) above the origin O'. A rotation theta about the pivot
is a rotation about O' plus the translation u = z_O theta of O'. The absolute velocity
potential in the tank frame is

    (P1) Phi = u' xi + theta' Omega + sum_n beta_n' phi_n,
    (P2) phi_n = sin(k_n xi) cosh(k_n (z + d)) / (k_n sinh(k_n d)),  k_n = (2n - 1) pi / L,
    (P3) Omega = -xi z + sum_n 2 c_n sin(k_n xi) sinh(k_n (z + d/2)) / (k_n cosh(k_n d/2)),

Omega the Stokes-Joukowski potential of a unit rotation about O' (normal velocity of the
walls k x r on the walls and on the mean surface), c_n = 2 (-1)^(n+1) / (l k_n^2) the
coefficients of xi = sum c_n sin(k_n xi) (theory.md eq. (52)), and beta_n the amplitudes of
the surface elevation zeta = sum beta_n sin(k_n xi) in the tank frame (the modes are
normalised so that d phi_n / dz = sin(k_n xi) on z = 0). With the liquid's kinetic
energy T = rho/2 int |grad Phi|^2 over the mean domain (Green's identity gives every
product in closed form, below) and the potential energy of tank and liquid to second
order,

    (P4) V = 1/2 (m_t g R + m_l g R_l) theta^2 + rho g l (1/2 sum beta_n^2 + theta sum c_n beta_n),
(R, R_l the distances from the pivot down to the tank's and the liquid's centres of mass),
Lagrange's equations are M q'' + K q = 0 for q = (theta, beta_1..beta_N) (theory.md eq. (68)):

    (P5) M_00 = J_t + rho (z_O^2 L d + 2 z_O l d^2) + J_Omega,
         M_0n = rho l c_n (z_O + S_n),  S_n = 2 tanh(k_n d / 2) / k_n,
         M_nn = rho l g / omega_n^2,  omega_n^2 = g k_n tanh(k_n d)   (theory.md eq. (51)),
         K_00 = m_t g R + m_l g R_l,  K_0n = rho g l c_n,  K_nn = rho g l,

J_t the empty tank's inertia about the pivot and J_Omega = rho int |grad Omega|^2 the
liquid's irrotational ("Stokes-Joukowski") pitch inertia about O'. The beta_n rows are the
modal equations beta_n'' + omega_n^2 beta_n = -(omega_n^2 c_n / g) (u'' + g theta + S_n
theta'') of the dynamic surface condition projected on each mode, which checks (P5). The
natural frequencies are the square roots of the eigenvalues of M^-1 K.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.linalg import eigh

from ..errors import ParameterError, check_positive
from .linear import GRAVITY, mode_wavenumbers, natural_frequencies

N_MODES = 40  # antisymmetric modes kept: the pendulum frequency converges to ~1e-9


def stokes_joukowski_inertia(length: float, depth: float, rho: float,
                             n_modes: int = N_MODES) -> float:
    """J_Omega = rho int |grad Omega|^2 dA (kg m^2 per unit width) of the liquid rectangle
    about the centre of its free surface, from (P3) by Green's identity
    (int |grad Omega|^2 = contour integral of Omega dOmega/dn)."""
    check_positive("length", length)
    check_positive("depth", depth)
    l, d = 0.5 * length, depth
    k = mode_wavenumbers(length, n_modes)
    n = np.arange(1, n_modes + 1)
    sgn = np.where(n % 2 == 1, 1.0, -1.0)          # (-1)^(n+1) = sin(k_n l)
    c = 2.0 * sgn / (l * k**2)
    th = np.tanh(0.5 * k * d)
    # side walls: 2 int (l z^2 - z psi(l, z)) dz, with int z psi(l, z) dz in closed form
    z_psi = np.sum(4.0 * c * sgn * (d / (2.0 * k**2) - th / k**3))
    sides = 2.0 * l * d**3 / 3.0 - 2.0 * z_psi
    # floor and surface: -2 l^3 d / 3 + 2 int xi psi(xi, 0) dxi
    ends = -2.0 * l**3 * d / 3.0 + 4.0 * l * np.sum(c**2 * th / k)
    return rho * (sides + ends)


@dataclass(frozen=True)
class PendulumModes:
    """The coupled linear modes of a liquid-filled tank on a pivot: angular frequencies
    (rad/s, ascending), the mass and stiffness matrices (P5) and the frozen-liquid
    frequencies for comparison: ``omega_frozen_translating`` (the liquid translates with
    the tank, no pitch inertia of its own) and ``omega_frozen_rigid`` (rigid liquid)."""

    omega: np.ndarray
    mass: np.ndarray
    stiffness: np.ndarray
    omega_frozen_translating: float
    omega_frozen_rigid: float
    stokes_joukowski_inertia: float

    @property
    def period(self) -> float:
        """The pendulum mode's period (s): the lowest mode."""
        return 2.0 * math.pi / float(self.omega[0])


def pendulum_modes(length: float, depth: float, liquid_mass: float, tank_mass: float,
                   tank_inertia: float, pivot_above_cm: float, cm_height: float,
                   gravity: float = GRAVITY, n_modes: int = N_MODES) -> PendulumModes:
    """Coupled linear modes (P5, theory.md eq. (68)) of the pendulum.

    ``length``, ``depth``: the liquid rectangle (m); ``liquid_mass`` (kg/m; the density is
    liquid_mass / (length depth)); ``tank_mass``, ``tank_inertia``: the empty tank (kg/m,
    kg m^2/m about its centre of mass C); ``pivot_above_cm``: the pivot's height above C
    (m, > 0: hanging); ``cm_height``: C's height above the tank floor (m).
    """
    for name, v in (("length", length), ("depth", depth), ("liquid_mass", liquid_mass),
                    ("tank_mass", tank_mass), ("gravity", gravity)):
        check_positive(name, v)
    if tank_inertia < 0.0:
        raise ParameterError(f"tank_inertia = {tank_inertia!r} must be >= 0 (kg m^2/m)")
    if pivot_above_cm <= 0.0:
        raise ParameterError(f"pivot_above_cm = {pivot_above_cm!r} must be > 0 (m): the tank "
                             "must hang below its pivot")
    L, d, g = float(length), float(depth), float(gravity)
    l = 0.5 * L
    rho = liquid_mass / (L * d)
    R = float(pivot_above_cm)
    z_o = cm_height + R - d                 # pivot above the mean free surface
    R_l = z_o + 0.5 * d                     # pivot above the liquid's centre of mass
    if R_l <= 0.0:
        raise ParameterError(f"pivot_above_cm = {pivot_above_cm!r}: the liquid's centre of mass "
                             "must lie below the pivot")
    k = mode_wavenumbers(L, n_modes)
    om2 = natural_frequencies(L, d, g, n_modes) ** 2
    n = np.arange(1, n_modes + 1)
    c = 2.0 * np.where(n % 2 == 1, 1.0, -1.0) / (l * k**2)
    s = 2.0 * np.tanh(0.5 * k * d) / k
    j_sj = stokes_joukowski_inertia(L, d, rho, n_modes)
    j_t = tank_inertia + tank_mass * R**2
    M = np.zeros((n_modes + 1, n_modes + 1))
    K = np.zeros_like(M)
    M[0, 0] = j_t + rho * (z_o**2 * L * d + 2.0 * z_o * l * d**2) + j_sj
    M[0, 1:] = M[1:, 0] = rho * l * c * (z_o + s)
    M[1:, 1:] = np.diag(rho * l * g / om2)
    K[0, 0] = tank_mass * g * R + liquid_mass * g * R_l
    K[0, 1:] = K[1:, 0] = rho * g * l * c
    K[1:, 1:] = np.diag(np.full(n_modes, rho * g * l))
    lam = eigh(K, M, eigvals_only=True)
    if lam[0] <= 0.0:
        raise ParameterError("the hanging tank is not statically stable (lowest eigenvalue "
                             f"{lam[0]:.3g} <= 0)")
    inertia_translating = j_t + liquid_mass * R_l**2
    j_rigid = liquid_mass * (L**2 + d**2) / 12.0
    return PendulumModes(np.sqrt(lam), M, K,
                         math.sqrt(K[0, 0] / inertia_translating),
                         math.sqrt(K[0, 0] / (inertia_translating + j_rigid)), j_sj)


def pendulum_modes_for(scene, liquid_mass: float | None = None,
                       n_modes: int = N_MODES) -> PendulumModes:
    """:func:`pendulum_modes` for a scene with a revolute ``[body]`` (the pivot straight
    above the tank's centre of mass at rest, which the liquid's symmetry requires for the
    hanging equilibrium at phi = 0)."""
    b = scene.body
    if b is None or b.joint != "revolute":
        raise ParameterError(f"body.joint = {getattr(b, 'joint', None)!r}: the pendulum "
                             "reference needs 'revolute'")
    dx_p = b.pivot_x - b.x0
    dy_p = b.pivot_y - b.y0
    t, q = scene.tank, scene.liquid
    if abs(dx_p) > 1e-12 * max(1.0, abs(dy_p)) or abs(t.cm_x - 0.5 * t.length) > 1e-12:
        raise ParameterError("the pendulum reference needs the pivot straight above the tank's "
                             f"centre of mass and that centre mid-tank (pivot offset {dx_p!r} m, "
                             f"cm_x = {t.cm_x!r} m of L = {t.length!r} m)")
    m_liq = q.rho * t.length * q.fill_depth if liquid_mass is None else liquid_mass
    mass = float(b.mass)
    inertia = float(b.with_inertia(t).inertia)
    return pendulum_modes(t.length, q.fill_depth, m_liq, mass, inertia, dy_p, t.cm_y,
                          q.gravity, n_modes)
