"""References a run is set beside: linear potential flow for prescribed sway
(theory.md eqs. (53)-(55)) and the coupled references (theory.md eqs. (57), (59)).

The linear tank uses the SPH liquid's actual mass (the hydrostatic lattice is 0.5 %
denser than rho0 on average at c0 = 10 sqrt(g d)), so the comparison is like for like.
"""

from __future__ import annotations

import numpy as np

from ..mechanics.loads import HarmonicPush
from ..mechanics.motion import Rest, SwayCosine, SwaySine
from ..theory import linear


def linear_tank_for(scene, liquid_mass: float | None = None, n_modes: int = 20) -> linear.LinearTank:
    L, d = scene.tank.length, scene.liquid.fill_depth
    rho = scene.liquid.rho if liquid_mass is None else liquid_mass / (L * d)
    return linear.LinearTank(L, d, rho=rho, gravity=scene.liquid.gravity, n_modes=n_modes)


def sway_reference(scene, motion, t, liquid_mass=None, probe_x=()):
    """The linear response to the scene's horizontal motion at times ``t``, or None if
    the motion is not a horizontal sway."""
    tank = linear_tank_for(scene, liquid_mass)
    t = np.asarray(t, dtype=float)
    if isinstance(motion, SwayCosine):
        return linear.sway_one_minus_cos(tank, t, motion.amplitude, motion.omega, probe_x=probe_x)
    if isinstance(motion, SwaySine):
        return linear.sway_sine(tank, t, motion.amplitude, motion.omega, probe_x=probe_x)
    if isinstance(motion, Rest):
        return None
    kin = motion.kinematics(0.0)
    if kin.phi == 0.0 and kin.omega == 0.0 and hasattr(motion, "accel_x"):
        return linear.sway_response(tank, t, lambda s: motion.kinematics(float(s)).ax, probe_x=probe_x)
    return None


def surface_line(scene, motion, time: float, liquid_mass=None, n_points=97):
    """The linear-theory free surface (x, y) at ``time`` for plots, or None."""
    xs = np.linspace(0.0, scene.tank.length, n_points)
    ref = sway_reference(scene, motion, np.array([0.0, time]), liquid_mass, probe_x=xs)
    if ref is None:
        return None
    return xs, scene.liquid.fill_depth + ref.eta_probe[-1]


def coupled_references(scene, t, liquid_mass: float, n_modes: int = 20) -> dict:
    """For a tank on a frictionless floor pushed by F0 sin(omega t): the fully filled
    model (liquid moving rigidly, x'' = F/(m + m_liq)) and the linear equivalent
    mechanical model (theory.md eqs. (59), (57)), at times ``t``. Keys x_rigid, vx_rigid, x_linear,
    vx_linear (m, m/s)."""
    body = scene.body
    push = HarmonicPush(body.push_amplitude, body.push_omega)
    m = float(body.mass)
    t = np.asarray(t, dtype=float)
    rigid = linear.rigid_sine_response(m + liquid_mass, t, push.amplitude, push.omega)
    emm = linear.coupled_emm(linear_tank_for(scene, liquid_mass, n_modes), m, t, push.force_x)
    return {"x_rigid": rigid.x, "vx_rigid": rigid.vx, "x_linear": emm.x, "vx_linear": emm.vx}
