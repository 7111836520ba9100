"""Everything the SPH solver needs, derived from a scene in one place
(:func:`slosh_fmu.scene.derive.sph_config`)."""

from __future__ import annotations

from dataclasses import dataclass

from .eos import GAMMA
from .schemes import Scheme, scheme_info


@dataclass(frozen=True)
class SPHConfig:
    """Everything the SPH solver needs, derived in one place from a scene (theory.md §1-§3).

    Lengths in m; ``nx, ny`` the particle lattice (columns, rows) that fills the liquid
    rectangle exactly: the spacings ``dx_x = L/nx``, ``dx_y = d/ny`` with
    ``nx = round(L/dx)``, ``ny = round(d/dx)``, so the still level is the fill depth
    (tank B at dx = 0.01 m: 96 x 19 particles, dx_y = 10.1 mm; theory.md eq. (14)).
    """

    length: float
    height: float
    fill_depth: float
    cm_x: float
    cm_y: float
    rho0: float
    viscosity: float
    gravity: float
    dx: float
    nx: int
    ny: int
    kernel: str
    kernel_id: int
    h: float
    support_radius: float
    c0: float
    dt: float
    cfl: float
    force_factor: float
    xsph: float
    artificial_viscosity: float
    delta_sph: float
    noslip: bool
    density_error_limit: float
    wall_pressure: str = "ghost"
    scheme: str = "standard"
    riemann_limiter: float = 3.0
    shifting: float = 1.0
    viscous_term: str = "strain-rate"

    @property
    def scheme_info(self) -> Scheme:
        return scheme_info(self.scheme)

    @property
    def dx_x(self) -> float:
        return self.length / self.nx

    @property
    def dx_y(self) -> float:
        return self.fill_depth / self.ny

    @property
    def p0(self) -> float:
        """Tait's P0 = rho0 c0^2 / gamma (theory.md eq. (9), the paper's eq. 12)."""
        return self.rho0 * self.c0**2 / GAMMA
