"""What the slosh and rigid-tank FMUs need besides FMI itself (issue 4).

1. **A numba cache keyed by content** (:class:`ContentCacheLocator`,
   :func:`install_cache_locator`). fmpy and libcosim unzip every FMU into a fresh temporary
   folder and numba's stock cache is keyed by the source path, so each new process would
   recompile the kernels. Inside an FMU this package is bundled under a name that carries
   the hash of its sources (``slosh_fmu_bundled_<version>_<hash>``, see ``build_fmu.py``);
   the locator caches the kernels of such a bundle in a per-user folder named after the
   bundle, with the file's content hash as the freshness stamp.
2. **The variable tables** of both FMUs (:data:`SLOSH_TANK_VARIABLES`,
   :data:`RIGID_TANK_VARIABLES`; units in :data:`UNITS`): names, causality, type, start
   value, unit, description and, for outputs, which inputs they depend on at the same
   instant. The slaves register from them; ``build_fmu.py`` writes the units,
   descriptions and ModelStructure from them.
3. **The models behind the slaves**, FMI-free so they test without an FMU: the slosh
   model contract (:class:`SloshModel`; ``advance``, ``outputs``, ``get_state``,
   ``set_state``), the registry :data:`FIDELITIES` (``'sph'``, :class:`SPHSloshModel`;
   ``'frozen'``, ``'linear'``, ``'auto'`` in :mod:`slosh_fmu.fidelity`) and
   :class:`RigidTankModel`.

Only the standard library, numba and the package's ``errors`` are imported at the top of
this module, so that a slave can install the cache locator before any kernel module of the
bundled package is imported; the physics core is imported inside the functions that use it.
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
import os
import re
import sys
import threading
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple, Protocol

from numba.core import caching as _nb_caching

from .errors import ParameterError, SimulationDiverged, check_choice, check_range

#: Prefix of the bundled copy's package name inside an FMU (``build_fmu.py``).
BUNDLE_PREFIX = "slosh_fmu_bundled_"
#: The file in an FMU's resources folder that names the bundled package.
BUNDLE_NAME_FILE = "slosh_fmu_bundle.txt"
#: Environment variable that overrides the folder of the content-keyed numba cache.
CACHE_DIR_ENV = "SLOSH_FMU_CACHE_DIR"
#: Environment variable that, set to anything, leaves numba's stock cache in charge.
STOCK_CACHE_ENV = "SLOSH_FMU_STOCK_NUMBA_CACHE"


# --------------------------------------------------------------------------------------
# 1. numba cache keyed by content
# --------------------------------------------------------------------------------------
def cache_root() -> Path:
    """The per-user folder of the content-keyed numba cache: ``$SLOSH_FMU_CACHE_DIR`` if
    set, else ``<user cache dir>/slosh_fmu/numba`` (numba's bundled appdirs; on Linux
    ``~/.cache/slosh_fmu/numba``)."""
    env = os.environ.get(CACHE_DIR_ENV)
    if env:
        return Path(env)
    try:
        from numba.misc.appdirs import AppDirs
        return Path(AppDirs("slosh_fmu", appauthor=False).user_cache_dir) / "numba"
    except ImportError:  # pragma: no cover - numba without its vendored appdirs
        return Path.home() / ".cache" / "slosh_fmu" / "numba"


def bundle_of(py_file: str | os.PathLike) -> str | None:
    """The bundled package (``slosh_fmu_bundled_*`` folder name) that ``py_file`` lies in,
    or None if it lies in none."""
    for parent in Path(py_file).parents:
        if parent.name.startswith(BUNDLE_PREFIX):
            return parent.name
    return None


def _file_digest(path: str) -> str:
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


class ContentCacheLocator(_nb_caching._CacheLocator):
    """numba cache locator for the kernels of a bundled copy of this package.

    Cache folder: ``cache_root() / <bundle name>`` (the name carries the hash of every
    source file of the bundle, so a change anywhere in the package, including a callee in
    another module, gives a fresh folder); freshness stamp: the SHA-256 of the source
    file; disambiguator: the function's first line, as numba's own locators do. Files
    outside a bundle are left to numba's stock locators (``from_function`` returns None).
    """

    _slosh_fmu_locator = True   # marker: install once even if this module is loaded twice

    def __init__(self, py_func, py_file, bundle):
        self._py_file = py_file
        self._lineno = py_func.__code__.co_firstlineno
        self._cache_path = str(cache_root() / bundle)
        self._stamp = _file_digest(py_file)

    def get_cache_path(self):
        return self._cache_path

    def get_source_stamp(self):
        return self._stamp

    def get_disambiguator(self):
        return str(self._lineno)

    @classmethod
    def from_function(cls, py_func, py_file):
        bundle = bundle_of(py_file)
        if bundle is None or not os.path.isfile(py_file):
            return None
        self = cls(py_func, py_file, bundle)
        try:
            self.ensure_cache_path()
        except OSError:
            return None    # not writable: numba's stock locators take over
        return self


def _cache_impl_class():
    """numba's CacheImpl (its name lost the underscore in numba 0.59)."""
    impl = getattr(_nb_caching, "CacheImpl", None) or getattr(_nb_caching, "_CacheImpl", None)
    if impl is None or not hasattr(impl, "_locator_classes"):  # pragma: no cover
        raise ImportError("numba.core.caching has no CacheImpl._locator_classes; "
                          f"numba {getattr(_nb_caching, 'numba', None)} is not supported")
    return impl


def install_cache_locator() -> bool:
    """Put :class:`ContentCacheLocator` first in numba's locator list (idempotent).

    Must run before the bundled package's kernel modules are imported: numba picks a
    function's locator when the ``@njit(cache=True)`` decorator runs. Returns True if it
    was installed now, False if it already was (or ``$SLOSH_FMU_STOCK_NUMBA_CACHE`` is
    set, for comparisons with numba's own cache).
    """
    classes = _cache_impl_class()._locator_classes
    if any(getattr(c, "_slosh_fmu_locator", False) for c in classes):
        return False
    if os.environ.get(STOCK_CACHE_ENV):
        return False    # benchmarks: numba's stock, path-keyed cache
    classes.insert(0, ContentCacheLocator)
    pkg = __name__.rpartition(".")[0]
    if pkg.startswith(BUNDLE_PREFIX):
        late = [m for m in ("solver", "forces", "kernels", "frame", "surface")
                if f"{pkg}.{m}" in sys.modules]
        if late:
            warnings.warn(f"{pkg}: kernel modules {late} were imported before the cache "
                          "locator; their kernels use numba's stock cache")
    return True


_WORKER = None
_WORKER_LOCK = threading.Lock()


def compute(n_threads: int, fn, *args):
    """Run ``fn(*args)`` with ``n_threads`` numba threads (0: numba's default) in this
    process's compute thread and return its result; exceptions propagate.

    Inside a pythonfmu FMU, numba code run directly in an FMI call (Python entered from
    the C++ wrapper through ``PyGILState_Ensure``) corrupts the heap now and then: the host
    aborts at exit with "corrupted double-linked list" (measured with a 10-line FMU holding
    one ``@njit(parallel=True)`` kernel, fmpy host: 22 of 60 runs; the same kernel in a
    Python thread: 0 of 56). So the slosh FMU does all its numba work in one long-lived
    worker thread, shared by the instances of a process (a hand-off costs some 30 us).
    """
    global _WORKER
    with _WORKER_LOCK:
        if _WORKER is None:
            from concurrent.futures import ThreadPoolExecutor
            _WORKER = ThreadPoolExecutor(max_workers=1, thread_name_prefix="slosh_fmu")
    return _WORKER.submit(_with_threads, n_threads, fn, args).result()


_WORKER_THREADS = [0]    # the compute thread's numba thread count (0: numba's default)


def _with_threads(n_threads, fn, args):
    """In the compute thread: set its numba thread count when it changes, then run."""
    if n_threads != _WORKER_THREADS[0]:
        import numba
        full = numba.config.NUMBA_NUM_THREADS
        numba.set_num_threads(full if n_threads <= 0 else min(int(n_threads), full))
        _WORKER_THREADS[0] = n_threads
    return fn(*args)


# --------------------------------------------------------------------------------------
# 2. Variable tables
# --------------------------------------------------------------------------------------
class VarSpec(NamedTuple):
    """One FMU variable.

    ``causality``: 'parameter' (fixed, set before initialisation), 'input' or 'output';
    ``type``: 'Real', 'Integer' or 'String'; ``start``: the start value (parameters and
    inputs); ``unit``: a name in :data:`UNITS` or None (dimensionless); ``depends``: for an
    output, the inputs it depends on at the same instant (ModelStructure/Outputs);
    ``init_depends``: the inputs its initial value depends on (InitialUnknowns; the
    parameters are always listed).
    """

    name: str
    causality: str
    type: str
    start: object
    unit: str | None
    description: str
    depends: tuple = ()
    init_depends: tuple = ()


#: Unit name -> SI base-unit exponents (FMI 2.0 UnitDefinitions/BaseUnit).
UNITS: dict[str, dict[str, int]] = {
    "m": {"m": 1},
    "rad": {"rad": 1},
    "s": {"s": 1},
    "m/s": {"m": 1, "s": -1},
    "rad/s": {"rad": 1, "s": -1},
    "m/s2": {"m": 1, "s": -2},
    "rad/s2": {"rad": 1, "s": -2},
    "N": {"kg": 1, "m": 1, "s": -2},
    "N.m": {"kg": 1, "m": 2, "s": -2},
    "N.s": {"kg": 1, "m": 1, "s": -1},
    "J": {"kg": 1, "m": 2, "s": -2},
    "kg": {"kg": 1},
    "kg.m2": {"kg": 1, "m": 2},
    "kg/m3": {"kg": 1, "m": -3},
    "Pa.s": {"kg": 1, "m": -1, "s": -1},
    "N/m": {"kg": 1, "s": -2},
    "N.m/rad": {"kg": 1, "m": 2, "s": -2, "rad": -1},
}

KINEMATIC_INPUTS = (
    ("x", "m", "x of the tank's centre of mass C, inertial frame"),
    ("y", "m", "y of C, inertial frame"),
    ("phi", "rad", "tank angle, body to inertial frame"),
    ("vx", "m/s", "velocity of C along x, inertial frame"),
    ("vy", "m/s", "velocity of C along y, inertial frame"),
    ("omega", "rad/s", "angular velocity of the tank"),
    ("ax", "m/s2", "acceleration of C along x, inertial frame (held over a step)"),
    ("ay", "m/s2", "acceleration of C along y, inertial frame (held over a step)"),
    ("alpha", "rad/s2", "angular acceleration of the tank (held over a step)"),
)

#: The wall layer's stiffness against the tank's rigid motion (issue 7): outputs of the
#: slosh FMU, inputs of the rigid FMU (same names connect), from which the rigid FMU
#: derives the tank-wall mode omega_w and the longest stable communication step.
WALL_STIFFNESS = (
    ("wall_stiffness_x", "N/m", "stiffness of the liquid's wall layer against the tank's x "
     "motion, rho0 c0^2 (wetted wall length) / dx, times tank_width (0: no acoustic wall "
     "layer, fidelity frozen or linear)"),
    ("wall_stiffness_y", "N/m", "the same against the tank's y motion"),
    ("wall_stiffness_phi", "N.m/rad", "the same against the tank's rotation about C"),
)

_PHI = ("phi",)
_MOMENTUM = ("phi", "vx", "vy", "omega")


def _p(name, start, unit, description, vtype="Real"):
    return VarSpec(name, "parameter", vtype, start, unit, description)


def _o(name, unit, description, vtype="Real", init=_PHI, depends=()):
    return VarSpec(name, "output", vtype, None, unit, description, depends, init)


#: The slosh FMU's variables, in value-reference order (issue 4: the names are the public
#: contract). Defaults: paper tank B (SPEC §7) at dx = 0.02 m (48 x 10 = 480 particles),
#: with the field's clean-pressure settings (Wendland C2, delta-SPH 0.1, artificial
#: viscosity 0.01, no XSPH): the slosh force is this FMU's main output and the paper's
#: Gaussian + XSPH choice gives a noisy wall pressure at coarse dx (SPEC §4).
SLOSH_TANK_VARIABLES: tuple[VarSpec, ...] = (
    *(VarSpec(n, "input", "Real", 0.0, u, d) for n, u, d in KINEMATIC_INPUTS),
    _o("slosh_Fx", "N", "slosh force of the liquid on the tank along x, inertial, times tank_width"),
    _o("slosh_Fy", "N", "slosh force of the liquid on the tank along y, inertial, times tank_width"),
    _o("slosh_Mz", "N.m", "slosh torque of the liquid on the tank about C, times tank_width"),
    _o("eta_left", "m",
       "free-surface elevation above the still level at the left wall (-fill_depth where dry)"),
    _o("eta_right", "m",
       "free-surface elevation above the still level at the right wall (-fill_depth where dry)"),
    _o("eta_probe", "m",
       "free-surface elevation above the still level at probe_x (-fill_depth where dry)"),
    _o("liquid_px", "N.s", "liquid momentum along x, inertial, times tank_width", init=_MOMENTUM),
    _o("liquid_py", "N.s", "liquid momentum along y, inertial, times tank_width", init=_MOMENTUM),
    _o("liquid_kinetic_energy", "J", "liquid kinetic energy, inertial frame, times tank_width",
       init=_MOMENTUM),
    _o("density_error_max", None, "max |rho/rho0 - 1| over the particles"),
    _o("particle_count", None, "number of fluid particles", "Integer", init=()),
    _o("step_count", None, "SPH time steps taken so far", "Integer", init=()),
    _o("slosh_Fx_mean", "N", "impulse of slosh_Fx over the last communication step / H"),
    _o("slosh_Fy_mean", "N", "impulse of slosh_Fy over the last communication step / H"),
    _o("slosh_Mz_mean", "N.m", "angular impulse of slosh_Mz over the last communication step / H"),
    *(_o(n, u, d, init=(), depends=()) for n, u, d in WALL_STIFFNESS),
    _p("tank_length", 0.96, "m", "inner length L of the tank"),
    _p("tank_height", 1.0, "m", "inner height of the tank"),
    _p("fill_depth", 0.192, "m", "still liquid depth d"),
    _p("tank_width", 1.0, "m", "width out of the plane; forces are per unit width times it"),
    _p("cm_x", 0.48, "m", "x of the empty tank's centre of mass from the inner bottom-left corner"),
    _p("cm_y", 0.5, "m", "y of the empty tank's centre of mass from the inner bottom-left corner"),
    _p("probe_x", 0.48, "m", "x of the surface probe eta_probe from the left wall"),
    _p("rho", 1000.0, "kg/m3", "liquid density rho0"),
    _p("viscosity", 0.0, "Pa.s", "dynamic viscosity (0: inviscid, as the paper)"),
    _p("gravity", 9.81, "m/s2", "gravity, along -y of the inertial frame"),
    _p("dx", 0.02, "m", "particle spacing"),
    _p("kernel", "wendland-c2", None, "SPH kernel: gaussian, wendland-c2 or cubic-spline", "String"),
    _p("h_over_dx", 1.5, None, "smoothing length h / dx (Wendland C2 at 1.3 grows an interior instability in inviscid sloshing; 1.45 is stable)"),
    _p("sound_speed", 0.0, "m/s", "artificial sound speed c0 (0: automatic, SPEC §2)"),
    _p("max_accel", 0.0, "m/s2", "largest |a_C| expected, for the automatic c0"),
    _p("dt", 0.0, "s", "fixed SPH time step (0: adaptive from cfl and force_factor)"),
    _p("cfl", 0.2, None, "acoustic CFL number of the adaptive step"),
    _p("force_factor", 0.25, None, "factor of the force condition of the adaptive step"),
    _p("xsph", 0.0, None, "XSPH factor of eq. 11 (paper 0.3)"),
    _p("artificial_viscosity", 0.01, None, "Monaghan's artificial viscosity alpha (paper 0)"),
    _p("delta_sph", 0.1, None, "delta-SPH density diffusion (paper 0)"),
    _p("wall", "free-slip", None, "wall condition: free-slip or no-slip", "String"),
    _p("wall_pressure", "ghost", None, "how the walls hold the hydrostatic pressure: ghost "
       "(hydrostatic mirror ghosts, SPEC 4) or field (plain mirror ghosts plus a "
       "conservative wall field: closes the inviscid energy budget)", "String"),
    _p("density_error_limit", 0.2, None, "blow-up check on max |rho/rho0 - 1|"),
    _p("fidelity", "sph", None, "liquid model: sph (SPH), linear (modal EMM, translation and "
       "pitch), frozen (rigid liquid) or auto (linear, switching to sph when the liquid "
       "leaves the linear regime)", "String"),
    _p("n_modes", 10, None, "antisymmetric sloshing modes of fidelity linear and auto",
       "Integer"),
    _p("auto_wall_fraction", 0.1, None, "auto: switch to sph when |eta| at a wall exceeds "
       "this fraction of min(fill_depth, tank_height - fill_depth)"),
    _p("max_retries", 3, None, "retries of a failed step with the SPH step halved each time",
       "Integer"),
    _p("num_threads", 1, None, "numba threads while the FMU computes (0: numba's setting)",
       "Integer"),
)

#: The rigid FMU's load inputs, in the order ``RigidTankModel`` takes them.
RIGID_LOAD_INPUTS = ("slosh_Fx", "slosh_Fy", "slosh_Mz", "ext_Fx", "ext_Fy", "ext_Mz")
_STIFFNESS = tuple(n for n, _, _ in WALL_STIFFNESS)
_STATE_OUT = dict(init=(), depends=())
_ACC_OUT = dict(init=RIGID_LOAD_INPUTS, depends=RIGID_LOAD_INPUTS)

#: The rigid-tank FMU's variables, in value-reference order. Mass and inertia are those
#: of the empty tank in the basis of the slosh forces (per tank width, like them).
RIGID_TANK_VARIABLES: tuple[VarSpec, ...] = (
    VarSpec("slosh_Fx", "input", "Real", 0.0, "N", "slosh force on the tank along x, inertial"),
    VarSpec("slosh_Fy", "input", "Real", 0.0, "N", "slosh force on the tank along y, inertial"),
    VarSpec("slosh_Mz", "input", "Real", 0.0, "N.m", "slosh torque on the tank about C"),
    VarSpec("ext_Fx", "input", "Real", 0.0, "N", "applied force on the tank along x, inertial"),
    VarSpec("ext_Fy", "input", "Real", 0.0, "N", "applied force on the tank along y, inertial"),
    VarSpec("ext_Mz", "input", "Real", 0.0, "N.m", "applied torque on the tank about C"),
    *(_o(n, u, d, **_STATE_OUT) for n, u, d in KINEMATIC_INPUTS[:6]),
    _o("ax", "m/s2", "acceleration of C along x, inertial frame", **_ACC_OUT),
    _o("ay", "m/s2", "acceleration of C along y, inertial frame", **_ACC_OUT),
    _o("alpha", "rad/s2", "angular acceleration of the tank", **_ACC_OUT),
    _o("reaction_Fx", "N", "constraint reaction force on the tank along x, inertial", **_ACC_OUT),
    _o("reaction_Fy", "N", "constraint reaction force on the tank along y, inertial", **_ACC_OUT),
    _o("reaction_Mz", "N.m", "constraint reaction torque on the tank about C", **_ACC_OUT),
    *(VarSpec(n, "input", "Real", 0.0, u, f"the slosh FMU's output {n} (0: no limit "
              "from the tank-wall mode)") for n, u, _ in WALL_STIFFNESS),
    _o("wall_omega", "rad/s", "tank-wall mode omega_w: the highest frequency of the tank's "
       "free motions on the wall_stiffness springs (0: none)", init=_STIFFNESS,
       depends=_STIFFNESS),
    _o("max_communication_step", "s", "longest communication step H that keeps "
       "omega_w H <= tank_step_factor (an explicit exchange with a light tank grows beyond; "
       "1e300: no limit)", init=_STIFFNESS, depends=_STIFFNESS),
    _p("mass", 100.0, "kg", "mass m of the empty tank"),
    _p("inertia", 10.0, "kg.m2", "moment of inertia J_C of the empty tank about C"),
    _p("gravity", 9.81, "m/s2", "gravity, along -y; the own weight m g is added inside"),
    _p("joint", "prismatic-x", None, "joint: prismatic-x, revolute (about pivot) or free",
       "String"),
    _p("pivot_x", 0.0, "m", "x of the fixed pivot of joint revolute, inertial"),
    _p("pivot_y", 0.0, "m", "y of the fixed pivot of joint revolute, inertial"),
    _p("x0", 0.0, "m", "initial x of C"),
    _p("y0", 0.0, "m", "initial y of C"),
    _p("phi0", 0.0, "rad", "initial angle"),
    _p("vx0", 0.0, "m/s", "initial velocity of C along x"),
    _p("vy0", 0.0, "m/s", "initial velocity of C along y"),
    _p("omega0", 0.0, "rad/s", "initial angular velocity"),
    _p("push_amplitude", 0.0, "N", "amplitude F0 of the built-in push F0 sin(push_omega t) along x"),
    _p("push_omega", math.pi, "rad/s", "angular frequency of the built-in push"),
    _p("max_step", 0.005, "s", "largest internal integration step"),
    _p("tank_step_factor", 0.25, None, "omega_w H limit of max_communication_step (as the "
       "monolithic solver's omega_w dt limit)"),
)


def start_values(specs) -> dict:
    """Parameter and input start values by name."""
    return {s.name: s.start for s in specs if s.causality != "output"}


def register_variables(slave, specs, getter, setter) -> None:
    """Register ``specs`` on a pythonfmu ``Fmi2Slave`` in table order.

    ``getter(name)`` / ``setter(name)`` return the closures for one variable. Parameters
    are fixed with initial exact, inputs continuous (Real) or discrete, outputs continuous
    (Real) or discrete (Integer) with initial calculated. pythonfmu is imported here, not
    at the top, so that this module stays FMI-free.
    """
    from pythonfmu import Integer, Real, String
    from pythonfmu.enums import Fmi2Causality, Fmi2Initial, Fmi2Variability

    kinds = {"Real": Real, "Integer": Integer, "String": String}
    for s in specs:
        if s.causality == "parameter":
            kw = dict(causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed,
                      initial=Fmi2Initial.exact)
        elif s.causality == "input":
            kw = dict(causality=Fmi2Causality.input, variability=Fmi2Variability.continuous
                      if s.type == "Real" else Fmi2Variability.discrete)
        else:
            kw = dict(causality=Fmi2Causality.output, initial=Fmi2Initial.calculated,
                      variability=Fmi2Variability.continuous if s.type == "Real"
                      else Fmi2Variability.discrete)
        var = kinds[s.type](s.name, description=s.description, getter=getter(s.name),
                            setter=None if s.causality == "output" else setter(s.name), **kw)
        slave.register_variable(var, nested=False)


# --------------------------------------------------------------------------------------
# 3a. The slosh model
# --------------------------------------------------------------------------------------
class StepOutcome(NamedTuple):
    """What ``advance`` did: success, the reason of a failure, SPH steps taken and the
    retries (halvings of the SPH step) it needed."""

    ok: bool
    message: str = ""
    steps: int = 0
    retries: int = 0


class SloshModel(Protocol):
    """Contract of a liquid model behind the slosh FMU.

    ``advance(t, H, kin)`` advances from t to t + H with the tank's kinematics ``kin``
    (a :class:`~slosh_fmu.frame.Kinematics` at t, accelerations held over the step) and
    returns a :class:`StepOutcome`; on failure the model is back at t. ``outputs()`` maps
    every output name of :data:`SLOSH_TANK_VARIABLES` to its value at the model's time.
    ``get_state()`` returns an object that ``set_state`` restores bit-identically (any
    number of times).

    No direct feedthrough: the outputs after ``advance(t, H, kin)`` are those at t + H
    with the kinematics ``held(kin, H)`` (the inputs of the step's start); setting inputs
    without a step changes no output. Models whose load depends on the tank's
    acceleration at the same instant (frozen, linear) are evaluated that way too, so the
    ModelStructure (slosh outputs independent of the inputs) holds for every fidelity.
    """

    def advance(self, t: float, H: float, kin) -> StepOutcome: ...

    def outputs(self) -> dict: ...

    def get_state(self) -> object: ...

    def set_state(self, state) -> None: ...


@dataclass(frozen=True)
class SloshSetup:
    """The checked parameters of a slosh FMU: the core's scene objects and config, the
    probe position (m), the width (m), the model name and the FMU's own settings."""

    tank: object
    liquid: object
    sph: object
    config: object
    probe_x: float
    width: float
    fidelity: str
    max_retries: int
    num_threads: int
    n_modes: int = 10
    auto_wall_fraction: float = 0.1


#: Core parameter names (as their messages spell them) -> the slosh FMU's names.
_CORE_NAMES = {"tank.length": "tank_length", "tank.height": "tank_height",
               "tank.width": "tank_width", "tank.cm_x": "cm_x", "tank.cm_y": "cm_y",
               "output.probe_x": "probe_x"}


def fmu_message(message: str) -> str:
    """A core :class:`ParameterError` message with the FMU's parameter names
    (``liquid.rho`` -> ``rho``, ``sph.dx`` -> ``dx``, ``tank.length`` -> ``tank_length``)."""
    for core, fmu in _CORE_NAMES.items():
        message = message.replace(core, fmu)
    return re.sub(r"\b(?:liquid|sph)\.(\w+)", r"\1", message)


def slosh_setup(values: dict) -> SloshSetup:
    """Check the slosh FMU's parameter ``values`` (by name) and derive the core's objects.

    Raises :class:`ParameterError` whose message names the FMU parameter, its value and
    what is allowed.
    """
    from .scene import Liquid, Output, Scene, SPHSettings, Tank, sph_config

    v = values
    check_choice("fidelity", v["fidelity"], tuple(FIDELITIES) + PLANNED_FIDELITIES)
    n_modes = _integer("n_modes", v.get("n_modes", 10), 1, 200)
    wall_fraction = check_range("auto_wall_fraction", v.get("auto_wall_fraction", 0.1), 0.0,
                                1.0, lo_open=True)
    if v["fidelity"] in ("linear", "auto") and not v["gravity"] > 0.0:
        raise ParameterError(f"gravity = {v['gravity']!r} must be > 0 with fidelity = "
                             f"{v['fidelity']!r} (no gravity, no sloshing modes); use "
                             "'frozen' or 'sph'")
    retries = _integer("max_retries", v["max_retries"], 0, 10)
    threads = _integer("num_threads", v["num_threads"], 0, 1024)
    check_range("max_accel", v["max_accel"], 0.0, 1e6)
    try:
        tank = Tank(v["tank_length"], v["tank_height"], v["tank_width"], v["cm_x"], v["cm_y"])
        liquid = Liquid(v["fill_depth"], v["rho"], v["viscosity"], v["gravity"])
        sph = SPHSettings.from_dict({k: v[k] for k in _SPH_KEYS})
        Scene("fmu", 1.0, tank, liquid, sph, output=Output(probe_x=v["probe_x"]))
        config = sph_config(tank, liquid, sph, max_accel=v["max_accel"])
    except ParameterError as exc:
        raise ParameterError(fmu_message(str(exc))) from None
    check_size(config)
    return SloshSetup(tank, liquid, sph, config, float(v["probe_x"]), float(v["tank_width"]),
                      v["fidelity"], retries, threads, n_modes, wall_fraction)


_SPH_KEYS = ("dx", "kernel", "h_over_dx", "sound_speed", "dt", "cfl", "force_factor", "xsph",
             "artificial_viscosity", "delta_sph", "wall", "density_error_limit", "wall_pressure")


#: Largest particle count and neighbour-grid size a slosh FMU accepts (issue 7: a dx far
#: too fine would exhaust the host's memory or take hours per step instead of failing).
MAX_PARTICLES = 1_000_000
MAX_GRID_CELLS = 20_000_000


def check_size(config) -> None:
    """Refuse a configuration whose particle lattice or cell grid exceeds
    :data:`MAX_PARTICLES` / :data:`MAX_GRID_CELLS`, naming dx and the allowed range."""
    n = config.nx * config.ny
    if n > MAX_PARTICLES:
        dx_min = math.sqrt(config.length * config.fill_depth / MAX_PARTICLES)
        raise ParameterError(f"dx = {config.dx!r} gives {n:.3g} particles for tank_length x "
                             f"fill_depth; at most {MAX_PARTICLES:.0e} are allowed "
                             f"(dx >= {dx_min:.3g})")
    cell = config.support_radius
    cells = (config.length / cell + 4.0) * (config.height / cell + 4.0)
    if cells > MAX_GRID_CELLS:
        raise ParameterError(f"tank_height = {config.height!r} with dx = {config.dx!r}: the "
                             f"neighbour grid needs {cells:.3g} cells; at most "
                             f"{MAX_GRID_CELLS:.0e} are allowed (tank_height <= "
                             f"{MAX_GRID_CELLS / (config.length / cell + 4.0) * cell:.3g})")


def _integer(name: str, value, lo: int, hi: int) -> int:
    if int(value) != value or not lo <= value <= hi:
        raise ParameterError(f"{name} = {value!r} must be an integer in [{lo}, {hi}]")
    return int(value)


def held(kin, s: float):
    """The tank's kinematics a time ``s`` after ``kin`` with its accelerations held:
    v + a s, x + v s + a s^2 / 2 (likewise phi, omega, alpha)."""
    h = 0.5 * s * s
    return type(kin)(kin.x + kin.vx * s + kin.ax * h, kin.y + kin.vy * s + kin.ay * h,
                      kin.phi + kin.omega * s + kin.alpha * h, kin.vx + kin.ax * s,
                      kin.vy + kin.ay * s, kin.omega + kin.alpha * s, kin.ax, kin.ay, kin.alpha)


#: Exceptions that mark a failed SPH step (retried with a smaller step).
STEP_FAILURES = (SimulationDiverged, ArithmeticError, IndexError, ValueError)


class SPHSloshModel:
    """The liquid as weakly-compressible SPH (the core's :class:`SPHSolver`), fidelity 'sph'.

    ``advance`` first carries the liquid over to the input kinematics at t keeping its
    absolute velocity (:meth:`_match_frame`), then takes as many SPH steps as
    ``stable_dt`` allows, the last one shortened to end exactly at t + H (two even steps
    instead of a long one and a sliver, as the core's ``advance_to``), with the tank's
    kinematics advanced from ``kin`` by :func:`held`. The step-averaged load is the
    impulse of the slosh load (trapezoidal over the substeps, as the leapfrog kicks apply
    it; see :meth:`_substep_load`) plus the wall guard's impulse, divided by H: it equals
    the liquid's momentum change over the step (minus gravity's impulse) to round-off.
    A failed step (a blow-up check, a non-finite load) is retried from t with the SPH
    step (cfl, force_factor or the fixed dt) halved, up to ``max_retries`` times.
    """

    name = "sph"

    def __init__(self, setup: SloshSetup, kin0, t0: float = 0.0):
        from .frame import to_inertial
        from .solver import SPHSolver
        from .surface import SurfaceProbes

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
        d'Alembert load to round-off (SPEC §5: central pair forces; measured 1e-15
        relative) at no cost; with viscosity the torque differs, so the d'Alembert load is
        evaluated (some 17 us, 5 % of an SPH step at 480 particles)."""
        if self.solver.cfg.viscosity > 0.0:
            return self._slosh_load()
        fx, fy = self._to_inertial(phi, -wall.fx, -wall.fy)     # F_L = -A F'_C (eq. 15)
        load = (fx, fy, -wall.mz + self.solver.wall_field_torque(phi))
        if not all(math.isfinite(f) for f in load):
            raise SimulationDiverged(self.solver.time, "non-finite slosh load", math.nan)
        return load

    def advance(self, t: float, H: float, kin) -> StepOutcome:
        start = self.get_state() if self.setup.max_retries > 0 else None
        reason = ""
        for attempt in range(self.setup.max_retries + 1):
            try:
                steps = self._integrate(t, H, kin, 0.5 ** attempt)
                return StepOutcome(True, "", steps, attempt)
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

        The inputs at t differ from the kinematics this model extrapolated over the
        previous step (held accelerations): velocities by O(H^2), accelerations by O(H).
        The liquid keeps its absolute velocity across the jump (relative velocities change
        by -A^T dv_C - d(omega) k x r'), and its relative accelerations at t are
        re-evaluated with the input's a_C, alpha, omega and phi (SPEC §3), as is the
        slosh load at t. Then the liquid's momentum is continuous, its exchange with the
        tank over the step is exactly the impulse behind ``slosh_*_mean``, and the
        relative velocity follows the true velocity increments of the inputs. Nothing
        changes when the inputs continue the extrapolation exactly.

        (:meth:`SPHSolver.set_kinematics`.)
        """
        if tuple(kin) == tuple(self.solver.kin):
            return
        self.solver.set_kinematics(kin)
        self._load = self._slosh_load()

    def _integrate(self, t: float, H: float, kin, scale: float) -> int:
        from .solver import step_towards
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
            import numpy as np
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


def _fidelity_model(name: str):
    """A factory of the model class ``name`` of :mod:`slosh_fmu.fidelity` (imported when
    first used: that module imports the physics core)."""
    def factory(setup, kin0, t0=0.0):
        from . import fidelity
        return getattr(fidelity, name)(setup, kin0, t0)
    factory.__name__ = name
    return factory


#: Implemented liquid models by fidelity name: factory(setup, kin0, t0) -> SloshModel.
FIDELITIES = {"sph": SPHSloshModel, "frozen": _fidelity_model("FrozenSloshModel"),
              "linear": _fidelity_model("LinearSloshModel"),
              "auto": _fidelity_model("AutoSloshModel")}
#: Names a later issue adds (none left).
PLANNED_FIDELITIES = ()


def make_slosh_model(setup: SloshSetup, kin0, t0: float = 0.0) -> SloshModel:
    """The liquid model that ``setup.fidelity`` names."""
    return FIDELITIES[setup.fidelity](setup, kin0, t0)


# --------------------------------------------------------------------------------------
# 3b. The rigid tank
# --------------------------------------------------------------------------------------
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


def rigid_setup(values: dict) -> RigidSetup:
    """Check the rigid-tank FMU's parameter ``values`` (by name); raise
    :class:`ParameterError` naming the parameter, its value and what is allowed."""
    from .errors import check_finite, check_positive
    from .rigid_body import RigidBodyParams

    v = values
    check_choice("joint", v["joint"], ("prismatic-x", "revolute", "free"))
    pivot = None
    if v["joint"] == "revolute":
        pivot = (check_finite("pivot_x", v["pivot_x"]), check_finite("pivot_y", v["pivot_y"]))
    try:
        params = RigidBodyParams(v["mass"], v["inertia"], v["gravity"], v["joint"], pivot)
    except ParameterError as exc:
        msg = str(exc).replace("mass (kg/m)", "mass").replace("inertia J_C (kg m^2/m)", "inertia")
        raise ParameterError(msg) from None
    q0 = tuple(check_finite(n, v[n]) for n in ("x0", "y0", "phi0"))
    qd0 = tuple(check_finite(n, v[n]) for n in ("vx0", "vy0", "omega0"))
    amp = check_finite("push_amplitude", v["push_amplitude"])
    omega = check_range("push_omega", v["push_omega"], 0.0, 1e6)
    max_step = check_positive("max_step", v["max_step"])
    factor = check_range("tank_step_factor", v["tank_step_factor"], 0.0, 2.0)
    return RigidSetup(params, q0, qd0, amp, omega, max_step, factor)


#: max_communication_step when nothing limits it (a finite stand-in for infinity).
NO_STEP_LIMIT = 1e300


class RigidTankModel:
    """The tank alone (SPEC §6): the core's :class:`RigidBody` advanced by its
    kick-drift-kick ``step`` with the loads held over a communication step, except the
    built-in push F0 sin(Omega t), evaluated at the substep times. Substeps: the fewest
    equal ones no longer than ``max_step``; time from the substep count."""

    def __init__(self, setup: RigidSetup, t0: float = 0.0):
        import numpy as np
        from .rigid_body import RigidBody, RigidBodyState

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
        import numpy as np
        sfx, sfy, smz, efx, efy, emz = held_loads
        return np.array([sfx + efx + self.push(t), sfy + efy, smz + emz])

    def advance(self, t: float, H: float, held_loads) -> StepOutcome:
        from .rigid_body import step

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
        stiffness diag(``stiffness``) (issue 7): omega_w from
        :func:`~slosh_fmu.rigid_body.free_motion_frequency` at the current state, the step
        ``tank_step_factor / omega_w`` (the monolithic solver's limit on its own step,
        :mod:`slosh_fmu.monolithic`), :data:`NO_STEP_LIMIT` when there is none."""
        import numpy as np
        from .rigid_body import free_motion_frequency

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
        from .rigid_body import RigidBodyState
        q, qd, t = state
        self.state = RigidBodyState(q.copy(), qd.copy())
        self.time = t


def setup_outputs(setup: SloshSetup) -> dict:
    """The slosh FMU's outputs that follow from its parameters alone: the wall-layer
    stiffness (:func:`~slosh_fmu.monolithic.wall_stiffness`, times tank_width) of the
    models with an acoustic wall layer (sph, auto), zero for frozen and linear."""
    if setup.fidelity in ("frozen", "linear"):
        k = (0.0, 0.0, 0.0)
    else:
        from .monolithic import wall_stiffness
        k = tuple(setup.width * float(v) for v in wall_stiffness(setup.config).diagonal())
    return dict(zip((n for n, _, _ in WALL_STIFFNESS), k))


def kinematics_from(values: dict):
    """The :class:`~slosh_fmu.frame.Kinematics` of the inputs ``x, y, phi, vx, vy, omega,
    ax, ay, alpha`` in ``values``."""
    from .frame import Kinematics
    return Kinematics(*(float(values[n]) for n, _, _ in KINEMATIC_INPUTS))


def non_finite(values: dict, names) -> dict:
    """The entries of ``values`` among ``names`` that are not finite numbers."""
    return {n: values[n] for n in names if not math.isfinite(values[n])}
