"""Applied loads on the tank (F_E of theory.md eq. (45), the paper's eq. 17).

A load is called as ``load(t) -> (Fx, Fy, Mz)`` (inertial, N/m, N m/m about C).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import check_finite


@dataclass(frozen=True)
class HarmonicPush:
    """F_x = amplitude sin(omega t) (paper case C: F0 sin(pi t))."""

    amplitude: float = 0.0
    omega: float = math.pi

    def __post_init__(self):
        check_finite("push_amplitude", self.amplitude)
        check_finite("push_omega", self.omega)

    def __call__(self, t: float) -> np.ndarray:
        return np.array([self.amplitude * math.sin(self.omega * t), 0.0, 0.0])

    def impulse(self, t: float) -> float:
        """int_0^t F_x dt = F0 (1 - cos omega t) / omega."""
        if self.omega == 0.0:
            return 0.0
        return self.amplitude * (1.0 - math.cos(self.omega * t)) / self.omega

    def force_x(self, t):
        """F_x(t), vectorised (for the linear references)."""
        return self.amplitude * np.sin(self.omega * np.asarray(t, dtype=float))
