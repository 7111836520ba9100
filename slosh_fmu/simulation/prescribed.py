"""Running a prescribed-motion scene with the SPH core.

:func:`simulate` drives :class:`~slosh_fmu.sph.solver.SPHSolver` with the scene's prescribed
tank motion and records the time series at fixed sample times (reached exactly: the step
before a sample is shortened), free-surface snapshots at the scene's snapshot times, and
stops cleanly on a blow-up, keeping what it had (:class:`~slosh_fmu.simulation.recorder.RunResult`).
"""

from __future__ import annotations

from ..mechanics.motion import make_motion
from ..scene.derive import sound_speed_terms, sph_config
from ..scene.model import Scene
from ..sph.solver import SPHSolver, step_towards
from ..theory.linear import natural_frequencies
from .recorder import Recorder, RunResult, run_sampled


def motion_from_scene(scene: Scene):
    """The scene's prescribed motion; ``omega_ratio`` stands for omega / omega_1
    (omega_1 of theory.md eq. (51))."""
    params = dict(scene.motion)
    kind = params.pop("kind", "rest")
    if "omega_ratio" in params:
        w1 = float(natural_frequencies(scene.tank.length, scene.liquid.fill_depth,
                                       scene.liquid.gravity, 1)[0])
        params["omega"] = params.pop("omega_ratio") * w1
    return make_motion(kind, **params)


def advance_to(solver: SPHSolver, t_target: float, kinematics) -> int:
    """Step a prescribed-motion solver until ``t_target`` exactly; returns steps taken.

    Each step size is the stable one, the last shortened to land on the target; the
    health checks run after every step (raises :class:`~slosh_fmu.errors.SimulationDiverged`).
    """
    steps = 0
    while solver.time < t_target - 1e-12:
        remaining = t_target - solver.time
        dt = step_towards(solver.stable_dt(), remaining)
        t_next = t_target if dt == remaining else solver.time + dt
        solver.step(dt, kinematics(t_next))
        solver.time = t_next
        solver.check_health()
        steps += 1
    return steps


def advance_motion(solver: SPHSolver, t_target: float, motion) -> int:
    """:func:`advance_to` under ``motion``: by the solver's multi-step path
    (:meth:`~slosh_fmu.sph.solver.SPHSolver.advance_prescribed`, the same steps and checks in
    one compiled loop) when the motion has compiled kinematics, else step by step."""
    steps = solver.advance_prescribed(t_target, motion)
    if steps is None:
        steps = advance_to(solver, t_target, motion.kinematics)
    return steps


def simulate(scene: Scene, *, duration: float | None = None, progress: bool = False,
             snapshot_times=None) -> RunResult:
    """Run ``scene`` under its prescribed motion; returns a :class:`RunResult`.

    A blow-up ends the run with ``success = False`` and the message of the failed check;
    the rows recorded up to then are kept.
    """
    duration = scene.duration if duration is None else duration
    motion = motion_from_scene(scene)
    cfg = sph_config(scene.tank, scene.liquid, scene.sph, **sound_speed_terms(scene, motion))
    solver = SPHSolver(cfg, kinematics=motion.kinematics(0.0))
    rec = Recorder(solver, scene.probe_x, scene.tank.width)
    return run_sampled(scene, duration, lambda t: advance_motion(solver, t, motion),
                       lambda: rec.row(solver), solver, progress=progress,
                       snapshot_times=snapshot_times, extra={"config": cfg, "motion": motion, "solver": solver})


