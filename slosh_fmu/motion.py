"""Prescribed tank motions: the tank's kinematics as functions of time (issue 2).

A motion is any object with ``kinematics(t) -> Kinematics`` and ``max_accel`` (the largest
|a_C| it reaches, used for the automatic sound speed, SPEC §2). Built in:

- :class:`Rest`;
- :class:`SwayCosine`: s = s0 (1 - cos Omega t), paper case A (SPEC §7);
- :class:`SwaySine`: x = D sin(omega t), paper case B;
- :class:`RampedAcceleration`: a constant horizontal acceleration reached smoothly;
- :class:`RampedPitch`: the tank pitched slowly about its centre of mass to a fixed angle;
- :class:`RampedSpin`: spin-up about the centre of mass to a constant rate;
- :class:`Prescribed`: any user functions of time for position, velocity, acceleration.

``MOTIONS`` maps the scene names to the classes; :func:`make_motion` checks the name.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

from .errors import ParameterError, check_choice, check_finite, check_positive
from .frame import Kinematics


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


@dataclass(frozen=True)
class Rest:
    """The tank at rest at the origin."""

    max_accel: float = 0.0

    def kinematics(self, t: float) -> Kinematics:
        return Kinematics()


@dataclass(frozen=True)
class SwayCosine:
    """s(t) = s0 (1 - cos Omega t) along x (paper case A, SPEC §7)."""

    amplitude: float
    omega: float

    @property
    def max_accel(self) -> float:
        return abs(self.amplitude) * self.omega**2

    def kinematics(self, t: float) -> Kinematics:
        s0, w = self.amplitude, self.omega
        return Kinematics(x=s0 * (1.0 - math.cos(w * t)), vx=s0 * w * math.sin(w * t),
                          ax=s0 * w * w * math.cos(w * t))

    def accel(self, t):
        """s''(t), vectorised over numpy arrays (for the linear references)."""
        import numpy as np
        return self.amplitude * self.omega**2 * np.cos(self.omega * np.asarray(t))


@dataclass(frozen=True)
class SwaySine:
    """x(t) = D sin(omega t) along x (paper case B, SPEC §7); starts with vx = D omega."""

    amplitude: float
    omega: float

    @property
    def max_accel(self) -> float:
        return abs(self.amplitude) * self.omega**2

    def kinematics(self, t: float) -> Kinematics:
        d, w = self.amplitude, self.omega
        return Kinematics(x=d * math.sin(w * t), vx=d * w * math.cos(w * t),
                          ax=-d * w * w * math.sin(w * t))

    def accel(self, t):
        import numpy as np
        return -self.amplitude * self.omega**2 * np.sin(self.omega * np.asarray(t))


@dataclass(frozen=True)
class RampedAcceleration:
    """a_x(t) = accel * S(t / ramp_time): a constant horizontal acceleration reached smoothly."""

    accel_x: float
    ramp_time: float

    @property
    def max_accel(self) -> float:
        return abs(self.accel_x)

    def kinematics(self, t: float) -> Kinematics:
        s, _, _ = smooth_ramp(t, self.ramp_time)
        i1, i2 = _ramp_integral(t, self.ramp_time)
        return Kinematics(x=self.accel_x * i2, vx=self.accel_x * i1, ax=self.accel_x * s)


@dataclass(frozen=True)
class RampedPitch:
    """phi(t) = angle * S(t / ramp_time): the tank pitched slowly about its centre of mass."""

    angle: float
    ramp_time: float

    @property
    def max_accel(self) -> float:
        return 0.0

    def kinematics(self, t: float) -> Kinematics:
        s, ds, dds = smooth_ramp(t, self.ramp_time)
        return Kinematics(phi=self.angle * s, omega=self.angle * ds, alpha=self.angle * dds)


@dataclass(frozen=True)
class RampedSpin:
    """omega(t) = rate * S(t / ramp_time): spin-up about the centre of mass."""

    rate: float
    ramp_time: float

    @property
    def max_accel(self) -> float:
        return 0.0

    def kinematics(self, t: float) -> Kinematics:
        s, ds, _ = smooth_ramp(t, self.ramp_time)
        i1, _ = _ramp_integral(t, self.ramp_time)
        return Kinematics(phi=self.rate * i1, omega=self.rate * s, alpha=self.rate * ds)


@dataclass(frozen=True)
class Prescribed:
    """Any motion: ``position(t)``, ``velocity(t)``, ``acceleration(t)`` each return
    (x, y, phi), (vx, vy, omega), (ax, ay, alpha)."""

    position: Callable[[float], tuple]
    velocity: Callable[[float], tuple]
    acceleration: Callable[[float], tuple]
    max_accel: float = 0.0

    def kinematics(self, t: float) -> Kinematics:
        return Kinematics(*self.position(t), *self.velocity(t), *self.acceleration(t))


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
