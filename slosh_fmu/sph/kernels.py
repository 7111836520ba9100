"""SPH smoothing kernels in 2D (theory.md §1).

Each kernel is a pair W(r, h), dW/dr(r, h) of numba functions, selected inside the pair
loops by an integer id. The registry :data:`KERNELS` maps the public names to
:class:`KernelInfo` (id and support radius in units of h); :func:`kernel_id` checks a name.

- ``gaussian``: the paper's kernel W = exp(-(r/h)^2) / (pi h^2), truncated at r = 3h,
  shifted so it reaches zero there and renormalised (theory.md §1 allows both):
  W = C (exp(-q^2) - exp(-9)), C = 1 / (pi h^2 (1 - 10 exp(-9))).
- ``wendland-c2``: W = 7/(4 pi h^2) (1 - q/2)^4 (2q + 1), support 2h.
- ``cubic-spline``: the M4 B-spline, 10/(7 pi h^2) normalisation, support 2h (PySPH's
  ``CubicSpline``), for like-for-like comparisons.

The gradient is grad_a W_ab = (r_a - r_b)/r_ab * dW/dr (theory.md §1, sign as corrected there).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba as nb

from ..errors import check_choice

GAUSSIAN = 0
WENDLAND_C2 = 1
CUBIC_SPLINE = 2

_E9 = math.exp(-9.0)
_GAUSS_NORM = 1.0 / (math.pi * (1.0 - 10.0 * _E9))
_WENDLAND_NORM = 7.0 / (4.0 * math.pi)
_CUBIC_NORM = 10.0 / (7.0 * math.pi)


class KernelInfo(NamedTuple):
    """A kernel's integer id (used in the numba kernels) and support radius k (r < k h)."""

    id: int
    support: float


KERNELS = {
    "gaussian": KernelInfo(GAUSSIAN, 3.0),
    "wendland-c2": KernelInfo(WENDLAND_C2, 2.0),
    "cubic-spline": KernelInfo(CUBIC_SPLINE, 2.0),
}


def kernel_info(name: str) -> KernelInfo:
    """Return the :class:`KernelInfo` of ``name``; raise listing the valid names if unknown."""
    check_choice("kernel", name, tuple(KERNELS))
    return KERNELS[name]


@nb.njit(cache=True, inline="always")
def w(kind: int, r: float, h: float) -> float:
    """Kernel value W(r, h) in 1/m^2 (2D), zero outside the support."""
    q = r / h
    inv_h2 = 1.0 / (h * h)
    if kind == GAUSSIAN:
        if q >= 3.0:
            return 0.0
        return _GAUSS_NORM * inv_h2 * (math.exp(-q * q) - _E9)
    elif kind == WENDLAND_C2:
        if q >= 2.0:
            return 0.0
        t = 1.0 - 0.5 * q
        return _WENDLAND_NORM * inv_h2 * t * t * t * t * (2.0 * q + 1.0)
    else:
        if q >= 2.0:
            return 0.0
        if q < 1.0:
            return _CUBIC_NORM * inv_h2 * (1.0 - 1.5 * q * q * (1.0 - 0.5 * q))
        t = 2.0 - q
        return _CUBIC_NORM * inv_h2 * 0.25 * t * t * t


@nb.njit(cache=True, inline="always")
def dwdr(kind: int, r: float, h: float) -> float:
    """Radial derivative dW/dr in 1/m^3 (negative inside the support)."""
    q = r / h
    inv_h3 = 1.0 / (h * h * h)
    if kind == GAUSSIAN:
        if q >= 3.0:
            return 0.0
        return -2.0 * q * _GAUSS_NORM * inv_h3 * math.exp(-q * q)
    elif kind == WENDLAND_C2:
        if q >= 2.0:
            return 0.0
        t = 1.0 - 0.5 * q
        return -5.0 * q * _WENDLAND_NORM * inv_h3 * t * t * t
    else:
        if q >= 2.0:
            return 0.0
        if q < 1.0:
            return _CUBIC_NORM * inv_h3 * (-3.0 * q + 2.25 * q * q)
        t = 2.0 - q
        return -_CUBIC_NORM * inv_h3 * 0.75 * t * t


@nb.njit(cache=True, inline="always")
def w_and_dwdr(kind: int, r: float, h: float):
    """(W, dW/dr) together: one exponential for the Gaussian (the pair loops need both)."""
    q = r / h
    inv_h2 = 1.0 / (h * h)
    if kind == GAUSSIAN:
        if q >= 3.0:
            return 0.0, 0.0
        e = math.exp(-q * q)
        c = _GAUSS_NORM * inv_h2
        return c * (e - _E9), -2.0 * q * c * e / h
    elif kind == WENDLAND_C2:
        if q >= 2.0:
            return 0.0, 0.0
        t = 1.0 - 0.5 * q
        t3 = t * t * t
        c = _WENDLAND_NORM * inv_h2
        return c * t3 * t * (2.0 * q + 1.0), -5.0 * q * c * t3 / h
    else:
        return w(kind, r, h), dwdr(kind, r, h)


@nb.njit(cache=True, inline="always")
def w_and_f(kind: int, r: float, h: float):
    """(W, F) with F = (1/r) dW/dr, the factor of the gradient grad_a W_ab = (r_a - r_b) F
    (theory.md §1). Written without a division by r for the Gaussian and Wendland C2 (the
    symmetric pair loop's inner work); zero outside the support."""
    inv_h = 1.0 / h  # loop-invariant in the pair loops: one multiplication per pair
    q = r * inv_h
    inv_h2 = inv_h * inv_h
    if kind == WENDLAND_C2:
        if q >= 2.0:
            return 0.0, 0.0
        t = 1.0 - 0.5 * q
        t3 = t * t * t
        c = _WENDLAND_NORM * inv_h2
        return c * t3 * t * (2.0 * q + 1.0), -5.0 * c * t3 * inv_h2
    elif kind == GAUSSIAN:
        if q >= 3.0:
            return 0.0, 0.0
        e = math.exp(-q * q)
        c = _GAUSS_NORM * inv_h2
        return c * (e - _E9), -2.0 * c * e * inv_h2
    else:
        if q >= 2.0:
            return 0.0, 0.0
        c = _CUBIC_NORM * inv_h2
        if q < 1.0:
            return c * (1.0 - 1.5 * q * q * (1.0 - 0.5 * q)), c * inv_h2 * (-3.0 + 2.25 * q)
        t = 2.0 - q
        return c * 0.25 * t * t * t, -c * 0.75 * t * t * inv_h / r
