"""The liquid frozen into the tank: a rigid body moving with it (fidelity 'frozen';
theory.md §7.3).

The liquid keeps its still shape (the rectangle 0 <= x <= L, 0 <= y <= d of tank
coordinates) and moves rigidly with the tank. Its mass m = rho L d, its centre of mass
r'_G = (L/2 - cm_x, d/2 - cm_y) (body frame, relative to the tank's centre of mass C) and
its inertia about G, I_G = m (L^2 + d^2) / 12, are all it needs (per unit width).

Newton-Euler with the transport acceleration of theory.md eq. (17) (the liquid has no
relative motion, so a_abs = a_e = A^T a_C + alpha k x r' - omega^2 r'), reduced to C as
theory.md eqs. (31)-(33) reduce the particles' sums, gives theory.md eq. (64):

    F'_C = m (a'_G - g'),   a'_G = A^T a_C + alpha k x r'_G - omega^2 r'_G
    M_C  = m r'_G x (A^T a_C - g') + alpha I_C,   I_C = I_G + m |r'_G|^2
    F_L  = -A F'_C,   M_L = -M_C                     (on the tank; inertial components)

with g' = A^T (0, -g). At rest F_L = (0, -m g) and M_L = -m g x'_G: the liquid's weight.
The same sums over the SPH particles with zero relative acceleration give this load (the
d'Alembert identity :meth:`~slosh_fmu.sph.solver.SPHSolver.dalembert_load` checks).

The load depends on the tank's acceleration at the same instant (a direct feedthrough);
the FMU evaluates it with the accelerations held from the step's start (see
:class:`slosh_fmu.liquid.contract.SloshModel`; theory.md §7.3, "No direct feedthrough").
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from ..errors import check_finite, check_positive, check_range
from ..mechanics.frame import Kinematics
from .contract import SloshSetup, held
from .reduced import RigidKinematicsModel


@dataclass(frozen=True)
class RigidLiquid:
    """A rigid body of liquid in the tank frame: ``mass`` (kg/m), centre of mass
    (``gx``, ``gy``) relative to C in body axes (m), ``inertia`` about its own centre of
    mass (kg m^2/m)."""

    mass: float
    gx: float
    gy: float
    inertia: float

    def __post_init__(self):
        check_positive("mass", self.mass)
        check_finite("gx", self.gx)
        check_finite("gy", self.gy)
        check_range("inertia", self.inertia, 0.0, math.inf)

    @classmethod
    def from_geometry(cls, length: float, depth: float, cm_x: float, cm_y: float,
                      rho: float) -> "RigidLiquid":
        """The still liquid rectangle L x d of density rho in a tank whose centre of mass
        is (cm_x, cm_y) from the inner bottom-left corner (the FMU's parameters)."""
        L, d = check_positive("tank_length", length), check_positive("fill_depth", depth)
        m = check_positive("rho", rho) * L * d
        return cls(m, 0.5 * L - cm_x, 0.5 * d - cm_y, m * (L * L + d * d) / 12.0)

    @classmethod
    def from_particles(cls, x, y, m, cm_x: float, cm_y: float) -> "RigidLiquid":
        """The rigid body of a particle set (tank coordinates, masses): for checks against
        the SPH sums, which use the particles' own masses and positions."""
        m = np.asarray(m, dtype=float)
        mt = float(m.sum())
        gx = float(np.sum(m * x)) / mt
        gy = float(np.sum(m * y)) / mt
        ig = float(np.sum(m * ((x - gx) ** 2 + (y - gy) ** 2)))
        return cls(mt, gx - cm_x, gy - cm_y, ig)

    @property
    def inertia_c(self) -> float:
        """I_C = I_G + m |r'_G|^2 (kg m^2/m)."""
        return self.inertia + self.mass * (self.gx * self.gx + self.gy * self.gy)


def _body(phi, vx, vy):
    """A(phi)^T (vx, vy), arrays allowed."""
    c, s = np.cos(phi), np.sin(phi)
    return c * vx + s * vy, -s * vx + c * vy


def _inertial(phi, vx, vy):
    """A(phi) (vx, vy), arrays allowed."""
    c, s = np.cos(phi), np.sin(phi)
    return c * vx - s * vy, s * vx + c * vy


def point_load(m, rx, ry, ax, ay, phi, gravity: float):
    """The load (F_L x, F_L y inertial; M_L about C) on the tank of a point mass m at body
    position r' = (rx, ry) relative to C whose absolute acceleration, body components, is
    (ax, ay), the tank at angle phi: F_L = -A m (a - g'), M_L = -m r' x (a - g') (theory.md
    eq. (63)). Arrays broadcast."""
    gxb, gyb = -gravity * np.sin(phi), -gravity * np.cos(phi)
    fx, fy = m * (ax - gxb), m * (ay - gyb)
    lx, ly = _inertial(phi, -fx, -fy)
    return lx, ly, -(rx * fy - ry * fx)


def transport_acceleration(rx, ry, kin: Kinematics):
    """a_e = A^T a_C + alpha k x r' - omega^2 r' at body position r' (theory.md eq. (17)),
    body components. ``kin``'s fields and r' may be arrays that broadcast."""
    acx, acy = _body(kin.phi, kin.ax, kin.ay)
    w2 = kin.omega * kin.omega
    return acx - kin.alpha * ry - w2 * rx, acy + kin.alpha * rx - w2 * ry


def rigid_load(body: RigidLiquid, kin: Kinematics, gravity: float) -> tuple[float, float, float]:
    """Slosh force and torque of the frozen liquid on the tank (module docstring):
    (F_L x, F_L y) inertial components (N/m), M_L about C (N m/m). ``kin``'s fields may
    be arrays (several instants at once)."""
    ax, ay = transport_acceleration(body.gx, body.gy, kin)
    fx, fy, mz = point_load(body.mass, body.gx, body.gy, ax, ay, kin.phi, gravity)
    return fx, fy, mz - kin.alpha * body.inertia


def rigid_momentum(body: RigidLiquid, kin: Kinematics) -> tuple[float, float]:
    """The liquid's momentum m v_G, inertial components (N s/m)."""
    ux, uy = _inertial(kin.phi, -kin.omega * body.gy, kin.omega * body.gx)
    return body.mass * (kin.vx + ux), body.mass * (kin.vy + uy)


def rigid_kinetic_energy(body: RigidLiquid, kin: Kinematics) -> float:
    """1/2 m |v_G|^2 + 1/2 I_G omega^2 (J/m)."""
    px, py = rigid_momentum(body, kin)
    return 0.5 * (px * px + py * py) / body.mass + 0.5 * body.inertia * kin.omega ** 2


@functools.lru_cache(maxsize=64)
def gauss_nodes(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre nodes and weights on [0, 1] (n points: exact for degree 2n - 1)."""
    x, w = np.polynomial.legendre.leggauss(int(n))
    return 0.5 * (x + 1.0), 0.5 * w


def mean_rigid_load(body: RigidLiquid, kin: Kinematics, H: float, gravity: float,
                    held) -> tuple[float, float, float]:
    """Impulse of :func:`rigid_load` over [t, t + H] divided by H, with the tank's
    kinematics ``held(kin, s)`` (accelerations held): the force from the momentum change,
    (m v_G(t) - m v_G(t + H)) / H + m g, g = (0, -g) (exact); the torque by 8-point
    Gauss-Legendre quadrature (its integrand is smooth in s: cos and sin of the quadratic
    phi(s)); theory.md eq. (65)."""
    p0 = rigid_momentum(body, kin)
    p1 = rigid_momentum(body, held(kin, H))
    fx = (p0[0] - p1[0]) / H
    fy = (p0[1] - p1[1]) / H - body.mass * gravity
    s, w = gauss_nodes(8)
    mz = float(w @ rigid_load(body, held(kin, s * H), gravity)[2])
    return float(fx), float(fy), mz


class FrozenSloshModel(RigidKinematicsModel):
    """Fidelity 'frozen': the liquid as a rigid body (:mod:`slosh_fmu.liquid.frozen`), from the
    tank and liquid geometry; eta = 0."""

    name = "frozen"

    def __init__(self, setup: SloshSetup, kin0, t0: float = 0.0):
        t, liq = setup.tank, setup.liquid
        self.body = RigidLiquid.from_geometry(t.length, liq.fill_depth, t.cm_x, t.cm_y, liq.rho)
        super().__init__(setup, kin0, t0)

    def _load_at(self, kin):
        return rigid_load(self.body, kin, self.gravity)

    def _step(self, kin, H):
        return mean_rigid_load(self.body, kin, H, self.gravity, held)

    def _momentum(self):
        return rigid_momentum(self.body, self.kin)

    def _kinetic_energy(self):
        return rigid_kinetic_energy(self.body, self.kin)

    def _eta(self):
        return (0.0, 0.0, 0.0)
