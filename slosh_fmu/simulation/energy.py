"""The energy budget of a coupled run: every term, and the work the scheme does itself.

The ledger of theory.md §5.4, eqs. (42)-(44). For tank plus liquid, inviscid and without
XSPH, the semi-discrete SPH equations conserve

    (42) E = T_tank + V_tank + T_liquid + V_liquid + U (+ V_field),   U = sum_a m_a u(rho_a),
         u(rho) = int_rho0^rho p / rho^2 drho (p the Tait pressure, theory.md eq. (9)),

exactly for the fluid-fluid pairs: with the symmetric momentum equation (theory.md eq. (7))
and the continuity equation (eq. (6)), the pair (a, b) puts power
-m_a m_b (P_a + P_b) (v_a - v_b) . grad_a W_ab into motion and the same with the opposite
sign into U (P = p / rho^2), and the wall forces do no work on the tank-liquid pair as a
whole except on the relative motion (the tank feels -F'_C, -M_C, theory.md eq. (33)). What
is left is the power of the terms that are not part of a conservative pair:

    (43) P_nc = sum_a m_a (f_a . v_a + P_a drho_a/dt) (- P_field),

f_a the interaction acceleration (pair forces, ghosts included; not gravity, not the frame
terms) and v_a the velocity relative to the tank. P_nc collects the mirror ghosts' work
that no energy accounts for (the hydrostatic ghost pressure, theory.md eq. (24), is not
derived from a potential; negative ghost pressures are clipped, eq. (25)), the artificial
viscosity's and the viscous term's dissipation and δ-SPH's density diffusion. Then

    (44) E(t) - E(0) = int_0^t P_nc dt + (the time integration's error, O(dt^2)).

With ``wall_pressure = "field"`` the ghosts are plain mirrors (a conservative pair system
in the doubled, mirrored liquid) and the hydrostatic correction is the wall field of
:mod:`slosh_fmu.sph.wall_field`, a potential V_field (theory.md eq. (29)) with its torque on
the tank (eq. (30)): V_field joins E and its power P_field leaves P_nc, so ``work_nc`` is
left with the clipping of negative ghost pressures and the dissipative terms (pendulum at
dx = 20 mm: 0.2 % of the swing energy instead of 6.7 %).

:class:`EnergyLedger` steps a :class:`~slosh_fmu.simulation.monolithic.MonolithicSolver` and
keeps int P_nc dt by the trapezoidal rule over the steps; the wall guard's reflections
(theory.md eq. (27)) are counted apart (their energy jumps are not in P_nc).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..sph.eos import pressure


def nonconservative_power(liquid) -> float:
    """P_nc of theory.md eq. (43) (W per unit width) at the state of the liquid's last force
    evaluation (positions at the step's end, predicted velocities; the pressure from the
    density at the step's end, which differs from the predicted one by O(dt^2))."""
    s, c, r = liquid.state, liquid.cfg, liquid.rates
    vx, vy = liquid.evaluated_velocity()
    rho = s.rho
    p_rho2 = pressure(rho, c.rho0, c.c0) / (rho * rho)
    return (float(np.sum(s.m * (r[:, 0] * vx + r[:, 1] * vy + p_rho2 * r[:, 2])))
            - liquid.wall_field_power())


@dataclass
class EnergyLedger:
    """Steps a monolithic solver and keeps the terms of theory.md eqs. (42)-(44).

    ``work_nc``: int P_nc dt (J/m); ``guards``: wall-guard reflections so far;
    ``rows``: one dict per :meth:`sample` (time, the terms of E, E - E(0), work_nc and
    the residual E - E(0) - work_nc).
    """

    solver: object
    work_nc: float = 0.0
    rows: list = field(default_factory=list)

    def __post_init__(self):
        self._p_prev = nonconservative_power(self.solver.liquid)
        self._e0 = self.energy()
        self._guard0 = self.solver.liquid.total_guard

    def energy(self) -> dict:
        """The terms of theory.md eq. (42) (J/m)."""
        return self.solver.total_energy()

    @property
    def guards(self) -> int:
        return self.solver.liquid.total_guard - self._guard0

    def advance_to(self, t_target: float) -> None:
        """Step the solver to ``t_target`` (its own ``advance_to``), integrating P_nc."""
        self.solver.advance_to(t_target, on_step=self._integrate)

    def _integrate(self, dt: float) -> None:
        p = nonconservative_power(self.solver.liquid)
        self.work_nc += 0.5 * dt * (self._p_prev + p)
        self._p_prev = p

    def sample(self) -> dict:
        e = self.energy()
        total = sum(e.values())
        d_e = total - sum(self._e0.values())
        row = {"time": self.solver.time, **e, "energy_change": d_e, "work_nc": self.work_nc,
               "residual": d_e - self.work_nc, "guards": self.guards}
        self.rows.append(row)
        return row

    def table(self) -> dict:
        """The samples as arrays by column."""
        return {k: np.array([r[k] for r in self.rows]) for k in self.rows[0]}
