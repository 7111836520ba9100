"""Prescribed tank motions: the tank's kinematics as functions of time.

A motion is any object with ``kinematics(t) -> Kinematics``, ``max_accel`` and ``max_speed``
(the largest |a_C| and |v_C| it reaches) and ``moves`` (whether the tank moves at all): the
automatic sound speed's terms (theory.md eqs. (10), (78)). Built in:

- :class:`Rest`;
- :class:`SwayCosine`: s = s0 (1 - cos Omega t), paper case A (theory.md §9);
- :class:`SwaySine`: x = D sin(omega t), paper case B;
- :class:`RampedAcceleration`: a constant horizontal acceleration reached smoothly;
- :class:`RampedPitch`: the tank pitched slowly about its centre of mass to a fixed angle;
- :class:`RampedSpin`: spin-up about the centre of mass to a constant rate;
- :class:`Prescribed`: any user functions of time for position, velocity, acceleration.

``MOTIONS`` maps the scene names to the classes; :func:`make_motion` checks the name.

The built-in motions' formulas are numba functions (:func:`motion_kinematics`, selected by
an integer kind and a parameter array, :meth:`jit_spec`): ``kinematics(t)`` calls them from
Python, and the solver's multi-step path
(:meth:`slosh_fmu.sph.solver.SPHSolver.advance_prescribed`) calls the same compiled code for
every step of a batch, so both paths see the same kinematics bit for bit. :class:`Prescribed`
(Python callables) has no such spec and is stepped one step at a time.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Callable

import numba as nb
import numpy as np

from ..errors import ParameterError, check_choice, check_finite, check_positive
from .frame import Kinematics


@nb.njit(cache=True)
def smooth_ramp(t: float, ramp_time: float) -> tuple[float, float, float]:
    """S(t/T) = s - sin(2 pi s)/(2 pi) for s < 1, else 1, with its two time derivatives.

    S rises from 0 to 1 with zero slope at both ends, so the driven quantity starts and
    stops without a jerk.
    """
    if ramp_time <= 0.0 or t >= ramp_time:
        return 1.0, 0.0, 0.0
    if t <= 0.0:
        return 0.0, 0.0, 0.0
    s = t / ramp_time
    k = 2.0 * math.pi
    value = s - math.sin(k * s) / k
    rate = (1.0 - math.cos(k * s)) / ramp_time
    accel = k * math.sin(k * s) / ramp_time**2
    return value, rate, accel


@nb.njit(cache=True)
def _ramp_integral(t: float, ramp_time: float) -> tuple[float, float]:
    """The first and second time integrals of S (see :func:`smooth_ramp`) from 0 to t."""
    T = ramp_time
    k = 2.0 * math.pi
    if T <= 0.0:
        return t, 0.5 * t * t
    tt = min(t, T)
    s = tt / T
    i1 = T * (0.5 * s * s + (math.cos(k * s) - 1.0) / k**2)
    i2 = T * T * (s**3 / 6.0 + (math.sin(k * s) / k - s) / k**2)
    if t > T:
        i1_T = T * 0.5
        i2_T = T * T * (1.0 / 6.0 - 1.0 / k**2)
        dt = t - T
        return i1_T + dt, i2_T + i1_T * dt + 0.5 * dt * dt
    return i1, i2


#: integer kinds of :func:`motion_kinematics` (see each class's ``jit_spec``; HELD: the
#: kinematics of a co-simulation step, :func:`held_spec`)
REST, SWAY_COSINE, SWAY_SINE, RAMPED_ACCELERATION, RAMPED_PITCH, RAMPED_SPIN, HELD = range(7)


@nb.njit(cache=True)
def motion_kinematics(kind, p, t):
    """The built-in motions' kinematics at time ``t`` as the 9 values of
    :class:`~slosh_fmu.mechanics.frame.Kinematics` (x, y, phi, vx, vy, omega, ax, ay, alpha);
    ``kind`` one of the integer kinds above, ``p`` the motion's parameters (``jit_spec``)."""
    z = 0.0
    if kind == SWAY_COSINE:  # s = s0 (1 - cos W t)
        s0 = p[0]
        w = p[1]
        return (s0 * (1.0 - math.cos(w * t)), z, z, s0 * w * math.sin(w * t), z, z,
                s0 * w * w * math.cos(w * t), z, z)
    if kind == SWAY_SINE:  # x = D sin(w t)
        d = p[0]
        w = p[1]
        return (d * math.sin(w * t), z, z, d * w * math.cos(w * t), z, z,
                -d * w * w * math.sin(w * t), z, z)
    if kind == RAMPED_ACCELERATION:
        a = p[0]
        s, _, _ = smooth_ramp(t, p[1])
        i1, i2 = _ramp_integral(t, p[1])
        return (a * i2, z, z, a * i1, z, z, a * s, z, z)
    if kind == RAMPED_PITCH:
        a = p[0]
        s, ds, dds = smooth_ramp(t, p[1])
        return (z, z, a * s, z, z, a * ds, z, z, a * dds)
    if kind == RAMPED_SPIN:
        r = p[0]
        s, ds, _ = smooth_ramp(t, p[1])
        i1, _ = _ramp_integral(t, p[1])
        return (z, z, r * i1, z, z, r * s, z, z, r * ds)
    if kind == HELD:  # the kinematics p[1:] at t = p[0], accelerations held (theory.md eq. (69))
        s = t - p[0]
        h = 0.5 * s * s
        return (p[1] + p[4] * s + p[7] * h, p[2] + p[5] * s + p[8] * h,
                p[3] + p[6] * s + p[9] * h, p[4] + p[7] * s, p[5] + p[8] * s,
                p[6] + p[9] * s, p[7], p[8], p[9])
    return (z, z, z, z, z, z, z, z, z)


def held_spec(kin, t0: float) -> tuple[int, tuple]:
    """The (kind, parameters) of :func:`motion_kinematics` for the kinematics ``kin`` at
    ``t0`` with its accelerations held: at t the same numbers, in the same operations, as
    :func:`slosh_fmu.liquid.contract.held` (kin, t - t0)."""
    return HELD, (float(t0),) + tuple(float(v) for v in kin)


class _JitMotion:
    """Mixin of the built-in motions: ``kinematics(t)`` by :func:`motion_kinematics` with
    the parameters of ``jit_spec()`` (as a float64 array, made once); the tank moves."""

    moves = True

    @functools.cached_property
    def _jit_params(self) -> np.ndarray:
        return np.array(self.jit_spec()[1], dtype=np.float64)

    def kinematics(self, t: float) -> Kinematics:
        return Kinematics(*motion_kinematics(self.jit_spec()[0], self._jit_params, float(t)))


@dataclass(frozen=True)
class Rest:
    """The tank at rest at the origin."""

    max_accel: float = 0.0
    max_speed: float = 0.0
    moves = False

    def kinematics(self, t: float) -> Kinematics:
        return Kinematics()

    def jit_spec(self) -> tuple[int, tuple]:
        """(kind, parameters) of :func:`motion_kinematics`."""
        return REST, ()


@dataclass(frozen=True)
class SwayCosine(_JitMotion):
    """s(t) = s0 (1 - cos Omega t) along x (paper case A, theory.md §9)."""

    amplitude: float
    omega: float

    @property
    def max_accel(self) -> float:
        return abs(self.amplitude) * self.omega**2

    @property
    def max_speed(self) -> float:
        return abs(self.amplitude) * self.omega

    def jit_spec(self) -> tuple[int, tuple]:
        return SWAY_COSINE, (self.amplitude, self.omega)

    def accel(self, t):
        """s''(t), vectorised over numpy arrays (for the linear references)."""
        return self.amplitude * self.omega**2 * np.cos(self.omega * np.asarray(t))


@dataclass(frozen=True)
class SwaySine(_JitMotion):
    """x(t) = D sin(omega t) along x (paper case B, theory.md §9); starts with vx = D omega."""

    amplitude: float
    omega: float

    @property
    def max_accel(self) -> float:
        return abs(self.amplitude) * self.omega**2

    @property
    def max_speed(self) -> float:
        return abs(self.amplitude) * self.omega

    def jit_spec(self) -> tuple[int, tuple]:
        return SWAY_SINE, (self.amplitude, self.omega)

    def accel(self, t):
        return -self.amplitude * self.omega**2 * np.sin(self.omega * np.asarray(t))


@dataclass(frozen=True)
class RampedAcceleration(_JitMotion):
    """a_x(t) = accel * S(t / ramp_time): a constant horizontal acceleration reached smoothly."""

    accel_x: float
    ramp_time: float

    @property
    def max_accel(self) -> float:
        return abs(self.accel_x)

    @property
    def max_speed(self) -> float:
        """0: the frame's uniform speed does not move the liquid relative to the tank (its acceleration does, through max_accel)."""
        return 0.0

    def jit_spec(self) -> tuple[int, tuple]:
        return RAMPED_ACCELERATION, (self.accel_x, self.ramp_time)


@dataclass(frozen=True)
class RampedPitch(_JitMotion):
    """phi(t) = angle * S(t / ramp_time): the tank pitched slowly about its centre of mass."""

    angle: float
    ramp_time: float

    @property
    def max_accel(self) -> float:
        return 0.0

    @property
    def max_speed(self) -> float:
        """0: a rotation: the liquid's speed relative to the tank is covered by the run-up term."""
        return 0.0

    def jit_spec(self) -> tuple[int, tuple]:
        return RAMPED_PITCH, (self.angle, self.ramp_time)


@dataclass(frozen=True)
class RampedSpin(_JitMotion):
    """omega(t) = rate * S(t / ramp_time): spin-up about the centre of mass."""

    rate: float
    ramp_time: float

    @property
    def max_accel(self) -> float:
        return 0.0

    @property
    def max_speed(self) -> float:
        """0: a rotation: the liquid's speed relative to the tank is covered by the run-up term."""
        return 0.0

    def jit_spec(self) -> tuple[int, tuple]:
        return RAMPED_SPIN, (self.rate, self.ramp_time)


@dataclass(frozen=True)
class Prescribed:
    """Any motion: ``position(t)``, ``velocity(t)``, ``acceleration(t)`` each return
    (x, y, phi), (vx, vy, omega), (ax, ay, alpha)."""

    position: Callable[[float], tuple]
    velocity: Callable[[float], tuple]
    acceleration: Callable[[float], tuple]
    max_accel: float = 0.0
    max_speed: float = 0.0
    moves = True

    def kinematics(self, t: float) -> Kinematics:
        return Kinematics(*self.position(t), *self.velocity(t), *self.acceleration(t))

    def jit_spec(self) -> None:
        """None: user callables, stepped one step at a time."""
        return None


MOTIONS = {
    "rest": Rest,
    "sway-cosine": SwayCosine,
    "sway-sine": SwaySine,
    "ramped-acceleration": RampedAcceleration,
    "ramped-pitch": RampedPitch,
    "ramped-spin": RampedSpin,
}


def make_motion(kind: str, **params):
    """Build a built-in motion by scene name; the error lists valid names and parameters."""
    check_choice("motion.kind", kind, tuple(MOTIONS))
    cls = MOTIONS[kind]
    fields = tuple(cls.__dataclass_fields__)
    unknown = sorted(set(params) - set(fields))
    if unknown:
        raise ParameterError(f"motion '{kind}' has no parameter(s) {unknown}; its parameters are {list(fields)}")
    for name, value in params.items():
        check_finite(f"motion.{name}", value)
    if "omega" in params:
        check_positive("motion.omega", params["omega"])
    try:
        return cls(**params)
    except TypeError as exc:  # a missing required parameter
        raise ParameterError(f"motion '{kind}': {exc}; its parameters are {list(fields)}") from None
