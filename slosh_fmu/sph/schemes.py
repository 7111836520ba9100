"""The SPH schemes selectable by name: ``[sph] scheme`` (docs/liquid.md).

A scheme fixes which terms the pair loops of :mod:`slosh_fmu.sph.pair_loop` compute besides
theory.md §1's pressure and continuity terms; the coefficients stay in their own ``[sph]`` keys
(``artificial_viscosity``, ``delta_sph``, ``riemann_limiter``, ``shifting``, ``xsph``).

- ``standard``: theory.md §1's pair terms; Monaghan's artificial viscosity (alpha) and
  density diffusion with the hydrostatic part of the density difference removed
  (Molteni & Colagrossi 2009, Fourtakas et al. 2019) when their coefficients are > 0.
- ``delta-sph``: the density diffusion of Antuono et al. (2010, 2012): the linear part of
  the density difference removed with the renormalised density gradient
  <grad rho>^L_a = sum_b (rho_b - rho_a) L_a grad_a W_ab V_b,
  L_a = [sum_b r_ba (x) grad_a W_ab V_b]^-1 (Randles & Libersky), one extra pair pass.
- ``delta-plus``: ``delta-sph`` with the particle shifting of Sun et al. (2017):
  dr_a = -4 h U_max dt sum_b [1 + R (W_ab / W(dx))^4] grad_a W_ab V_b (R = 0.2, the
  coefficient ``shifting`` scales it), normal component removed near the free surface
  (0.4 <= lambda_a <= 0.75, lambda_a the smallest eigenvalue of L_a^-1) and none at the
  surface (lambda_a < 0.4).
- ``riemann``: the Riemann-solver WCSPH of Zhang, Hu & Adams (2017) as SPHinXsys does it:
  the pair's pressure P* = (p_a + p_b)/2 + beta rho0 c0 (u_L - u_R)/2 in the momentum
  equation, with the low-dissipation limiter beta = min(eta max(u_L - u_R, 0)/c0, 1)
  (eta = ``riemann_limiter``, 3 in the paper), and the velocity U* = (u_L + u_R)/2 +
  (p_a - p_b)/(2 rho0 c0) in the continuity equation (its dissipative part acts on the
  pressure difference less its hydrostatic part).

Every scheme takes the hydrostatic part of the density (or pressure) difference from the
apparent gravity g' - a_e of the tank frame (theory.md §2), and with ``wall_pressure = "field"``
compares a fluid particle with a plain mirror ghost through the ghost's parent continued
hydrostatically, so that a still liquid has no diffusive flux at the walls.

``viscous_term`` chooses the operator of the liquid's physical viscosity (``liquid.
viscosity`` > 0): ``strain-rate`` (theory.md eqs. (7)-(8), two passes) or ``laplacian``
(Morris, Fox & Zhu 1997: a_a += sum_b m_b 2 mu (r_ab . grad_a W_ab) v_ab /
(rho_a rho_b (r_ab^2 + 0.01 h^2)), one pass); the mirror ghosts make the walls free-slip
or no-slip (``wall``).
"""

from __future__ import annotations

from typing import NamedTuple

from ..errors import check_choice

#: density-diffusion kinds of the pair loop
DIFFUSION_HYDROSTATIC = 0
DIFFUSION_RENORMALISED = 1
#: viscous operators
VISCOUS_STRAIN_RATE = 0
VISCOUS_LAPLACIAN = 1
#: R and the exponent of Sun et al. (2017)'s shifting weight 1 + R (W / W(dx))^n
SHIFT_R = 0.2
SHIFT_N = 4
#: dr = -SHIFT_FACTOR * shifting * h U_max dt S (Sun et al. 2017: CFL Ma (2h)^2 = 4 h U dt)
SHIFT_FACTOR = 4.0
#: the largest shift per step, a fraction of h (a guard; the shift is U dt-sized)
SHIFT_CAP = 0.1
#: lambda thresholds of the free-surface treatment (Sun et al. 2017)
SHIFT_LAMBDA_SURFACE = 0.4
SHIFT_LAMBDA_NEAR = 0.75


class Scheme(NamedTuple):
    """The terms a scheme name switches on (see the module text)."""

    diffusion: int          # DIFFUSION_* (used when delta_sph > 0)
    riemann: bool           # Riemann P* and U* in the pair terms
    shifting: bool          # Sun et al. (2017) shifting with the free-surface treatment


SCHEMES = {
    "standard": Scheme(DIFFUSION_HYDROSTATIC, False, False),
    "delta-sph": Scheme(DIFFUSION_RENORMALISED, False, False),
    "delta-plus": Scheme(DIFFUSION_RENORMALISED, False, True),
    "riemann": Scheme(DIFFUSION_HYDROSTATIC, True, False),
}

VISCOUS_TERMS = {"strain-rate": VISCOUS_STRAIN_RATE, "laplacian": VISCOUS_LAPLACIAN}


def scheme_info(name: str) -> Scheme:
    """The :class:`Scheme` of ``name``; raises naming the valid schemes if unknown."""
    check_choice("sph.scheme", name, tuple(SCHEMES))
    return SCHEMES[name]


def viscous_kind(name: str) -> int:
    check_choice("sph.viscous_term", name, tuple(VISCOUS_TERMS))
    return VISCOUS_TERMS[name]
