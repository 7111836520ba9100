"""A tuned liquid damper as a co-simulation: the Structure FMU (C) carrying SloshTank.fmu.

:func:`run_forced` runs the system of a :class:`~slosh_fmu.theory.tld.TLDSystem` forced by
the structure's built-in F0 sin(W t) (or released from a displacement, F0 = 0) under one of
the project's fmpy masters, for a liquid model of :data:`LIQUIDS`: the slosh FMU's
``sph``, ``linear`` and ``frozen`` fidelities, or ``none`` (the structure alone, the
Structure FMU stepped by itself). :func:`sweep_point` is one point of a frequency sweep
(:func:`slosh_fmu.studies.sweep.run_sweep`): the steady amplitude of the floor over the
last cycles (:func:`~slosh_fmu.theory.tld.steady_amplitude`).

The coupling: iqn-ils by default. The liquid's impulsive mass m0 acts on the floor at the
same instant, and the sloshing mass's force lags by a step under Gauss-Seidel, which adds
an artificial damping of the order m_1 omega^2 |xi| omega H against the structure's own
c omega |x| (near tuning |xi| ~ 10 |x|: tens of percent of the structure's damping at
H = 0.01 s); the iterative master removes the lag.
"""

from __future__ import annotations

import json
import math
import time as _time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..cosim.fmpy_component import FMUComponent
from ..cosim.masters import Master
from ..cosim.run import ensure_fmu
from ..errors import ParameterError, check_choice
from ..fmi.tld import tld_parameters
from ..fmi.variables import KINEMATICS
from ..theory.tld import TLDSystem, steady_amplitude
from ..timeseries import rows_to_table, write_csv

#: Liquid models: the slosh FMU's fidelities, and the structure alone.
LIQUIDS = ("sph", "linear", "frozen", "none")
#: Default communication step by liquid (s): the frozen and linear liquids are integrated
#: exactly over a step (held accelerations), SPH at H = 0.01 s, where the tank-wall limit
#: takes no substeps with a structure of a few tonnes.
STEPS = {"sph": 0.01, "linear": 0.02, "frozen": 0.02, "none": 0.02}
#: Columns of a run's table (a subset of the masters' rows).
COLUMNS = ("time", "x", "vx", "ax", "slosh_Fx", "eta_left", "eta_right", "iterations")
#: The system's fields a sweep point carries.
SYSTEM_FIELDS = ("mass", "stiffness", "zeta", "tank_length", "fill_depth", "tank_height",
                 "tank_width", "rho", "gravity", "n_modes")


@dataclass
class TLDRun:
    """One run: ``table`` (structured array, :data:`COLUMNS`), ``success`` and ``message``
    (a stopped run keeps its rows), CPU and wall seconds of the run."""

    table: np.ndarray
    success: bool
    message: str
    cpu_s: float
    wall_s: float


def run_forced(system: TLDSystem, liquid: str, push_amplitude: float, push_omega: float | None,
               duration: float, *, fmu_dir="dist", master: str = "iqn-ils",
               step: float | None = None, dx: float | None = None, sph: dict | None = None,
               x0: float = 0.0, progress: bool = False) -> TLDRun:
    """Run the structure with ``liquid`` (:data:`LIQUIDS`) under F0 sin(W t) from rest
    (or from the displacement ``x0``) for ``duration`` s under ``master`` with the
    communication step ``step`` (default :data:`STEPS`); ``dx`` and ``sph``: the slosh
    FMU's particle spacing and other settings. The FMUs are built into ``fmu_dir`` if
    missing or stale."""
    check_choice("liquid", liquid, LIQUIDS)
    h = STEPS[liquid] if step is None else float(step)
    slosh_p, structure_p = tld_parameters(system, "frozen" if liquid == "none" else liquid,
                                          push_amplitude, push_omega, dx, sph, x0)
    structure_fmu = ensure_fmu("Structure", fmu_dir)
    cpu0, wall0 = _time.process_time(), _time.perf_counter()
    if liquid == "none":
        table, ok, msg = _structure_alone(structure_fmu, structure_p, h, duration)
    else:
        slosh_fmu = ensure_fmu("SloshTank", fmu_dir)
        slosh = FMUComponent(slosh_fmu, "slosh", slosh_p)
        try:
            structure = FMUComponent(structure_fmu, "structure", structure_p)
            try:
                r = Master(slosh, structure, h, master=master).run(duration, progress=progress)
            finally:
                structure.close()
        finally:
            slosh.close()
        table = np.zeros(len(r.table), dtype=[(c, "f8") for c in COLUMNS])
        for c in COLUMNS:
            table[c] = r.table[c]
        ok, msg = r.success, r.message
    return TLDRun(table, ok, msg, _time.process_time() - cpu0, _time.perf_counter() - wall0)


def _structure_alone(path, params, h, duration):
    s = FMUComponent(path, "structure", params)
    try:
        n = int(round(duration / h))
        rows = []

        def row(t, its):
            k = dict(zip(KINEMATICS, s.get(KINEMATICS)))
            rows.append(dict(time=t, x=k["x"], vx=k["vx"], ax=k["ax"], slosh_Fx=0.0,
                             eta_left=0.0, eta_right=0.0, iterations=its))

        row(0.0, 1)
        for i in range(n):
            if not s.step(i * h, h):
                return rows_to_table(rows, COLUMNS), False, f"the structure discarded the step at t = {i * h:g} s"
            row((i + 1) * h, 1)
        return rows_to_table(rows, COLUMNS), True, "completed"
    finally:
        s.close()


def system_point(system: TLDSystem) -> dict:
    """The system's fields as a sweep point's entries (:data:`SYSTEM_FIELDS`)."""
    return {k: getattr(system, k) for k in SYSTEM_FIELDS}


def point_system(point: dict) -> TLDSystem:
    """The :class:`TLDSystem` of a sweep point (:func:`system_point`)."""
    missing = [k for k in SYSTEM_FIELDS if k not in point]
    if missing:
        raise ParameterError(f"sweep point {point!r} lacks the system's fields {missing}")
    values = {k: point[k] for k in SYSTEM_FIELDS}
    values["n_modes"] = int(values["n_modes"])
    return TLDSystem(**values)


def sweep_point(point: dict) -> dict:
    """One point of a frequency sweep (a top-level function for
    :func:`~slosh_fmu.studies.sweep.run_sweep`).

    ``point``: the system's fields (:func:`system_point`), ``liquid``, ``force`` (F0, N),
    ``omega`` (W, rad/s), ``duration`` (s), ``cycles`` (the periods the amplitude is
    measured over), and optionally ``dx``, ``step``, ``master``, ``sph`` (a JSON object of
    slosh FMU settings), ``fmu_dir``, ``series_dir`` (a folder for the run's time series
    as CSV, every ``series_every``-th row). Returns the floor's steady amplitude ``x_amp``
    (m), its amplification k x_amp / F0, its phase, ``x_amp_before`` (the amplitude over the
    ``cycles`` periods before, the transient's trace), the surface at the left wall: its
    amplitude at W ``eta_amp``, its largest excursion ``eta_max`` and its highest crest and
    lowest trough over the last periods ``eta_crest``, ``eta_trough`` (m, from the still
    level: the SPH probe reads about -dx/2 at rest), the mean coupling iterations, CPU and
    simulated seconds, and whether the run completed."""
    system = point_system(point)
    liquid, force, omega = point["liquid"], float(point["force"]), float(point["omega"])
    duration, cycles = float(point["duration"]), int(point.get("cycles", 5))
    dx = point.get("dx")
    sph = json.loads(point["sph"]) if point.get("sph") else None
    run = run_forced(system, liquid, force, omega, duration, fmu_dir=point.get("fmu_dir", "dist"),
                     master=point.get("master") or "iqn-ils", step=point.get("step"),
                     dx=None if dx in (None, "") or liquid != "sph" else float(dx), sph=sph)
    t, x = run.table["time"], run.table["x"]
    if point.get("series_dir"):
        every = int(point.get("series_every", 5))
        folder = Path(point["series_dir"])
        folder.mkdir(parents=True, exist_ok=True)
        write_csv(folder / f"point_{int(point.get('point_id', 0)):03d}.csv", run.table[::every])
    out = dict(completed=int(run.success), message=run.message[:300], cpu_s=run.cpu_s,
               simulated_s=float(t[-1]), iterations=float(np.mean(run.table["iterations"][1:])))
    period = 2 * math.pi / omega
    if not run.success or t[-1] < 2 * cycles * period:
        return dict(out, x_amp=math.nan, amplification=math.nan, phase=math.nan,
                    x_amp_before=math.nan, eta_amp=math.nan, eta_max=math.nan,
                    eta_crest=math.nan, eta_trough=math.nan)
    amp, phase = steady_amplitude(t, x, omega, cycles)
    before = t <= t[-1] - cycles * period + 1e-12
    amp_before, _ = steady_amplitude(t[before], x[before], omega, cycles)
    eta_amp, _ = steady_amplitude(t, run.table["eta_left"], omega, cycles)
    last = t >= t[-1] - cycles * period - 1e-12
    eta = run.table["eta_left"][last]
    return dict(out, x_amp=amp, amplification=system.stiffness * amp / force, phase=phase,
                x_amp_before=amp_before, eta_amp=eta_amp, eta_max=float(np.max(np.abs(eta))),
                eta_crest=float(np.max(eta)), eta_trough=float(np.min(eta)))
