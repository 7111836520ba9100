"""Recording a run: sampled rows of the slosh FMU's variables, free-surface snapshots, and
the result that keeps every row up to a failure."""

from __future__ import annotations

import math
import time as _time
from dataclasses import dataclass, field

import numpy as np
from tqdm import tqdm

from ..errors import SimulationDiverged
from ..scene.model import Scene
from ..sph.solver import SPHSolver
from ..sph.surface import SurfaceProbes, surface_profile
from ..timeseries import Result, rows_to_table

#: The time-series columns; the names are the slosh FMU's variables (docs/fmu.md).
COLUMNS = ("time", "x", "y", "phi", "vx", "vy", "omega", "ax", "ay", "alpha",
           "slosh_Fx", "slosh_Fy", "slosh_Mz", "eta_left", "eta_right", "eta_probe",
           "liquid_px", "liquid_py", "liquid_kinetic_energy", "density_error_max")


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
class RunResult(Result):
    """A run in one process (:class:`~slosh_fmu.timeseries.Result`: the table, one field
    per column of :data:`COLUMNS` plus any extra, success and message, wall time) with its
    free-surface ``snapshots``, the SPH ``steps`` taken, the ``liquid_mass`` (kg/m) and
    the ``particle_count``."""

    snapshots: list = field(default_factory=list)
    steps: int = 0
    liquid_mass: float = 0.0
    particle_count: int = 0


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
    return RunResult(rows_to_table(rows, tuple(rows[0]) if rows else COLUMNS), success=success,
                     message=message, wall_time=_time.perf_counter() - t0, extra=extra or {},
                     snapshots=snapshots, steps=solver.step_count,
                     liquid_mass=solver.liquid_mass(), particle_count=solver.state.n)


def _progress(enabled: bool, total: float, name: str):
    if not enabled:
        return None
    return tqdm(total=total, desc=name, unit="s sim", bar_format="{l_bar}{bar}| {n:.2f}/{total:.2f} s [{elapsed}<{remaining}]")
