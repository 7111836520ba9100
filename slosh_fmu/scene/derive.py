"""The quantities derived from a scene: the SPH solver's configuration."""

from __future__ import annotations

from ..errors import ParameterError
from ..sph import kernels
from ..sph.config import SPHConfig
from ..sph.eos import auto_sound_speed
from .model import Liquid, SPHSettings, Tank


def sph_config(tank: Tank, liquid: Liquid, sph: SPHSettings, max_accel: float = 0.0,
               max_speed: float = 0.0) -> SPHConfig:
    """Derive the solver's :class:`SPHConfig`; c0 from theory.md eq. (10) unless
    ``sph.sound_speed``."""
    info = kernels.kernel_info(sph.kernel)
    h = sph.h_over_dx * sph.dx
    c0 = sph.sound_speed or auto_sound_speed(liquid.gravity, liquid.fill_depth, tank.length,
                                             max_accel, max_speed)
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
