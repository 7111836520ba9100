"""Linear references for sloshing in a 2D rectangular tank (theory.md §7.1).

Two references, both fair in the linear (small-amplitude) regime only:

* linear potential flow (Faltinsen 1978; Wu 2007) for a prescribed horizontal tank motion
  s(t), solved mode by mode (``sway_response`` and its closed forms);
* the equivalent mechanical model, EMM (Abramson, NASA SP-106; Ibrahim 2005): a rigid
  mass m0 plus one spring-mass (m_n, k_n = m_n omega_n**2) per mode, here for the tank of
  paper case C (theory.md §9) on a frictionless floor pushed by F(t) (``coupled_emm``),
  next to the "fully filled, no sloshing" model x'' = F / (m + m_liq) (``rigid_response``).

Conventions. Per unit width: masses in kg/m, forces in N/m, lengths in m, times in s. x is
measured from the left wall, xi = x - l from mid-tank, l = L/2; y is up, gravity is g > 0
downward. Only the modes that horizontal forcing excites are kept, those antisymmetric
about mid-tank: mode n = 1..N here is mode 2n - 1 of the usual numbering (which numbers
all modes, k = n pi / L). The equations, numbered as in theory.md:

    (51) k_n = (2n - 1) pi / L,  omega_n**2 = g k_n tanh(k_n d)
    (52) xi = sum c_n sin(k_n xi) on [-l, l],  c_n = 2 (-1)**(n+1) / (l k_n**2)
    (53) a_n'' + omega_n**2 a_n = -(omega_n**2 c_n / g) s'',  a_n(0) = a_n'(0) = 0
    (54) eta(x, t) = sum a_n(t) sin(k_n (x - l))
    (55) slosh force on the tank  F_x = -(m_liq s'' + rho sum w_n a_n''),
         w_n = int xi sin(k_n xi) dxi = 2 (-1)**(n+1) / k_n**2;  F_y = -m_liq g
    (56) m_n = m_liq 8 tanh(k_n d) / ((2n - 1)**3 pi**3 d / L),  m0 = m_liq - sum m_n
    (57) EMM: (m + m0) x'' + sum m_n (x'' + xi_n'') = F,  xi_n'' + omega_n**2 xi_n = -x''
    (58) surface of the EMM: a_n = (omega_n**2 c_n / g) xi_n
    (59) fully filled: x'' = F / (m + m_liq)

(53) follows from the linearised free-surface conditions in the tank frame, where the
frame's acceleration adds the potential s'' xi and (52) expands xi in the sloshing modes.
(55) is the rate of change of the liquid's momentum, m_liq s' + rho sum w_n a_n'.
With (58), (57) is (53) with s = x and the two slosh forces agree term by term, since
m_n = rho w_n omega_n**2 c_n / g.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
from scipy.integrate import solve_ivp

from ..errors import ParameterError, SloshError

GRAVITY = 9.81  # m/s**2, the project's default (theory.md §9)
DENSITY = 1000.0  # kg/m**3, water (theory.md §9)
N_MODES = 20  # modes kept by default: sum m_n is then within 0.03 % of its limit
RTOL = 1e-10  # solve_ivp relative tolerance: closed forms are matched to ~1e-9
ATOL = 1e-14  # solve_ivp absolute tolerance (states are metres and m/s)
STEPS_PER_PERIOD = 20  # max_step = (shortest modal period) / STEPS_PER_PERIOD
METHOD = "DOP853"  # explicit 8th-order Runge-Kutta: the modal ODEs are not stiff

TimeFunction = Callable[[float], float]


class LinearSolveError(SloshError, RuntimeError):
    """solve_ivp did not reach the end of the requested time span."""


# --------------------------------------------------------------------- input checks


def _finite(name: str, value) -> float:
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a finite real number, got {value!r}") from None
    if not np.isfinite(number):
        raise ParameterError(f"{name} must be a finite real number, got {value!r}")
    return number


def _positive(name: str, value) -> float:
    number = _finite(name, value)
    if number <= 0.0:
        raise ParameterError(f"{name} must be finite and > 0, got {value!r}")
    return number


def _max_step(value) -> float:
    step = float(value) if isinstance(value, (int, float, np.floating)) else np.nan
    if not step > 0.0:
        raise ParameterError(f"max_step must be > 0 s (np.inf for no limit), got {value!r}")
    return step


def _mode_count(n_modes) -> int:
    integral = isinstance(n_modes, (int, np.integer)) and not isinstance(n_modes, bool)
    if not integral or n_modes < 1:
        raise ParameterError(f"n_modes must be an integer >= 1, got {n_modes!r}")
    return int(n_modes)


def _times(t) -> np.ndarray:
    try:
        times = np.atleast_1d(np.asarray(t, dtype=float))
    except (TypeError, ValueError):
        raise ParameterError(f"t must be an array of times in s, got {t!r}") from None
    if times.ndim != 1 or times.size == 0:
        raise ParameterError(f"t must be a non-empty 1D array of times, got shape {times.shape}")
    if not np.all(np.isfinite(times)) or times.min() < 0.0:
        raise ParameterError("t must hold finite times >= 0 s (the motion starts from rest at t = 0)")
    return times


def _positions(name: str, x, length: float) -> np.ndarray:
    positions = np.atleast_1d(np.asarray(x, dtype=float))
    if positions.ndim != 1:
        raise ParameterError(f"{name} must be a 1D sequence of positions, got shape {positions.shape}")
    inside = np.isfinite(positions) & (positions >= 0.0) & (positions <= length)
    if not np.all(inside):
        raise ParameterError(f"{name} must lie in [0, {length}] m (from the left wall), got {x!r}")
    return positions


def _sample(name: str, func: TimeFunction, times: np.ndarray) -> np.ndarray:
    """func on the array ``times``; func may be vectorised or take scalars only."""
    try:
        values = np.asarray(func(times), dtype=float)
    except (TypeError, ValueError):
        values = None
    if values is None or values.shape != times.shape:
        values = np.array([float(func(time)) for time in times])
    if not np.all(np.isfinite(values)):
        raise ParameterError(f"{name}(t) must be finite on the requested times")
    return values


# ------------------------------------------------------------------ modal properties


def mode_wavenumbers(length, n_modes) -> np.ndarray:
    """Wavenumbers k_n = (2n - 1) pi / L of the antisymmetric modes, n = 1..n_modes
    (theory.md eq. (51)).

    length: tank length L in m. Returns shape (n_modes,), 1/m. These are the modes
    horizontal forcing excites (the odd n of the usual k = n pi / L).
    """
    length = _positive("length", length)
    odd = 2 * np.arange(1, _mode_count(n_modes) + 1) - 1
    return odd * np.pi / length


def natural_frequencies(length, depth, gravity=GRAVITY, n_modes=N_MODES) -> np.ndarray:
    """Natural frequencies omega_n = sqrt(g k_n tanh(k_n d)) in rad/s (theory.md
    eq. (51)).

    length L and depth d in m, gravity g in m/s**2. Shape (n_modes,).
    Tank B (L = 0.96, d = 0.192): omega_1 = 4.228 rad/s; tank A (L = 2, d = 1): 3.759.
    """
    k = mode_wavenumbers(length, n_modes)
    depth = _positive("depth", depth)
    return np.sqrt(_positive("gravity", gravity) * k * np.tanh(k * depth))


def modal_masses(liquid_mass, length, depth, n_modes=N_MODES) -> np.ndarray:
    """EMM modal masses m_n = m_liq 8 tanh(k_n d) / ((2n-1)**3 pi**3 d/L) in kg/m
    (theory.md eq. (56)).

    liquid_mass m_liq in kg/m, length L and depth d in m. Shape (n_modes,).
    Abramson (NASA SP-106), Ibrahim (2005).
    """
    k = mode_wavenumbers(length, n_modes)
    ratio = _positive("depth", depth) / _positive("length", length)
    odd_cubed = (k * length / np.pi) ** 3
    return _positive("liquid_mass", liquid_mass) * 8 * np.tanh(k * depth) / (odd_cubed * np.pi**3 * ratio)


def rigid_mass(liquid_mass, length, depth, n_modes=N_MODES) -> float:
    """EMM rigid (impulsive) mass m0 = m_liq - sum m_n in kg/m (theory.md eq. (56)).

    Tank B (184.32 kg/m): about 40 kg/m; tank A (2000 kg/m): about 1000 kg/m. The
    truncated sum leaves m0 slightly too large: by 0.04 kg/m (B) and 0.16 kg/m (A) at 20
    modes.
    """
    masses = modal_masses(liquid_mass, length, depth, n_modes)
    return float(liquid_mass) - float(masses.sum())


@dataclass(frozen=True)
class LinearTank:
    """A 2D rectangular tank for the linear references (theory.md §7.1).

    length L (m), depth d (m) of the still liquid, rho (kg/m**3), gravity g (m/s**2,
    magnitude), n_modes antisymmetric modes kept. Derived arrays have shape (n_modes,).
    """

    length: float
    depth: float
    rho: float = DENSITY
    gravity: float = GRAVITY
    n_modes: int = N_MODES

    def __post_init__(self):
        for name in ("length", "depth", "rho", "gravity"):
            object.__setattr__(self, name, _positive(name, getattr(self, name)))
        object.__setattr__(self, "n_modes", _mode_count(self.n_modes))

    @property
    def half_length(self) -> float:
        """l = L / 2 in m."""
        return 0.5 * self.length

    @property
    def liquid_mass(self) -> float:
        """m_liq = rho L d in kg/m."""
        return self.rho * self.length * self.depth

    @property
    def wavenumbers(self) -> np.ndarray:
        """k_n in 1/m (theory.md eq. (51))."""
        return mode_wavenumbers(self.length, self.n_modes)

    @property
    def omega(self) -> np.ndarray:
        """omega_n in rad/s (theory.md eq. (51))."""
        return natural_frequencies(self.length, self.depth, self.gravity, self.n_modes)

    @property
    def surface_coefficients(self) -> np.ndarray:
        """c_n = 2 (-1)**(n+1) / (l k_n**2), the sine-series coefficients of xi, in m
        (theory.md eq. (52))."""
        return self.first_moments / self.half_length

    @property
    def first_moments(self) -> np.ndarray:
        """w_n = int_{-l}^{l} xi sin(k_n xi) dxi = 2 (-1)**(n+1) / k_n**2 in m**2
        (theory.md eq. (55))."""
        signs = (-1.0) ** np.arange(self.n_modes)
        return 2.0 * signs / self.wavenumbers**2

    @property
    def modal_masses(self) -> np.ndarray:
        """m_n in kg/m (theory.md eq. (56))."""
        return modal_masses(self.liquid_mass, self.length, self.depth, self.n_modes)

    @property
    def rigid_mass(self) -> float:
        """m0 = m_liq - sum m_n in kg/m (theory.md eq. (56))."""
        return self.liquid_mass - float(self.modal_masses.sum())

    @property
    def surface_gains(self) -> np.ndarray:
        """omega_n**2 c_n / g (dimensionless): a_n = gain * xi_n (theory.md eq. (58)), the
        forcing's factor in theory.md eq. (53)."""
        return self.omega**2 * self.surface_coefficients / self.gravity

    @property
    def max_step(self) -> float:
        """Default solve_ivp max_step in s: the shortest modal period / STEPS_PER_PERIOD."""
        return 2.0 * np.pi / float(self.omega[-1]) / STEPS_PER_PERIOD

    def elevation(self, amplitudes, x) -> np.ndarray:
        """Free-surface elevation eta in m at positions x (m, from the left wall)
        (theory.md eq. (54)).

        amplitudes: a_n in m, shape (..., n_modes). Returns shape (..., len(x)).
        """
        shapes = np.sin(np.outer(_positions("x", x, self.length) - self.half_length, self.wavenumbers))
        return np.asarray(amplitudes, dtype=float) @ shapes.T

    def slosh_force_x(self, accel, amplitude_accels) -> np.ndarray:
        """Horizontal slosh force on the tank in N/m (theory.md eq. (55)), minus the liquid's
        momentum rate.

        accel: the tank's s'' in m/s**2, shape (n_t,); amplitude_accels: a_n'', shape
        (n_t, n_modes).
        """
        return -(self.liquid_mass * accel + self.rho * amplitude_accels @ self.first_moments)


# ------------------------------------------- prescribed sway (theory.md eqs. (53)-(55))


@dataclass(frozen=True, eq=False)
class SwayResponse:
    """Linear response to a prescribed horizontal motion (theory.md eqs. (53)-(55)).

    t (n_t,) s; accel s''(t) (n_t,) m/s**2; amplitudes a_n and amplitude_accels a_n''
    (n_t, n_modes) in m and m/s**2; eta_left, eta_right (n_t,) m at x = 0 and x = L;
    eta_probe (n_t, n_probe) m at probe_x; force_x, force_y (n_t,) N/m, the slosh force on
    the tank.
    """

    t: np.ndarray
    accel: np.ndarray
    amplitudes: np.ndarray
    amplitude_accels: np.ndarray
    probe_x: np.ndarray
    eta_left: np.ndarray
    eta_right: np.ndarray
    eta_probe: np.ndarray
    force_x: np.ndarray
    force_y: np.ndarray


def _sway_result(tank: LinearTank, times, accel, amplitudes, probe_x) -> SwayResponse:
    probes = _positions("probe_x", probe_x, tank.length)
    amplitude_accels = -(tank.omega**2) * amplitudes - np.outer(accel, tank.surface_gains)
    walls = tank.elevation(amplitudes, [0.0, tank.length])
    return SwayResponse(
        t=times,
        accel=accel,
        amplitudes=amplitudes,
        amplitude_accels=amplitude_accels,
        probe_x=probes,
        eta_left=walls[:, 0],
        eta_right=walls[:, 1],
        eta_probe=tank.elevation(amplitudes, probes),
        force_x=tank.slosh_force_x(accel, amplitude_accels),
        force_y=np.full_like(times, -tank.liquid_mass * tank.gravity),
    )


def _integrate(rhs, n_state: int, times: np.ndarray, max_step: float) -> np.ndarray:
    """Integrate y' = rhs(t, y) from y(0) = 0; the states at ``times``, (n_t, n_state)."""
    end = float(times.max())
    if end == 0.0:
        return np.zeros((times.size, n_state))
    solution = solve_ivp(rhs, (0.0, end), np.zeros(n_state), method=METHOD, dense_output=True,
                         rtol=RTOL, atol=ATOL, max_step=_max_step(max_step))
    if not solution.success:
        raise LinearSolveError(f"solve_ivp stopped at t = {solution.t[-1]} s: {solution.message}")
    return solution.sol(times).T


def sway_response(tank: LinearTank, t, accel: TimeFunction, probe_x=(), max_step=None) -> SwayResponse:
    """Linear sloshing for a prescribed horizontal tank acceleration s''(t) (theory.md
    eqs. (53)-(55)).

    Initial conditions: at t = 0 the liquid is at rest relative to the tank, flat
    (a_n = a_n' = 0); the tank's own position and velocity at t = 0 do not enter, only
    s''. accel: callable, s'' in m/s**2, vectorised or scalar. t: times (s) >= 0.
    probe_x: positions (m, from the left wall) where eta is also returned.
    max_step: solve_ivp's max_step in s, default ``tank.max_step``; make it smaller if
    the forcing has features shorter than that. Integrates the 2 n_modes ODEs (theory.md
    eq. (53)) with solve_ivp (DOP853, rtol 1e-10) and evaluates its dense output at t.
    """
    times = _times(t)
    omega2, gains, n = tank.omega**2, tank.surface_gains, tank.n_modes

    def rhs(time, state):
        return np.concatenate((state[n:], -omega2 * state[:n] - gains * float(accel(time))))

    states = _integrate(rhs, 2 * n, times, tank.max_step if max_step is None else max_step)
    return _sway_result(tank, times, _sample("accel", accel, times), states[:, :n], probe_x)


def _unit_harmonic_responses(omega, freq: float, times):
    """y'' + omega**2 y = cos(freq t), resp. sin(freq t), with y(0) = y'(0) = 0.

    Written as (cos Wt - cos wt)/(w**2 - W**2) and (sin Wt - (W/w) sin wt)/(w**2 - W**2)
    rearranged with sum-to-product identities so that they stay exact at and near
    resonance (freq = omega gives the secular t sin(wt)/(2w) and
    (sin wt / w - t cos wt)/(2w)). Shapes (n_t, n_modes).
    """
    tt = times[:, None]
    total, diff = omega + freq, omega - freq
    envelope = tt * np.sinc(diff * tt / (2.0 * np.pi))  # 2 sin(diff t / 2) / diff
    response_cos = envelope * np.sin(0.5 * total * tt) / total
    response_sin = (np.sin(omega * tt) / omega - envelope * np.cos(0.5 * total * tt)) / total
    return response_cos, response_sin


def harmonic_sway_response(tank: LinearTank, t, freq, cos_amp=0.0, sin_amp=0.0, probe_x=()) -> SwayResponse:
    """Closed form of theory.md eq. (53) for s''(t) = cos_amp cos(freq t) + sin_amp sin(freq t).

    Particular plus homogeneous solution with a_n(0) = a_n'(0) = 0 (liquid at rest
    relative to the tank at t = 0), exact also at resonance:
    a_n = -(omega_n**2 c_n / g) [cos_amp Y_c(t) + sin_amp Y_s(t)], with Y_c, Y_s the unit
    responses of ``_unit_harmonic_responses``. freq in rad/s, amplitudes in m/s**2.
    """
    times, freq = _times(t), _positive("freq", freq)
    cos_amp, sin_amp = _finite("cos_amp", cos_amp), _finite("sin_amp", sin_amp)
    response_cos, response_sin = _unit_harmonic_responses(tank.omega, freq, times)
    amplitudes = -tank.surface_gains * (cos_amp * response_cos + sin_amp * response_sin)
    accel = cos_amp * np.cos(freq * times) + sin_amp * np.sin(freq * times)
    return _sway_result(tank, times, accel, amplitudes, probe_x)


def sway_one_minus_cos(tank: LinearTank, t, s0, freq, probe_x=()) -> SwayResponse:
    """Case A (theory.md §9; eq. (53) in closed form): s = s0 (1 - cos(freq t)), from rest
    (s = s' = 0 at t = 0).

    s'' = s0 freq**2 cos(freq t); Duhamel gives
    a_n = -(omega_n**2 c_n / g) s0 freq**2 (cos(freq t) - cos(omega_n t)) / (omega_n**2 - freq**2).
    s0 in m, freq in rad/s.
    """
    freq = _positive("freq", freq)
    return harmonic_sway_response(tank, t, freq, cos_amp=_finite("s0", s0) * freq**2, probe_x=probe_x)


def sway_sine(tank: LinearTank, t, amplitude, freq, probe_x=()) -> SwayResponse:
    """Case B (theory.md §9; eq. (53) in closed form): x = D sin(freq t), D = amplitude in m,
    freq in rad/s.

    Initial conditions: x(0) = 0, x'(0) = D freq (the tank already moves, as the SPH tank
    does), and the liquid moves with it, at rest relative to the tank and flat
    (a_n = a_n' = 0). s'' = -D freq**2 sin(freq t), so
    a_n = (omega_n**2 c_n / g) D freq**2
          (sin(freq t) - (freq / omega_n) sin(omega_n t)) / (omega_n**2 - freq**2).
    """
    freq = _positive("freq", freq)
    return harmonic_sway_response(tank, t, freq, sin_amp=-_finite("amplitude", amplitude) * freq**2,
                                  probe_x=probe_x)


# ------------------------------------------------------ coupled EMM and rigid model


@dataclass(frozen=True, eq=False)
class CoupledResponse:
    """EMM of a tank on a frictionless floor pushed by F(t) (paper case C; theory.md
    eqs. (57)-(58)).

    t (n_t,) s; x, vx, ax (n_t,) the tank's displacement (m), velocity (m/s),
    acceleration (m/s**2); xi, xi_dot (n_t, n_modes) the modal masses' displacements
    relative to the tank (m, m/s); force_x, force_y (n_t,) the slosh force on the tank
    (N/m); amplitudes a_n (n_t, n_modes) m and eta_left, eta_right (n_t,) m, the free
    surface (theory.md eq. (58)); tank_mass, rigid_mass (kg/m) and modal_masses (n_modes,)
    kg/m used.
    """

    t: np.ndarray
    x: np.ndarray
    vx: np.ndarray
    ax: np.ndarray
    xi: np.ndarray
    xi_dot: np.ndarray
    force_x: np.ndarray
    force_y: np.ndarray
    amplitudes: np.ndarray
    eta_left: np.ndarray
    eta_right: np.ndarray
    tank_mass: float
    rigid_mass: float
    modal_masses: np.ndarray


def _emm_masses(tank: LinearTank, masses) -> np.ndarray:
    if masses is None:
        return tank.modal_masses
    masses = np.asarray(masses, dtype=float)
    if masses.shape != (tank.n_modes,) or not np.all(np.isfinite(masses)) or np.any(masses < 0):
        raise ParameterError(f"modal_masses must be {tank.n_modes} finite values >= 0 kg/m, got {masses!r}")
    if masses.sum() > tank.liquid_mass * (1 + 1e-12):
        raise ParameterError(f"modal_masses must sum to <= the liquid mass {tank.liquid_mass} kg/m, "
                             f"got {masses.sum()}")
    return masses


def coupled_emm(tank: LinearTank, tank_mass, t, force: TimeFunction, modal_masses=None,
                max_step=None) -> CoupledResponse:
    """Coupled linear EMM, translation along x only, from rest (theory.md eq. (57)).

    (m + m0) x'' + sum m_n (x'' + xi_n'') = F(t),  xi_n'' + omega_n**2 xi_n = -x''.
    Eliminating xi_n'' gives x'' = (F + sum m_n omega_n**2 xi_n) / (m + m0), then
    solve_ivp. At t = 0 tank and liquid are at rest, the surface flat. tank_mass m: the
    empty tank in kg/m; force: callable F(t) in N/m (vectorised or scalar); modal_masses:
    override of tank.modal_masses (kg/m, e.g. zeros for the fully filled model), m0 then
    being m_liq - sum m_n. Slosh force on the tank: -(m0 x'' + sum m_n (x'' + xi_n'')).
    """
    times, mass = _times(t), _positive("tank_mass", tank_mass)
    masses = _emm_masses(tank, modal_masses)
    m0, omega2, n = tank.liquid_mass - float(masses.sum()), tank.omega**2, tank.n_modes
    stiffness, inertia = masses * omega2, mass + m0

    def rhs(time, state):
        accel = (float(force(time)) + stiffness @ state[1:n + 1]) / inertia
        return np.concatenate((state[n + 1:], [accel], -accel - omega2 * state[1:n + 1]))

    states = _integrate(rhs, 2 * (n + 1), times, tank.max_step if max_step is None else max_step)
    xi, xi_dot = states[:, 1:n + 1], states[:, n + 2:]
    ax = (_sample("force", force, times) + xi @ stiffness) / inertia
    xi_ddot = -ax[:, None] - omega2 * xi
    amplitudes = tank.surface_gains * xi
    walls = tank.elevation(amplitudes, [0.0, tank.length])
    return CoupledResponse(
        t=times, x=states[:, 0], vx=states[:, n + 1], ax=ax, xi=xi, xi_dot=xi_dot,
        force_x=-(m0 * ax + (ax[:, None] + xi_ddot) @ masses),
        force_y=np.full_like(times, -tank.liquid_mass * tank.gravity),
        amplitudes=amplitudes, eta_left=walls[:, 0], eta_right=walls[:, 1],
        tank_mass=mass, rigid_mass=m0, modal_masses=masses,
    )


@dataclass(frozen=True, eq=False)
class RigidResponse:
    """Fully filled, no-sloshing model x'' = F / M (theory.md eq. (59)): t, x, vx, ax, (n_t,)."""

    t: np.ndarray
    x: np.ndarray
    vx: np.ndarray
    ax: np.ndarray


def rigid_response(total_mass, t, force: TimeFunction, max_step=np.inf) -> RigidResponse:
    """x'' = F(t) / M from rest, M = m + m_liq in kg/m (tank plus all its liquid, moving
    rigidly); force: callable F(t) in N/m, vectorised or scalar; solve_ivp, rtol 1e-10.
    """
    times, total_mass = _times(t), _positive("total_mass", total_mass)
    states = _integrate(lambda time, state: [state[1], float(force(time)) / total_mass], 2, times, max_step)
    return RigidResponse(t=times, x=states[:, 0], vx=states[:, 1],
                         ax=_sample("force", force, times) / total_mass)


def rigid_sine_response(total_mass, t, force_amplitude, freq=np.pi) -> RigidResponse:
    """Closed form of x'' = F0 sin(W t) / M from rest (theory.md eq. (59); paper case C
    uses W = pi rad/s):

    v = F0 (1 - cos W t) / (W M),  x = F0 (t / W - sin(W t) / W**2) / M.
    total_mass M in kg/m, force_amplitude F0 in N/m, freq W in rad/s.
    """
    times, total_mass = _times(t), _positive("total_mass", total_mass)
    scale, freq = _finite("force_amplitude", force_amplitude) / total_mass, _positive("freq", freq)
    return RigidResponse(t=times, x=scale * (times / freq - np.sin(freq * times) / freq**2),
                         vx=scale * (1.0 - np.cos(freq * times)) / freq, ax=scale * np.sin(freq * times))
