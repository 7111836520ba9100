"""The liquid's viscosity in free decay of tank B's first mode, against linear theory's
viscous damping (docs/liquid.md; benchmarks/liquid_viscous.py runs it at 12 mm over
20 s): the interior's 2 nu k^2 / omega_1 with free-slip walls, plus the Stokes layers on
the floor and the end walls (docs/tld.md (T7)) with no-slip walls."""

import functools
import math

import numpy as np
import pytest
from potential_flow import mode1_amplitude, mode1_velocity
from scipy.optimize import curve_fit

from slosh_fmu.mechanics.frame import Kinematics
from slosh_fmu.mechanics.motion import Rest
from slosh_fmu.scene import Liquid, SPHSettings, Tank, sph_config
from slosh_fmu.simulation.prescribed import advance_motion
from slosh_fmu.sph.solver import SPHSolver
from slosh_fmu.theory.tld import boundary_layer_damping

L, D, NU = 0.96, 0.192, 1e-3
K = math.pi / L
OMEGA = math.sqrt(9.81 * K * math.tanh(K * D))


def _decay(dx, nu, wall, duration, every=0.01):
    """The solver after ``duration`` of free decay from 5 mm of mode 1's velocity field,
    and the mode's amplitude sampled every ``every``."""
    cfg = sph_config(Tank(L, 1.0), Liquid(D, viscosity=1000.0 * nu),
                     SPHSettings.from_dict({"dx": dx, "wall": wall}))
    s = SPHSolver(cfg)
    u, v = mode1_velocity(s.state.x, s.state.y, L, D)
    s.state.vx, s.state.vy = 0.005 * OMEGA * u, 0.005 * OMEGA * v
    s.reframe(Kinematics())
    t, q = [], []
    for i in range(int(round(duration / every)) + 1):
        if i:
            advance_motion(s, i * every, Rest())
        t.append(s.time)
        q.append(mode1_amplitude(s.state, L, D))
    return s, np.array(t), np.array(q)


@functools.lru_cache(maxsize=None)
def _damping_ratio(nu, wall):
    """The fitted damping ratio of 6 s at dx = 24 mm (the inviscid run is the same for
    both walls: test_the_no_slip_mirror_changes_nothing_without_viscosity)."""
    t, q = _decay(0.024, nu, wall if nu > 0.0 else "free-slip", 6.0)[1:]

    def f(t, a, z, w, p):
        return a * np.exp(-z * w * t) * np.sin(w * t + p)
    popt, _ = curve_fit(f, t, q, p0=[np.max(np.abs(q)), 0.002, OMEGA, math.pi / 2], maxfev=20000)
    return popt[1]


def test_the_no_slip_mirror_changes_nothing_without_viscosity():
    """The no-slip image enters the viscous operator alone (theory.md §3): without
    viscosity free-slip and no-slip walls give the same liquid, bit for bit. (With the
    image in the continuity equation too, the inviscid first mode damped at 1.25 % instead
    of 0.14 % at 12 mm.)"""
    a, _, qa = _decay(0.048, 0.0, "free-slip", 0.3)
    b, _, qb = _decay(0.048, 0.0, "no-slip", 0.3)
    np.testing.assert_array_equal(qa, qb)
    for name in ("x", "y", "vx", "vy", "rho"):
        np.testing.assert_array_equal(getattr(a.state, name), getattr(b.state, name))


@pytest.mark.parametrize("wall", ["free-slip", "no-slip"])
def test_viscous_damping_within_a_factor_2_of_linear_theory(wall):
    """nu = 1e-3 m^2/s (the Stokes layer sqrt(2 nu / omega_1) = 22 mm, a spacing at
    dx = 24 mm), 6 s: the damping ratio less the inviscid run's against linear theory's
    viscous damping (interior 0.51 %, layers 2.46 %). The criterion is the factor 2 within
    which a model's boundary-layer damping must land (docs/liquid.md); measured ratios 0.80
    (free-slip) and 0.68 (no-slip), 0.91 and 0.64 at 12 mm over 20 s."""
    theory = 2.0 * NU * K * K / OMEGA
    if wall == "no-slip":
        theory += boundary_layer_damping(L, D, NU)
    ratio = (_damping_ratio(NU, wall) - _damping_ratio(0.0, wall)) / theory
    assert 0.5 < ratio < 2.0, (ratio, theory)
