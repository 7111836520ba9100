"""Linear modal sloshing in general plane motion: translation and pitch (fidelity 'linear').

The liquid of a 2D rectangular tank (length L, still depth d) in linear potential flow
(Faltinsen & Timokha, *Sloshing*, Cambridge 2009, ch. 5 and 7; Ibrahim, *Liquid Sloshing
Dynamics*, Cambridge 2005, ch. 1 and 6; Faltinsen 1978), as its equivalent mechanical
model (EMM; Graham & Rodriguez 1952, Abramson NASA SP-106): a rigid part (mass m0 at
r'_0, inertia I0 about it) and one mass m_n per antisymmetric mode, sliding along the
body x axis at the height y_n on a spring k_n = m_n omega_n^2. Everything else (the frame,
theory.md eqs. (15)-(18); the load, eq. (63)) follows from Newton-Euler of these masses,
whose rigid kinematics (tank angle, rates, Coriolis) are exact; only the sloshing is linear.
The model is theory.md §7.2, eqs. (60)-(63); the equations below carry its numbers.

Derivation (body axes, origin O at the middle of the still surface, xi = x - L/2,
z = y - d; l = L/2; k_n = (2n - 1) pi / L; omega_n^2 = g k_n tanh(k_n d), theory.md
eq. (51)). The absolute velocity is grad Phi, Phi = v_O . r + omega Psi + chi: Psi is the
Stokes-Joukowski potential of a rotation about O, harmonic with dPsi/dn = (r x n).k on the
walls and on the still surface; chi = sum a_n' phi_n with dchi/dn = 0 on the walls and
d(chi)/dz = eta_t on z = 0, phi_n = sin(k_n xi) cosh(k_n (z + d)) / (k_n sinh(k_n d)),
eta = sum a_n sin(k_n xi). The relative velocity grad chi + omega (grad Psi - k x r) has
the vorticity -2 omega of an irrotational liquid seen from the turning tank; the
linearised Euler equation in the tank frame (body force g' - a'_O - alpha k x r) then
gives p / rho = -chi_t - alpha Psi + (g' - a'_O) . r + c(t). With p = 0 on the surface,
projected on sin(k_n xi):

    (60)  a_n'' + omega_n^2 a_n = -(omega_n^2 c_n / g) [a'_Ox - g'_x + P_n alpha / c_n]

with xi = sum c_n sin(k_n xi), c_n = 2 (-1)^(n+1) / (l k_n^2) (theory.md eq. (52)), and
P_n the sine coefficients of Psi(xi, 0). The series solution of Psi for the rectangle
(:func:`rotation_potential`: Psi = xi z + d xi + sum_m A_m sinh(mu_m xi) cos(mu_m z),
mu_m = m pi / d, m odd) gives in closed form

          P_n = 2 c_n tanh(k_n d / 2) / k_n   (the P_n of (60)).

With q_n = a_n g / (omega_n^2 c_n) (the EMM mass's displacement, theory.md eq. (58)) and
a'_Ox = a'_Cx - alpha (d - cm_y) (the body-x acceleration of O), (60) is the EMM mass's
equation q_n'' + omega_n^2 q_n = g'_x - a_e,x(r'_n) at the height

    (61)  y_n = d - (2 / k_n) tanh(k_n d / 2)   above the floor,

and, by the same algebra on the liquid's momentum and angular momentum (the coupling term
rho int r x grad phi_n dA = rho l P_n by Green's identity), the EMM reproduces the
potential-flow force and torque on the tank. The rigid part makes up the remaining mass,
first moment and irrotational inertia: m0 = m - sum m_n, m0 y0 = m y_G - sum m_n y_n, and
I0 = J_G - m0 (y0 - y_G)^2 - sum m_n (y_n - y_G)^2, where J_G is the Stokes-Joukowski
inertia of the liquid under a lid at the still level about its centre of mass G,

    (62)  J_O = rho [2 d l^3 / 3 + sum_{m odd} 64 tanh(mu_m l) / (d mu_m^5)],
          J_G = J_O - m d^2 / 4

(a square gives J_G / I_solid = 0.1565, Lamb's *Hydrodynamics* §72). The liquid frozen
solid (fidelity 'frozen') has I_G = m (L^2 + d^2) / 12 instead, and no modes: in pitch
the two differ by I_G - J_G and by the modal masses' hanging at y_n; in translation only
by the modes (at a forcing frequency W << omega_1 the modal force is
sum m_n (W / omega_n)^2 of the rigid one, relatively).

Time stepping: over a communication step the tank's accelerations are held
(:func:`slosh_fmu.liquid.contract.held`); the forcing of each mode, g'_x - a_e,x, is then
constant in translation and smooth in rotation: it is fitted by the quadratic through
s = 0, H/2, H and the modal ODEs are integrated exactly for it (exact in translation, no
internal time step).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError, check_positive
from ..mechanics.frame import Kinematics, to_body, to_inertial
from ..theory.linear import modal_masses, mode_wavenumbers
from .contract import SloshSetup, held
from .frozen import gauss_nodes, point_load, transport_acceleration
from .reduced import RigidKinematicsModel

#: Terms of the series of the Stokes-Joukowski potential (odd m): they fall off as m^-5
#: in J (theory.md eq. (62)) and as m^-2 in the wall velocity; 400 terms give J to 1e-12
#: and the wall velocity to 1e-4 of omega d.
SERIES_TERMS = 400


# --------------------------------------------------------------------------------------
# Rotation about O: the Stokes-Joukowski potential of the rectangle
# --------------------------------------------------------------------------------------
def _series(depth: float):
    m = 2.0 * np.arange(SERIES_TERMS) + 1.0
    mu = m * np.pi / depth
    return mu, -8.0 / (depth * mu * mu)


def _sinh_cosh_ratio(mu, xi, half):
    """sinh(mu xi) / cosh(mu l) and cosh(mu xi) / cosh(mu l) without overflow."""
    a = np.exp(mu * (xi - half))
    b = np.exp(-mu * (xi + half))
    den = 1.0 + np.exp(-2.0 * mu * half)
    return (a - b) / den, (a + b) / den


def rotation_potential(length: float, depth: float, xi, z):
    """Psi and grad Psi (Psi_xi, Psi_z) of a unit rotation about O (module docstring) at
    points (xi, z) relative to O (arrays of one shape): dPsi/dn = (r x n).k on the walls
    and on the still surface z = 0. Units m^2, m."""
    xi = np.asarray(xi, dtype=float)[..., None]
    z = np.asarray(z, dtype=float)[..., None]
    mu, b = _series(depth)
    amp = b / mu
    sh, ch = _sinh_cosh_ratio(mu, xi, 0.5 * length)
    cz, sz = np.cos(mu * z), np.sin(mu * z)
    psi = xi[..., 0] * z[..., 0] + depth * xi[..., 0] + np.sum(amp * sh * cz, axis=-1)
    psi_xi = z[..., 0] + depth + np.sum(amp * mu * ch * cz, axis=-1)
    psi_z = xi[..., 0] - np.sum(amp * mu * sh * sz, axis=-1)
    return psi, psi_xi, psi_z


def stokes_joukowski_inertia(length: float, depth: float, rho: float) -> float:
    """J_G (theory.md eq. (62)): the irrotational liquid's inertia about its centre of mass
    in a tank closed by a lid at the still level (kg m^2/m)."""
    mu, _ = _series(depth)
    half = 0.5 * length
    jo = 2.0 * depth * half**3 / 3.0 + float(np.sum(64.0 * np.tanh(mu * half) / (depth * mu**5)))
    return rho * jo - rho * length * depth * depth**2 / 4.0


# --------------------------------------------------------------------------------------
# The equivalent mechanical model in pitch
# --------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class PitchEMM:
    """Equivalent mechanical model of the liquid for translation and pitch (module docstring;
    theory.md eqs. (60)-(62)). Per unit width; positions relative to the tank's centre of mass
    C in body axes (x along the floor, y up), m; ``*_from_bottom`` above the tank floor.

    liquid_mass m (kg/m); rigid_mass m0 at (rigid_x, rigid_y) with rigid_inertia I0 about
    that point (kg m^2/m; may be negative: it is what is left of J_G once the modal masses
    take their share); modal_masses m_n (kg/m) at (modal_x, modal_heights y_n); omega
    omega_n (rad/s), wavenumbers k_n (1/m), surface_gains (omega_n^2 c_n / g: eta's mode
    amplitude a_n per metre of q_n); centre of mass (gx, gy); irrotational inertia J_G and
    the frozen liquid's I_G about G (kg m^2/m).
    """

    liquid_mass: float
    rigid_mass: float
    rigid_x: float
    rigid_y: float
    rigid_inertia: float
    modal_masses: np.ndarray
    modal_x: float
    modal_heights: np.ndarray
    omega: np.ndarray
    wavenumbers: np.ndarray
    surface_gains: np.ndarray
    gx: float
    gy: float
    irrotational_inertia: float
    solid_inertia: float
    length: float
    depth: float
    cm_y: float

    @property
    def n_modes(self) -> int:
        return int(self.modal_masses.shape[0])

    @property
    def modal_heights_from_bottom(self) -> np.ndarray:
        """y_n above the floor (theory.md eq. (61)), m."""
        return self.modal_heights + self.cm_y

    @property
    def rigid_height_from_bottom(self) -> float:
        return self.rigid_y + self.cm_y

    @property
    def stiffness(self) -> np.ndarray:
        """k_n = m_n omega_n^2 (N/m per m)."""
        return self.modal_masses * self.omega**2

    def elevation(self, q, x) -> np.ndarray:
        """eta (m) at x (m from the left wall) for modal displacements q (n_modes,)."""
        x = np.atleast_1d(np.asarray(x, dtype=float))
        shapes = np.sin(np.outer(x - 0.5 * self.length, self.wavenumbers))
        return shapes @ (self.surface_gains * np.asarray(q, dtype=float))


def pitch_emm(tank, liquid, n_modes: int = 10) -> PitchEMM:
    """The EMM (theory.md eqs. (60)-(62)) of the still liquid ``liquid``
    (:class:`~slosh_fmu.scene.model.Liquid`: fill_depth, rho, gravity) in ``tank``
    (:class:`~slosh_fmu.scene.model.Tank`: length, cm_x, cm_y) with ``n_modes`` antisymmetric
    modes; the modes beyond are rigid.

    Example (the pendulum scene, 0.4 m x 0.15 m of water): m = 60 kg/m, m_1 = 34.1 kg/m
    at 0.015 m above the floor (omega_1 = 7.98 rad/s), m0 = 23.8 kg/m at 0.160 m,
    I0 = 0.273, J_G = 0.569, I_G = 0.9125 kg m^2/m.
    """
    if liquid.gravity <= 0.0:
        raise ParameterError(f"gravity = {liquid.gravity!r} must be > 0 for the modal model "
                             "(no gravity, no sloshing modes); use fidelity 'frozen' or 'sph'")
    if not (isinstance(n_modes, (int, np.integer)) and 1 <= n_modes <= 200):
        raise ParameterError(f"n_modes = {n_modes!r} must be an integer in [1, 200]")
    L, d, rho, g = tank.length, liquid.fill_depth, liquid.rho, liquid.gravity
    m = rho * L * d
    k = mode_wavenumbers(L, n_modes)
    omega = np.sqrt(g * k * np.tanh(k * d))
    mn = modal_masses(m, L, d, n_modes)
    cn = 2.0 * (-1.0) ** np.arange(n_modes) / (0.5 * L * k**2)
    ox = 0.5 * L - tank.cm_x
    gy = 0.5 * d - tank.cm_y
    yn = d - 2.0 / k * np.tanh(0.5 * k * d) - tank.cm_y                  # (61)
    m0 = m - float(mn.sum())
    y0 = (m * gy - float(mn @ yn)) / m0
    jg = stokes_joukowski_inertia(L, d, rho)                               # (62)
    i0 = jg - m0 * (y0 - gy) ** 2 - float(mn @ (yn - gy) ** 2)
    return PitchEMM(m, m0, ox, y0, i0, mn, ox, yn, omega, k, omega**2 * cn / g, ox, gy, jg,
                    m * (L * L + d * d) / 12.0, L, d, tank.cm_y)


def pendulum_frequencies(emm: PitchEMM, tank_mass: float, tank_inertia: float,
                         pivot_height: float, gravity: float = 9.81) -> np.ndarray:
    """Small-amplitude natural frequencies (rad/s, ascending) of the tank hanging from a
    pivot ``pivot_height`` (m) above its centre of mass C, with the EMM liquid.

    Coordinates theta (the tank angle) and q_n. Point masses at s_i = r'_i - (0, R) from
    the pivot; linearised about the hanging rest (needs emm.modal_x = 0):
    T = 1/2 theta'^2 (sum m_i |s_i|^2 + I0 + J_t) + 1/2 sum m_n (q_n'^2 + 2 (R - y_n) theta' q_n'),
    V = 1/2 g theta^2 sum m_i (R - y_i) + g theta sum m_n q_n + 1/2 sum k_n q_n^2,
    the sums over the tank (m_t at C), m0 and the m_n. tank_mass m_t (kg/m), tank_inertia
    J_t about C (kg m^2/m). With the liquid frozen instead, use omega^2 = K/M of the
    single rigid body.
    """
    R = check_positive("pivot_height", pivot_height)
    n = emm.n_modes
    masses = np.concatenate(([tank_mass, emm.rigid_mass], emm.modal_masses))
    xs = np.concatenate(([0.0, emm.rigid_x], np.full(n, emm.modal_x)))
    ys = np.concatenate(([0.0, emm.rigid_y], emm.modal_heights))
    M = np.zeros((n + 1, n + 1))
    K = np.zeros((n + 1, n + 1))
    M[0, 0] = float(masses @ (xs**2 + (ys - R) ** 2)) + emm.rigid_inertia + tank_inertia
    K[0, 0] = gravity * float(masses @ (R - ys))
    M[0, 1:] = M[1:, 0] = emm.modal_masses * (R - emm.modal_heights)
    K[0, 1:] = K[1:, 0] = gravity * emm.modal_masses
    M[1:, 1:] = np.diag(emm.modal_masses)
    K[1:, 1:] = np.diag(emm.stiffness)
    w2 = np.linalg.eigvals(np.linalg.solve(M, K)).real
    return np.sqrt(np.sort(w2))


# --------------------------------------------------------------------------------------
# The modal liquid in the tank frame
# --------------------------------------------------------------------------------------
def _body_accel_x(kin: Kinematics, gravity: float) -> float:
    """g'_x - (A^T a_C)_x: the uniform part of a mode's forcing (body x, m/s^2)."""
    c, s = np.cos(kin.phi), np.sin(kin.phi)
    return -(c * kin.ax + s * kin.ay) - gravity * s


class ModalLiquid:
    """The EMM liquid's state (q_n, q_n'; m, m/s) and its load on the tank.

    ``q`` are the modal masses' displacements along the body x axis relative to the tank;
    the free surface is eta = sum gain_n q_n sin(k_n (x - L/2)). Starts flat and at rest
    relative to the tank (as the SPH lattice does).
    """

    def __init__(self, emm: PitchEMM, gravity: float):
        self.emm = emm
        self.gravity = float(gravity)
        self.q = np.zeros(emm.n_modes)
        self.qd = np.zeros(emm.n_modes)

    # -- dynamics --------------------------------------------------------------------------
    def forcing(self, kin: Kinematics) -> np.ndarray:
        """q_n'' + omega_n^2 q_n = g'_x - a_e,x at (x_n, y_n) (the linearised EMM); array
        fields of ``kin`` (shape (k,)) give shape (k, n_modes)."""
        e = self.emm
        k = Kinematics(*(np.asarray(f, dtype=float)[..., None] for f in kin))
        return (_body_accel_x(k, self.gravity) + k.alpha * e.modal_heights
                + k.omega**2 * e.modal_x)

    def accelerations(self, kin: Kinematics, q=None) -> np.ndarray:
        q = self.q if q is None else q
        return self.forcing(kin) - self.emm.omega**2 * q

    def solution(self, kin: Kinematics, H: float, held, s) -> tuple:
        """The exact solution of the modal ODEs from the current state for the forcing
        fitted over [0, H] (module docstring), at the times ``s`` (array, s): q, q', q''
        of shape (len(s), n_modes)."""
        e = self.emm
        u0 = _body_accel_x(kin, self.gravity)
        uh = _body_accel_x(held(kin, 0.5 * H), self.gravity)
        u1 = _body_accel_x(held(kin, H), self.gravity)
        c2 = 2.0 * (u0 - 2.0 * uh + u1) / (H * H)
        c1 = (u1 - u0) / H - c2 * H
        w0, al = kin.omega, kin.alpha
        f0 = u0 + al * e.modal_heights + w0 * w0 * e.modal_x
        f1 = c1 + 2.0 * w0 * al * e.modal_x
        f2 = c2 + al * al * e.modal_x
        W = e.omega
        W2 = W * W
        qp0 = (f0 - 2.0 * f2 / W2) / W2
        A = self.q - qp0
        B = (self.qd - f1 / W2) / W
        s = np.asarray(s, dtype=float)[:, None]
        cs, sn = np.cos(W * s), np.sin(W * s)
        q = qp0 + (f1 * s + f2 * s * s) / W2 + A * cs + B * sn
        qd = (f1 + 2.0 * f2 * s) / W2 + W * (B * cs - A * sn)
        qdd = 2.0 * f2 / W2 - W2 * (A * cs + B * sn)
        return q, qd, qdd

    def advance(self, kin: Kinematics, H: float, held) -> None:
        q, qd, _ = self.solution(kin, H, held, [H])
        self.q, self.qd = q[0], qd[0]

    # -- load, momentum, energy ---------------------------------------------------------
    def load(self, kin: Kinematics, q=None, qd=None, qdd=None) -> tuple[float, float, float]:
        """The slosh force (inertial) and torque about C of the EMM on the tank (theory.md
        eq. (63)), by Newton-Euler of its masses; q'' from the ODE unless given. With
        ``kin``'s fields arrays of shape (k,), q, q', q'' are (k, n_modes) and the load
        arrays (k,)."""
        e, g = self.emm, self.gravity
        q = self.q if q is None else q
        qd = self.qd if qd is None else qd
        if qdd is None:
            qdd = self.forcing(kin) - e.omega**2 * q
        ax, ay = transport_acceleration(e.rigid_x, e.rigid_y, kin)
        fx, fy, mz = point_load(e.rigid_mass, e.rigid_x, e.rigid_y, ax, ay, kin.phi, g)
        mz = mz - kin.alpha * e.rigid_inertia
        k = Kinematics(*(np.asarray(f, dtype=float)[..., None] for f in kin))
        rx = e.modal_x + q
        ax, ay = transport_acceleration(rx, e.modal_heights, k)
        mfx, mfy, mmz = point_load(e.modal_masses, rx, e.modal_heights, ax + qdd,
                                   ay + 2.0 * k.omega * qd, k.phi, g)
        return fx + np.sum(mfx, axis=-1), fy + np.sum(mfy, axis=-1), mz + np.sum(mmz, axis=-1)

    def momentum(self, kin: Kinematics, q=None, qd=None) -> tuple[float, float]:
        """The liquid's momentum, inertial components (N s/m)."""
        e = self.emm
        q = self.q if q is None else q
        qd = self.qd if qd is None else qd
        vcx, vcy = to_body(kin.phi, kin.vx, kin.vy)
        w = kin.omega
        mn = e.modal_masses
        px = e.rigid_mass * (vcx - w * e.rigid_y) + float(mn @ (vcx - w * e.modal_heights + qd))
        py = e.rigid_mass * (vcy + w * e.rigid_x) + float(mn @ (vcy + w * (e.modal_x + q)))
        px, py = to_inertial(kin.phi, px, py)
        return float(px), float(py)

    def kinetic_energy(self, kin: Kinematics) -> float:
        """1/2 sum m_i |u_i|^2 + 1/2 I0 omega^2 (J/m), inertial frame."""
        e = self.emm
        vcx, vcy = to_body(kin.phi, kin.vx, kin.vy)
        w = kin.omega
        k0 = e.rigid_mass * ((vcx - w * e.rigid_y) ** 2 + (vcy + w * e.rigid_x) ** 2)
        ux = vcx - w * e.modal_heights + self.qd
        uy = vcy + w * (e.modal_x + self.q)
        return 0.5 * (k0 + float(e.modal_masses @ (ux * ux + uy * uy)) + e.rigid_inertia * w * w)

    def step(self, kin: Kinematics, H: float, held) -> tuple[float, float, float]:
        """Advance the state over [t, t + H] with the kinematics ``held(kin, s)`` and
        return the impulse of :meth:`load` over the step divided by H. Force: from the
        momentum change, (P(t) - P(t + H)) / H + m g (exact); torque: Gauss-Legendre
        quadrature of the exact modal solution, 8 + omega_N H points."""
        e = self.emm
        s, w = gauss_nodes(min(200, 8 + int(math.ceil(float(e.omega[-1]) * H))))
        q, qd, qdd = self.solution(kin, H, held, np.append(s * H, H))
        p0 = self.momentum(kin)
        p1 = self.momentum(held(kin, H), q[-1], qd[-1])
        fx = (p0[0] - p1[0]) / H
        fy = (p0[1] - p1[1]) / H - e.liquid_mass * self.gravity
        mz = float(w @ self.load(held(kin, s * H), q[:-1], qd[:-1], qdd[:-1])[2])
        self.q, self.qd = q[-1].copy(), qd[-1].copy()
        return float(fx), float(fy), mz

    # -- the liquid's fields, for a hand-over to SPH ---------------------------------------
    def fields(self, kin: Kinematics, x, y) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Relative velocity (body components, m/s) and pressure (Pa) of the linear
        solution at tank coordinates (x, y) (module docstring): v_r = grad chi +
        omega (grad Psi - k x r), p = rho [F(xi, z) - F(xi, 0) + g_eff (eta - z)],
        F = -chi_t - alpha Psi + (g'_x - a'_Ox) xi, g_eff = g cos(phi) + a'_Oy, so that
        p = 0 on the modal free surface."""
        e, g = self.emm, self.gravity
        rho = e.liquid_mass / (e.length * e.depth)
        xi = np.asarray(x, dtype=float) - 0.5 * e.length
        z = np.asarray(y, dtype=float) - e.depth
        k, d = e.wavenumbers, e.depth
        adot = e.surface_gains * self.qd
        addot = e.surface_gains * self.accelerations(kin)
        den = 1.0 - np.exp(-2.0 * k * d)
        zz = np.minimum(z, 0.0)[..., None]
        ch = (np.exp(k * zz) + np.exp(-k * (zz + 2.0 * d))) / den      # cosh(k(z+d))/sinh(kd)
        sh = (np.exp(k * zz) - np.exp(-k * (zz + 2.0 * d))) / den
        sx, cx = np.sin(k * xi[..., None]), np.cos(k * xi[..., None])
        chi_x = np.sum(adot * cx * ch, axis=-1)
        chi_z = np.sum(adot * sx * sh, axis=-1)
        psi, psi_x, psi_z = rotation_potential(e.length, d, xi, np.minimum(z, 0.0))
        w = kin.omega
        vx = chi_x + w * (psi_x + z)          # k x r = (-z, xi)
        vy = chi_z + w * (psi_z - xi)
        oy = d - e.cm_y
        aox, aoy = transport_acceleration(e.modal_x, oy, kin)
        gxb, gyb = to_body(kin.phi, 0.0, -g)
        eta = self.elevation_at(x)
        chi_t = np.sum(addot / k * sx * ch, axis=-1)
        chi_t0 = np.sum(addot / k * sx * (1.0 / np.tanh(k * d)), axis=-1)
        psi0, _, _ = rotation_potential(e.length, d, xi, np.zeros_like(xi))
        dF = -(chi_t - chi_t0) - kin.alpha * (psi - psi0)
        g_eff = -(gyb - aoy)
        p = rho * (dF + g_eff * (eta - z))
        return vx, vy, p

    def elevation_at(self, x) -> np.ndarray:
        return self.emm.elevation(self.q, np.ravel(x)).reshape(np.shape(x))


class LinearSloshModel(RigidKinematicsModel):
    """Fidelity 'linear': the EMM of linear potential flow in translation and pitch
    (:func:`slosh_fmu.liquid.modal.pitch_emm`, ``n_modes`` modes), integrated exactly over each
    step for the held kinematics; eta from the modal amplitudes at the walls and
    probe_x (elevation above the still level in the body frame, 0 at t0, as SPH's)."""

    name = "linear"

    def __init__(self, setup: SloshSetup, kin0, t0: float = 0.0):
        self.emm = pitch_emm(setup.tank, setup.liquid, setup.n_modes)
        self.liquid = ModalLiquid(self.emm, setup.liquid.gravity)
        self._probes = np.array([0.0, setup.tank.length, setup.probe_x])
        super().__init__(setup, kin0, t0)

    def _load_at(self, kin):
        return self.liquid.load(kin)

    def _step(self, kin, H):
        return self.liquid.step(kin, H, held)

    def _momentum(self):
        return self.liquid.momentum(self.kin)

    def _kinetic_energy(self):
        return self.liquid.kinetic_energy(self.kin)

    def _eta(self):
        return self.emm.elevation(self.liquid.q, self._probes)

    def _own_state(self):
        return (self.liquid.q.copy(), self.liquid.qd.copy())

    def _set_own_state(self, own) -> None:
        self.liquid.q, self.liquid.qd = own[0].copy(), own[1].copy()
