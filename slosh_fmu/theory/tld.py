"""Linear theory of a tuned liquid damper: a structure's sway mode carrying a tank of liquid.

The structure is one sway mode (modal mass m, stiffness k, damping c = 2 zeta sqrt(k m)) at
the floor that carries the tank; the liquid is its equivalent mechanical model
(:mod:`slosh_fmu.theory.linear`, L4 and L8): a rigid mass m0 and one mass m_n per
antisymmetric sloshing mode on a spring m_n omega_n^2, optionally with a viscous damper
2 zeta_n omega_n m_n on the first mode (the "equivalent damper", docs/tld.md). With
q = (x, xi_1 .. xi_N), x the floor's displacement and xi_n the modal masses' displacements
relative to the tank, cited as (T1)..(T6) in docs/tld.md:

    (T1) M q'' + C q' + K q = (F(t), 0, ..., 0),
         M = [[m + m_liq, m_1 .. m_N], [m_n, diag(m_n)]],  m_liq = m0 + sum m_n,
         C = diag(c, 2 zeta_n omega_n m_n),  K = diag(k, m_n omega_n^2)
    (T2) Z(s) = (m + m0) s^2 + c s + k
                + sum_n m_n s^2 (omega_n^2 + 2 zeta_n omega_n s) / (s^2 + 2 zeta_n omega_n s + omega_n^2)
         X(i W) = F0 / Z(i W)                                   (frequency response)
    (T3) frozen liquid: Z = (m + m_liq) s^2 + c s + k;  no liquid: Z = m s^2 + c s + k
    (T4) y' = A y + b F(t), y = (q, q'):  from rest under F0 sin(W t),
         y(t) = Im(Y e^{i W t}) + V e^{L t} V^-1 (y(0) - Im Y),  Y = (i W - A)^-1 b F0
    (T5) omega_1 = sqrt(g k_1 tanh(k_1 d)),  k_1 = pi / L       (linear.py L2)
    (T6) Den Hartog's optimum of a damped absorber of mass ratio mu:
         omega_d / omega_s = 1 / (1 + mu),  zeta_d = sqrt(3 mu / (8 (1 + mu)^3))
    (T7) laminar boundary-layer damping of the first mode of a 2D tank (floor and end walls):
         zeta_bl = (1/2) sqrt(nu / (2 omega_1)) (L/2 + sinh(2 k d) / (2 k) - d)
                   / ((L/2) sinh(2 k d) / (2 k))

(T1) is Lagrange's equation of the kinetic energy m x'^2/2 + m0 x'^2/2 + sum m_n (x' + xi_n')^2/2;
the slosh force on the floor is -(m0 x'' + sum m_n (x'' + xi_n'')), linear.py (L7)-(L8).
(T2) follows from (T1) with xi_n = -s^2 x / (s^2 + 2 zeta_n omega_n s + omega_n^2); (T4) is
the exact solution of the linear ODEs (eigen-decomposition of A), no time step.

Units: SI, extensive quantities for the whole tank (per unit width times ``tank_width``), as
the FMUs' outputs. Amplification: k |X| / F0 (1 at W = 0).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from scipy.optimize import least_squares, minimize_scalar

from ..errors import ParameterError, check_choice
from .linear import LinearTank

#: Liquid models of the frequency response: the equivalent mechanical model, the liquid as a
#: rigid mass, the structure alone.
LIQUIDS = ("linear", "frozen", "none")
#: Modes kept by default: the slosh FMU's default ``n_modes`` (fidelity linear).
N_MODES = 10


def _positive(name: str, value) -> float:
    v = float(value)
    if not (math.isfinite(v) and v > 0.0):
        raise ParameterError(f"{name} = {value!r} must be a finite number > 0")
    return v


def _nonnegative(name: str, value) -> float:
    v = float(value)
    if not (math.isfinite(v) and v >= 0.0):
        raise ParameterError(f"{name} = {value!r} must be a finite number >= 0")
    return v


@dataclass(frozen=True)
class TLDSystem:
    """A structure's sway mode with a rectangular tank of liquid on its floor.

    mass (kg), stiffness (N/m), zeta: the structure's modal mass (the empty tank included),
    stiffness and damping ratio. tank_length L, fill_depth d, tank_height (m), tank_width
    (m, out of the plane), rho (kg/m^3), gravity (m/s^2): the tank and its liquid.
    n_modes: sloshing modes of the mechanical model. damper_omega (rad/s, None: the linear
    omega_1) and damper_zeta: the first mode's frequency and viscous damping ratio in the
    equivalent-damper model (T1); the higher modes keep linear theory's, undamped.
    """

    mass: float
    stiffness: float
    zeta: float
    tank_length: float
    fill_depth: float
    tank_height: float = 1.0
    tank_width: float = 1.0
    rho: float = 1000.0
    gravity: float = 9.81
    n_modes: int = N_MODES
    damper_omega: float | None = None
    damper_zeta: float = 0.0

    def __post_init__(self):
        for name in ("mass", "stiffness", "tank_length", "fill_depth", "tank_height",
                     "tank_width", "rho", "gravity"):
            _positive(name, getattr(self, name))
        _nonnegative("zeta", self.zeta)
        _nonnegative("damper_zeta", self.damper_zeta)
        if self.damper_omega is not None:
            _positive("damper_omega", self.damper_omega)
        if not self.fill_depth < self.tank_height:
            raise ParameterError(f"fill_depth = {self.fill_depth!r} must be below tank_height "
                                 f"= {self.tank_height!r}")
        if not (isinstance(self.n_modes, (int, np.integer)) and self.n_modes >= 1):
            raise ParameterError(f"n_modes = {self.n_modes!r} must be an integer >= 1")

    # -- derived quantities ------------------------------------------------------------
    @property
    def tank(self) -> LinearTank:
        """The liquid's linear model per unit width (:class:`LinearTank`)."""
        return LinearTank(self.tank_length, self.fill_depth, self.rho, self.gravity,
                          int(self.n_modes))

    @property
    def liquid_mass(self) -> float:
        """m_liq = rho L d times tank_width (kg)."""
        return self.tank.liquid_mass * self.tank_width

    @property
    def modal_masses(self) -> np.ndarray:
        """m_n times tank_width (kg), shape (n_modes,)."""
        return self.tank.modal_masses * self.tank_width

    @property
    def rigid_mass(self) -> float:
        """m0 = m_liq - sum m_n (kg)."""
        return self.liquid_mass - float(self.modal_masses.sum())

    @property
    def slosh_omega(self) -> np.ndarray:
        """omega_n of the model (rad/s): linear theory's (T5), the first replaced by
        ``damper_omega`` when given."""
        omega = self.tank.omega.copy()
        if self.damper_omega is not None:
            omega[0] = self.damper_omega
        return omega

    @property
    def slosh_zeta(self) -> np.ndarray:
        """Damping ratios of the modes: ``damper_zeta`` for the first, 0 for the others."""
        z = np.zeros(int(self.n_modes))
        z[0] = self.damper_zeta
        return z

    @property
    def damping(self) -> float:
        """c = 2 zeta sqrt(k m) (N s/m)."""
        return 2.0 * self.zeta * math.sqrt(self.stiffness * self.mass)

    @property
    def natural_omega(self) -> float:
        """sqrt(k / m) of the structure alone (rad/s)."""
        return math.sqrt(self.stiffness / self.mass)

    @property
    def structure_omega(self) -> float:
        """sqrt(k / (m + m_liq - m_1)) (rad/s): the structure with everything of the liquid
        that does not slosh in the first mode, the frequency a damper is tuned to."""
        return math.sqrt(self.stiffness / (self.mass + self.liquid_mass - self.modal_masses[0]))

    @property
    def mass_ratio(self) -> float:
        """mu = m_1 / (m + m_liq - m_1): the first sloshing mass over the rest that moves."""
        m1 = float(self.modal_masses[0])
        return m1 / (self.mass + self.liquid_mass - m1)

    @property
    def tuning(self) -> float:
        """omega_1 / structure_omega: 1 is tuned to the structure, Den Hartog's optimum is
        1 / (1 + mu) (T6)."""
        return float(self.slosh_omega[0]) / self.structure_omega

    def with_damper(self, omega=None, zeta=0.0) -> TLDSystem:
        """A copy whose first mode has frequency ``omega`` (None: linear theory's) and
        damping ratio ``zeta``."""
        return replace(self, damper_omega=omega, damper_zeta=zeta)

    # -- the linear system (T1) --------------------------------------------------------
    def matrices(self, liquid: str = "linear") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(M, C, K) of (T1) for ``liquid`` in :data:`LIQUIDS` (frozen and none: 1 x 1)."""
        check_choice("liquid", liquid, LIQUIDS)
        if liquid != "linear":
            mass = self.mass + (self.liquid_mass if liquid == "frozen" else 0.0)
            return (np.array([[mass]]), np.array([[self.damping]]), np.array([[self.stiffness]]))
        mn, wn, zn = self.modal_masses, self.slosh_omega, self.slosh_zeta
        n = mn.size
        M = np.zeros((n + 1, n + 1))
        M[0, 0] = self.mass + self.liquid_mass
        M[0, 1:] = M[1:, 0] = mn
        M[1:, 1:] = np.diag(mn)
        C = np.diag(np.concatenate(([self.damping], 2.0 * zn * wn * mn)))
        K = np.diag(np.concatenate(([self.stiffness], mn * wn**2)))
        return M, C, K

    def state_matrices(self, liquid: str = "linear") -> tuple[np.ndarray, np.ndarray]:
        """(A, b) of y' = A y + b F with y = (q, q') (T4)."""
        M, C, K = self.matrices(liquid)
        n = M.shape[0]
        Minv = np.linalg.inv(M)
        A = np.zeros((2 * n, 2 * n))
        A[:n, n:] = np.eye(n)
        A[n:, :n] = -Minv @ K
        A[n:, n:] = -Minv @ C
        b = np.zeros(2 * n)
        b[n:] = Minv[:, 0]
        return A, b


# ------------------------------------------------------------------ frequency response


def receptance(system: TLDSystem, omega, liquid: str = "linear") -> np.ndarray:
    """X / F0 (m/N, complex) of the floor under F0 e^{i W t} at W = ``omega`` (rad/s) (T2, T3)."""
    check_choice("liquid", liquid, LIQUIDS)
    W = np.asarray(omega, dtype=float)
    s = 1j * W
    if liquid == "none":
        Z = system.mass * s**2 + system.damping * s + system.stiffness
    elif liquid == "frozen":
        Z = (system.mass + system.liquid_mass) * s**2 + system.damping * s + system.stiffness
    else:
        mn, wn, zn = system.modal_masses, system.slosh_omega, system.slosh_zeta
        ss = s[..., None]
        with np.errstate(divide="ignore", invalid="ignore"):
            slosh = mn * ss**2 * (wn**2 + 2 * zn * wn * ss) / (ss**2 + 2 * zn * wn * ss + wn**2)
            Z = ((system.mass + system.rigid_mass) * s**2 + system.damping * s + system.stiffness
                 + slosh.sum(axis=-1))
            # at an undamped mode's own frequency its term is infinite: the floor stands still
            return np.where(np.isfinite(Z), 1.0 / Z, 0.0)
    return 1.0 / Z


def amplification(system: TLDSystem, omega, liquid: str = "linear") -> np.ndarray:
    """k |X| / F0: the floor's steady amplitude over its static deflection (T2, T3)."""
    return system.stiffness * np.abs(receptance(system, omega, liquid))


def damper_impedance(system: TLDSystem, omega) -> np.ndarray:
    """G = -F_s / X (N/m, complex) of the steady state (T2): the liquid's force on the floor
    F_s = -(K_e x + C_e x') with K_e = Re G (a negative stiffness: the added mass
    -K_e / W^2) and C_e = Im G / W (the damping it adds, N s/m; 0 for an inviscid liquid)."""
    W = np.asarray(omega, dtype=float)
    s = 1j * W[..., None]
    mn, wn, zn = system.modal_masses, system.slosh_omega, system.slosh_zeta
    with np.errstate(divide="ignore", invalid="ignore"):
        inertia = system.rigid_mass + np.sum(mn * (wn**2 + 2 * zn * wn * s)
                                             / (s**2 + 2 * zn * wn * s + wn**2), axis=-1)
    return (s[..., 0] ** 2) * inertia


def slosh_amplitude(system: TLDSystem, omega) -> np.ndarray:
    """|eta| / (F0 / k) at the tank's walls in the steady state of (T2): the surface's
    amplitude a_1 + a_2 + ... (linear.py L9) over the structure's static deflection."""
    W = np.asarray(omega, dtype=float)
    s = 1j * W[..., None]
    wn, zn = system.slosh_omega, system.slosh_zeta
    xi = -s**2 / (s**2 + 2 * zn * wn * s + wn**2) * receptance(system, W)[..., None]
    gains = wn**2 * system.tank.surface_coefficients / system.gravity
    walls = np.sin(system.tank.wavenumbers * system.tank.half_length)
    return system.stiffness * np.abs((xi * gains * walls).sum(axis=-1))


@dataclass(frozen=True)
class Peak:
    """A peak of the amplification curve: frequency (rad/s) and height k |X| / F0."""

    omega: float
    height: float


def peaks(system: TLDSystem, liquid: str = "linear", omega_range=None, n_grid: int = 4001) -> list[Peak]:
    """The local maxima of :func:`amplification` in ``omega_range`` (rad/s; default
    0.5 to 1.5 times the structure's frequency), located on a grid of ``n_grid`` points
    and refined by bounded Brent (the frequency to ~1e-8 relative, the height to
    round-off: the curve is flat at its top)."""
    lo, hi = omega_range or (0.5 * system.structure_omega, 1.5 * system.structure_omega)
    grid = np.linspace(lo, hi, int(n_grid))
    a = amplification(system, grid, liquid)
    out = []
    for i in range(1, grid.size - 1):
        if a[i] >= a[i - 1] and a[i] > a[i + 1]:
            r = minimize_scalar(lambda w: -float(amplification(system, w, liquid)),
                                bounds=(grid[i - 1], grid[i + 1]), method="bounded",
                                options={"xatol": 1e-10})
            out.append(Peak(float(r.x), float(-r.fun)))
    return out


def modes(system: TLDSystem, liquid: str = "linear", count: int = 2) -> list[tuple[float, float]]:
    """(damped angular frequency rad/s, damping ratio) of the ``count`` lowest modes of (T1)."""
    A, _ = system.state_matrices(liquid)
    lam = np.linalg.eigvals(A)
    lam = lam[lam.imag > 0]
    lam = lam[np.argsort(lam.imag)][:count]
    return [(float(l.imag), float(-l.real / abs(l))) for l in lam]


# ------------------------------------------------------------------------ time domain


def forced_response(system: TLDSystem, t, force_amplitude, force_omega, liquid: str = "linear",
                    x0: float = 0.0) -> np.ndarray:
    """The floor's x(t) (m) under F0 sin(W t) from x(0) = ``x0``, everything else at rest
    (the liquid flat and at rest relative to the tank), in closed form (T4).

    force_amplitude F0 (N, 0 for a free decay), force_omega W (rad/s), t: times (s)."""
    A, b = system.state_matrices(liquid)
    times = np.asarray(t, dtype=float)
    W = float(force_omega)
    n = A.shape[0]
    y0 = np.zeros(n)
    y0[0] = float(x0)
    if force_amplitude != 0.0:
        Y = np.linalg.solve(1j * W * np.eye(n) - A, b * float(force_amplitude))
        particular = np.imag(Y[0] * np.exp(1j * W * times))
        start = y0 - np.imag(Y)
    else:
        particular = np.zeros_like(times)
        start = y0
    lam, V = np.linalg.eig(A)
    if np.linalg.cond(V) > 1e10:
        raise ParameterError("the system's modes are (nearly) repeated: the eigenvector "
                             "solution of (T4) is ill-conditioned; perturb a parameter")
    coef = np.linalg.solve(V, start.astype(complex))
    homogeneous = np.real(np.exp(np.outer(times, lam)) @ (V[0] * coef))
    return particular + homogeneous


def steady_amplitude(t, x, omega, cycles: int = 5) -> tuple[float, float]:
    """(amplitude, phase) of the component at ``omega`` (rad/s) of the signal x(t) over its
    last ``cycles`` periods: the least-squares fit a cos(W t) + b sin(W t) + mean on those
    samples; amplitude sqrt(a^2 + b^2) and phase atan2(-a, b) of x = A sin(W t + phase).
    Exact for a sinusoid at W plus a constant, whatever the sampling."""
    t, x = np.asarray(t, dtype=float), np.asarray(x, dtype=float)
    period = 2 * math.pi / float(omega)
    sel = t >= t[-1] - cycles * period - 1e-12
    if t[-1] - t[0] < cycles * period or sel.sum() < 4:
        raise ParameterError(f"the signal covers {t[-1] - t[0]:.4g} s, less than cycles = "
                             f"{cycles} periods of {period:.4g} s")
    ts = t[sel]
    basis = np.column_stack([np.cos(omega * ts), np.sin(omega * ts), np.ones_like(ts)])
    (a, b, _), *_ = np.linalg.lstsq(basis, x[sel], rcond=None)
    return float(math.hypot(a, b)), float(math.atan2(a, b))


def motion_impedance(system: TLDSystem, omega, force_amplitude, amplitude, phase) -> complex:
    """G = -F_s / X (N/m, complex) of the liquid on the floor, from the floor's measured
    steady motion x = amplitude sin(W t + phase) under F0 sin(W t) (W = ``omega``) and the
    structure's own m, c, k: G = F0 e^{-i phase} / amplitude - (k - m W^2 + i c W), the part
    of the forcing that the structure does not take itself (as :func:`damper_impedance`).
    Im G / W is the damping the liquid adds (its dissipation pi W C_e |X|^2 per cycle is the
    forcing's work minus the structure's own damping's); it needs only the motion, not the
    liquid's force, and holds for a nonlinear liquid too, G then describing the part of its
    force at W."""
    W = float(omega)
    g = float(force_amplitude) * np.exp(-1j * float(phase)) / float(amplitude)
    return complex(g - (system.stiffness - system.mass * W**2 + 1j * system.damping * W))


def invert_damper(system: TLDSystem, omega, impedance) -> tuple[float, float]:
    """(omega_d, zeta_d) of the equivalent damper whose :func:`damper_impedance` at the
    forcing frequency ``omega`` is ``impedance`` (a measured G, :func:`motion_impedance`):
    two real equations for two unknowns, solved by least squares within +-30 % of linear
    theory's omega_1. Well posed near the damper's resonance, where G depends strongly on
    both; far from it G is the liquid's mass and says little about them."""
    g = complex(impedance)
    w1 = float(system.tank.omega[0])

    def resid(p):
        m = complex(damper_impedance(system.with_damper(p[0] * w1, p[1]), omega))
        return [(m.real - g.real) / abs(g), (m.imag - g.imag) / abs(g)]

    best = None
    for start in ([1.0, 0.01], [0.95, 0.05], [1.05, 0.05], [1.0, 0.3]):
        r = least_squares(resid, start, bounds=([0.7, 0.0], [1.3, 5.0]), xtol=1e-14, ftol=1e-14)
        if best is None or r.cost < best.cost:
            best = r
    return float(best.x[0] * w1), float(best.x[1])


# --------------------------------------------------------------------- sizing a damper


def first_mode_omega(length, depth, gravity=9.81) -> float:
    """omega_1 = sqrt(g k tanh(k d)), k = pi / L (rad/s) (T5)."""
    k = math.pi / _positive("length", length)
    return math.sqrt(_positive("gravity", gravity) * k * math.tanh(k * _positive("depth", depth)))


def depth_for_omega(length, omega, gravity=9.81) -> float:
    """The still depth d whose first mode in a tank of length L is ``omega`` (T5):
    d = atanh(omega^2 / (g k)) / k; raises unless omega < sqrt(g pi / L), the deep-liquid
    limit of that length."""
    k = math.pi / _positive("length", length)
    ratio = _positive("omega", omega) ** 2 / (_positive("gravity", gravity) * k)
    if ratio >= 1.0:
        raise ParameterError(f"omega = {omega!r} rad/s is out of reach for tank_length = "
                             f"{length!r} m: its first mode is below sqrt(g pi / L) = "
                             f"{math.sqrt(gravity * k):.4g} rad/s at any depth; take a shorter tank")
    return math.atanh(ratio) / k


def length_for_omega(depth_ratio, omega, gravity=9.81) -> float:
    """The tank length L whose first mode is ``omega`` at the depth d = depth_ratio L (T5)."""
    r = _positive("depth_ratio", depth_ratio)
    w = _positive("omega", omega)
    # omega^2 = g (pi / L) tanh(pi r): L = g pi tanh(pi r) / omega^2
    return _positive("gravity", gravity) * math.pi * math.tanh(math.pi * r) / w**2


def boundary_layer_damping(length, depth, kinematic_viscosity=1.0e-6, gravity=9.81) -> float:
    """Damping ratio of a real liquid's first sloshing mode from its Stokes boundary layers
    on the floor and the two end walls of a 2D tank (T7): the mean dissipation
    (rho / 2) sqrt(nu omega / 2) U^2 per unit wall area, U the potential flow's slip
    velocity there, over 2 omega times the mode's energy (Keulegan 1959's method, without
    side walls). Tank B in water (nu = 1e-6 m^2/s): 7.8e-4."""
    L, d = _positive("length", length), _positive("depth", depth)
    nu = _positive("kinematic_viscosity", kinematic_viscosity)
    k = math.pi / L
    omega = first_mode_omega(L, d, gravity)
    moment = math.sinh(2 * k * d) / (2 * k)       # int_0^d cosh^2 + sinh^2 dz
    return 0.5 * math.sqrt(nu / (2 * omega)) * (0.5 * L + moment - d) / (0.5 * L * moment)


def den_hartog(mass_ratio) -> tuple[float, float]:
    """(omega_d / omega_s, zeta_d) of Den Hartog's optimal damped absorber (T6)."""
    mu = _positive("mass_ratio", mass_ratio)
    return 1.0 / (1.0 + mu), math.sqrt(3.0 * mu / (8.0 * (1.0 + mu) ** 3))


def size_damper(mass, stiffness, zeta, mass_ratio, depth_ratio, tuning=1.0, tank_height=None,
                rho=1000.0, gravity=9.81, n_modes=N_MODES, iterations=50) -> TLDSystem:
    """A rectangular tank tuned to a structure: its first mode at ``tuning`` times the
    structure's frequency :attr:`TLDSystem.structure_omega`, its first sloshing mass
    ``mass_ratio`` times the rest of what moves (:attr:`TLDSystem.mass_ratio`), at the depth
    ``depth_ratio`` = d / L. The length follows from (T5), the width from the mass ratio;
    both change the liquid's mass that the structure's frequency includes, so they are
    found by fixed-point iteration (to 1e-12). tank_height: default 2.5 d."""
    for name, v in (("mass", mass), ("stiffness", stiffness), ("mass_ratio", mass_ratio),
                    ("depth_ratio", depth_ratio), ("tuning", tuning)):
        _positive(name, v)
    per_width = LinearTank(1.0, depth_ratio, rho, gravity, int(n_modes))  # L = 1, scaled below
    m1_frac = float(per_width.modal_masses[0]) / per_width.liquid_mass   # m_1 / m_liq
    liquid = 0.0
    for _ in range(int(iterations)):
        omega_s = math.sqrt(stiffness / (mass + liquid * (1.0 - m1_frac)))
        length = length_for_omega(depth_ratio, tuning * omega_s, gravity)
        m1 = mass_ratio * (mass + liquid * (1.0 - m1_frac))
        new = m1 / m1_frac
        if abs(new - liquid) <= 1e-12 * max(new, 1.0):
            liquid = new
            break
        liquid = new
    depth = depth_ratio * length
    width = liquid / (rho * length * depth)
    return TLDSystem(mass, stiffness, zeta, length, depth,
                     tank_height=tank_height if tank_height is not None else 2.5 * depth,
                     tank_width=width, rho=rho, gravity=gravity, n_modes=n_modes)


# ----------------------------------------------------------------- equivalent damper fit


@dataclass(frozen=True)
class DamperFit:
    """The equivalent damper fitted to measured amplifications (T1 with damper_omega,
    damper_zeta): omega (rad/s), zeta, the detuning omega / omega_1 - 1 against linear
    theory's omega_1, and the rms relative misfit of the fit."""

    omega: float
    zeta: float
    detuning: float
    misfit: float


def fit_damper(system: TLDSystem, omegas, amplifications, zeta0: float = 0.01) -> DamperFit:
    """Fit the first mode's frequency and damping ratio of the equivalent damper so that
    :func:`amplification` matches measured ``amplifications`` (k |X| / F0) at the forcing
    frequencies ``omegas`` (rad/s): least squares on A / max(A), so that the peaks weigh
    most and a point near an antiresonance (where an inviscid model's A vanishes and a
    measurement's does not quite) does not dominate; zeta >= 0, omega within +-30 % of
    linear theory's. misfit: rms of (model - A) / max(A)."""
    W = np.asarray(omegas, dtype=float)
    a = np.asarray(amplifications, dtype=float)
    ok = np.isfinite(a) & (a >= 0)
    if ok.sum() < 3:
        raise ParameterError(f"fit_damper needs >= 3 finite amplifications >= 0, got {int(ok.sum())}")
    W, a = W[ok], a[ok]
    w1 = float(system.tank.omega[0])
    scale = float(np.max(a))

    def resid(p):
        return (amplification(system.with_damper(p[0] * w1, p[1]), W) - a) / scale

    best = None
    for z in (zeta0, 0.002, 0.05, 0.2):
        for f in (1.0, 0.99, 1.01):
            r = least_squares(resid, [f, z], bounds=([0.7, 0.0], [1.3, 2.0]), x_scale=[0.01, 0.01])
            if best is None or r.cost < best.cost:
                best = r
    ratio, zeta = best.x
    return DamperFit(float(ratio * w1), float(zeta), float(ratio - 1.0),
                     float(np.sqrt(np.mean(best.fun**2))))


def fit_decay(system: TLDSystem, t, x, x0: float, zeta0: float = 0.01) -> DamperFit:
    """Fit the equivalent damper's first-mode frequency and damping ratio so that the
    closed-form free decay (:func:`forced_response` with F0 = 0 from ``x0``) matches a
    measured floor displacement x(t) (m) at times t (s); least squares on x, omega within
    +-30 % of linear theory's; misfit: rms of the residual over rms of x."""
    t, x = np.asarray(t, dtype=float), np.asarray(x, dtype=float)
    w1 = float(system.tank.omega[0])

    def resid(p):
        return (forced_response(system.with_damper(p[0] * w1, p[1]), t, 0.0, 0.0, x0=x0) - x) / abs(x0)

    best = None
    for z in (zeta0, 0.002, 0.05):
        r = least_squares(resid, [1.0, z], bounds=([0.7, 0.0], [1.3, 2.0]), x_scale=[0.01, 0.01])
        if best is None or r.cost < best.cost:
            best = r
    scale, zeta = best.x
    misfit = float(np.sqrt(np.mean((best.fun * abs(x0)) ** 2)) / np.sqrt(np.mean(x**2)))
    return DamperFit(float(scale * w1), float(zeta), float(scale - 1.0), misfit)


def tank_b_damper(mass: float = 5000.0, zeta: float = 0.01) -> TLDSystem:
    """The damper of the project's examples: the paper's tank B (L = 0.96 m, d = 0.192 m,
    1 m wide: 184 kg of water, m_1 = 132 kg, omega_1 = 4.228 rad/s) on a structure of modal
    mass ``mass`` (kg) whose stiffness k = m omega_1^2 puts the structure alone at omega_1."""
    omega_1 = first_mode_omega(0.96, 0.192)
    return TLDSystem(mass, mass * omega_1**2, zeta, 0.96, 0.192)
