"""The liquid as weakly-compressible SPH behind the slosh FMU: fidelity ``sph``."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..component import STEP_FAILURES, StepOutcome
from ..errors import SimulationDiverged
from ..mechanics.frame import to_inertial
from ..mechanics.motion import held_spec
from ..sph.solver import SPHSolver, step_towards
from ..sph.surface import SurfaceProbes
from .contract import SloshSetup, held


class SPHSloshModel:
    """The liquid as weakly-compressible SPH (the core's :class:`SPHSolver`), fidelity 'sph'.

    ``advance`` first carries the liquid over to the input kinematics at t keeping its
    absolute velocity (:meth:`_match_frame`), then takes as many SPH steps as
    ``stable_dt`` allows, the last one shortened to end exactly at t + H (two even steps
    instead of a long one and a sliver, as the core's ``advance_to``), with the tank's
    kinematics advanced from ``kin`` by :func:`held`; inviscid, the whole step is one
    call of the solver's compiled multi-step path (:meth:`SPHSolver.advance_compiled`, the
    same steps and impulse to round-off), otherwise a Python loop. The step-averaged load is the
    impulse of the slosh load (trapezoidal over the substeps, as the leapfrog kicks apply
    it; see :meth:`_substep_load`) plus the wall guard's impulse, divided by H: it equals
    the liquid's momentum change over the step (minus gravity's impulse) to round-off.
    A failed step (a blow-up check, a non-finite load) is retried from t with the SPH
    step (cfl, force_factor or the fixed dt) halved, up to ``max_retries`` times.
    """

    name = "sph"

    def __init__(self, setup: SloshSetup, kin0, t0: float = 0.0):

        self._to_inertial = to_inertial
        self.setup = setup
        self.solver = SPHSolver(setup.config, kinematics=kin0, time=t0)
        c = setup.config
        self.probes = SurfaceProbes(self.solver, [0.0, c.length, setup.probe_x])
        self._load = self._slosh_load()
        self._mean = self._load
        self._outputs = None

    # -- stepping --------------------------------------------------------------------
    def _slosh_load(self) -> tuple[float, float, float]:
        load = self.solver.slosh_load()
        if not all(math.isfinite(f) for f in load):
            raise SimulationDiverged(self.solver.time, "non-finite slosh load", math.nan)
        return load

    def _substep_load(self, wall, phi: float) -> tuple[float, float, float]:
        """The slosh load at the end of a substep for the impulse. Inviscid, the ghosts'
        force and torque on the liquid (which ``kick_drift`` returns anyway) equal the
        d'Alembert load to round-off (theory.md §4.2: central pair forces; measured 1e-15
        relative) at no cost; with viscosity the torque differs, so the d'Alembert load is
        evaluated (some 17 us, 5 % of an SPH step at 480 particles)."""
        if self.solver.cfg.viscosity > 0.0:
            return self._slosh_load()
        fx, fy = self._to_inertial(phi, -wall.fx, -wall.fy)     # F_L = -A F'_C (theory.md eq. (33))
        load = (fx, fy, -wall.mz + self.solver.wall_field_torque(phi))
        if not all(math.isfinite(f) for f in load):
            raise SimulationDiverged(self.solver.time, "non-finite slosh load", math.nan)
        return load

    def advance(self, t: float, H: float, kin) -> StepOutcome:
        start = self.get_state() if self.setup.max_retries > 0 else None
        reason = ""
        warned = bool(self.solver.sound_speed_warning)
        for attempt in range(self.setup.max_retries + 1):
            try:
                steps = self._integrate(t, H, kin, 0.5 ** attempt)
                # the Mach watch's warning, once, through the FMU's logger
                news = ("" if warned or not self.solver.sound_speed_warning else
                        f"Mach watch: {self.solver.sound_speed_warning}")
                return StepOutcome(True, news, steps, attempt)
            except STEP_FAILURES as exc:
                reason = f"{type(exc).__name__}: {exc}"
                if start is None:
                    break
                self.set_state(start)
            finally:
                self.solver.cfg = self.setup.config
        tried = (f" (tried with the SPH step scaled by 1, ..., 1/{2 ** self.setup.max_retries})"
                 if start is not None else " (max_retries = 0: the state is not restored)")
        return StepOutcome(False, f"SPH step from t = {t:.9g} s over H = {H:.9g} s failed: "
                                  f"{reason}{tried}", 0, self.setup.max_retries)

    def _match_frame(self, kin) -> None:
        """Carry the liquid over to the input kinematics ``kin`` at the step's start.

        The inputs at t differ from the kinematics this model extrapolated over the previous
        step (held accelerations): velocities by O(H^2), accelerations by O(H). The liquid
        keeps its absolute velocity across the jump (relative velocities change by
        -A^T dv_C - d(omega) k x r', theory.md eq. (21)), and its relative accelerations at t are
        re-evaluated with the input's a_C, alpha, omega and phi (theory.md eq. (20)), as is
        the slosh load at t. Then the liquid's momentum is continuous, its exchange with the
        tank over the step is exactly the impulse behind ``slosh_*_mean``, and the relative
        velocity follows the true velocity increments of the inputs. Nothing changes when
        the inputs continue the extrapolation exactly.

        (:meth:`SPHSolver.set_kinematics`.)
        """
        if tuple(kin) == tuple(self.solver.kin):
            return
        self.solver.set_kinematics(kin)
        self._load = self._slosh_load()

    def _integrate(self, t: float, H: float, kin, scale: float) -> int:
        to_inertial = self._to_inertial
        s = self.solver
        base = self.setup.config
        if scale != 1.0:
            s.cfg = dataclasses.replace(base, cfl=base.cfl * scale, dt=base.dt * scale,
                                        force_factor=base.force_factor * scale)
        self._match_frame(kin)
        s.time = t
        t_end = t + H
        f0 = self._load
        if s.cfg.viscosity == 0.0:
            # the compiled multi-step path: the same steps and impulse as the loop below
            out = s.advance_compiled(t_end, held_spec(kin, t), lambda tk: held(kin, tk - t), f0)
            if out is not None:
                steps, (jx, jy, jm) = out
                return self._finish(t_end, H, steps, jx, jy, jm)
        jx = jy = jm = 0.0
        steps = 0
        while s.time < t_end - 1e-12:
            remaining = t_end - s.time
            dt = step_towards(s.stable_dt(), remaining)
            t_next = t_end if dt == remaining else s.time + dt
            k = held(kin, t_next - t)
            wall = s.kick_drift(dt, k.phi)
            s.complete(dt, k)
            s.time = t_next
            s.check_health()
            f1 = self._substep_load(wall, k.phi)
            gx, gy = to_inertial(k.phi, s.info.guard_jx, s.info.guard_jy)
            jx += 0.5 * dt * (f0[0] + f1[0]) - gx
            jy += 0.5 * dt * (f0[1] + f1[1]) - gy
            jm += 0.5 * dt * (f0[2] + f1[2]) - s.info.guard_jm
            f0 = f1
            steps += 1
        return self._finish(t_end, H, steps, jx, jy, jm)

    def _finish(self, t_end: float, H: float, steps: int, jx: float, jy: float,
                jm: float) -> int:
        """The step's end: the load at t + H and the step-averaged load from the impulse."""
        s = self.solver
        s.time = t_end
        if steps:
            self._load = self._slosh_load()
        self._mean = (jx / H, jy / H, jm / H) if steps else self._load
        self._outputs = None
        return steps

    # -- outputs and state -------------------------------------------------------------
    def outputs(self) -> dict:
        if self._outputs is None:
            s, b = self.solver, self.setup.width
            fx, fy, mz = self._load
            px, py = s.liquid_momentum()
            # a dry probe (no liquid under it, NaN in the core) reads the floor: -d
            eta = np.nan_to_num(self.probes.elevations(s.state), nan=-s.cfg.fill_depth)
            self._outputs = dict(
                slosh_Fx=b * fx, slosh_Fy=b * fy, slosh_Mz=b * mz,
                eta_left=float(eta[0]), eta_right=float(eta[1]), eta_probe=float(eta[2]),
                liquid_px=b * px, liquid_py=b * py,
                liquid_kinetic_energy=b * s.kinetic_energy(),
                density_error_max=s.density_error_max(), particle_count=s.state.n,
                step_count=s.step_count, slosh_Fx_mean=b * self._mean[0],
                slosh_Fy_mean=b * self._mean[1], slosh_Mz_mean=b * self._mean[2])
        return self._outputs

    def get_state(self) -> dict:
        return {"solver": self.solver.snapshot(), "load": self._load, "mean": self._mean}

    def set_state(self, state: dict) -> None:
        self.solver.restore(state["solver"])
        self._load = state["load"]
        self._mean = state["mean"]
        self._outputs = None
