"""The tank-wall limit: the light tank's rattle against the liquid's wall layer.

A wall displacement compresses the liquid's first particle layer, a spring of stiffness
about rho0 c0^2 (wetted wall length) / dx; on it the empty tank vibrates at
omega_w = sqrt(k_w / m), and an explicit exchange between tank and liquid (the monolithic
step, or a co-simulation master's communication step) grows once omega_w dt is not small
(theory.md eqs. (40), (41), (77)).
"""

from __future__ import annotations

import numpy as np

from ..mechanics.rigid_body import RigidBody, RigidBodyState, free_motion_frequency

#: the largest omega_w dt of the tank-wall mode that the monolithic step allows. Measured
#: on tank A's liquid (2000 kg/m, dx = 0.1 m, 500 N, 1.5 s): omega_w dt = 0.59 and 0.68
#: diverge after 1.3 s and 1.15 s, 0.34 is stable; 0.25 leaves a margin.
TANK_STEP_FACTOR = 0.25


def wall_stiffness(cfg) -> np.ndarray:
    """diag(k_x, k_y, k_phi) of the liquid's wall layer against the tank's rigid motion
    about its centre of mass C (N/m^2, N/m^2, N m per unit width): a wall displacement
    u_n normal to a wetted wall compresses the first layer by u_n / dx, so the pressure
    changes by rho0 c0^2 u_n / dx (theory.md eq. (9) linearised) over the wetted length.
    Side walls wetted to the fill depth d, the floor over its length L; in rotation the
    normal displacement is phi times the distance along the wall from C (theory.md
    eq. (40))."""
    k = cfg.rho0 * cfg.c0 * cfg.c0 / cfg.dx
    d, L, xc, yc = cfg.fill_depth, cfg.length, cfg.cm_x, cfg.cm_y
    side_phi = ((d - yc) ** 3 + yc ** 3) / 3.0          # int_0^d (y - y_C)^2 dy
    floor_phi = ((L - xc) ** 3 + xc ** 3) / 3.0         # int_0^L (x - x_C)^2 dx
    return np.diag([2.0 * k * d, k * L, k * (2.0 * side_phi + floor_phi)])


def tank_wall_frequency(body: RigidBody, cfg, state: "RigidBodyState", t: float = 0.0) -> float:
    """omega_w (rad/s): the highest frequency of the tank's free motions on the wall-layer
    springs of :func:`wall_stiffness`, with the liquid held still (its inertia much larger
    than the tank's in the cases that matter; theory.md eq. (41)):
    :func:`~slosh_fmu.mechanics.rigid_body.free_motion_frequency`."""
    return free_motion_frequency(body, wall_stiffness(cfg), state.q, t)
