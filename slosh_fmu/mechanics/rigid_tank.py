"""The rigid tank behind the rigid-tank FMU: its body, joint and loads over a
communication step, and the tank-wall mode that limits the step."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..component import STEP_FAILURES, StepOutcome
from ..errors import ParameterError, SimulationDiverged
from .rigid_body import RigidBody, RigidBodyState, free_motion_frequency, step


@dataclass(frozen=True)
class RigidSetup:
    """The checked parameters of a rigid-tank FMU: the core's body parameters, the initial
    state q0, qd0, the push F0 sin(Omega t) and the largest internal step (s)."""

    params: object
    q0: tuple
    qd0: tuple
    push_amplitude: float
    push_omega: float
    max_step: float
    tank_step_factor: float = 0.25


#: max_communication_step when nothing limits it (a finite stand-in for infinity).
NO_STEP_LIMIT = 1e300


class RigidTankModel:
    """The tank alone (theory.md §6, eqs. (45)-(49)): the core's :class:`RigidBody` advanced
    by its kick-drift-kick ``step`` with the loads held over a communication step, except the
    built-in push F0 sin(Omega t), evaluated at the substep times. Substeps: the fewest equal
    ones no longer than ``max_step``; time from the substep count."""

    def __init__(self, setup: RigidSetup, t0: float = 0.0):

        self.setup = setup
        self.body = RigidBody(setup.params, setup.q0, t0)
        self.state = RigidBodyState(np.array(setup.q0), np.array(setup.qd0))
        _, vel = self.body.constraint_violation(self.state, t0)
        if vel > 1e-9 * (1.0 + float(np.max(np.abs(self.state.qd)))):
            raise ParameterError(
                f"(vx0, vy0, omega0) = {setup.qd0} violates the joint {setup.params.joint!r} "
                f"by |Phi'| = {vel:.3g}; give an initial velocity the joint allows "
                "(prismatic-x: vy0 = omega0 = 0)")
        self.time = float(t0)

    def push(self, t: float) -> float:
        """The built-in push along x at time t (N)."""
        return self.setup.push_amplitude * math.sin(self.setup.push_omega * t)

    def loads(self, t: float, held_loads) -> "np.ndarray":
        """[Fx, Fy, Mz] at t: the held inputs (slosh + applied) plus the push."""
        sfx, sfy, smz, efx, efy, emz = held_loads
        return np.array([sfx + efx + self.push(t), sfy + efy, smz + emz])

    def advance(self, t: float, H: float, held_loads) -> StepOutcome:

        n = max(1, math.ceil(H / self.setup.max_step - 1e-9))
        h = H / n
        start = self.state.copy()
        load = lambda tt, q, qd: self.loads(tt, held_loads)  # noqa: E731
        try:
            for k in range(n):
                self.state = step(self.body, self.state, t + k * h, h, load)
            if not (all(math.isfinite(a) for a in self.state.q)
                    and all(math.isfinite(a) for a in self.state.qd)):
                raise SimulationDiverged(t + H, "non-finite tank state", math.nan)
        except STEP_FAILURES as exc:
            self.state = start
            return StepOutcome(False, f"rigid tank step from t = {t:.9g} s over H = {H:.9g} s "
                                      f"failed: {type(exc).__name__}: {exc}", 0, 0)
        self.time = t + H
        return StepOutcome(True, "", n, 0)

    def accelerations(self, held_loads):
        """q'' and the reaction at the model's time with the loads now applied."""
        return self.body.solve_accelerations(self.state, self.time,
                                             self.loads(self.time, held_loads))

    def wall_mode(self, stiffness) -> tuple[float, float]:
        """(omega_w, longest communication step) of the tank on the liquid's wall layer of
        stiffness diag(``stiffness``) (theory.md eqs. (40), (41), (77)): omega_w from
        :func:`~slosh_fmu.mechanics.rigid_body.free_motion_frequency` at the current state,
        the step ``tank_step_factor / omega_w`` (the monolithic solver's limit on its own
        step, :mod:`slosh_fmu.simulation.monolithic`), :data:`NO_STEP_LIMIT` when there is
        none."""

        if not all(math.isfinite(k) and k >= 0.0 for k in stiffness):
            return math.nan, math.nan
        if not any(stiffness):
            return 0.0, NO_STEP_LIMIT
        omega = free_motion_frequency(self.body, np.diag(stiffness), self.state.q, self.time)
        factor = self.setup.tank_step_factor
        step = factor / omega if omega > 0.0 and factor > 0.0 else NO_STEP_LIMIT
        return omega, step

    def outputs(self, held_loads, stiffness=(0.0, 0.0, 0.0)) -> dict:
        """The outputs at the model's time; the accelerations and reactions from the loads
        now applied (NaN while a load is not finite: positions and velocities stay); the
        tank-wall mode from the wall-layer ``stiffness`` (:meth:`wall_mode`)."""
        q, qd = self.state.q, self.state.qd
        out = dict(x=q[0], y=q[1], phi=q[2], vx=qd[0], vy=qd[1], omega=qd[2])
        out["wall_omega"], out["max_communication_step"] = self.wall_mode(stiffness)
        if all(math.isfinite(f) for f in held_loads):
            acc = self.accelerations(held_loads)
            qdd, reaction = acc.qdd, acc.reaction
        else:
            qdd = reaction = (math.nan,) * 3
        out.update(ax=qdd[0], ay=qdd[1], alpha=qdd[2], reaction_Fx=reaction[0],
                   reaction_Fy=reaction[1], reaction_Mz=reaction[2])
        return out

    def get_state(self) -> tuple:
        return (self.state.q.copy(), self.state.qd.copy(), self.time)

    def set_state(self, state) -> None:
        q, qd, t = state
        self.state = RigidBodyState(q.copy(), qd.copy())
        self.time = t
