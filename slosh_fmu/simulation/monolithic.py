"""The paper's monolithic coupling: liquid and tank in one time loop (theory.md eq. (38)).

Each step of :class:`MonolithicSolver` is kick-drift-kick for the liquid and the tank
together, so that momentum passes between them exactly:

1. tank: half kick q'_{n+1/2} = q'_n + dt/2 q''_n, drift q_{n+1} = q_n + dt q'_{n+1/2};
2. liquid: half kick, drift, wall guard, interaction forces at t_{n+1}
   (:meth:`SPHSolver.kick_drift`) -> the slosh load F_L(t_{n+1}) (theory.md eqs. (33)-(34)), which
   depends on the liquid's state only;
3. tank: q''_{n+1} from the augmented system (theory.md eq. (48)) with F_L(t_{n+1}) + F_E(t_{n+1})
   (velocity-dependent terms with the predicted q'* = q'_{n+1/2} + dt/2 q''_n);
4. liquid: frame terms with the tank's kinematics at t_{n+1}, second half kick;
5. tank: second half kick; the wall guard's impulse on the liquid is applied to the tank
   with the opposite sign (through the constraint, theory.md eq. (50)); projection onto the
   constraints.

So the tank's acceleration in the liquid's inertial terms is the one of the same instant
(no lag): the paper's section 2.3 elimination is exact here because the slosh load has no
direct dependence on the tank's acceleration (hydrostatic ghosts use gravity only,
theory.md eq. (24)).
The scheme is explicit, so it has an acoustic stability limit of its own as the tank gets
light: the tank rattles against the liquid's wall layer, a spring of stiffness about
rho0 c0^2 (wetted wall length) / dx (the pressure of the first layer, theory.md eq. (9)
linearised, compressed by the tank's displacement; theory.md eq. (40)), at
omega_w = sqrt(k_w / m_tank), and the explicit exchange
(the tank's acceleration at t_n+1 from the liquid's state that its acceleration at t_n
produced) grows when omega_w dt is not small. :func:`tank_wall_frequency` computes
omega_w for the joint's free motions; :meth:`MonolithicSolver.stable_dt` keeps
omega_w dt <= ``tank_step_factor`` (default :data:`TANK_STEP_FACTOR`; theory.md eq. (41))
besides the liquid's own limits, which costs nothing until the tank is light (benchmarks/
extremes_monolithic.py measures where and what it costs). An added-mass relaxation of the
tank's acceleration cannot replace it: on this mode it lags and destabilises (measured,
and in the two-line leapfrog analysis of a mass on a spring).
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import ParameterError, SimulationDiverged, check_finite
from ..mechanics.frame import Kinematics, to_body, to_inertial
from ..mechanics.loads import HarmonicPush
from ..mechanics.rigid_body import (
    RigidBody,
    RigidBodyParams,
    RigidBodyState,
    solve_augmented,
)
from ..scene.derive import sound_speed_terms, sph_config
from ..scene.model import Scene
from ..sph.solver import SPHSolver, step_towards
from .recorder import Recorder, RunResult, run_sampled
from .tank_wall import TANK_STEP_FACTOR, tank_wall_frequency


def _kinematics(q, qd, qdd) -> Kinematics:
    return Kinematics(float(q[0]), float(q[1]), float(q[2]), float(qd[0]), float(qd[1]), float(qd[2]),
                      float(qdd[0]), float(qdd[1]), float(qdd[2]))


class MonolithicSolver:
    """Liquid (SPH in the tank frame) and tank (constrained rigid body) advanced together.

    Parameters
    ----------
    liquid : an :class:`SPHSolver` whose kinematics will be overwritten.
    body : the :class:`RigidBody`; ``state`` its initial state.
    load : the applied load F_E(t) -> (Fx, Fy, Mz).
    """

    def __init__(self, liquid: SPHSolver, body: RigidBody, state: RigidBodyState, load,
                 added_mass: float = 0.0, tank_step_factor: float = TANK_STEP_FACTOR):
        self.liquid = liquid
        check_finite("tank_step_factor", tank_step_factor)
        if tank_step_factor < 0.0:
            raise ParameterError(f"tank_step_factor = {tank_step_factor!r} must be >= 0 "
                                 "(0: no limit from the tank-wall mode)")
        #: preconditioner: with m_a > 0 the tank's acceleration solves
        #: (M + M_a) q''_{n+1} = F_L + F_E + M_a q''_n, M_a = m_a diag(1, 1, r_g^2), a
        #: relaxation whose fixed point is the explicit update (so the physics is the same)
        #: but which damps the one-step added-mass feedback of a light tank. It costs
        #: exact momentum exchange: the balance is then off by dt m_a (a_0 - a_n), bounded.
        #: Measured: with m_a = m0 it destabilises the light-tank cases it
        #: was meant to fix (it lags the tank-wall mode, module docstring); off by default,
        #: the tank-wall step limit (``tank_step_factor``) is the fix.
        self.added_mass = None
        if added_mass > 0.0:
            c = liquid.cfg
            rg2 = (c.length**2 + c.fill_depth**2) / 12.0
            self.added_mass = added_mass * np.diag([1.0, 1.0, rg2])
        self.body = body
        proj = body.project(state, liquid.time)
        if not proj.converged or np.linalg.norm(proj.state.qd - state.qd) > 1e-9 * (1 + np.linalg.norm(state.qd)):
            raise ParameterError(
                f"the tank's initial state q = {state.q.tolist()}, q' = {state.qd.tolist()} violates its "
                f"joint's constraints (consistent: q' = {proj.state.qd.tolist()})")
        self.state = proj.state
        #: omega_w of the tank-wall mode and the step limit it sets (module docstring)
        self.tank_wall_omega = tank_wall_frequency(body, liquid.cfg, self.state, liquid.time)
        self.tank_dt = (tank_step_factor / self.tank_wall_omega
                        if tank_step_factor > 0.0 and self.tank_wall_omega > 0.0 else math.inf)
        self.load = load
        self.time = liquid.time
        self.reaction = np.zeros(3)
        self.guard_impulse = np.zeros(3)  # total impulse of the guard on the tank (inertial)
        self.applied_impulse = 0.0        # trapezoidal sum of dt/2 (F_E,x(t_n) + F_E,x(t_n+1))
        fl = self.slosh_load()
        self.qdd = self._accelerations(self.state, self.time, fl)
        self.liquid.reframe(_kinematics(self.state.q, self.state.qd, self.qdd))

    @classmethod
    def from_scene(cls, scene: Scene, added_mass: float = 0.0,
                   tank_step_factor: float = TANK_STEP_FACTOR) -> "MonolithicSolver":
        spec = scene.body.with_inertia(scene.tank)
        pivot = (spec.pivot_x, spec.pivot_y) if spec.joint == "revolute" else None
        params = RigidBodyParams(mass=spec.mass, inertia=spec.inertia,
                                 gravity=scene.liquid.gravity, joint=spec.joint, pivot=pivot)
        body = RigidBody(params, [spec.x0, spec.y0, spec.phi0])
        push = HarmonicPush(spec.push_amplitude, spec.push_omega)
        state = RigidBodyState([spec.x0, spec.y0, spec.phi0], [spec.vx0, spec.vy0, spec.omega0])
        cfg = sph_config(scene.tank, scene.liquid, scene.sph, **sound_speed_terms(scene))
        liquid = SPHSolver(cfg, kinematics=_kinematics(state.q, state.qd, np.zeros(3)))
        return cls(liquid, body, state, push, added_mass=added_mass,
                   tank_step_factor=tank_step_factor)

    # -- the coupling --------------------------------------------------------------------
    def slosh_load(self, phi: float | None = None) -> np.ndarray:
        """F_L, M_L on the tank (inertial, about C) from the liquid's current forces: the
        ghost-summed F'_C (theory.md eq. (34), equal to the d'Alembert form (31)-(32)) turned by
        A(phi) (default: the tank's current angle), plus the wall field's torque (theory.md
        eq. (30)) of
        :mod:`slosh_fmu.sph.wall_field` when the scene uses it."""
        w = self.liquid.wall_load()
        phi = float(self.state.q[2]) if phi is None else float(phi)
        fx, fy = to_inertial(phi, -w.fx, -w.fy)
        return np.array([fx, fy, -w.mz + self.liquid.wall_field_torque(phi)])

    def _accelerations(self, state: RigidBodyState, t: float, slosh: np.ndarray) -> np.ndarray:
        loads = slosh + self.load(t)
        if self.added_mass is not None and hasattr(self, "qdd"):
            acc = self.body.solve_accelerations(state, t, loads + self.added_mass @ self.qdd,
                                                added_mass=self.added_mass)
        else:
            acc = self.body.solve_accelerations(state, t, loads)
        self.reaction = acc.reaction
        return acc.qdd

    def step(self, dt: float) -> None:
        """One coupled kick-drift-kick step (module docstring, steps 1-5)."""
        s, h = self.state, 0.5 * dt
        t1 = self.time + dt
        fe0 = self.load(self.time)[0]
        qd_h = s.qd + h * self.qdd
        q1 = s.q + dt * qd_h
        self.liquid.kick_drift(dt, float(q1[2]))
        slosh = self.slosh_load(q1[2])
        qd_pred = qd_h + h * self.qdd
        qdd1 = self._accelerations(RigidBodyState(q1, qd_pred), t1, slosh)
        self.liquid.complete(dt, _kinematics(q1, qd_pred, qdd1))
        qd1 = qd_h + h * qdd1 + self._guard_velocity_jump(q1, t1)
        proj = self.body.project(RigidBodyState(q1, qd1), t1)
        if not proj.converged:
            raise SimulationDiverged(t1, "constraint projection |Phi|", proj.position_violation)
        self.state = proj.state
        self.qdd = qdd1
        self.time = t1
        self.liquid.time = t1
        self.applied_impulse += h * (fe0 + self.load(t1)[0])
        self.liquid.kin = self.liquid.kin._replace(
            x=float(self.state.q[0]), y=float(self.state.q[1]), phi=float(self.state.q[2]),
            vx=float(self.state.qd[0]), vy=float(self.state.qd[1]), omega=float(self.state.qd[2]))

    def _guard_velocity_jump(self, q, t) -> np.ndarray:
        """The tank's velocity jump from minus the wall guard's impulse on the liquid,
        through the constraint: [[M, Phi_q^T], [Phi_q, 0]] [dq'; mu] = [-J; 0]."""
        info = self.liquid.info
        if info.n_guard == 0:
            return np.zeros(3)
        jx, jy = to_inertial(float(q[2]), info.guard_jx, info.guard_jy)
        j = -np.array([jx, jy, info.guard_jm])
        self.guard_impulse += j
        jac = self.body.constraint.jacobian(q, t)
        dqd, _ = solve_augmented(self.body.params.mass_matrix, jac, j, np.zeros(jac.shape[0]), t)
        # the walls moved impulsively: the liquid's absolute velocities stay as they are
        dvx, dvy = to_body(float(q[2]), float(dqd[0]), float(dqd[1]))
        self.liquid.shift_frame_velocity(dvx, dvy, float(dqd[2]))
        return dqd

    def stable_dt(self) -> float:
        """The liquid's step limit (theory.md eq. (39)) and the tank-wall mode's (eq. (41))."""
        return min(self.liquid.stable_dt(), self.tank_dt)

    def advance_to(self, t_target: float, on_step=None) -> int:
        """Step until ``t_target`` exactly (last step shortened); health checks each step,
        then ``on_step(dt)`` if given (the energy ledger's integration)."""
        steps = 0
        while self.time < t_target - 1e-12:
            remaining = t_target - self.time
            dt = step_towards(self.stable_dt(), remaining)
            self.step(dt)
            if dt == remaining:
                self.time = self.liquid.time = t_target
            self.check_health()
            if on_step is not None:
                on_step(dt)
            steps += 1
        return steps

    def check_health(self) -> None:
        self.liquid.check_health()
        if not np.all(np.isfinite(self.state.q)) or not np.all(np.isfinite(self.state.qd)):
            raise SimulationDiverged(self.time, "non-finite tank state", float("nan"))

    # -- diagnostics -----------------------------------------------------------------------
    def total_momentum_x(self) -> float:
        """Tank plus liquid horizontal momentum, inertial (N s/m)."""
        px, _ = self.liquid.liquid_momentum()
        return self.body.params.mass * float(self.state.qd[0]) + px

    def total_energy(self) -> dict:
        """Kinetic and potential energy of tank and liquid and the liquid's compression
        energy (J/m)."""
        b = self.body
        return {"tank_kinetic": b.kinetic_energy(self.state),
                "tank_potential": b.params.mass * b.params.gravity * float(self.state.q[1]),
                "liquid_kinetic": self.liquid.kinetic_energy(),
                "liquid_potential": self.liquid.potential_energy(),
                "liquid_compression": self.liquid.compression_energy(),
                "wall_field": self.liquid.wall_field_energy()}


COUPLED_EXTRA = ("reaction_Fx", "reaction_Fy", "reaction_Mz", "total_px", "applied_impulse",
                 "energy_total")


def simulate_coupled(scene: Scene, *, duration: float | None = None, progress: bool = False,
                     snapshot_times=None, solver: MonolithicSolver | None = None) -> RunResult:
    """Run a coupled scene with the monolithic solver; rows as
    :func:`slosh_fmu.simulation.prescribed.simulate` plus the
    reactions, the total horizontal momentum and the applied impulse. A blow-up ends the
    run with ``success = False``, keeping the rows so far."""
    duration = scene.duration if duration is None else duration
    mono = solver or MonolithicSolver.from_scene(scene)
    rec = Recorder(mono.liquid, scene.probe_x, scene.tank.width)
    return run_sampled(scene, duration, mono.advance_to,
                       lambda: _coupled_row(mono, rec, scene.tank.width), mono.liquid,
                       progress=progress, snapshot_times=snapshot_times,
                       extra={"config": mono.liquid.cfg, "solver": mono})


def _coupled_row(mono: MonolithicSolver, rec: Recorder, width: float) -> dict:
    row = rec.row(mono.liquid)
    f = mono.slosh_load()
    q, qd, qdd = mono.state.q, mono.state.qd, mono.qdd
    row.update(x=q[0], y=q[1], phi=q[2], vx=qd[0], vy=qd[1], omega=qd[2], ax=qdd[0], ay=qdd[1],
               alpha=qdd[2], slosh_Fx=width * f[0], slosh_Fy=width * f[1], slosh_Mz=width * f[2])
    e = mono.total_energy()
    row.update(reaction_Fx=width * mono.reaction[0], reaction_Fy=width * mono.reaction[1],
               reaction_Mz=width * mono.reaction[2], total_px=width * mono.total_momentum_x(),
               applied_impulse=width * mono.applied_impulse, energy_total=width * sum(e.values()))
    return row
