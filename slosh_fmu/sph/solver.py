"""The SPH liquid in the tank frame: state, time stepping, slosh load (theory.md §1-§4).

:class:`SPHSolver` holds the particle arrays and advances them with kick-drift-kick
leapfrog (theory.md §1), split in two halves so that a coupled tank can be advanced in the
same half-steps:

1. :meth:`SPHSolver.kick_drift` (dt, phi at t+dt): half kick of velocity and density with
   the rates at t, drift of positions (plus XSPH), the wall guard, then the interaction
   forces at t+dt. These give the slosh load at t+dt, which depends on the liquid's state
   only (theory.md §4): the tank can solve its acceleration at t+dt from it.
2. :meth:`SPHSolver.complete` (dt, tank kinematics at t+dt): the frame terms (theory.md §2) give
   the relative accelerations at t+dt, then the second half kick.

Velocity-dependent terms at t+dt (continuity, Coriolis, viscosity, XSPH) are evaluated
with the predicted velocity v* = v_{n+1/2} + dt/2 a_n, and the density with
rho* = rho_{n+1/2} + dt/2 drho_n.

The slosh load (eqs. 13-15) is computed by d'Alembert from the absolute accelerations
and, independently, summed from the ghost forces (:meth:`SPHSolver.wall_load`).
"""

from __future__ import annotations

import copy
import dataclasses
import hashlib
import math
import warnings
from dataclasses import dataclass
from pathlib import Path

import numba as nb
import numpy as np

from ..errors import SimulationDiverged, SoundSpeedWarning
from ..mechanics.frame import (
    Kinematics,
    absolute_acceleration_sums,
    frame_terms,
    relative_acceleration_from_rates,
    to_body,
    to_body_jit,
    to_inertial,
    to_inertial_jit,
)
from ..mechanics.motion import motion_kinematics
from .config import SPHConfig
from .eos import GAMMA, density, needed_sound_speed
from .ghosts import wall_guard
from .kernels import w as kernel_w
from .neighbours import build_cells, grid_for_tank
from .pair_loop import PARALLEL_MIN_PARTICLES, PairParams, evaluate
from .schemes import SHIFT_CAP, SHIFT_FACTOR, viscous_kind
from .wall_field import field_table, wall_field_acceleration, wall_field_energy, wall_field_torque

#: default :attr:`SPHSolver.resort_interval` (steps)
RESORT_INTERVAL = 10


@dataclass
class ParticleState:
    """The fluid particles in tank coordinates (origin at the inner bottom-left corner):
    positions (m), velocities relative to the tank (m/s, body components), densities
    (kg/m^3), masses (kg/m)."""

    x: np.ndarray
    y: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    rho: np.ndarray
    m: np.ndarray

    @property
    def n(self) -> int:
        return self.x.shape[0]

    def copy(self) -> "ParticleState":
        return ParticleState(*(a.copy() for a in (self.x, self.y, self.vx, self.vy, self.rho, self.m)))


#: check_health's time-step collapse limit, a fraction of the still liquid's step
DT_COLLAPSE = 1e-3
#: the Mach number max |v| / c0 at which the Mach watch warns (the automatic c0 aims at 0.1)
MACH_WATCH = 0.15


def step_towards(dt_stable: float, remaining: float) -> float:
    """The step to take with ``remaining`` time to a target: the stable step, the exact
    remainder when it would (nearly) overshoot, or half the remainder when a stable step
    would leave only a sliver for the next one. A result equal to ``remaining`` lands on
    the target."""
    if dt_stable >= remaining * (1.0 - 1e-9):
        return remaining
    if dt_stable > 0.5 * remaining:
        return 0.5 * remaining
    return dt_stable


def hydrostatic_lattice(cfg: SPHConfig) -> ParticleState:
    """Particles on the regular lattice of :class:`SPHConfig` (cell centres of nx x ny
    cells filling the liquid rectangle exactly), at rest, with the hydrostatic pressure
    p = rho0 g (d - y) and density from the inverted theory.md eq. (9); mass m = rho * dx_x * dx_y,
    so that the initial state is the SPH-consistent hydrostatic equilibrium (theory.md §1)."""
    dxx, dxy = cfg.dx_x, cfg.dx_y
    xs = (np.arange(cfg.nx) + 0.5) * dxx
    ys = (np.arange(cfg.ny) + 0.5) * dxy
    X, Y = np.meshgrid(xs, ys, indexing="xy")
    x = X.ravel().copy()
    y = Y.ravel().copy()
    p = cfg.rho0 * cfg.gravity * (cfg.fill_depth - y)
    rho = np.array([density(pi, cfg.rho0, cfg.c0) for pi in p])
    m = rho * dxx * dxy
    z = np.zeros_like(x)
    return ParticleState(x, y, z, z.copy(), rho, m)


# ------------------------------------------------------------------ fused step kernels
# The per-particle work of a step outside the pair loops, one pass each (no numpy
# temporaries): theory.md §1's half kicks and drift with the wall guard of §4, the frame terms
# of §3 with the second half kick, the ghost-force sums of §5 and the step-size maxima.


@nb.njit(cache=True)
def _kick_drift_kernel(x, y, vx, vy, rho, ax, ay, rates, m, dt, xsph, length, height, cmx, cmy,
                       margin, shift):
    """Half kick (v, rho), drift with XSPH (eq. 11) and, if ``shift = (c, cap)`` has
    c > 0, the particle shifting dr = -c U_max dt S of the ``delta-plus`` scheme (S in
    rate columns 9, 10; |dr| <= cap), the wall guard on the half-step velocity, then the
    predicted v*, rho* at t + dt. Returns (vxh, vyh, rhoh, vxp, vyp, rhop, n_guard, jx,
    jy, jm)."""
    n = x.shape[0]
    h = 0.5 * dt
    vxh = np.empty(n)
    vyh = np.empty(n)
    rhoh = np.empty(n)
    sc = 0.0
    if shift[0] > 0.0 and rates.shape[1] > 10:
        sc = shift[0] * math.sqrt(_max_sq(vx, vy)) * dt
    for i in range(n):
        a = vx[i] + h * ax[i]
        b = vy[i] + h * ay[i]
        vxh[i] = a
        vyh[i] = b
        rhoh[i] = rho[i] + h * rates[i, 2]
        x[i] += dt * (a + xsph * rates[i, 3])
        y[i] += dt * (b + xsph * rates[i, 4])
        if sc > 0.0:
            sx = -sc * rates[i, 9]
            sy = -sc * rates[i, 10]
            s2 = sx * sx + sy * sy
            if s2 > shift[1] * shift[1]:
                f = shift[1] / math.sqrt(s2)
                sx *= f
                sy *= f
            x[i] += sx
            y[i] += sy
    n_g, jx, jy, jm = wall_guard(x, y, vxh, vyh, m, length, height, cmx, cmy, margin)
    vxp = np.empty(n)
    vyp = np.empty(n)
    rhop = np.empty(n)
    for i in range(n):
        vxp[i] = vxh[i] + h * ax[i]
        vyp[i] = vyh[i] + h * ay[i]
        rhop[i] = rhoh[i] + h * rates[i, 2]
    return vxh, vyh, rhoh, vxp, vyp, rhop, n_g, jx, jy, jm


@nb.njit(cache=True)
def _second_kick(vxh, vyh, rhoh, ax, ay, drho_col, dt):
    n = vxh.shape[0]
    h = 0.5 * dt
    vx = np.empty(n)
    vy = np.empty(n)
    rho = np.empty(n)
    for i in range(n):
        vx[i] = vxh[i] + h * ax[i]
        vy[i] = vyh[i] + h * ay[i]
        rho[i] = rhoh[i] + h * drho_col[i, 2]
    return vx, vy, rho


@nb.njit(cache=True)
def _wall_sums(x, y, rates, cmx, cmy):
    """F'_C and M_C from the ghosts' forces (columns 5, 6 of the rates)."""
    fx = 0.0
    fy = 0.0
    mz = 0.0
    for i in range(x.shape[0]):
        a = rates[i, 5]
        b = rates[i, 6]
        fx += a
        fy += b
        mz += (x[i] - cmx) * b - (y[i] - cmy) * a
    return fx, fy, mz


@nb.njit(cache=True)
def _max_sq(ax, ay):
    """max over particles of ax^2 + ay^2."""
    mx = 0.0
    for i in range(ax.shape[0]):
        v = ax[i] * ax[i] + ay[i] * ay[i]
        if v > mx:
            mx = v
    return mx


@nb.njit(cache=True)
def _stable_dt(vx, vy, ax, ay, dt_fixed, cfl, h, c0, force_factor, mu, rho0):
    """:meth:`SPHSolver.stable_dt` (theory.md §1): the fixed dt if > 0, else the smallest of the
    acoustic CFL, the force and the viscous conditions."""
    if dt_fixed > 0.0:
        return dt_fixed
    vmax = math.sqrt(_max_sq(vx, vy))
    amax = math.sqrt(_max_sq(ax, ay))
    dt = cfl * h / (c0 + vmax)
    if amax > 0.0:
        dt = min(dt, force_factor * math.sqrt(h / amax))
    if mu > 0.0:
        dt = min(dt, 0.125 * h * h * rho0 / mu)
    return dt


#: :func:`step_towards` compiled (the same logic) for the multi-step loop
_step_towards_jit = nb.njit(cache=True)(step_towards)


@nb.njit(cache=True)
def _health_scan(x, y, vx, vy, rho, ax, ay, rho0, length, height):
    """:meth:`SPHSolver.check_health`'s per-particle checks in one pass: non-finite
    counts of (x, y, vx, vy, rho, ax, ay), max |rho/rho0 - 1| (meaningful when all are
    finite), particles outside the tank, and the Mach watch's max |v|^2 (relative)."""
    bad = np.zeros(7, np.int64)
    err = 0.0
    outside = 0
    v2 = 0.0
    for i in range(x.shape[0]):
        if not np.isfinite(x[i]):
            bad[0] += 1
        if not np.isfinite(y[i]):
            bad[1] += 1
        if not np.isfinite(vx[i]):
            bad[2] += 1
        if not np.isfinite(vy[i]):
            bad[3] += 1
        if not np.isfinite(rho[i]):
            bad[4] += 1
        if not np.isfinite(ax[i]):
            bad[5] += 1
        if not np.isfinite(ay[i]):
            bad[6] += 1
        e = abs(rho[i] / rho0 - 1.0)
        if e > err:
            err = e
        q = vx[i] * vx[i] + vy[i] * vy[i]
        if q > v2:
            v2 = q
        if x[i] < 0.0 or x[i] > length or y[i] < 0.0 or y[i] > height:
            outside += 1
    return bad, err, outside, v2


@nb.njit(cache=True)
def cell_order(x, y, xmin, ymin, cell, ncx, ncy):
    """The permutation that sorts particles by cell (cell-major, stable), and whether it
    is the identity."""
    order, _ = build_cells(x, y, xmin, ymin, cell, ncx, ncy)
    same = True
    for k in range(order.shape[0]):
        if order[k] != k:
            same = False
            break
    return order, same


@nb.njit(cache=True)
def _healthy(x, y, vx, vy, rho, ax, ay, rho0, length, height, rho_limit, dt_now, dt_floor):
    """Whether :meth:`SPHSolver.check_health` passes (the same checks in the same terms),
    with the density error and max |v|^2 of the Mach watch: ``dt_now`` is the stable step
    of the state, ``dt_floor`` DT_COLLAPSE times the still liquid's step (negative: no
    collapse check, fixed dt)."""
    bad, err, outside, v2 = _health_scan(x, y, vx, vy, rho, ax, ay, rho0, length, height)
    for k in range(bad.shape[0]):
        if bad[k]:
            return False, err, v2
    if err > rho_limit or outside:
        return False, err, v2
    return not dt_now < dt_floor, err, v2


#: the modules whose compiled code the multi-step loop links in (numba's disk cache
#: tracks only the source file of the cached function itself)
_LINKED_MODULES = ("sph/pair_loop.py", "sph/ghosts.py", "sph/kernels.py", "sph/neighbours.py",
                   "sph/eos.py", "mechanics/frame.py", "mechanics/motion.py", "sph/wall_field.py")


def _linked_sources_digest() -> str:
    """SHA-256 of the sources in :data:`_LINKED_MODULES`: part of the multi-step loop's
    cache key, so that an edit of a pair loop recompiles it (numba caches a function by
    its own file's time stamp; the code it inlines from other files would go stale)."""
    package = Path(__file__).resolve().parents[1]
    digest = hashlib.sha256()
    for name in _LINKED_MODULES:
        digest.update((package / name).read_bytes())
    return digest.hexdigest()


def _make_advance_kernel(linked_digest: str):
    """The compiled multi-step loop; ``linked_digest`` enters numba's cache key (the
    index key hashes a closure's cell contents) and nothing else."""

    @nb.njit(cache=True)
    def _advance_kernel(x, y, vx, vy, rho, m, ax, ay, rates, evx, evy, time, t_target,
                        step_count, resort, mkind, mpar, pp, parallel, length, height, noslip,
                        cmx, cmy, margin, xsph, gravity, dt_fixed, cfl, h, c0, force_factor,
                        mu, rho0, rho_limit, dt_floor, shift, load0):
        """The multi-step path of :meth:`SPHSolver.advance_prescribed`: whole steps under
        the built-in motion ``(mkind, mpar)`` (:func:`~slosh_fmu.mechanics.motion.motion_kinematics`)
        until ``t_target`` or a failed health check, in one compiled loop. Each step is the
        step-by-step path's sequence of the same compiled kernels (stable dt and
        :func:`step_towards`, kick/drift/guard, the cell re-sort every ``resort`` steps,
        :func:`evaluate` with gravity's body components at phi(t + dt), theory.md eq. (20)'s frame
        terms, the second half kick, time = t + dt, the health checks), so it gives the
        same state to round-off.

        Returns the arrays (x, y, vx, vy, rho, m, ax, ay, rates, evx, evy), time, step
        count, steps taken, guard reflections summed, the last step's (dt, n_ghost,
        n_guard, jx, jy, jm), whether the last step passed the health checks, the
        largest density error and |v|^2 after any step (the Mach watch), and the slosh
        load's impulse over the steps (inertial components): the trapezoidal rule on the
        ghosts' load at each step's end, starting from ``load0`` (the load at the first
        step's start), less the wall guard's impulse (as
        :meth:`slosh_fmu.liquid.sph_model.SPHSloshModel` sums it step by step). The
        scheme's apparent gravity takes the frame's transport acceleration of the step
        before (as :meth:`SPHSolver.kick_drift` does), starting from ``pp``'s."""
        key = linked_digest  # noqa: F841  (the closure cell in the cache key)
        xmin = pp[10]
        ymin = pp[11]
        cell = pp[12]
        ncx = pp[13]
        ncy = pp[14]
        steps = 0
        guard_total = 0
        dt = 0.0
        n_ghost = -1
        n_g = 0
        jx = 0.0
        jy = 0.0
        jm = 0.0
        healthy = True
        dt_next = _stable_dt(vx, vy, ax, ay, dt_fixed, cfl, h, c0, force_factor, mu, rho0)
        lacx = pp[20]
        lacy = pp[21]
        lom = pp[22]
        lal = pp[23]
        err_seen = 0.0
        v2_seen = 0.0
        f0x = load0[0]
        f0y = load0[1]
        f0m = load0[2]
        ix = 0.0
        iy = 0.0
        im = 0.0
        while time < t_target - 1e-12:
            remaining = t_target - time
            dt = _step_towards_jit(dt_next, remaining)
            t_next = t_target if dt == remaining else time + dt
            kx, ky, kphi, kvx, kvy, kom, kax, kay, kal = motion_kinematics(mkind, mpar, t_next)
            # first half (SPHSolver.kick_drift)
            vxh, vyh, rhoh, vxp, vyp, rhop, n_g, jx, jy, jm = _kick_drift_kernel(
                x, y, vx, vy, rho, ax, ay, rates, m, dt, xsph, length, height, cmx, cmy, margin,
                shift)
            guard_total += n_g
            if resort > 0 and step_count % resort == 0:
                order, same = cell_order(x, y, xmin, ymin, cell, ncx, ncy)
                if not same:
                    x = x[order]
                    y = y[order]
                    m = m[order]
                    vxh = vxh[order]
                    vyh = vyh[order]
                    rhoh = rhoh[order]
                    vxp = vxp[order]
                    vyp = vyp[order]
                    rhop = rhop[order]
                    if rates.shape[1] > 7:  # the scheme's lagged density gradient
                        rates = rates[order]
            gxb, gyb = to_body_jit(kphi, 0.0, -gravity)
            ppn = (pp[0], pp[1], pp[2], pp[3], pp[4], pp[5], pp[6], pp[7], gxb, gyb, xmin, ymin,
                   cell, ncx, ncy, pp[15], pp[16], pp[17], pp[18], pp[19], lacx, lacy, lom, lal,
                   pp[24], pp[25])
            if rates.shape[1] > 7:
                rates, n_ghost = evaluate(x, y, vxp, vyp, rhop, m, length, height, noslip, ppn,
                                          parallel, None, rates[:, 7:9])
            else:
                rates, n_ghost = evaluate(x, y, vxp, vyp, rhop, m, length, height, noslip, ppn,
                                          parallel)
            evx = vxp
            evy = vyp
            # second half (SPHSolver.complete): frame terms (eq. 9) at t + dt, second kick
            acx, acy = to_body_jit(kphi, kax, kay)
            # every entry of ax, ay is rewritten (a re-sort needs no permutation of them)
            relative_acceleration_from_rates(x, y, cmx, cmy, vxp, vyp, rates, gxb, gyb, acx, acy,
                                             kom, kal, ax, ay)
            vx, vy, rho = _second_kick(vxh, vyh, rhoh, ax, ay, rates, dt)
            # the slosh load at t + dt from the ghosts, F_L = -A F'_C (theory.md eq. (33))
            wfx, wfy, wmz = _wall_sums(x, y, rates, cmx, cmy)
            f1x, f1y = to_inertial_jit(kphi, -wfx, -wfy)
            f1m = -wmz
            gjx, gjy = to_inertial_jit(kphi, jx, jy)
            ix += 0.5 * dt * (f0x + f1x) - gjx
            iy += 0.5 * dt * (f0y + f1y) - gjy
            im += 0.5 * dt * (f0m + f1m) - jm
            f0x = f1x
            f0y = f1y
            f0m = f1m
            lacx = acx
            lacy = acy
            lom = kom
            lal = kal
            time = t_next
            step_count += 1
            steps += 1
            dt_next = _stable_dt(vx, vy, ax, ay, dt_fixed, cfl, h, c0, force_factor, mu, rho0)
            ok, err, v2 = _healthy(x, y, vx, vy, rho, ax, ay, rho0, length, height, rho_limit,
                                   dt_next, dt_floor)
            err_seen = max(err_seen, err)
            v2_seen = max(v2_seen, v2)
            if not ok:
                healthy = False
                break
        return (x, y, vx, vy, rho, m, ax, ay, rates, evx, evy, time, step_count, steps, guard_total,
                dt, n_ghost, n_g, jx, jy, jm, healthy, err_seen, v2_seen, ix, iy, im)

    return _advance_kernel


_advance_kernel = _make_advance_kernel(_linked_sources_digest())


@dataclass
class WallLoad:
    """The force and torque of the tank on the liquid, body components, about C:
    ``fx, fy`` (N/m), ``mz`` (N m/m); from the ghosts (:meth:`SPHSolver.wall_load`) or by
    d'Alembert (:meth:`SPHSolver.dalembert_load`)."""

    fx: float
    fy: float
    mz: float


@dataclass
class StepInfo:
    """What one step did: its size, ghosts made, wall-guard reflections and the guard's
    impulse on the liquid (body components, N s/m and N m s/m)."""

    dt: float = 0.0
    n_ghost: int = 0
    n_guard: int = 0
    guard_jx: float = 0.0
    guard_jy: float = 0.0
    guard_jm: float = 0.0


class SPHSolver:
    """Weakly-compressible SPH of the liquid in the tank's body frame (theory.md §1-§4).

    Parameters
    ----------
    config : the derived settings (:func:`slosh_fmu.scene.derive.sph_config`).
    state : initial particles; default the hydrostatic lattice.
    kinematics : the tank's kinematics at t = 0.
    """

    def __init__(self, config: SPHConfig, state: ParticleState | None = None,
                 kinematics: Kinematics = Kinematics(), time: float = 0.0):
        self.cfg = config
        self.state = state.copy() if state is not None else hydrostatic_lattice(config)
        self.time = float(time)
        self.step_count = 0
        self.kin = _floats(kinematics)
        self.grid = grid_for_tank(config.length, config.height, config.support_radius)
        #: threaded pair loops (numba prange) when there are enough particles to pay
        self.parallel = self.state.n >= PARALLEL_MIN_PARTICLES and nb.get_num_threads() > 1
        self.total_guard = 0
        #: every how many steps the particles are re-sorted by cell (memory locality of
        #: the pair loops; 0 = never). The order of the particle arrays is therefore not
        #: fixed: every per-particle array is permuted together.
        self.resort_interval = RESORT_INTERVAL
        self._pp_key = None
        self._pp = None
        #: the wall field's table when cfg.wall_pressure is "field" (slosh_fmu.sph.wall_field)
        self._wall_table = (field_table(config.kernel_id) if config.wall_pressure == "field"
                            else None)
        n = self.state.n
        self.rates = np.zeros((n, 7))
        self.ax = np.zeros(n)
        self.ay = np.zeros(n)
        self.info = StepInfo()
        self._vh = None
        self._pred = None
        #: the Mach watch: largest relative speed and density error seen, its warning
        self.max_speed_seen = 0.0
        self.max_density_error_seen = 0.0
        self.sound_speed_warning = ""
        self._rates_at(self.state.x, self.state.y, self.state.vx, self.state.vy,
                       self.state.rho, kinematics.phi)
        self._frame(kinematics, self.state.vx, self.state.vy)

    # -- building blocks ---------------------------------------------------------------
    def pair_params(self, phi: float, kin: Kinematics | None = None) -> PairParams:
        """The pair loops' scalars with gravity in body components at angle ``phi``, and
        the scheme's (:mod:`slosh_fmu.sph.schemes`) with the frame's transport acceleration of
        ``kin`` (default: the solver's current kinematics) for the apparent gravity."""
        c = self.cfg
        gxb, gyb = to_body(phi, 0.0, -c.gravity)
        g = self.grid
        kin = self.kin if kin is None else kin
        acx, acy = to_body(kin.phi, kin.ax, kin.ay)
        sch = c.scheme_info
        w0 = kernel_w(c.kernel_id, c.dx, c.h) if (sch.shifting and c.shifting > 0.0) else 0.0
        return PairParams(c.kernel_id, c.h, c.support_radius, c.c0, c.rho0, c.viscosity,
                          c.artificial_viscosity, c.delta_sph, gxb, gyb, g.xmin, g.ymin,
                          g.cell, g.ncx, g.ncy, sch.diffusion, int(sch.riemann),
                          c.riemann_limiter, viscous_kind(c.viscous_term), w0, acx, acy,
                          kin.omega, kin.alpha, c.cm_x, c.cm_y)

    def _shift_args(self) -> tuple[float, float]:
        """(c, cap) of the drift's particle shifting: c = SHIFT_FACTOR shifting h
        (dr = -c U_max dt S), 0 without shifting; cap = SHIFT_CAP h."""
        c = self.cfg
        on = c.scheme_info.shifting and c.shifting > 0.0
        return (SHIFT_FACTOR * c.shifting * c.h if on else 0.0, SHIFT_CAP * c.h)

    def _pair_tuple(self, phi: float) -> tuple:
        """:meth:`pair_params` as the plain tuple the numba loops take, kept while phi
        (hence gravity's body components), the frame's accelerations and the config
        object are unchanged."""
        k = self.kin
        key = (phi, id(self.cfg), k.phi, k.ax, k.ay, k.omega, k.alpha)
        if self._pp_key != key:
            self._pp = tuple(self.pair_params(phi))
            self._pp_key = key
        return self._pp

    def _rates_at(self, x, y, vx, vy, rho, phi):
        # the renormalised diffusion takes the density gradient of the step before (rate
        # columns 7, 8; slosh_fmu.sph.pair_loop.evaluate), the first evaluation its own pass
        grad_prev = self.rates[:, 7:9] if self.rates.shape[1] > 7 else None
        out, ng = evaluate(x, y, vx, vy, rho, self.state.m, self.cfg.length, self.cfg.height,
                           self.cfg.noslip, self._pair_tuple(phi), self.parallel, self._wall_table,
                           grad_prev)
        self.rates = out
        self.info.n_ghost = ng
        self._eval_v = (vx, vy)

    def _frame(self, kin: Kinematics, vx, vy):
        kin = _floats(kin)
        gx, gy, acx, acy, om, al = frame_terms(kin, self.cfg.gravity)
        s = self.state
        relative_acceleration_from_rates(s.x, s.y, self.cfg.cm_x, self.cfg.cm_y, vx, vy, self.rates,
                                         gx, gy, acx, acy, om, al, self.ax, self.ay)
        self.kin = kin

    def _resort(self, order, extra):
        """Permute every per-particle array by ``order`` (cell-major sort); ``extra`` are
        the step's own arrays, returned permuted."""
        s = self.state
        for name in ("x", "y", "vx", "vy", "rho", "m"):
            setattr(s, name, getattr(s, name)[order])
        self.ax = self.ax[order]
        self.ay = self.ay[order]
        self.rates = self.rates[order]
        return tuple(a[order] for a in extra)

    # -- time stepping -------------------------------------------------------------------
    def stable_dt(self) -> float:
        """dt from the acoustic CFL, the force condition and the viscous condition (SPEC
        §2), or the fixed dt of the scene."""
        c, s = self.cfg, self.state
        return _stable_dt(s.vx, s.vy, self.ax, self.ay, c.dt, c.cfl, c.h, c.c0, c.force_factor,
                          c.viscosity, c.rho0)

    def kick_drift(self, dt: float, phi_next: float) -> WallLoad:
        """First half of a step: kick, drift, guard, interaction forces at t + dt.
        Returns the ghost-summed load at t + dt (body components)."""
        s, r, c = self.state, self.rates, self.cfg
        margin = 1e-6 * c.dx
        vxh, vyh, rhoh, vxp, vyp, rhop, n_g, jx, jy, jm = _kick_drift_kernel(
            s.x, s.y, s.vx, s.vy, s.rho, self.ax, self.ay, r, s.m, dt, c.xsph, c.length, c.height,
            c.cm_x, c.cm_y, margin, self._shift_args())
        self.info = StepInfo(dt=dt, n_guard=n_g, guard_jx=jx, guard_jy=jy, guard_jm=jm)
        self.total_guard += n_g
        k = self.resort_interval
        if k > 0 and self.step_count % k == 0:
            g = self.grid
            order, same = cell_order(s.x, s.y, g.xmin, g.ymin, g.cell, g.ncx, g.ncy)
            if not same:
                vxh, vyh, rhoh, vxp, vyp, rhop = self._resort(order, (vxh, vyh, rhoh, vxp, vyp, rhop))
        self._vh = (vxh, vyh, rhoh)
        self._rates_at(s.x, s.y, vxp, vyp, rhop, phi_next)
        self.info.dt = dt
        return self.wall_load()

    def complete(self, dt: float, kin_next: Kinematics) -> None:
        """Second half of a step: frame terms with the tank's kinematics at t + dt, then
        the second half kick; time and step count advance."""
        vxh, vyh, rhoh = self._vh
        vxp, vyp = self._eval_v
        self._frame(kin_next, vxp, vyp)
        s = self.state
        s.vx, s.vy, s.rho = _second_kick(vxh, vyh, rhoh, self.ax, self.ay, self.rates, dt)
        self.time += dt
        self.step_count += 1
        self._vh = None

    def reframe(self, kin: Kinematics) -> None:
        """Recompute the relative accelerations at the current time for new tank
        kinematics (same interaction forces): used when the tank's acceleration at t is
        solved from the slosh load at t (monolithic coupling)."""
        self._frame(kin, *self._eval_v)

    def _frame_jump(self, dvx: float, dvy: float, domega: float):
        """dv_C + domega k x r' per particle (body components)."""
        s, c = self.state, self.cfg
        return dvx - domega * (s.y - c.cm_y), dvy + domega * (s.x - c.cm_x)

    def shift_frame_velocity(self, dvx: float, dvy: float, domega: float) -> None:
        """The tank's velocity jumped by (dvx, dvy) (body components) and its rate by
        domega: keep every particle's absolute velocity by shifting the relative ones,
        v_r -= dv_C + domega k x r'."""
        jx, jy = self._frame_jump(dvx, dvy, domega)
        self.state.vx = self.state.vx - jx
        self.state.vy = self.state.vy - jy

    def set_kinematics(self, kin: Kinematics) -> None:
        """New tank kinematics at the current time (a co-simulation input, theory.md §2): every
        particle keeps its absolute velocity across the tank's velocity jump, and the
        relative accelerations are re-evaluated in the new frame (same interaction
        forces). Nothing changes when ``kin`` equals the current kinematics."""
        old = self.kin
        if tuple(kin) == tuple(old):
            return
        dvx, dvy = to_body(kin.phi, kin.vx - old.vx, kin.vy - old.vy)
        dom = kin.omega - old.omega
        evx, evy = self._eval_v
        if dvx != 0.0 or dvy != 0.0 or dom != 0.0:
            jx, jy = self._frame_jump(dvx, dvy, dom)
            self.state.vx = self.state.vx - jx
            self.state.vy = self.state.vy - jy
            evx, evy = evx - jx, evy - jy
        self._eval_v = (evx, evy)
        self._frame(kin, evx, evy)

    def step(self, dt: float, kin_next: Kinematics) -> None:
        """One whole step under prescribed tank kinematics at t + dt."""
        self.kick_drift(dt, kin_next.phi)
        self.complete(dt, kin_next)

    def collapse_floor(self) -> float:
        """:meth:`check_health`'s time-step floor: DT_COLLAPSE times the still liquid's step
        (acoustic cfl h / c0, or the viscous one if smaller); -1 for a fixed dt."""
        c = self.cfg
        if c.dt > 0.0:
            return -1.0
        ref = c.cfl * c.h / c.c0
        if c.viscosity > 0.0:
            ref = min(ref, 0.125 * c.h * c.h * c.rho0 / c.viscosity)
        return DT_COLLAPSE * ref

    def advance_prescribed(self, t_target: float, motion) -> int | None:
        """Step under a built-in prescribed motion until ``t_target`` exactly, many steps
        per compiled call (the multi-step path): the same steps, to round-off, as the
        step-by-step loop of :func:`slosh_fmu.simulation.prescribed.advance_to` (stable dt, the last
        step shortened to land on the target, :meth:`step`, time = t + dt,
        :meth:`check_health` after every step, raising :class:`SimulationDiverged` with
        the same time, check and value). Returns the steps taken, or None without
        stepping if ``motion`` has no compiled kinematics (``jit_spec()`` None, e.g.
        :class:`~slosh_fmu.mechanics.motion.Prescribed`)."""
        spec = getattr(motion, "jit_spec", None)
        spec = spec() if spec is not None else None
        if spec is None:
            return None
        out = self.advance_compiled(t_target, spec, motion.kinematics)
        return None if out is None else out[0]

    def advance_compiled(self, t_target: float, spec, kinematics, load0=(0.0, 0.0, 0.0)):
        """The multi-step path under the compiled kinematics ``spec`` = (kind, parameters)
        of :func:`~slosh_fmu.mechanics.motion.motion_kinematics` (``kinematics(t)`` the same
        as a :class:`Kinematics`): returns (steps, impulse), the impulse of the slosh load
        over the steps (trapezoidal from ``load0``, the load at the start, less the wall
        guard's; inertial components, per unit width), or None without stepping where the
        compiled path does not apply (the wall field)."""
        if self._wall_table is not None:   # the wall field: step by step
            return None
        if self._vh is not None:
            raise RuntimeError("the multi-step path called between kick_drift and complete")
        kind, params = spec
        s, c = self.state, self.cfg
        arrays = [np.ascontiguousarray(a, dtype=np.float64) for a in
                  (s.x, s.y, s.vx, s.vy, s.rho, s.m, self.ax, self.ay)]
        evx, evy = (np.ascontiguousarray(a, dtype=np.float64) for a in self._eval_v)
        rates = np.ascontiguousarray(self.rates, dtype=np.float64)
        out = _advance_kernel(
            *arrays, rates, evx, evy, float(self.time), float(t_target), int(self.step_count),
            int(self.resort_interval), int(kind), np.array(params, dtype=np.float64),
            self._pair_tuple(self.kin.phi), bool(self.parallel), c.length, c.height, c.noslip,
            c.cm_x, c.cm_y, 1e-6 * c.dx, c.xsph, c.gravity, c.dt, c.cfl, c.h, c.c0,
            c.force_factor, c.viscosity, c.rho0, c.density_error_limit, self.collapse_floor(),
            self._shift_args(), tuple(float(f) for f in load0))
        (x, y, vx, vy, rho, m, ax, ay, rates, evx, evy, time, step_count, steps, guard_total,
         dt, n_ghost, n_g, jx, jy, jm, healthy, err_seen, v2_seen, ix, iy, im) = out
        if steps == 0:
            return 0, (0.0, 0.0, 0.0)
        s.x, s.y, s.vx, s.vy, s.rho, s.m = x, y, vx, vy, rho, m
        self.ax, self.ay, self.rates = ax, ay, rates
        self._eval_v = (evx, evy)
        self.time = time
        self.step_count = step_count
        self.total_guard += guard_total
        self.info = StepInfo(dt=dt, n_ghost=n_ghost, n_guard=n_g, guard_jx=jx, guard_jy=jy,
                             guard_jm=jm)
        self.kin = kinematics(time)
        self.watch_sound_speed(math.sqrt(v2_seen), err_seen)
        if not healthy:
            self.check_health()  # raises with the step-by-step path's message
        return steps, (ix, iy, im)

    # -- loads and diagnostics -------------------------------------------------------------
    def evaluated_velocity(self) -> tuple[np.ndarray, np.ndarray]:
        """The relative velocities at which ``rates`` were last evaluated (the predicted
        v* of the step just taken, theory.md §1), in the current particle order."""
        return self._eval_v

    def wall_load(self) -> WallLoad:
        """F'_C and M_C summed from the ghosts' forces on the fluid (theory.md §4 check)."""
        s = self.state
        fx, fy, mz = _wall_sums(s.x, s.y, self.rates, self.cfg.cm_x, self.cfg.cm_y)
        return WallLoad(fx, fy, mz)

    def dalembert_load(self) -> WallLoad:
        """Eqs. 13-14: F'_C = sum m a_abs - sum m g', M_C likewise (body components)."""
        s, c, kin = self.state, self.cfg, self.kin
        gx, gy, acx, acy, om, al = frame_terms(kin, c.gravity)
        xb = s.x - c.cm_x
        yb = s.y - c.cm_y
        vx, vy = self._eval_v
        sx, sy, sm = absolute_acceleration_sums(s.m, xb, yb, vx, vy, self.ax, self.ay, acx, acy, om, al)
        mt = float(np.sum(s.m))
        mgx = float(np.sum(s.m * xb))
        mgy = float(np.sum(s.m * yb))
        return WallLoad(sx - mt * gx, sy - mt * gy, sm - (mgx * gy - mgy * gx))

    def slosh_load(self) -> tuple[float, float, float]:
        """The slosh force and torque on the tank (eq. 15), inertial components, about C:
        F_L = -A F'_C, M_L = -M_C (per unit width)."""
        load = self.dalembert_load()
        fx, fy = to_inertial(self.kin.phi, -load.fx, -load.fy)
        return fx, fy, -load.mz + self.wall_field_torque()

    def wall_field_torque(self, phi: float | None = None) -> float:
        """The wall field's torque on the tank, -dV/dphi ((F3) of
        :mod:`slosh_fmu.sph.wall_field`; 0 with the ghosts' hydrostatic pressure)."""
        if self._wall_table is None:
            return 0.0
        s = self.state
        return wall_field_torque(s.x, s.y, s.m, self.cfg, self.kin.phi if phi is None else phi)

    def wall_field_energy(self) -> float:
        """The wall field's potential energy V ((F2) of :mod:`slosh_fmu.sph.wall_field`, J/m;
        0 with the ghosts' hydrostatic pressure)."""
        if self._wall_table is None:
            return 0.0
        s = self.state
        return wall_field_energy(s.x, s.y, s.m, self.cfg, self.kin.phi)

    def wall_field_power(self) -> float:
        """The wall field's power on the liquid's relative motion at the last evaluation,
        sum m a_field . v* (W/m; the energy ledger takes it out of P_nc, V accounts for it)."""
        if self._wall_table is None:
            return 0.0
        s = self.state
        ax, ay = wall_field_acceleration(s.x, s.y, self.cfg, self.kin.phi)
        vx, vy = self._eval_v
        return float(np.sum(s.m * (ax * vx + ay * vy)))

    def potential_energy(self) -> float:
        """Gravity's potential energy of the liquid, inertial frame, zero at y = 0 (J/m)."""
        s, c, k = self.state, self.cfg, self.kin
        sn, cs = math.sin(k.phi), math.cos(k.phi)
        y_abs = k.y + sn * (s.x - c.cm_x) + cs * (s.y - c.cm_y)
        return c.gravity * float(np.sum(s.m * y_abs))

    def compression_energy(self) -> float:
        """The Tait liquid's stored elastic energy sum m u(rho), u = int p/rho^2 drho
        from rho0 (eq. 12) (J/m)."""
        c, rho = self.cfg, self.state.rho
        b, g, r0 = c.p0, GAMMA, c.rho0
        u = b * (rho ** (g - 1) / ((g - 1) * r0**g) + 1.0 / rho) - b * (1.0 / ((g - 1) * r0) + 1.0 / r0)
        return float(np.sum(self.state.m * u))

    def liquid_mass(self) -> float:
        return float(np.sum(self.state.m))

    def absolute_velocity(self) -> tuple[np.ndarray, np.ndarray]:
        """Each particle's absolute velocity, body components: A^T v_C + omega k x r' + v_r."""
        s, c, k = self.state, self.cfg, self.kin
        vcx, vcy = to_body(k.phi, k.vx, k.vy)
        return vcx - k.omega * (s.y - c.cm_y) + s.vx, vcy + k.omega * (s.x - c.cm_x) + s.vy

    def liquid_momentum(self) -> tuple[float, float]:
        """The liquid's linear momentum in the inertial frame (N s/m)."""
        ux, uy = self.absolute_velocity()
        m = self.state.m
        return to_inertial(self.kin.phi, float(np.sum(m * ux)), float(np.sum(m * uy)))

    def kinetic_energy(self) -> float:
        """The liquid's kinetic energy in the inertial frame (J/m)."""
        ux, uy = self.absolute_velocity()
        return 0.5 * float(np.sum(self.state.m * (ux * ux + uy * uy)))

    def density_error_max(self) -> float:
        """max |rho/rho0 - 1|."""
        return float(np.max(np.abs(self.state.rho / self.cfg.rho0 - 1.0)))

    def volume(self) -> float:
        """Sum m/rho (m^2 per unit width)."""
        return float(np.sum(self.state.m / self.state.rho))

    def check_health(self) -> None:
        """Raise :class:`SimulationDiverged` naming the check, the time and the value if the
        state shows a blow-up: non-finite values, density deviation beyond
        ``density_error_limit``, a particle outside the tank, or the adaptive time step
        (theory.md §1) collapsed below :data:`DT_COLLAPSE` times the still liquid's step
        (acoustic cfl h / c0, or the viscous one if smaller): a speed near 1/DT_COLLAPSE
        times c0 or an acceleration that only a blow-up gives; left alone, the stepping
        loops would crawl on and hang the host."""
        s, c = self.state, self.cfg
        # one fused pass for the per-particle checks (the same counts and maximum)
        bad, err, outside, v2 = _health_scan(s.x, s.y, s.vx, s.vy, s.rho, self.ax, self.ay,
                                             c.rho0, c.length, c.height)
        for k, name in enumerate(("x", "y", "vx", "vy", "rho", "ax", "ay")):
            if bad[k]:
                raise SimulationDiverged(self.time, f"non-finite {name}", float(bad[k]), "count of particles")
        self.watch_sound_speed(math.sqrt(v2), err)
        if err > c.density_error_limit:
            raise SimulationDiverged(self.time, "max |rho/rho0 - 1|", err,
                                     f"limit {c.density_error_limit}; {self.sound_speed_advice()}")
        outside = int(outside)
        if outside:
            raise SimulationDiverged(self.time, "particles outside the tank", outside)
        if c.dt <= 0.0:
            ref = c.cfl * c.h / c.c0
            if c.viscosity > 0.0:
                ref = min(ref, 0.125 * c.h * c.h * c.rho0 / c.viscosity)
            dt = self.stable_dt()
            if dt < DT_COLLAPSE * ref:
                raise SimulationDiverged(self.time, "time step dt (s)", dt,
                                         f"collapsed below {DT_COLLAPSE:g} x the still "
                                         f"liquid's step {ref:.3g} s")

    # -- the Mach watch (theory.md eq. (79)) ------------------------------------------------
    def watch_sound_speed(self, max_speed: float, density_error: float) -> None:
        """Record the largest relative speed and density error seen; the first time the
        Mach number max |v| / c0 passes :data:`MACH_WATCH` or the density error half its
        limit, warn (:class:`~slosh_fmu.errors.SoundSpeedWarning`, once per solver) naming
        the sound speed the liquid needs and the parameter to set. ``sound_speed_warning``
        holds the message ('' until then)."""
        c = self.cfg
        if max_speed > self.max_speed_seen:
            self.max_speed_seen = max_speed
        if density_error > self.max_density_error_seen:
            self.max_density_error_seen = density_error
        if self.sound_speed_warning:
            return
        if (self.max_speed_seen > MACH_WATCH * c.c0
                or self.max_density_error_seen > 0.5 * c.density_error_limit):
            self.sound_speed_warning = (
                f"t = {self.time:.4g} s: the liquid reached Mach {self.max_speed_seen / c.c0:.3f} "
                f"(max |v| = {self.max_speed_seen:.3g} m/s relative to the tank) and a density "
                f"error of {self.max_density_error_seen:.3g} (limit {c.density_error_limit:g}); "
                f"{self.sound_speed_advice()}")
            warnings.warn(self.sound_speed_warning, SoundSpeedWarning, stacklevel=2)

    def needed_sound_speed(self) -> float:
        """The c0 the liquid needs from what this run has seen (:func:`~slosh_fmu.sph.eos.
        needed_sound_speed`)."""
        c = self.cfg
        return needed_sound_speed(c.c0, self.max_speed_seen, self.max_density_error_seen,
                                  c.density_error_limit)

    def sound_speed_advice(self) -> str:
        """The watch's advice: the c0 needed, the one used, and the parameter to set; for a
        flow faster than its sound speed (Mach > 1: no liquid state any more, a blow-up
        from an absurd input or too long a step) no sound speed would help, and it says so."""
        if self.max_speed_seen > self.cfg.c0:
            return ("the flow is faster than its sound speed, so the state has blown up (an "
                    "absurd input or too long a step) and no sound speed would hold it: check "
                    "the inputs and the time step")
        need = max(self.needed_sound_speed(), self.cfg.c0)
        return (f"the liquid needs a sound speed c0 >= {math.ceil(need):.0f} m/s (this run "
                f"has c0 = {self.cfg.c0:.3g} m/s): set sph.sound_speed (the FMU parameter "
                "sound_speed) to it")

    # -- state for rollback ----------------------------------------------------------------
    def snapshot(self) -> dict:
        """Everything needed to resume bit-identically (arrays copied); the Mach watch's
        warning is not rolled back (it is given once)."""
        return {k: _copied(v) for k, v in self.__dict__.items() if k not in (
            "cfg", "grid", "parallel", "_pp", "_pp_key", "_wall_table", "sound_speed_warning")}

    def restore(self, snap: dict) -> None:
        """Return to a :meth:`snapshot` (the snapshot stays usable)."""
        self.__dict__.update({k: _copied(v) for k, v in snap.items()})


def _floats(kin: Kinematics) -> Kinematics:
    """``kin`` with every value a float: an int among them (``Kinematics(ax=1)``) would type
    the compiled loops' arguments anew and compile them again (the pair loop: some 45 s)."""
    return kin if all(type(v) is float for v in kin) else Kinematics(*(float(v) for v in kin))


def _copied(value):
    """A copy of one solver attribute for :meth:`SPHSolver.snapshot`: arrays and the
    particle state copied, plain tuples element by element, dataclasses shallow (their
    fields are numbers), immutable values (numbers, named tuples, strings) as they are; a
    fraction of ``copy.deepcopy``'s cost (it ran once per communication step)."""
    if isinstance(value, (np.ndarray, ParticleState)):
        return value.copy()
    if isinstance(value, tuple) and not hasattr(value, "_fields"):
        return tuple(_copied(v) for v in value)
    if dataclasses.is_dataclass(value):
        return copy.copy(value)
    return value
