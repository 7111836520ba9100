"""Running a prescribed-motion scene with the SPH core (issue 2).

:func:`simulate` drives :class:`~slosh_fmu.solver.SPHSolver` with the scene's prescribed
tank motion and records the time series at fixed sample times (reached exactly: the step
before a sample is shortened), free-surface snapshots at the scene's snapshot times, and
stops cleanly on a blow-up, keeping what it had (:class:`RunResult`).
"""

from __future__ import annotations

import math
import time as _time
from dataclasses import dataclass, field

import numpy as np

from .errors import SimulationDiverged
from .motion import make_motion
from .scene import Scene, natural_frequency_1, sph_config
from .solver import SPHSolver, step_towards
from .surface import SurfaceProbes, surface_profile

#: The time-series columns; the names are the slosh FMU's variables (issue 4).
COLUMNS = ("time", "x", "y", "phi", "vx", "vy", "omega", "ax", "ay", "alpha",
           "slosh_Fx", "slosh_Fy", "slosh_Mz", "eta_left", "eta_right", "eta_probe",
           "liquid_px", "liquid_py", "liquid_kinetic_energy", "density_error_max")


def table_dtype(columns=COLUMNS) -> np.dtype:
    return np.dtype([(c, "f8") for c in columns])


def motion_from_scene(scene: Scene):
    """The scene's prescribed motion; ``omega_ratio`` stands for omega / omega_1 (SPEC §8)."""
    params = dict(scene.motion)
    kind = params.pop("kind", "rest")
    if "omega_ratio" in params:
        w1 = natural_frequency_1(scene.tank.length, scene.liquid.fill_depth, scene.liquid.gravity)
        params["omega"] = params.pop("omega_ratio") * w1
    return make_motion(kind, **params)


@dataclass
class Snapshot:
    """The particles and the surface line at one time (tank coordinates)."""

    time: float
    x: np.ndarray
    y: np.ndarray
    speed: np.ndarray
    surface_x: np.ndarray
    surface_y: np.ndarray


@dataclass
class RunResult:
    """A run's record: ``table`` a structured array (one field per column of
    :data:`COLUMNS`, plus any extra), ``snapshots``, ``success`` and ``message`` (why it
    stopped early), ``wall_time`` (s), ``steps`` (SPH steps), ``liquid_mass`` (kg/m)."""

    table: np.ndarray
    snapshots: list = field(default_factory=list)
    success: bool = True
    message: str = ""
    wall_time: float = 0.0
    steps: int = 0
    liquid_mass: float = 0.0
    particle_count: int = 0
    extra: dict = field(default_factory=dict)

    def column(self, name: str) -> np.ndarray:
        return self.table[name]

    def to_csv(self, path) -> None:
        """Write the table as CSV with a header row of column names."""
        names = self.table.dtype.names
        data = np.column_stack([self.table[n] for n in names]) if len(self.table) else np.zeros((0, len(names)))
        np.savetxt(path, data, delimiter=",", header=",".join(names), comments="", fmt="%.10g")


class Recorder:
    """Samples a solver's outputs into rows (shared by the prescribed and coupled runs)."""

    def __init__(self, solver: SPHSolver, probe_x: float, width: float = 1.0):
        L = solver.cfg.length
        self.probes = SurfaceProbes(solver, [0.0, L, probe_x])
        self.width = width

    def row(self, solver: SPHSolver) -> dict:
        k = solver.kin
        fx, fy, mz = solver.slosh_load()
        px, py = solver.liquid_momentum()
        eta = self.probes.elevations(solver.state)
        b = self.width
        return dict(time=solver.time, x=k.x, y=k.y, phi=k.phi, vx=k.vx, vy=k.vy, omega=k.omega,
                    ax=k.ax, ay=k.ay, alpha=k.alpha, slosh_Fx=b * fx, slosh_Fy=b * fy,
                    slosh_Mz=b * mz, eta_left=eta[0], eta_right=eta[1], eta_probe=eta[2],
                    liquid_px=b * px, liquid_py=b * py,
                    liquid_kinetic_energy=b * solver.kinetic_energy(),
                    density_error_max=solver.density_error_max())


def snapshot(solver: SPHSolver) -> Snapshot:
    s = solver.state
    sx, sy = surface_profile(solver)
    return Snapshot(solver.time, s.x.copy(), s.y.copy(), np.hypot(s.vx, s.vy), sx, sy)


def sample_times(duration: float, interval: float) -> np.ndarray:
    """Sample times k * interval from 0 to duration (from an integer count)."""
    n = int(math.floor(duration / interval + 1e-9))
    t = np.arange(n + 1) * interval
    if duration - t[-1] > 1e-9 * interval:
        t = np.append(t, duration)
    return t


def advance_to(solver: SPHSolver, t_target: float, kinematics) -> int:
    """Step a prescribed-motion solver until ``t_target`` exactly; returns steps taken.

    Each step size is the stable one, the last shortened to land on the target; the
    health checks run after every step (raises :class:`SimulationDiverged`).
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
    (:meth:`~slosh_fmu.solver.SPHSolver.advance_prescribed`, the same steps and checks in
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
    cfg = sph_config(scene.tank, scene.liquid, scene.sph, max_accel=motion.max_accel)
    solver = SPHSolver(cfg, kinematics=motion.kinematics(0.0))
    rec = Recorder(solver, scene.probe_x, scene.tank.width)
    return run_sampled(scene, duration, lambda t: advance_motion(solver, t, motion),
                       lambda: rec.row(solver), solver, progress=progress,
                       snapshot_times=snapshot_times, extra={"config": cfg, "motion": motion})


def run_sampled(scene: Scene, duration: float, advance, row, solver: SPHSolver, *,
                progress: bool = False, snapshot_times=None, extra=None) -> RunResult:
    """The sampling loop shared by the prescribed and the coupled runs: ``advance(t)``
    to each sample time of the scene, ``row()`` recorded there, snapshots of ``solver``
    at the snapshot times; a :class:`SimulationDiverged` ends the run with
    ``success = False`` and the rows so far."""
    snaps = sorted(scene.output.snapshot_times if snapshot_times is None else snapshot_times)
    rows, snapshots = [row()], []
    t0 = _time.perf_counter()
    success, message = True, "completed"
    bar = _progress(progress, duration, scene.name)
    try:
        for t_next in sample_times(duration, scene.output.sample_interval)[1:]:
            advance(t_next)
            rows.append(row())
            while snaps and snaps[0] <= solver.time + 1e-9:
                snaps.pop(0)
                snapshots.append(snapshot(solver))
            if bar is not None:
                bar.update(t_next - bar.n)
    except SimulationDiverged as exc:
        success, message = False, str(exc)
    finally:
        if bar is not None:
            bar.close()
    return RunResult(_rows_to_table(rows), snapshots, success, message, _time.perf_counter() - t0,
                     solver.step_count, solver.liquid_mass(), solver.state.n, extra=extra or {})


def _rows_to_table(rows: list[dict]) -> np.ndarray:
    names = tuple(rows[0]) if rows else COLUMNS
    table = np.zeros(len(rows), dtype=table_dtype(names))
    for i, r in enumerate(rows):
        for n in names:
            table[n][i] = r[n]
    return table


def _progress(enabled: bool, total: float, name: str):
    if not enabled:
        return None
    from tqdm import tqdm
    return tqdm(total=total, desc=name, unit="s sim", bar_format="{l_bar}{bar}| {n:.2f}/{total:.2f} s [{elapsed}<{remaining}]")
