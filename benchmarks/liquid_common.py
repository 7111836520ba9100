"""Shared pieces of the liquid benchmarks (liquid_mechanism.py, liquid_schemes.py).

Tank B (L = 0.96 m, H = 1 m, d = 0.192 m) at rest or in free decay of its first mode:
solvers from ``[sph]`` dictionaries, linear theory's mode-1 velocity field, its modal
amplitude, time series on the compiled multi-step path, fits of a growth rate and of a
damped oscillation.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from slosh_fmu.mechanics.frame import Kinematics  # noqa: E402
from slosh_fmu.mechanics.motion import Rest  # noqa: E402
from slosh_fmu.plots import plt  # noqa: E402
from slosh_fmu.scene import Liquid, SPHSettings, Tank, sph_config  # noqa: E402
from slosh_fmu.simulation.prescribed import advance_motion  # noqa: E402
from slosh_fmu.sph.solver import SPHSolver  # noqa: E402

L, H_TANK, D, G = 0.96, 1.0, 0.192, 9.81
K1 = math.pi / L
OMEGA1 = math.sqrt(G * K1 * math.tanh(K1 * D))      # 4.2285 rad/s
SQRT_GD = math.sqrt(G * D)                          # 1.372 m/s


def make_solver(dx: float, sph: dict, length=L, height=H_TANK, depth=D) -> SPHSolver:
    cfg = sph_config(Tank(length, height), Liquid(depth), SPHSettings.from_dict({"dx": dx, **sph}))
    return SPHSolver(cfg)


def mode_shape(x, y, length=L, depth=D):
    """Linear theory's first-mode velocity, phi ~ cosh(k y) cos(k x), k = pi / L, scaled so
    that the surface's vertical speed amplitude is 1 (divergence-free, no flow through the
    walls and the floor)."""
    k = math.pi / length
    b = 1.0 / (k * math.sinh(k * depth))
    return -b * k * np.cosh(k * y) * np.sin(k * x), b * k * np.sinh(k * y) * np.cos(k * x)


def start_mode(solver: SPHSolver, amplitude: float) -> None:
    """The flat surface moving with mode 1's velocity for a surface elevation amplitude
    ``amplitude`` (m): v = amplitude omega_1 mode_shape (a quarter period before the
    elevation peaks)."""
    c = solver.cfg
    k = math.pi / c.length
    w1 = math.sqrt(c.gravity * k * math.tanh(k * c.fill_depth))
    s = solver.state
    ux, uy = mode_shape(s.x, s.y, c.length, c.fill_depth)
    s.vx = amplitude * w1 * ux
    s.vy = amplitude * w1 * uy
    solver.reframe(Kinematics())


def modal_amplitude(solver: SPHSolver) -> float:
    """The projection of the particles' velocities on the mode shape (m/s: the surface's
    vertical speed amplitude of the mode)."""
    c, s = solver.cfg, solver.state
    ux, uy = mode_shape(s.x, s.y, c.length, c.fill_depth)
    return float(np.sum(s.m * (s.vx * ux + s.vy * uy)) / np.sum(s.m * (ux * ux + uy * uy)))


def rms_speed(solver: SPHSolver) -> float:
    """Mass-weighted rms speed of the liquid (m/s)."""
    return math.sqrt(2.0 * solver.kinetic_energy() / solver.liquid_mass())


def lost_particles(solver: SPHSolver, n0: int) -> int:
    s, c = solver.state, solver.cfg
    bad = (~np.isfinite(s.x) | ~np.isfinite(s.y) | (s.x < 0) | (s.x > c.length) | (s.y < 0)
           | (s.y > c.height))
    return int(np.sum(bad)) + (n0 - s.n)


def run_series(solver: SPHSolver, duration: float, every: float, sample, bar=None):
    """Advance the resting tank to ``duration`` (compiled multi-step path), calling
    ``sample(solver)`` at t = 0, every, 2 every, ...; returns (t, rows, message, cpu_s)
    and stops at a failed health check (message says which)."""
    motion = Rest()
    rows = [sample(solver)]
    ts = [solver.time]
    msg = "completed"
    cpu0 = time.process_time()
    n = int(round(duration / every))
    try:
        for i in range(1, n + 1):
            advance_motion(solver, i * every, motion)
            rows.append(sample(solver))
            ts.append(solver.time)
            if bar is not None:
                bar.update(every)
    except Exception as exc:  # a failed health check ends the run: report it
        msg = f"{type(exc).__name__}: {exc}"
    return np.array(ts), np.array(rows), msg, time.process_time() - cpu0


def growth_rate(t, ke, t_min=1.0, ke_max=1.0):
    """The e-folding rate (1/s) of the kinetic energy: least squares on ln KE over
    t >= t_min up to the first sample above ke_max (J/m; beyond it the growth is
    nonlinear). NaN with fewer than 5 samples."""
    t = np.asarray(t)
    ke = np.asarray(ke)
    sel = (t >= t_min) & (ke > 0)
    over = np.nonzero(ke > ke_max)[0]
    if len(over):
        sel &= np.arange(len(t)) < over[0]
    if np.sum(sel) < 5:
        return float("nan")
    return float(np.polyfit(t[sel], np.log(ke[sel]), 1)[0])


def fit_decay(t, q, omega_guess=OMEGA1):
    """Fit q = A exp(-zeta w t) sin(w t + p) (least squares); returns (A, zeta, w, p) and
    the frequency from the zero crossings (mean over the whole record)."""
    from scipy.optimize import curve_fit
    t = np.asarray(t)
    q = np.asarray(q)

    def f(t, a, z, w, p):
        return a * np.exp(-z * w * t) * np.sin(w * t + p)

    a0 = float(np.max(np.abs(q[: max(5, len(q) // 20)]))) + 1e-12
    popt, _ = curve_fit(f, t, q, p0=[a0, 0.002, omega_guess, math.pi / 2], maxfev=20000)
    zc = []
    for i in range(len(q) - 1):
        if (q[i] > 0 >= q[i + 1]) or (q[i] < 0 <= q[i + 1]):
            zc.append(t[i] + (t[i + 1] - t[i]) * q[i] / (q[i] - q[i + 1]))
    w_zc = math.pi * (len(zc) - 1) / (zc[-1] - zc[0]) if len(zc) > 2 else float("nan")
    return tuple(float(v) for v in popt), w_zc


def finish_plot(fig, ax, path: Path, xlabel: str, ylabel: str, title: str,
                legend_size: float = 7) -> None:
    """Label, grid and legend one axes, then write the figure to ``path`` (PNG, 120 dpi)
    and close it."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=legend_size)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def save_rms_plot(path: Path, curves: dict, title: str) -> None:
    """The rms speed over sqrt(g d) against time, one line per ``curves`` entry
    (label -> (t, rms)), with the 0.1 % criterion; log scale."""
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    for label, (t, r) in curves.items():
        ax.semilogy(t, np.maximum(r, 1e-7), label=label, lw=1)
    ax.axhline(1e-3, color="k", ls=":", lw=0.8, label="0.1 % of sqrt(g d)")
    finish_plot(fig, ax, path, "time t (s)", "rms speed / sqrt(g d) (-)", title)


def windowed_decay(t, q, width: float = 10.0):
    """:func:`fit_decay` over consecutive windows of ``width`` seconds: a list of
    (t_start, t_end, zeta, omega) (the fitted damping ratio and frequency of each)."""
    t = np.asarray(t)
    q = np.asarray(q)
    out = []
    a = float(t[0])
    while a + width <= t[-1] + 1e-9:
        sel = (t >= a - 1e-9) & (t <= a + width + 1e-9)
        (_, zeta, w, _), _ = fit_decay(t[sel] - a, q[sel])
        out.append((a, a + width, zeta, w))
        a += width
    return out


def compressible_omega1(c0: float, length=L, depth=D, g=G) -> float:
    """Mode 1's frequency for a barotropic liquid of sound speed c0 (linear theory:
    phi_tt = c0^2 lap phi - g phi_y, phi_tt + g phi_y = 0 at the surface, phi_y = 0 at
    the floor), by root finding."""
    from scipy.optimize import brentq
    k = math.pi / length
    w0 = math.sqrt(g * k * math.tanh(k * depth))

    def resid(w):
        disc = g * g + 4.0 * c0 * c0 * (c0 * c0 * k * k - w * w)
        l1 = (g + math.sqrt(disc)) / (2 * c0 * c0)
        l2 = (g - math.sqrt(disc)) / (2 * c0 * c0)
        bb = -l1 / l2
        f = math.exp(l1 * depth) + bb * math.exp(l2 * depth)
        fp = l1 * math.exp(l1 * depth) + bb * l2 * math.exp(l2 * depth)
        return -w * w * f + g * fp

    return brentq(resid, 0.5 * w0, 1.5 * w0)


def kdk_growth(omega_dt: float) -> float:
    """Growth of the solver's kick-drift-kick step on an acoustic oscillation
    rho' = -a v, v' = b rho (omega^2 = ab) whose rates are evaluated with the predicted
    rho* = rho_n + dt drho_n and v* = v_n + dt a_n (theory.md §1): the largest |eigenvalue|
    of one step's 4x4 map (rho, v, A, D) minus 1 gives, per unit time,
    sigma = ln|G| / dt (amplitude). Returns sigma dt."""
    dt = omega_dt
    m = np.zeros((4, 4))
    rs = np.array([1.0, 0.0, 0.0, dt])      # rho* = rho + dt D
    vs = np.array([0.0, 1.0, dt, 0.0])      # v* = v + dt A
    a1 = rs                                  # A_{n+1} = rho*
    d1 = -vs                                 # D_{n+1} = -v*
    m[0] = np.array([1.0, 0.0, 0.0, dt / 2]) + dt / 2 * d1
    m[1] = np.array([0.0, 1.0, dt / 2, 0.0]) + dt / 2 * a1
    m[2] = a1
    m[3] = d1
    return float(np.log(np.max(np.abs(np.linalg.eigvals(m)))))
