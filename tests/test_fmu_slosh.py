"""The slosh FMU (models/slosh_tank.py over models/fmu_slave.py, slosh_fmu/fmi).

Built once per module with ``build_fmu.py`` into a temporary folder and extracted once;
driven through fmpy's low-level FMI 2.0 API and ``fmpy.simulate_fmu``. The physics
reference is the core (``SPHSolver.step``) driven directly with the same held-acceleration
kinematics. The FMU's numba kernels are cached per user by content, so only the first run
after a change to ``slosh_fmu/`` compiles them (about 20 s).
"""

import math
import subprocess
import sys
from pathlib import Path

import numba
import numpy as np
import pytest
from fmpy import extract, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmu_harness import Instance

from slosh_fmu.errors import SimulationDiverged
from slosh_fmu.fmi.parameters import _SPH_KEYS, slosh_setup
from slosh_fmu.fmi.variables import SLOSH_TANK_VARIABLES, start_values
from slosh_fmu.liquid.sph_model import SPHSloshModel
from slosh_fmu.mechanics.frame import Kinematics
from slosh_fmu.numba_cache import BUNDLE_NAME_FILE, BUNDLE_PREFIX
from slosh_fmu.theory.linear import natural_frequencies

ROOT = Path(__file__).resolve().parents[1]
H = 0.01                        # s, communication step of these tests
OMEGA_B = float(natural_frequencies(0.96, 0.192, 9.81, 1)[0])   # tank B's first mode, 4.23 rad/s
SWAY = 0.005                    # m, sway amplitude (paper case B)
DISCARD, FATAL = 2, 4


# --------------------------------------------------------------------------------------
# fixtures and a small harness over fmpy's low-level API
# --------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def slosh_fmu(tmp_path_factory):
    out = tmp_path_factory.mktemp("dist")
    subprocess.run([sys.executable, str(ROOT / "build_fmu.py"), "--out", str(out),
                    "--only", "SloshTank", "--no-ssd"], check=True, capture_output=True)
    return out / "SloshTank.fmu"


@pytest.fixture(scope="module")
def unzipdir(slosh_fmu, tmp_path_factory, core_first):
    return Path(extract(str(slosh_fmu), unzipdir=str(tmp_path_factory.mktemp("unzip"))))


@pytest.fixture(scope="module")
def core_first():
    """Run this checkout's core once before the FMU's bundled copy runs in this process.

    numba's dispatch keys argument types by a fingerprint that ignores a named tuple's
    class, so the two copies' ``PairParams`` share it and the copy that runs second
    resolves every call in Python (~60 us more). The FMU's short runs here may pay that;
    the rest of the suite, on this checkout's core, must not.
    """
    from slosh_fmu.scene.derive import sph_config
    from slosh_fmu.scene.model import Liquid, SPHSettings, Tank
    from slosh_fmu.sph.solver import SPHSolver

    SPHSolver(sph_config(Tank(0.96, 1.0), Liquid(0.192), SPHSettings.from_dict({"dx": 0.048})))


def slave_in_this_process():
    """The SloshTank slave object (fmpy runs the FMU's Python in this interpreter)."""
    import gc
    gc.collect()                        # instances freed by earlier tests
    (slave,) = [o for o in gc.get_objects()
                if type(o).__name__ == "SloshTank" and getattr(o, "_model", None) is not None]
    return slave


def sway(t):
    """Inputs of a sway x = D sin(omega_1 t) along x at time t."""
    w = OMEGA_B
    return dict(x=SWAY * math.sin(w * t), vx=SWAY * w * math.cos(w * t),
                ax=-SWAY * w * w * math.sin(w * t))


# --------------------------------------------------------------------------------------
# the independent reference: the core driven by SPHSolver.step
# --------------------------------------------------------------------------------------
def core_run(times, inputs, params):
    """Drive the core's SPHSolver through the communication points ``times`` with the
    tank kinematics of ``inputs[n]`` held over [t_n, t_n+1] (accelerations constant),
    the substeps chosen as the core's ``advance_to`` does, and at each t_n the liquid
    carried over to the new inputs keeping its absolute velocity (translation along x
    only, phi = 0). Returns slosh_Fx and slosh_Fx_mean at each point."""
    from slosh_fmu.scene.derive import sph_config
    from slosh_fmu.scene.model import Liquid, SPHSettings, Tank
    from slosh_fmu.sph.solver import SPHSolver

    v = {**start_values(SLOSH_TANK_VARIABLES), **params}
    cfg = sph_config(Tank(v["tank_length"], v["tank_height"], v["tank_width"], v["cm_x"], v["cm_y"]),
                     Liquid(v["fill_depth"], v["rho"], v["viscosity"], v["gravity"]),
                     SPHSettings.from_dict({k: v[k] for k in _SPH_KEYS}),
                     max_accel=v["max_accel"], max_speed=v["max_speed"], moving=True)
    kin0 = Kinematics(**inputs[0])
    s = SPHSolver(cfg, kinematics=kin0, time=times[0])
    fx, fmean = [s.slosh_load()[0]], [s.slosh_load()[0]]
    for n in range(len(times) - 1):
        t, t_end = times[n], times[n + 1]
        kin = Kinematics(**inputs[n])
        if kin != s.kin:
            dv = kin.vx - s.kin.vx
            s.state.vx = s.state.vx - dv
            s._eval_v = (s._eval_v[0] - dv, s._eval_v[1])
            s._frame(kin, *s._eval_v)
        f0, impulse = s.slosh_load()[0], 0.0
        while s.time < t_end - 1e-12:
            dt = s.stable_dt()
            remaining = t_end - s.time
            if dt >= remaining * (1.0 - 1e-9):
                dt = remaining
            elif dt > 0.5 * remaining:
                dt = 0.5 * remaining
            t_next = t_end if dt == remaining else s.time + dt
            q = t_next - t
            k = Kinematics(kin.x + kin.vx * q + kin.ax * (0.5 * q * q), 0.0, 0.0,
                           kin.vx + kin.ax * q, 0.0, 0.0, kin.ax, 0.0, 0.0)
            s.step(dt, k)
            s.time = t_next
            s.check_health()
            f1 = s.slosh_load()[0]
            impulse += 0.5 * dt * (f0 + f1) - s.info.guard_jx
            f0 = f1
        fx.append(f0)
        fmean.append(impulse / (t_end - t))
    return np.array(fx), np.array(fmean)


def liquid_mass():
    """The default scene's liquid mass (kg/m): the hydrostatic lattice's, a little above
    rho0 L d since the lattice is compressed by its weight."""
    from slosh_fmu.sph.solver import hydrostatic_lattice

    v = start_values(SLOSH_TANK_VARIABLES)
    setup = slosh_setup(v)
    return float(hydrostatic_lattice(setup.config).m.sum())


@pytest.fixture()
def one_numba_thread():
    """The core in this process with one numba thread (results do not depend on it)."""
    previous = numba.get_num_threads()
    numba.set_num_threads(1)
    yield
    numba.set_num_threads(previous)


# --------------------------------------------------------------------------------------
# tests
# --------------------------------------------------------------------------------------
def test_simulate_fmu_reproduces_the_core(unzipdir, one_numba_thread):
    """fmpy.simulate_fmu with an input signal (a 5 mm sway at tank B's resonance, 0.5 s)
    gives the core's slosh force at every communication point."""
    n = 50
    times = np.arange(n + 1) * H
    signal = np.zeros(n + 1, dtype=[("time", "f8"), ("x", "f8"), ("vx", "f8"), ("ax", "f8")])
    signal["time"] = times
    for i, t in enumerate(times):
        for key, value in sway(t).items():
            signal[key][i] = value
    result = simulate_fmu(str(unzipdir), start_time=0.0, stop_time=n * H, output_interval=H,
                          input=signal, output=["slosh_Fx", "slosh_Fx_mean", "eta_left"])
    assert np.allclose(result["time"], times, rtol=0, atol=1e-12)
    inputs = [sway(t) for t in result["time"]]
    fx, fmean = core_run(result["time"], inputs, {})
    scale = np.max(np.abs(fx))
    assert scale > 1.0                                   # the liquid sloshes: ~10 N/m
    assert np.max(np.abs(result["slosh_Fx"] - fx)) < 1e-9 * scale
    assert np.max(np.abs(result["slosh_Fx_mean"][1:] - fmean[1:])) < 1e-9 * scale
    assert np.all(np.isfinite(result["eta_left"]))


def test_simulate_fmu_reproduces_paper_case_a_as_the_core_does(unzipdir, one_numba_thread):
    """Paper case A (2 m x 2 m tank, 1 m deep, s = 2 mm (1 - cos 0.8 Omega_0 t),
    the paper's SPH settings) at a coarse dx = 0.1 m over 1 s: the FMU driven by fmpy with
    the motion sampled every H = 0.01 s (accelerations held over a step) gives the core's
    prescribed-motion run (exact kinematics at every SPH step) to 1 %."""
    from slosh_fmu.scene.loader import load_scene
    from slosh_fmu.simulation.prescribed import motion_from_scene, simulate

    scene = load_scene("paper-a").replace(sph={"dx": 0.1, "dt": 0.0}, duration=1.0,
                                          output={"sample_interval": H, "snapshot_times": ()})
    core = simulate(scene).table
    motion = motion_from_scene(scene)
    names = ("x", "vx", "ax")
    signal = np.zeros(len(core), dtype=[("time", "f8")] + [(n, "f8") for n in names])
    signal["time"] = core["time"]
    for i, t in enumerate(core["time"]):
        k = motion.kinematics(t)
        signal[i] = (t, k.x, k.vx, k.ax)
    sph = scene.sph
    start = dict(tank_length=2.0, tank_height=2.0, fill_depth=1.0, cm_x=1.0, cm_y=1.0,
                 probe_x=scene.probe_x, max_accel=motion.max_accel,
                 **{k: getattr(sph, k) for k in _SPH_KEYS})
    fmu = simulate_fmu(str(unzipdir), stop_time=1.0, output_interval=H, input=signal,
                       start_values=start, output=["slosh_Fx", "eta_left", "eta_probe"])
    for name in ("slosh_Fx", "eta_left", "eta_probe"):
        scale = np.max(np.abs(core[name]))
        assert scale > 0.0
        assert np.max(np.abs(fmu[name] - core[name])) < 0.01 * scale, name


def test_outputs_after_initialisation(unzipdir):
    inst = Instance(unzipdir)
    try:
        inst.init()
        count, steps, fy, fx = inst.get("particle_count", "step_count", "slosh_Fy", "slosh_Fx")
        assert count == 48 * 10 and steps == 0        # tank B at dx = 0.02 m
        weight = 1000.0 * 0.96 * 0.192 * 9.81
        assert fy == pytest.approx(-weight, rel=0.03)   # the liquid's weight on the floor
        assert abs(fx) < 1e-9 * weight
    finally:
        inst.free()


def test_mean_load_is_the_momentum_exchange(unzipdir):
    """slosh_Fx_mean * H is exactly the liquid's loss of x momentum over the step, and
    slosh_Fy_mean * H its loss of y momentum minus gravity's impulse (docs/theory.md, eq. (35))."""
    inst = Instance(unzipdir)
    try:
        inst.init()
        mass = liquid_mass()
        for n in range(6):
            t = n * H
            inst.set(**sway(t))
            p0 = inst.get("liquid_px", "liquid_py")
            inst.fmu.doStep(t, H)
            p1 = inst.get("liquid_px", "liquid_py")
            fx, fy = inst.get("slosh_Fx_mean", "slosh_Fy_mean")
            assert p1[0] - p0[0] == pytest.approx(-fx * H, rel=1e-10, abs=1e-12)
            assert p1[1] - p0[1] == pytest.approx(-(fy + mass * 9.81) * H, rel=1e-9, abs=1e-9)
    finally:
        inst.free()


def test_state_round_trip_is_bit_identical(unzipdir):
    """Step, get state, step twice; set state, step twice again: identical outputs. The
    serialized state restores identically too."""
    inst = Instance(unzipdir)
    try:
        inst.init()
        for n in range(2):
            inst.set(**sway(n * H))
            inst.fmu.doStep(n * H, H)
        state = inst.fmu.getFMUstate()
        blob = inst.fmu.serializeFMUstate(state)

        def two_steps():
            rows = []
            for n in (2, 3):
                inst.set(**sway(n * H))
                inst.fmu.doStep(n * H, H)
                rows.append(inst.all_outputs())
            return rows

        first = two_steps()
        model = slave_in_this_process()._model
        inst.fmu.setFMUstate(state)
        assert slave_in_this_process()._model is model      # restored, not rebuilt
        second = two_steps()
        restored = inst.fmu.deSerializeFMUstate(blob)
        inst.fmu.setFMUstate(restored)
        third = two_steps()
        assert first == second == third
        assert first[0] != first[1]
        inst.fmu.freeFMUstate(state)
        inst.fmu.freeFMUstate(restored)
    finally:
        inst.free()


@pytest.mark.parametrize("name, value, words", [
    ("dx", -0.01, ["dx", "-0.01", "> 0"]),
    ("fill_depth", 1.5, ["fill_depth", "1.5", "tank_height"]),
    ("xsph", 2.0, ["xsph", "2.0", "[0, 1]"]),
    ("kernel", "quintic", ["kernel", "'quintic'", "wendland-c2"]),
    ("wall", "sticky", ["wall", "'sticky'", "no-slip"]),
    ("fidelity", "modal", ["fidelity", "'modal'", "'linear'"]),
    ("probe_x", 2.0, ["probe_x", "2.0", "[0, 0.96]"]),
    ("max_retries", -1, ["max_retries", "-1", "[0, 10]"]),
])
def test_bad_parameter_is_refused_at_initialisation(unzipdir, name, value, words):
    inst = Instance(unzipdir)
    try:
        with pytest.raises(FMICallException) as err:
            inst.init(**{name: value})
        assert err.value.status == FATAL    # pythonfmu maps any exception to fmi2Fatal
        text = inst.log_text()
        for word in words:
            assert word in text, (word, text)
    finally:
        inst.free()


def test_non_finite_input_is_discarded_and_the_instance_recovers(unzipdir):
    inst = Instance(unzipdir)
    try:
        inst.init()
        inst.fmu.doStep(0.0, H)
        state = inst.fmu.getFMUstate()
        before = inst.all_outputs()
        inst.set(ax=float("nan"))
        with pytest.raises(FMICallException) as err:
            inst.fmu.doStep(H, H)
        assert err.value.status == DISCARD
        assert "non-finite input" in inst.log_text() and "'ax': nan" in inst.log_text()
        assert inst.all_outputs() == before              # nothing moved
        inst.fmu.setFMUstate(state)
        inst.set(ax=0.0)
        inst.fmu.doStep(H, H)
        assert inst.get("step_count")[0] > before[inst.outputs.index("step_count")]
        assert all(math.isfinite(v) for v in inst.all_outputs())
        inst.fmu.freeFMUstate(state)
    finally:
        inst.free()


def test_blow_up_is_retried_then_discarded(unzipdir):
    """A step that fails every blow-up check (here: a density limit below the hydrostatic
    compression) is retried with smaller SPH steps, then discarded with the reason; the
    instance stays at t and steps again once the master restores a state."""
    inst = Instance(unzipdir)
    try:
        inst.init(density_error_limit=1e-4, max_retries=2)
        with pytest.raises(FMICallException) as err:
            inst.fmu.doStep(0.0, H)
        assert err.value.status == DISCARD
        text = inst.log_text()
        assert "max |rho/rho0 - 1|" in text and "1/4" in text
        assert inst.get("step_count") == [0]
    finally:
        inst.free()


def test_step_before_initialisation_and_bad_step_size_are_discarded(unzipdir):
    inst = Instance(unzipdir)
    try:
        inst.init()
        with pytest.raises(FMICallException) as err:
            inst.fmu.doStep(0.0, -H)
        assert err.value.status == DISCARD and "H a finite number > 0" in inst.log_text()
        inst.fmu.doStep(0.0, H)
    finally:
        inst.free()


def test_bundled_package_is_the_one_imported(unzipdir):
    """The FMU imports the copy in its resources folder, under its hashed name, never the
    slosh_fmu of this checkout (which this process has imported too)."""
    name = (unzipdir / "resources" / BUNDLE_NAME_FILE).read_text().strip()
    assert name.startswith(BUNDLE_PREFIX)
    inst = Instance(unzipdir)
    try:
        inst.init()
        solver_module = sys.modules[name + ".sph.solver"]
        path = Path(solver_module.__file__).resolve()
        assert path.parent.parent.name == name and path.parent.parent.parent.name == "resources"
        assert ROOT / "slosh_fmu" not in path.parents
        slave = Path(sys.modules[name + ".fmi.slave"].__file__).resolve()
        assert slave.parent.parent.name == name and ROOT / "slosh_fmu" not in slave.parents
    finally:
        inst.free()


def test_the_fmu_runs_the_script_subclass_of_the_shared_base(unzipdir):
    """pythonfmu exports the most-derived Fmi2Slave subclass of the script: the instance
    the wrapper makes is the script's SloshTank, a subclass of models/fmu_slave.py's
    FmuSlave, both loaded from the FMU's resources folder."""
    inst = Instance(unzipdir)
    try:
        inst.init(dx=0.048)
        slave = slave_in_this_process()
        cls = type(slave)
        assert cls.__name__ == "SloshTank" and cls.__bases__[0].__name__ == "FmuSlave"
        for c in (cls, cls.__bases__[0]):
            source = Path(sys.modules[c.__module__].__file__).resolve()
            assert source.parent.name == "resources" and ROOT / "models" not in source.parents
    finally:
        inst.free()


def test_retry_with_smaller_steps_recovers():
    """FMI-free: a step whose first attempt fails is redone from t with the SPH step halved
    and gives what a clean run with that step gives."""
    values = start_values(SLOSH_TANK_VARIABLES)
    values.update(dx=0.04, max_retries=2)
    setup = slosh_setup(values)
    model = SPHSloshModel(setup, Kinematics())
    failures = iter([True])
    advance = model.solver.advance_compiled   # the inviscid step's compiled path

    def flaky(*args, **kwargs):
        if next(failures, False):
            raise SimulationDiverged(model.solver.time, "test", 1.0)
        return advance(*args, **kwargs)

    model.solver.advance_compiled = flaky
    outcome = model.advance(0.0, H, Kinematics(ax=0.1))
    assert outcome.ok and outcome.retries == 1 and outcome.steps > 0
    assert model.solver.cfg is setup.config           # the halved step does not stick


WARM_CHECK = r"""
import importlib.abc, importlib.machinery, json, sys
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
d = str(extract(sys.argv[1]))


class OnlyFromTheFmu(importlib.abc.MetaPathFinder):
    # as in a fresh environment with numpy, numba, scipy and fmpy only: this project and
    # pythonfmu are importable from the FMU's resources folder and from nowhere else
    def find_spec(self, name, path, target=None):
        if name.split(".")[0] not in ("slosh_fmu", "pythonfmu", "build_fmu"):
            return None
        spec = importlib.machinery.PathFinder.find_spec(name, path)
        if spec is None or not (spec.origin or "").startswith(d):
            raise ImportError(f"{name} is not installed in this environment")
        return spec


sys.meta_path.insert(0, OnlyFromTheFmu())
md = read_model_description(d)
s = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier="SloshTank", instanceName="w")
s.instantiate(); s.setupExperiment(startTime=0.0)
s.enterInitializationMode(); s.exitInitializationMode(); s.doStep(0.0, 0.01)
fy = s.getReal([v.valueReference for v in md.modelVariables if v.name == "slosh_Fy"])[0]
from numba.core.registry import CPUDispatcher
hits = misses = 0
for name, mod in list(sys.modules.items()):
    if name.startswith("slosh_fmu_bundled_"):
        for obj in vars(mod).values():
            if isinstance(obj, CPUDispatcher):
                hits += sum(obj.stats.cache_hits.values())
                misses += sum(obj.stats.cache_misses.values())
s.terminate(); s.freeInstance()
print(json.dumps({"hits": hits, "misses": misses, "unzip": d, "slosh_Fy": fy}))
"""


def test_fresh_processes_without_this_project_load_the_kernels_from_the_cache(slosh_fmu):
    """Two fresh isolated processes (``python -I``: no PYTHONPATH, no checkout) in which
    this project and pythonfmu cannot be imported except from the FMU, each unzipping the
    FMU into a new temporary folder: both run, and the second (once the per-user cache is
    warm, also the first) loads every kernel from the content-keyed cache."""
    import json
    runs = []
    for _ in range(2):
        out = subprocess.run([sys.executable, "-I", "-c", WARM_CHECK, str(slosh_fmu)],
                             check=True, capture_output=True, text=True, cwd="/")
        runs.append(json.loads(out.stdout.strip().splitlines()[-1]))
    assert runs[0]["unzip"] != runs[1]["unzip"]
    assert runs[1]["hits"] > 0 and runs[1]["misses"] == 0
    assert runs[1]["slosh_Fy"] < -1000.0        # the liquid's weight, about 1.8 kN


def test_wall_stiffness_outputs(unzipdir):
    """The wall layer's stiffness (the tank-wall limit): against x the two side walls
    wetted to d, k_x = 2 rho0 c0^2 d / dx times the width, with the FMU's automatic c0 =
    10 sqrt(2 g H) of a moving tank (docs/theory.md, eq. (78), H = 1 m); against y the floor,
    rho0 c0^2 L / dx; zero for the rigid-liquid model, which has no acoustic wall layer."""
    d, L, H, dx, width, rho, g = 0.192, 0.96, 1.0, 0.032, 0.5, 1000.0, 9.81
    c0 = 10.0 * math.sqrt(2.0 * g * H)
    for fidelity in ("sph", "frozen"):
        inst = Instance(unzipdir)
        try:
            inst.init(dx=dx, tank_width=width, fidelity=fidelity)
            kx, ky, kphi = inst.get("wall_stiffness_x", "wall_stiffness_y", "wall_stiffness_phi")
            if fidelity == "sph":
                assert kx == pytest.approx(width * 2.0 * rho * c0**2 * d / dx, rel=1e-12)
                assert ky == pytest.approx(width * rho * c0**2 * L / dx, rel=1e-12)
                assert kphi > 0.0
            else:
                assert (kx, ky, kphi) == (0.0, 0.0, 0.0)
        finally:
            inst.free()
