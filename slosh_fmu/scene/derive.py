"""The quantities derived from a scene: the SPH solver's configuration."""

from __future__ import annotations

import math

from ..errors import ParameterError
from ..sph import kernels
from ..sph.config import SPHConfig
from ..sph.eos import auto_sound_speed
from .model import Liquid, SPHSettings, Tank


def sph_config(tank: Tank, liquid: Liquid, sph: SPHSettings, max_accel: float = 0.0,
               max_speed: float = 0.0, moving: bool | None = None) -> SPHConfig:
    """Derive the solver's :class:`SPHConfig`; c0 from theory.md eqs. (10), (78) unless
    ``sph.sound_speed``: the tank's largest acceleration ``max_accel`` and speed
    ``max_speed``, and, when the tank is ``moving`` (None: when either is > 0), the run-up
    over the tank's height."""
    info = kernels.kernel_info(sph.kernel)
    h = sph.h_over_dx * sph.dx
    if moving is None:
        moving = max_accel > 0.0 or max_speed > 0.0
    c0 = sph.sound_speed or auto_sound_speed(liquid.gravity, liquid.fill_depth, tank.length,
                                             max_accel, max_speed,
                                             tank.height if moving else 0.0)
    if c0 <= 0.0:
        raise ParameterError("sph.sound_speed: automatic c0 is 0 (no gravity, no motion); "
                             "give sph.sound_speed > 0")
    return SPHConfig(
        length=tank.length, height=tank.height, fill_depth=liquid.fill_depth,
        cm_x=tank.cm_x, cm_y=tank.cm_y, rho0=liquid.rho, viscosity=liquid.viscosity,
        gravity=liquid.gravity, dx=sph.dx, nx=max(int(round(tank.length / sph.dx)), 1),
        ny=max(int(round(liquid.fill_depth / sph.dx)), 1), kernel=sph.kernel,
        kernel_id=info.id, h=h, support_radius=info.support * h, c0=c0, dt=sph.dt,
        cfl=sph.cfl, force_factor=sph.force_factor, xsph=sph.xsph,
        artificial_viscosity=sph.artificial_viscosity, delta_sph=sph.delta_sph,
        noslip=sph.wall == "no-slip", density_error_limit=sph.density_error_limit,
        wall_pressure=sph.wall_pressure, scheme=sph.scheme, riemann_limiter=sph.riemann_limiter,
        shifting=sph.shifting, viscous_term=sph.viscous_term)


def liquid_mass(scene) -> float:
    """The liquid's mass rho0 L d (kg per unit width)."""
    return scene.liquid.rho * scene.tank.length * scene.liquid.fill_depth


def max_tank_acceleration(scene) -> float:
    """The tank's largest rigid acceleration a coupled scene's push gives,
    |F0| / (m + m_liquid) (m/s^2; 0 for a prescribed-motion scene): the automatic sound
    speed's acceleration term."""
    if scene.body is None:
        return 0.0
    return abs(scene.body.push_amplitude) / (scene.body.mass + liquid_mass(scene))


def max_tank_speed(scene) -> float:
    """The tank's largest speed a coupled scene gives (m/s; 0 for a prescribed-motion
    scene): its initial speed plus that of the tank and liquid as one rigid mass under the
    push from rest, max |F0 (1 - cos w t) / (M w)| = 2 |F0| / (M w), M = m + m_liquid
    (w = 0: sin(0 t) = 0, no push)."""
    if scene.body is None:
        return 0.0
    b = scene.body
    v0 = math.hypot(b.vx0, b.vy0)
    if b.push_omega <= 0.0:
        return v0
    return v0 + 2.0 * abs(b.push_amplitude) / ((b.mass + liquid_mass(scene)) * b.push_omega)


def sound_speed_terms(scene, motion=None) -> dict:
    """The automatic sound speed's motion terms of ``scene`` as keyword arguments of
    :func:`sph_config`: a coupled scene's push (:func:`max_tank_acceleration`,
    :func:`max_tank_speed`; its tank moves), else the prescribed ``motion``'s ``max_accel``,
    ``max_speed`` and ``moves``."""
    if scene.body is not None:
        return dict(max_accel=max_tank_acceleration(scene), max_speed=max_tank_speed(scene),
                    moving=True)
    return dict(max_accel=motion.max_accel, max_speed=getattr(motion, "max_speed", 0.0),
                moving=getattr(motion, "moves", True))
