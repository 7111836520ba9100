"""The speed-accuracy trade study: what each knob costs and buys.

A study varies one knob family at a time around a base point (plus the base point
itself) and runs every point as a task of :func:`slosh_fmu.studies.sweep.run_sweep`:

======================  ==================================================================
family                  knob (equations of docs/theory.md)
======================  ==================================================================
``dx``                  particle spacing (eq. (14)); also the reference's own convergence
``scheme``              the pair terms (``standard``, ``delta-sph``, ``delta-plus``,
                        ``riemann``; eqs. (6), (7), (13), (80)-(82))
``kernel``              Gaussian k = 3 against Wendland C2 (eqs. (2), (3))
``h_over_dx``           smoothing length over spacing (eqs. (2)-(4))
``cfl``                 safety factor of the adaptive time step (eq. (39))
``sound_speed``         artificial c0 as multiples of the automatic one (eqs. (9), (10))
``xsph``                XSPH factor (eq. (11))
``artificial_viscosity``  Monaghan's alpha (eq. (12); noise removed against sloshing damped)
``delta_sph``           delta-SPH density diffusion (eq. (13); noise removed against sloshing
                        damped)
``H``                   communication step of the co-simulation (coupled scenes, FMUs; §8)
``master``              master algorithm (coupled scenes, FMUs; eqs. (70)-(76))
``fidelity``            the slosh FMU's liquid model (§7; only when more than ``sph`` exists)
======================  ==================================================================

Each point records its wall time and its errors against the scene's best reference
(:func:`reference_kind`): linear potential flow where it holds (theory.md §7.1: case A,
early case B, case C at 30 N / 1000 kg), otherwise the monolithic (or prescribed-motion) solver
at a spacing finer than every point's (:func:`reference_dx`; its own convergence is shown
by the ``dx`` family against it).

Errors, over the run's sample times (:func:`errors_against`): the slosh force ``Fx``
(max and RMS of the difference), the left-wall elevation ``eta`` and, for coupled
scenes, the tank's displacement ``x`` and velocity ``vx``; each also relative to the
reference's largest magnitude (``*_rel``), over the samples after t = 0 (the row at t = 0
is the state before the first force evaluation, when the prescribed acceleration has not
acted yet). The force is also compared averaged over the liquid's lowest acoustic period
(``Fxa_*``): a step in the tank's acceleration rings that mode, which incompressible
linear theory lacks (as tests/test_paper_cases.py compares it). The one number the Pareto
front and the recommendations use, ``worst_rms_rel``, is the largest relative RMS error
of Fxa, eta, x and vx (the worst quantity). Two more columns say what the
noise-removing knobs do: ``force_noise_rel``
(RMS of the force minus its local cubic fit over T1/8, over max |F_ref|: pressure noise)
and ``eta_amplitude_ratio`` (max |eta| over the run's second half, SPH over reference:
below 1 the sloshing is damped).

Recommendations (:func:`recommend`) come from the Pareto front of (cost, error) over
the successful points (cost: the run's wall time, or its CPU time on a loaded machine):
``accurate`` the front's lowest error; ``balanced`` the cheapest
front point within a factor :data:`BALANCED_FACTOR` of that error; ``fast`` the cheapest
front point within :data:`FAST_FACTOR` of it.
"""

from __future__ import annotations

import contextlib
import dataclasses
import math
import time as _time
from dataclasses import dataclass, field
from pathlib import Path

import numba
import numpy as np
from scipy.signal import savgol_filter

from ..cosim.fmpy_component import FMUComponent
from ..cosim.masters import MASTERS, Master
from ..cosim.run import ensure_fmus
from ..errors import ParameterError, check_choice
from ..fmi.parameters import fmu_parameters
from ..liquid.registry import FIDELITIES
from ..mechanics.loads import HarmonicPush
from ..plots import plt
from ..scene.derive import sound_speed_terms, sph_config
from ..scene.loader import load_scene
from ..simulation.monolithic import MonolithicSolver, simulate_coupled
from ..simulation.prescribed import motion_from_scene, simulate
from ..sph.schemes import SCHEMES
from ..sph.solver import SPHSolver
from ..theory import linear
from ..theory.references import linear_tank_for, sway_reference
from .sweep import run_sweep, write_rows

#: The SPH settings a point carries (the [sph] keys it overrides).
SPH_KNOBS = ("dx", "scheme", "kernel", "h_over_dx", "cfl", "sound_speed", "xsph",
             "artificial_viscosity", "delta_sph")
#: The leading CSV columns of a study.
COLUMNS = ("point_id", "scene", "family", "label", "duration", "coupling", "H", "fidelity") + SPH_KNOBS + (
    "worst_rms_rel", "run_wall_s", "run_cpu_s", "realtime_factor", "success")
#: Recommendation rule (see the module docstring).
BALANCED_FACTOR = 1.5
FAST_FACTOR = 3.0
#: Relative window (of the first natural period T1) of the moving average in the noise metric.
NOISE_WINDOW = 1.0 / 8.0

#: Scenes where linear theory is the reference, with the time (s) up to which it holds
#: (None: the scene's whole duration). Case B is near resonance: the wave steepens after
#: a few periods, so only its start is linear.
LINEAR_SCENES = {"paper-a": None, "paper-b": 3.0, "paper-b-clean": 3.0, "paper-c-30N-1000kg": None}


@dataclass
class Study:
    """A trade study of one scene: the base point, each family's values, the duration."""

    scene: str
    duration: float
    base: dict
    families: dict = field(default_factory=dict)
    reference: str = "linear"
    coupled: bool = False


def fidelities() -> tuple:
    """The slosh FMU's liquid models by name."""
    return tuple(FIDELITIES)


def reference_kind(scene) -> str:
    """'linear' where linear theory holds for ``scene`` (:data:`LINEAR_SCENES`), else 'fine'."""
    return "linear" if scene.name in LINEAR_SCENES else "fine"


def auto_sound_speed_of(scene) -> float:
    """The automatic c0 the solver derives for ``scene`` (theory.md eq. (10))."""
    sph = dataclasses.replace(scene.sph, sound_speed=0.0)
    motion = None if scene.body is not None else motion_from_scene(scene)
    return sph_config(scene.tank, scene.liquid, sph, **sound_speed_terms(scene, motion)).c0


def _valid_dx(scene, dx: float) -> bool:
    return scene.liquid.fill_depth / dx >= 4.0 and scene.tank.length / dx >= 4.0


def make_study(scene_name: str, *, quick: bool = False, base_dx: float | None = None,
               duration: float | None = None, dx_factors=None, finest_dx: float | None = None,
               coupling_points: bool = True) -> Study:
    """The default study of a scene: base = the scene's [sph] with an adaptive step
    (``dt = 0``, so the CFL knob acts), at ``base_dx`` (default the scene's dx), over
    ``duration`` (default the scene's, cut to where linear theory holds).

    ``quick``: a handful of tiny points (base dx = fill depth / 8, 0.4 s, the dx family
    at 2 dx and dx, delta-SPH and AV one value each; no FMU points) for tests."""
    scene = load_scene(scene_name)
    kind = reference_kind(scene)
    horizon = LINEAR_SCENES.get(scene.name) if kind == "linear" else None
    dur = duration if duration is not None else min(scene.duration, horizon or scene.duration)
    if quick:
        base_dx = base_dx or scene.liquid.fill_depth / 8.0
        dur = duration if duration is not None else min(dur, 0.4)
    dx0 = float(base_dx or scene.sph.dx)
    base = {k: getattr(scene.sph, k) for k in SPH_KNOBS}
    base.update(dx=dx0, sound_speed=0.0, coupling="monolithic" if scene.body is not None else "prescribed",
                H=0.0, fidelity="sph")
    study = Study(scene=scene_name, duration=float(dur), base=base, reference=kind,
                  coupled=scene.body is not None)
    if quick:
        study.families = {"dx": [2.0 * dx0], "delta_sph": [0.05], "artificial_viscosity": [0.05]}
        return _drop_invalid(study, scene)
    factors = dx_factors or (2.0, math.sqrt(2.0), 1.0 / math.sqrt(2.0), 0.5)
    dxs = [dx0 * f for f in factors]
    if finest_dx is not None:
        dxs = [d for d in dxs if d >= finest_dx * (1 - 1e-9)]
    c0 = auto_sound_speed_of(scene)
    other_kernel = "wendland-c2" if base["kernel"] == "gaussian" else "gaussian"
    fam = {
        "dx": dxs,
        "scheme": [v for v in SCHEMES if v != base["scheme"]],
        "kernel": [other_kernel],
        "h_over_dx": [1.1, 1.5, 1.8],
        "cfl": [0.1, 0.3, 0.4],
        "sound_speed": [round(f * c0, 3) for f in (0.5, 0.75, 1.5)],
        "xsph": [0.0, 0.1, 0.5],
        "artificial_viscosity": [0.01, 0.05, 0.2],
        "delta_sph": [0.05, 0.1, 0.2],
    }
    if study.coupled and coupling_points:
        fam["H"] = [0.02, 0.01, 0.005]            # Gauss-Seidel through the FMUs
        fam["master"] = ["jacobi", "iqn-ils"]     # at H = 0.01
        extra = [f for f in fidelities() if f != "sph"]
        if extra:
            fam["fidelity"] = extra               # Gauss-Seidel, H = 0.01
    study.families = fam
    return _drop_invalid(study, scene)


def _drop_invalid(study: Study, scene) -> Study:
    """Drop values equal to the base's and spacings too coarse for the scene."""
    for name, values in list(study.families.items()):
        knob = name if name in SPH_KNOBS else None
        kept = []
        for v in values:
            if knob == "dx" and not _valid_dx(scene, v):
                continue
            if knob is not None and v == study.base[knob]:
                continue
            kept.append(v)
        study.families[name] = kept
    return study


def study_points(study: Study, *, series_dir=None, reference_file=None) -> list[dict]:
    """The points of ``study``: the base point (family 'base'), then one family at a time."""
    common = dict(scene=study.scene, duration=study.duration, reference=study.reference,
                  series_dir=str(series_dir) if series_dir else "",
                  reference_file=str(reference_file) if reference_file else "")
    pts = [dict(common, **study.base, family="base", label="base")]
    for name, values in study.families.items():
        for v in values:
            p = dict(common, **study.base, family=name)
            if name in SPH_KNOBS:
                p[name] = v
                p["label"] = f"{name}={v:g}" if isinstance(v, float) else f"{name}={v}"
            elif name == "H":
                p.update(coupling="gauss-seidel", H=float(v), label=f"gauss-seidel H={v:g}")
            elif name == "master":
                p.update(coupling=v, H=0.01, label=f"{v} H=0.01")
            elif name == "fidelity":
                p.update(coupling="gauss-seidel", H=0.01, fidelity=v, label=f"fidelity={v}")
            else:
                raise ParameterError(f"family = {name!r} is unknown; valid names are "
                                     f"{list(SPH_KNOBS) + ['H', 'master', 'fidelity']}")
            pts.append(p)
    for i, p in enumerate(pts):
        p["point_id"] = i
    return pts


# --------------------------------------------------------------------------- one point
def point_scene(point: dict):
    """The scene of a point: its [sph] knobs over the scene's, adaptive step."""
    scene = load_scene(point["scene"])
    sph = {k: point[k] for k in SPH_KNOBS if k in point}
    sph["dt"] = 0.0
    return scene.replace(sph=sph)


_WARM: set = set()


def _warm_up(scene, coupled: bool) -> None:
    """Compile (or load from numba's cache) the step once per worker, outside the timing."""
    key = (coupled, scene.sph.kernel)
    if key in _WARM:
        return
    dx = scene.liquid.fill_depth / 4.0
    tiny = scene.replace(sph={"dx": dx, "dt": 0.0}, output={"snapshot_times": ()})
    if coupled:
        simulate_coupled(tiny, duration=2 * scene.output.sample_interval)
    else:
        simulate(tiny, duration=2 * scene.output.sample_interval)
    _WARM.add(key)


def evaluate_point(point: dict) -> dict:
    """Run one point and measure it (the sweep's task; top-level, so picklable).

    Keys read: ``scene``, ``duration``, the :data:`SPH_KNOBS`, ``coupling``
    ('prescribed', 'monolithic' or a master name), ``H``, ``fidelity``, ``reference``
    ('linear' or 'fine'), ``reference_file`` (the fine reference's .npz),
    ``series_dir`` (where to save this point's time series, '' for nowhere), ``fmu_dir``
    (where the FMUs are, for co-simulation points; default ./dist), ``threads``
    (numba threads for the run, default 1: every point is measured on one core, and the
    sweep's parallelism is over points).
    Returns the run's wall time (``run_wall_s``, the sampling loop's, without set-up and
    JIT) and CPU time (``run_cpu_s``, the same span: steadier than wall time on a shared
    machine), success, particle count and the errors
    (:func:`errors_against`)."""
    scene = point_scene(point).replace(output={"snapshot_times": ()})
    duration = float(point["duration"])
    coupling = point.get("coupling", "prescribed")
    with numba_threads(int(point.get("threads") or 1)) as threads:
        _warm_up(scene, scene.body is not None)
        cpu0 = _time.process_time()
        run = _run(scene, duration, coupling, float(point.get("H") or 0.0), point.get("fidelity") or "sph",
                   point.get("fmu_dir") or "dist")
        run["cpu"] = _time.process_time() - cpu0
    t = run["table"]["time"]
    if point.get("reference", "linear") == "linear":
        ref = linear_reference(scene, t, run["liquid_mass"])
    else:
        ref = load_series(point["reference_file"], t)
    out = dict(run_wall_s=run["wall"], run_cpu_s=run["cpu"], success=bool(run["success"]), message=run["message"],
               particles=run["particles"], steps=run["steps"], c0=run["c0"],
               sim_s=float(t[-1]) if len(t) else 0.0, threads=threads)
    out["realtime_factor"] = out["run_wall_s"] / max(out["sim_s"], 1e-12)
    out["liquid_mass"] = run["liquid_mass"]
    out.update(errors_against(ref, run["table"], scene, c0=run["c0"],
                              complete=out["success"] and out["sim_s"] >= duration - 1e-9))
    if point.get("series_dir"):
        save_series(Path(point["series_dir"]) / f"point_{int(point['point_id']):03d}.npz", run["table"])
    return out


@contextlib.contextmanager
def numba_threads(n: int):
    """numba's thread count set to ``n`` (at most its maximum) inside, restored after;
    yields the count in force."""
    before = numba.get_num_threads()
    numba.set_num_threads(max(1, min(int(n), numba.config.NUMBA_NUM_THREADS)))
    try:
        yield numba.get_num_threads()
    finally:
        numba.set_num_threads(before)


def _run(scene, duration: float, coupling: str, H: float, fidelity: str, fmu_dir="dist") -> dict:
    if scene.body is None:
        r = simulate(scene, duration=duration)
        return dict(table=r.table, wall=r.wall_time, success=r.success, message=r.message,
                    particles=r.particle_count, steps=r.steps, liquid_mass=r.liquid_mass,
                    c0=r.extra["config"].c0)
    if coupling == "monolithic":
        r = simulate_coupled(scene, duration=duration)
        return dict(table=r.table, wall=r.wall_time, success=r.success, message=r.message,
                    particles=r.particle_count, steps=r.steps, liquid_mass=r.liquid_mass,
                    c0=r.extra["config"].c0)
    return _cosim(scene, duration, coupling, H, fidelity, fmu_dir)


def _cosim(scene, duration: float, master: str, H: float, fidelity: str, fmu_dir="dist") -> dict:
    """A co-simulation of the two FMUs (built into ``fmu_dir`` if missing) with the slosh
    FMU's ``fidelity``."""
    check_choice("master", master, MASTERS)
    slosh_path, rigid_path = ensure_fmus(fmu_dir)
    p_slosh, p_rigid = fmu_parameters(scene)
    p_slosh["fidelity"] = fidelity
    mono = MonolithicSolver.from_scene(scene)  # the same lattice: its liquid mass and c0
    slosh = FMUComponent(slosh_path, "slosh", p_slosh)
    rigid = FMUComponent(rigid_path, "rigid", p_rigid)
    try:
        r = Master(slosh, rigid, H, master=master).run(duration)
    finally:
        slosh.close()
        rigid.close()
    return dict(table=r.table, wall=r.wall_time, success=r.success, message=r.message,
                particles=mono.liquid.state.n, steps=len(r.table) - 1,
                liquid_mass=mono.liquid.liquid_mass(), c0=mono.liquid.cfg.c0)


# --------------------------------------------------------------------------- references
def linear_reference(scene, t, liquid_mass: float) -> dict:
    """Linear potential flow at times ``t``: prescribed sway (case A, B; theory.md
    eqs. (53)-(55)) or the coupled equivalent mechanical model (case C; eq. (57)). Keys time,
    slosh_Fx, eta_left (and x, vx for coupled scenes)."""
    t = np.asarray(t, dtype=float)
    if scene.body is not None:
        body = scene.body
        push = HarmonicPush(body.push_amplitude, body.push_omega)
        emm = linear.coupled_emm(linear_tank_for(scene, liquid_mass), body.mass, t, push.force_x)
        return {"time": t, "slosh_Fx": emm.force_x, "eta_left": emm.eta_left, "x": emm.x, "vx": emm.vx}
    ref = sway_reference(scene, motion_from_scene(scene), t, liquid_mass)
    if ref is None:
        raise ParameterError(f"scene {scene.name!r}: linear theory covers horizontal sway only; "
                             "use the fine reference")
    return {"time": t, "slosh_Fx": ref.force_x, "eta_left": ref.eta_left}


SERIES = ("time", "slosh_Fx", "eta_left", "x", "vx")


def save_series(path, table) -> Path:
    """The columns :data:`SERIES` of a run's table as .npz."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savez(path, **{c: np.asarray(table[c]) for c in SERIES if c in table.dtype.names})
    return path


def load_series(path, t) -> dict:
    """A saved series (:func:`save_series`) interpolated to times ``t``."""
    if not path:
        raise ParameterError("reference_file is empty: a 'fine' reference needs the reference run's series")
    with np.load(path) as z:
        src = {k: z[k] for k in z.files}
    t = np.asarray(t, dtype=float)
    if t[-1] > src["time"][-1] + 1e-9:
        raise ParameterError(f"reference_file {str(path)!r} ends at t = {src['time'][-1]:g} s, "
                             f"before the run's {t[-1]:g} s")
    return {"time": t, **{k: np.interp(t, src["time"], v) for k, v in src.items() if k != "time"}}


# --------------------------------------------------------------------------- errors
def errors_against(ref: dict, table, scene, *, complete: bool = True, c0: float | None = None) -> dict:
    """Errors of a run's ``table`` against ``ref`` (dict of arrays at the same times).

    For q in Fx (slosh_Fx), eta (eta_left) and, if both have them, x and vx:
    ``q_max`` = max |q - q_ref|, ``q_rms`` = RMS(q - q_ref) over the samples, and
    ``q_max_rel``, ``q_rms_rel`` the same over max |q_ref|; samples after t = 0 only.
    ``Fxa_*``: the force errors of both signals averaged over the liquid's lowest acoustic
    period (:func:`acoustic_period`, at the run's ``c0``), as tests/test_paper_cases.py
    compares them: a step of the tank's acceleration rings that mode, which
    incompressible linear theory lacks. ``worst_rms_rel`` = the largest of ``Fxa_rms_rel``
    (``Fx_rms_rel`` without ``c0``), ``eta_rms_rel`` and, for coupled scenes,
    ``x_rms_rel`` and ``vx_rms_rel`` (inf if the run did not complete). Also
    ``force_noise_rel`` and ``eta_amplitude_ratio`` (module docstring)."""
    n = min(len(table), len(ref["time"]))
    ref = {k: np.asarray(v)[1:n] for k, v in ref.items()}
    table = table[1:n]
    n -= 1
    series = {name: (np.asarray(table[col], dtype=float), np.asarray(ref[col], dtype=float))
              for name, col in (("Fx", "slosh_Fx"), ("eta", "eta_left"), ("x", "x"), ("vx", "vx"))
              if col in ref and col in table.dtype.names}
    if c0 and n > 2:
        dt = float(np.median(np.diff(table["time"])))
        w = max(int(round(acoustic_period(scene, c0) / dt)), 1)
        a, b = (np.convolve(v, np.ones(w) / w, mode="valid") for v in series["Fx"])
        series["Fxa"] = (a, b) if len(a) else series["Fx"]
    out = {}
    worst = 0.0
    for name, (a, b) in series.items():
        d = a - b
        scale = float(np.max(np.abs(b))) or 1.0
        out[f"{name}_max"] = float(np.max(np.abs(d)))
        out[f"{name}_rms"] = float(np.sqrt(np.mean(d * d)))
        out[f"{name}_max_rel"] = out[f"{name}_max"] / scale
        out[f"{name}_rms_rel"] = out[f"{name}_rms"] / scale
        if name != ("Fx" if "Fxa" in series else "Fxa"):
            worst = max(worst, out[f"{name}_rms_rel"])
    out["worst_rms_rel"] = worst if complete and math.isfinite(worst) else math.inf
    out["force_noise_rel"] = force_noise(table["time"], table["slosh_Fx"], scene) / (
        float(np.max(np.abs(ref["slosh_Fx"]))) or 1.0)
    half = slice(n // 2, n)
    ref_amp = float(np.max(np.abs(ref["eta_left"][half]))) if n > 1 else 0.0
    out["eta_amplitude_ratio"] = (float(np.max(np.abs(table["eta_left"][half]))) / ref_amp
                                  if ref_amp > 0 else math.nan)
    return out


def acoustic_period(scene, c0: float) -> float:
    """The liquid's lowest acoustic period 1 / (c0 sqrt(1/(2L)^2 + 1/(4d)^2)) (s): the
    closed-wall, free-surface rectangle's first mode (as tests/test_paper_cases.py)."""
    L, d = scene.tank.length, scene.liquid.fill_depth
    return 1.0 / (c0 * math.hypot(1.0 / (2.0 * L), 1.0 / (4.0 * d)))


def force_noise(t, f, scene) -> float:
    """RMS of ``f`` minus its local cubic fit (Savitzky-Golay) over T1 * :data:`NOISE_WINDOW`
    (T1 the first sloshing period, 2 pi / omega_1 of theory.md eq. (51)): what is faster than
    sloshing, i.e. noise. A cubic follows a sine over an eighth of its period to ~1e-4 of its
    amplitude."""
    t, f = np.asarray(t, dtype=float), np.asarray(f, dtype=float)
    if len(t) < 5:
        return 0.0
    dt = float(np.median(np.diff(t)))
    T1 = 2 * math.pi / float(linear.natural_frequencies(scene.tank.length, scene.liquid.fill_depth,
                                                       scene.liquid.gravity, 1)[0])
    w = max(int(round(T1 * NOISE_WINDOW / dt)), 5) | 1   # odd, > the cubic's 4 coefficients
    if w > len(f):
        w = len(f) if len(f) % 2 else len(f) - 1
    smooth = savgol_filter(f, w, 3, mode="interp")
    return float(np.sqrt(np.mean((f - smooth) ** 2)))


# --------------------------------------------------------------------------- the front
def pareto_front(rows, cost="run_wall_s", error="worst_rms_rel") -> list[dict]:
    """The non-dominated rows (no other row both cheaper-or-equal and more accurate-or-
    equal, and strictly better in one), sorted by cost. Rows whose cost or error is
    missing or not finite are left out."""
    good = [r for r in rows if _finite(r.get(cost)) and _finite(r.get(error))]
    good.sort(key=lambda r: (float(r[cost]), float(r[error])))
    front, best = [], math.inf
    for r in good:
        e = float(r[error])
        if e < best:
            front.append(r)
            best = e
    return front


def _finite(v) -> bool:
    try:
        return math.isfinite(float(v))
    except (TypeError, ValueError):
        return False


def recommend(rows, cost="run_wall_s", error="worst_rms_rel") -> dict:
    """'fast', 'balanced' and 'accurate' rows from the Pareto front (module docstring)."""
    front = pareto_front([r for r in rows if r.get("status", "ok") == "ok" and r.get("success", True) in (True, "True", 1)],
                         cost, error)
    if not front:
        return {}
    e_best = min(float(r[error]) for r in front)
    pick = lambda factor: next(r for r in front if float(r[error]) <= factor * e_best)  # noqa: E731
    return {"fast": pick(FAST_FACTOR), "balanced": pick(BALANCED_FACTOR),
            "accurate": next(r for r in front if float(r[error]) == e_best)}


def settings_text(row) -> str:
    """A point's settings in one line (for the table)."""
    parts = [f"dx={float(row['dx']):g}", str(row["scheme"]), str(row["kernel"]),
             f"h/dx={float(row['h_over_dx']):g}", f"cfl={float(row['cfl']):g}",
             f"c0={float(row.get('c0') or row['sound_speed']):.3g}", f"xsph={float(row['xsph']):g}",
             f"AV={float(row['artificial_viscosity']):g}", f"δ={float(row['delta_sph']):g}"]
    if row.get("coupling") not in (None, "", "prescribed", "monolithic"):
        parts.append(f"{row['coupling']} H={float(row['H']):g}")
    elif row.get("coupling") == "monolithic":
        parts.append("monolithic")
    if row.get("fidelity") not in (None, "", "sph"):
        parts.append(f"fidelity={row['fidelity']}")
    return ", ".join(parts)


def recommendation_table(rows, title: str = "", cost="run_wall_s") -> str:
    """The Markdown table of the recommended settings with their measured cost and errors
    (chosen on the front of ``cost``: run_wall_s or run_cpu_s)."""
    rec = recommend(rows, cost)
    coupled = any(_finite(r.get("x_rms_rel")) for r in rows)
    head = ("| choice | settings | wall (s) | CPU (s) | wall / simulated s | worst RMS rel | Fx max rel | Fx RMS rel | "
            "Fx acoustic-mean RMS rel | eta max rel | eta RMS rel |")
    sep = "|---|---|---|---|---|---|---|---|---|---|---|"
    if coupled:
        head += " x RMS rel | vx RMS rel |"
        sep += "---|---|"
    lines = ([f"**{title}**", ""] if title else []) + [head, sep]
    for name in ("fast", "balanced", "accurate"):
        r = rec.get(name)
        if r is None:
            continue
        cpu = f"{float(r['run_cpu_s']):.1f}" if _finite(r.get("run_cpu_s")) else "–"
        line = (f"| {name} | {settings_text(r)} | {float(r['run_wall_s']):.1f} | {cpu} | {float(r['realtime_factor']):.2f} | "
                f"{float(r['worst_rms_rel']):.3f} | {float(r['Fx_max_rel']):.3f} | {float(r['Fx_rms_rel']):.3f} | "
                f"{_fmt(r.get('Fxa_rms_rel'))} | {float(r['eta_max_rel']):.3f} | {float(r['eta_rms_rel']):.3f} |")
        if coupled:
            line += f" {float(r['x_rms_rel']):.2e} | {float(r['vx_rms_rel']):.2e} |"
        lines.append(line)
    return "\n".join(lines) + "\n"


def _fmt(v, fmt=".3f") -> str:
    return format(float(v), fmt) if _finite(v) else "–"


def points_table(rows) -> str:
    """Every point as a Markdown table row (family, label, cost, errors, noise, damping)."""
    lines = ["| id | family | point | wall (s) | CPU (s) | worst RMS rel | Fx max rel | Fx RMS rel | Fxa RMS rel | "
             "eta RMS rel | x RMS rel | vx RMS rel | noise rel | eta amp ratio | status |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        def f(k, fmt=".3f"):
            return format(float(r[k]), fmt) if _finite(r.get(k)) else "–"
        status = r.get("status", "")
        if status == "ok" and r.get("success") not in (True, "True", 1):
            status = "blew up"
        lines.append(f"| {r['point_id']} | {r['family']} | {r['label']} | {f('run_wall_s', '.1f')} | {f('run_cpu_s', '.1f')} | {f('worst_rms_rel')} | "
                     f"{f('Fx_max_rel')} | {f('Fx_rms_rel')} | {f('Fxa_rms_rel')} | {f('eta_rms_rel')} | "
                     f"{f('x_rms_rel', '.2e')} | {f('vx_rms_rel', '.2e')} | "
                     f"{f('force_noise_rel')} | {f('eta_amplitude_ratio', '.2f')} | {status} |")
    return "\n".join(lines) + "\n"


def plot_pareto(rows, path, *, title: str = "", cost="run_wall_s", error="worst_rms_rel") -> Path:
    """Error against wall time, one marker per knob family, the Pareto front drawn."""
    markers = "o^sDv<>pPX*h"
    ok = [r for r in rows if _finite(r.get(cost)) and _finite(r.get(error))]
    fams = list(dict.fromkeys(r["family"] for r in ok))
    fig, ax = plt.subplots(figsize=(7.5, 5.0))
    for i, fam in enumerate(fams):
        pts = [r for r in ok if r["family"] == fam]
        ax.scatter([float(r[cost]) for r in pts], [float(r[error]) for r in pts], marker=markers[i % len(markers)],
                   s=70 if fam == "base" else 40, label=fam, zorder=3)
    blown = [r for r in rows if _finite(r.get(cost)) and not _finite(r.get(error)) and r.get("status") == "ok"]
    if blown:
        top = max([float(r[error]) for r in ok] + [1e-3]) * 1.5
        ax.scatter([float(r[cost]) for r in blown], [top] * len(blown), marker="x", c="r", s=50, zorder=3,
                   label="blew up / incomplete")
        for r in blown:
            ax.annotate(str(r["label"]), (float(r[cost]), top), textcoords="offset points", xytext=(4, -10),
                        fontsize=7, color="r")
    front = pareto_front(ok, cost, error)
    if front:
        ax.step([float(r[cost]) for r in front], [float(r[error]) for r in front], where="post", color="k",
                lw=1.2, zorder=2, label="Pareto front")
        named: dict = {}
        for name, r in recommend(ok, cost, error).items():
            named.setdefault(id(r), [r, []])[1].append(name)
        for r, names in named.values():
            ax.annotate(" = ".join(names), (float(r[cost]), float(r[error])), textcoords="offset points",
                        xytext=(6, 6), fontsize=8)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("CPU time of the run (s, one thread)" if cost == "run_cpu_s" else "wall time of the run (s)")
    ax.set_ylabel("worst relative RMS error (Fx acoustic mean, eta, x, vx)")
    ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


# --------------------------------------------------------------------------- a study
def cost_estimate(point: dict) -> float:
    """Relative cost of a point, for the order of submission: particles (1/dx^2) times
    steps (duration / (cfl h), at a c0 that does not change much) times neighbours
    ((h/dx)^2), so duration (h/dx) / (cfl dx^3); co-simulation points count double."""
    dx, hdx = float(point["dx"]), float(point["h_over_dx"])
    c = float(point["duration"]) * hdx / (float(point["cfl"]) * dx**3)
    return 2 * c if point.get("coupling") not in ("prescribed", "monolithic") else c



def rescore(rows) -> list[dict]:
    """The rows with their errors recomputed from each point's saved series (series_dir)
    with the current :func:`errors_against`, so that a resumed study, whose points may
    have been measured by an earlier version, is scored one way."""
    for r in rows:
        f = Path(r.get("series_dir") or "") / f"point_{int(r['point_id']):03d}.npz"
        if r.get("status") != "ok" or not r.get("series_dir") or not f.exists():
            continue
        scene = point_scene(r)
        with np.load(f) as z:
            cols = {k: z[k] for k in z.files}
        table = np.zeros(len(cols["time"]), dtype=[(k, "f8") for k in cols])
        for k, v in cols.items():
            table[k] = v
        if r.get("reference", "linear") == "linear":
            mass = r.get("liquid_mass") or lattice_mass(scene)
            r["liquid_mass"] = mass
            ref = linear_reference(scene, cols["time"], mass)
        else:
            ref = load_series(r["reference_file"], cols["time"])
        complete = r.get("success") in (True, "True", 1) and float(r["sim_s"]) >= float(r["duration"]) - 1e-9
        r.update(errors_against(ref, table, scene, c0=r.get("c0"), complete=complete))
    return rows


def lattice_mass(scene) -> float:
    """The SPH liquid's mass (kg/m) on the scene's lattice (what the linear reference uses)."""
    if scene.body is not None:
        return MonolithicSolver.from_scene(scene).liquid.liquid_mass()
    motion = motion_from_scene(scene)
    cfg = sph_config(scene.tank, scene.liquid, scene.sph, **sound_speed_terms(scene, motion))
    return SPHSolver(cfg, kinematics=motion.kinematics(0.0)).liquid_mass()


def fine_reference(study: Study, out: Path, *, scheduler=None, n_workers=None, progress=True) -> Path:
    """For scenes without a linear reference: the monolithic (or prescribed) solver at
    :func:`reference_dx`, saved as out/series/reference.npz; returns its path."""
    dx_ref = reference_dx(study)
    point = dict(study.base, scene=study.scene, duration=study.duration, dx=dx_ref, family="reference",
                 label=f"reference dx={dx_ref:g}", reference="none", series_dir=str(out / "series"),
                 point_id=0, coupling="monolithic" if study.coupled else "prescribed")
    rows = run_sweep(run_reference, [point], out / "reference.csv", scheduler=scheduler, n_workers=n_workers,
                     progress=progress)
    if rows[0]["status"] != "ok" or rows[0].get("success") not in (True, "True", 1):
        raise ParameterError(f"the fine reference at dx = {dx_ref:g} m failed: {rows[0].get('error') or rows[0].get('message')}")
    return Path(rows[0]["series_file"])


def reference_dx(study: Study) -> float:
    """The fine reference's spacing: the study's finest dx over sqrt(2), so that every
    point, the finest included, is measured against a finer run (the dx family then shows
    the convergence towards it)."""
    return min([study.base["dx"]] + list(study.families.get("dx", []))) / math.sqrt(2.0)


def run_reference(point: dict) -> dict:
    """The fine reference run (a sweep task): its series saved, its cost returned."""
    scene = point_scene(point).replace(output={"snapshot_times": ()})
    with numba_threads(int(point.get("threads") or 1)):
        _warm_up(scene, scene.body is not None)
        cpu0 = _time.process_time()
        r = _run(scene, float(point["duration"]), point["coupling"], 0.0, "sph")
        r["cpu"] = _time.process_time() - cpu0
    path = save_series(Path(point["series_dir"]) / "reference.npz", r["table"])
    return dict(run_wall_s=r["wall"], run_cpu_s=r["cpu"], success=bool(r["success"]), message=r["message"],
                particles=r["particles"], series_file=str(path))


COSTS = {"wall": "run_wall_s", "cpu": "run_cpu_s"}


def run_study(study: Study, out, *, scheduler=None, n_workers=None, progress=True, resume=False,
              save_series_files=True, fmu_dir="dist", cost="wall") -> dict:
    """Run ``study`` into the folder ``out``: tradeoff.csv (every point, written by
    :func:`~slosh_fmu.studies.sweep.run_sweep` as they finish, then rewritten once with the errors
    recomputed from the saved series, :func:`rescore`), pareto.png, tradeoff.md (the recommendation
    table and every point). ``cost``: what the front is drawn against, 'wall' (the run's
    wall time) or 'cpu' (its CPU time: on a loaded shared machine the wall time of a
    one-thread run counts the waits for a core, the CPU time does not). Returns {'rows',
    'csv', 'png', 'table'}."""
    check_choice("cost", cost, tuple(COSTS))
    cost_key = COSTS[cost]
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    ref_file = None
    if study.reference == "fine":
        ref_file = fine_reference(study, out, scheduler=scheduler, n_workers=n_workers, progress=progress)
    pts = study_points(study, series_dir=out / "series" if save_series_files else None, reference_file=ref_file)
    if any(p["coupling"] not in ("prescribed", "monolithic") for p in pts):
        fmu_dir = Path(fmu_dir).resolve()
        ensure_fmus(fmu_dir)  # once, here: the workers would race to build them
        for p in pts:
            p["fmu_dir"] = str(fmu_dir)
    csv_path = out / "tradeoff.csv"
    pts.sort(key=cost_estimate, reverse=True)  # the longest first: the workers finish together
    rows = run_sweep(evaluate_point, pts, csv_path, scheduler=scheduler, n_workers=n_workers,
                     progress=progress, columns=COLUMNS, resume=resume)
    rows = rescore(rows)
    write_rows(csv_path, rows, COLUMNS)
    title = f"{study.scene}: {study.duration:g} s, reference {study.reference}"
    png = plot_pareto(rows, out / "pareto.png", title=title, cost=cost_key)
    table = recommendation_table(rows, title=f"{title}; front on {cost} time", cost=cost_key)
    (out / "tradeoff.md").write_text(table + "\n" + points_table(rows))
    return {"rows": rows, "csv": csv_path, "png": png, "table": table}
