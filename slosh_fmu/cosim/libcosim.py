"""The slosh FMU and the FMU it rides on, run by libcosim, an independent FMI importer.

libcosim (the Open Simulation Platform's co-simulation engine, through ``libcosimpy``)
loads the FMUs with its own FMI code (FMI Library), so a run here checks the FMUs
against an importer other than fmpy. The liquid rides on an FMU in the rigid tank's role:
RigidTank.fmu, or any FMU with its kinematic outputs and slosh-load inputs, such as the
Structure FMU written in C. Two ways in:

- :func:`run_by_hand`: an execution built call by call: both FMUs added as local slaves,
  parameters set as initial values, the tank's kinematics connected to the liquid's
  same-named inputs (``x, y, phi, vx, vy, omega, ax, ay, alpha``) and the slosh load to the
  tank's (``slosh_Fx, slosh_Fy, slosh_Mz``; ``force="mean"`` connects the step-averaged
  ``slosh_F*_mean`` outputs to them instead);
- :func:`run_ssp`: the execution libcosim builds from an SSP 1.0 ``.ssd`` file (the ones
  ``build_fmu.py`` writes: ``paper-c.ssd``, ``tld.ssd``; :func:`ssd_with_parameters` writes
  a copy with other parameter values, :func:`ssd_parameters` reads them back).

libcosim's fixed-step algorithm is a Jacobi scheme: every slave steps [t_n, t_n + H] from
the inputs transferred at t_n, the outputs read right after each step. Time is an integer
count of nanoseconds (``step`` must be a whole number of them); the FMUs get
t_n = n H / 1e9 and H_n = t_n+1 - t_n in double precision. Both runners return a
structured array with a ``time`` field (s) and one float field per name of :data:`RECORD`,
one row per communication point t_1 ... t_N (libcosim's C API gives no hook between
initialisation and the first step, so t_0 is not recorded).

Parameters are checked here first, with the FMUs' own checks (``slosh_fmu.fmi.parameters.slosh_setup``
and ``rigid_setup``; any other FMU is initialised once through fmpy, :func:`dry_initialise`),
and a bad one raises :class:`~slosh_fmu.errors.ParameterError`:
libcosim (libcosimpy 0.0.6) initialises its slaves in worker threads that do not catch,
so an FMU that refuses its parameters at ``exitInitializationMode`` aborts the whole
process (``terminate called after throwing an instance of 'cosim::error'``).
``isolated=True`` runs the execution in a child Python process, so that nothing the
importer does can take the caller down, with the interpreter's ``libpython`` preloaded
(pythonfmu's FMU binary needs it; a statically linked interpreter does not provide it as a
shared library). Within a ``python`` that is itself linked to ``libpython`` (the usual Linux
build) the in-process run works as it is.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import sysconfig
import tempfile
import zipfile
from pathlib import Path
from types import SimpleNamespace
from xml.etree import ElementTree as ET

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave, defaultCallbacks, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE

from ..errors import ParameterError, SloshError, check_choice, check_positive
from ..fmi.parameters import rigid_setup, slosh_setup
from ..fmi.ssp import SSD_NS
from ..fmi.variables import (
    KINEMATICS,
    LOADS,
    MEAN_LOADS,
    RIGID_TANK_VARIABLES,
    SLOSH_TANK_VARIABLES,
    start_values,
)

try:   # an optional dependency (the `cosim` extra): _libcosim() says how to install it
    from libcosimpy import _internal
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave
    _LIBCOSIM_MISSING = None
except ImportError as _exc:
    _LIBCOSIM_MISSING = _exc

#: Outputs recorded at each communication point: (component role, variable name).
RECORD = (tuple(("rigid", n) for n in KINEMATICS)
          + tuple(("slosh", n) for n in LOADS + MEAN_LOADS + ("eta_left", "eta_right", "liquid_px")))
#: Instance names of the two slaves in :func:`run_by_hand` (those of build_fmu.py's
#: paper-c.ssd); another FMU in the rigid role is named by its file's stem in lower case.
INSTANCES = {"slosh": "slosh", "rigid": "tank"}
FMU_FILES = {"slosh": "SloshTank.fmu", "rigid": "RigidTank.fmu"}
#: modelName of the slosh FMU and of the rigid-tank FMU (their checks are in Python).
SLOSH_MODEL, RIGID_MODEL = "SloshTank", "RigidTank"
FORCES = ("instant", "mean")
NANOSECONDS = 1_000_000_000
INPUT, PARAMETER = 0, 1  # libcosim's causality codes (libcosimpy CosimVariableCausality)

FMI_TYPES = ("Real", "Integer", "Boolean", "String")


class LibcosimError(SloshError, RuntimeError):
    """libcosim refused a call or a run failed; the message carries libcosim's reason."""


# --------------------------------------------------------------------------------------
# Small helpers
# --------------------------------------------------------------------------------------
def _libcosim() -> SimpleNamespace:
    """What this module uses of libcosimpy, or a clear error if it is not installed;
    libcosim logs errors only (the FMUs' own error messages among them)."""
    if _LIBCOSIM_MISSING is not None:
        raise LibcosimError(f"libcosimpy is not importable ({_LIBCOSIM_MISSING}); install it "
                            "with `pip install libcosimpy==0.0.6`")
    log_output_level(CosimLogLevel.ERROR)
    return SimpleNamespace(Execution=CosimExecution, Observer=CosimObserver,
                           LocalSlave=CosimLocalSlave, VariableType=CosimVariableType,
                           last_error=_internal.get_last_error_message)


def nanoseconds(name: str, seconds: float) -> int:
    """``seconds`` as libcosim's integer nanoseconds; raises unless it is a positive whole
    number of them (to 1e-6 ns)."""
    s = check_positive(name, seconds)
    ns = round(s * NANOSECONDS)
    if ns <= 0 or abs(s * NANOSECONDS - ns) > 1e-6:
        raise ParameterError(f"{name} = {seconds!r} s is not a whole number of nanoseconds, "
                             "which libcosim's time needs")
    return ns


def _fail(what: str) -> LibcosimError:
    return LibcosimError(f"libcosim: {what} failed: {_libcosim().last_error() or 'no reason given'}")


def _variables(execution, index: int) -> dict:
    """name -> (value reference, CosimVariableType value, CosimVariableCausality value) of
    one slave's variables."""
    return {v.name.decode(): (int(v.reference), int(v.type), int(v.causality))
            for v in execution.slave_variables(index)}


def _set_initial(execution, index: int, instance: str, variables: dict, params: dict) -> None:
    """Set ``params`` (by name) as initial values of slave ``index``."""
    T = _libcosim().VariableType
    setters = {T.REAL.value: (execution.real_initial_value, float),
               T.INTEGER.value: (execution.integer_initial_value, int),
               T.BOOLEAN.value: (execution.boolean_initial_value, bool),
               T.STRING.value: (execution.string_initial_value, str)}
    settable = sorted(n for n, (_, _, c) in variables.items() if c in (INPUT, PARAMETER))
    for name, value in params.items():
        if name not in settable:
            raise ParameterError(f"{instance} has no variable {name!r} to set; it has {settable}")
        ref, vtype, _ = variables[name]
        setter, cast = setters[vtype]
        if not setter(index, ref, cast(value)):
            raise _fail(f"setting the initial value {instance}.{name} = {value!r}")


def _simulate(execution, indices: dict, n_steps: int, step_ns: int) -> np.ndarray:
    """Step ``n_steps`` times, recording :data:`RECORD` after each step."""
    observer = _libcosim().Observer.create_last_value()
    if not execution.add_observer(observer):
        raise _fail("adding the last-value observer")
    refs = {role: _variables(execution, i) for role, i in indices.items()}
    wanted = {role: [n for r, n in RECORD if r == role] for role in indices}
    table = np.zeros(n_steps, dtype=[("time", "f8")] + [(n, "f8") for _, n in RECORD])
    for k in range(n_steps):
        if not execution.step(1):
            raise _fail(f"step {k + 1} (t = {k * step_ns / NANOSECONDS:.6g} s)")
        table["time"][k] = (k + 1) * step_ns / NANOSECONDS
        for role, names in wanted.items():
            values = observer.last_real_values(indices[role], [refs[role][n][0] for n in names])
            for n, v in zip(names, values):
                table[n][k] = v
    return table


def check_parameters(slosh_params: dict, rigid_params: dict, rigid_fmu=None) -> None:
    """Raise :class:`ParameterError` (naming the parameter, its value and what is allowed)
    if the FMUs would refuse these parameters; unknown names are left to the FMU.
    ``rigid_fmu``: the path of the FMU in the rigid role when it is not RigidTank.fmu; it
    is then initialised once through fmpy with ``rigid_params`` (:func:`dry_initialise`)."""
    checks = [(SLOSH_TANK_VARIABLES, slosh_params, slosh_setup)]
    if rigid_fmu is None or read_model_description(str(rigid_fmu)).modelName == RIGID_MODEL:
        checks.append((RIGID_TANK_VARIABLES, rigid_params, rigid_setup))
    else:
        dry_initialise(rigid_fmu, rigid_params)
    for specs, params, setup in checks:
        values = start_values(specs)
        values.update({k: v for k, v in params.items() if k in values})
        setup(values)


def dry_initialise(fmu, params: dict) -> None:
    """Instantiate the FMU ``fmu`` through fmpy, set ``params`` and initialise it, then
    free it; raise :class:`ParameterError` with the FMU's messages if it refuses (a C FMU
    with its own checks, for which there is no Python copy of them to call)."""
    md = read_model_description(str(fmu))
    variables = {v.name: v for v in md.modelVariables}
    unzipped = extract(str(fmu))
    messages = []

    def log(env, name, status, category, message):
        messages.append(message.decode(errors="replace"))

    logger = fmi2CallbackLoggerTYPE(log)
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = logger
    callbacks.allocateMemory = defaultCallbacks.allocateMemory
    callbacks.freeMemory = defaultCallbacks.freeMemory
    slave = FMU2Slave(guid=md.guid, unzipDirectory=unzipped,
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName="check")
    try:
        slave.instantiate(callbacks=callbacks, loggingOn=False)
        try:
            slave.setupExperiment(startTime=0.0)
            for name, value in params.items():
                var = variables.get(name)
                if var is None or var.causality not in ("parameter", "input"):
                    raise ParameterError(f"{md.modelName} ({fmu}) has no parameter {name!r}")
                setter = {"Real": (slave.setReal, float), "Integer": (slave.setInteger, int),
                          "Enumeration": (slave.setInteger, int),
                          "Boolean": (slave.setBoolean, bool)}.get(var.type, (slave.setString, str))
                setter[0]([var.valueReference], [setter[1](value)])
            slave.enterInitializationMode()
            slave.exitInitializationMode()
            slave.terminate()
        except FMICallException as exc:
            raise ParameterError(f"{md.modelName} ({fmu}) refused its parameters {params}: "
                                 f"{'; '.join(messages[-3:]) or exc}") from None
        finally:
            slave.freeInstance()
    finally:
        shutil.rmtree(unzipped, ignore_errors=True)


def _steps(step: float, duration: float) -> tuple[int, int]:
    step_ns = nanoseconds("step", step)
    n = round(check_positive("duration", duration) * NANOSECONDS / step_ns)
    if n < 1:
        raise ParameterError(f"duration = {duration!r} s is shorter than one step of {step!r} s")
    return step_ns, n


# --------------------------------------------------------------------------------------
# The two ways in
# --------------------------------------------------------------------------------------
def rigid_instance(rigid_fmu: str) -> str:
    """The instance name of the FMU in the rigid role in :func:`run_by_hand`: ``tank`` for
    RigidTank.fmu, else the file's stem in lower case (``structure`` for Structure.fmu)."""
    return INSTANCES["rigid"] if rigid_fmu == FMU_FILES["rigid"] else Path(rigid_fmu).stem.lower()


def run_by_hand(fmu_dir, slosh_params: dict, rigid_params: dict, step: float, duration: float,
                *, force: str = "instant", isolated: bool = False,
                rigid_fmu: str = FMU_FILES["rigid"]) -> np.ndarray:
    """Couple ``<fmu_dir>/SloshTank.fmu`` and ``<fmu_dir>/<rigid_fmu>`` (default
    RigidTank.fmu; any FMU with its kinematic outputs and slosh-load inputs, for example
    Structure.fmu) in a libcosim execution built by hand and run it for ``duration`` s with
    the communication step ``step`` s.

    ``slosh_params`` / ``rigid_params`` are the FMUs' parameters by name (as
    ``slosh_fmu.fmi.parameters.fmu_parameters`` or ``slosh_fmu.fmi.tld.tld_parameters``
    give them); ``force`` is ``'instant'`` (the slosh FMU's ``slosh_F*`` into the tank's
    ``slosh_F*``) or ``'mean'`` (its ``slosh_F*_mean``). Returns the structured array
    described in the module docstring.
    """
    check_choice("force", force, FORCES)
    step_ns, n_steps = _steps(step, duration)
    files = {"slosh": FMU_FILES["slosh"], "rigid": str(rigid_fmu)}
    instances = {"slosh": INSTANCES["slosh"], "rigid": rigid_instance(str(rigid_fmu))}
    paths = {role: Path(fmu_dir, f) for role, f in files.items()}
    missing = [str(p) for p in paths.values() if not p.is_file()]
    if missing:
        raise ParameterError(f"fmu_dir = {str(fmu_dir)!r} lacks {missing}; build them with "
                             "`python build_fmu.py --out DIR`")
    check_parameters(slosh_params, rigid_params,
                     None if files["rigid"] == FMU_FILES["rigid"] else paths["rigid"])
    if isolated:
        return _run_isolated("run_by_hand", fmu_dir=str(fmu_dir), slosh_params=slosh_params,
                             rigid_params=rigid_params, step=step, duration=duration, force=force,
                             rigid_fmu=str(rigid_fmu))
    lc = _libcosim()
    execution = lc.Execution.from_step_size(step_ns)
    slaves, indices = {}, {}
    for role, path in paths.items():
        slaves[role] = lc.LocalSlave(str(path.resolve()), instances[role])
        indices[role] = execution.add_local_slave(slaves[role])
        if indices[role] < 0:
            raise _fail(f"adding {path.name} as slave {instances[role]!r}")
    refs = {role: _variables(execution, i) for role, i in indices.items()}
    _set_initial(execution, indices["slosh"], instances["slosh"], refs["slosh"], slosh_params)
    _set_initial(execution, indices["rigid"], instances["rigid"], refs["rigid"], rigid_params)
    sources = LOADS if force == "instant" else MEAN_LOADS
    links = ([("rigid", n, "slosh", n) for n in KINEMATICS]
             + [("slosh", s, "rigid", t) for s, t in zip(sources, LOADS)])
    for a, out, b, inp in links:
        if execution.connect_real_variables(indices[a], refs[a][out][0], indices[b], refs[b][inp][0]) != 0:
            raise _fail(f"connecting {instances[a]}.{out} -> {instances[b]}.{inp}")
    return _simulate(execution, indices, n_steps, step_ns)


def ssd_roles(ssd_path) -> dict:
    """role -> (component name, FMU path) of an .ssd's two components: ``slosh`` the
    component whose FMU is SloshTank, ``rigid`` the other one."""
    path = Path(ssd_path)
    comps = {c.get("name"): path.parent / c.get("source")
             for c in ET.parse(path).getroot().iter(f"{{{SSD_NS['ssd']}}}Component")}
    models = {}
    for name, source in comps.items():
        if not source.is_file():
            raise ParameterError(f"{path}: component {name!r} references {source}, which is not a file")
        models[name] = read_model_description(str(source)).modelName
    slosh = [n for n, m in models.items() if m == SLOSH_MODEL]
    if len(comps) != 2 or len(slosh) != 1:
        raise ParameterError(f"{path} must hold two components, one of them a {SLOSH_MODEL} FMU; "
                             f"it has {models}")
    other = next(n for n in comps if n != slosh[0])
    return {"slosh": (slosh[0], comps[slosh[0]]), "rigid": (other, comps[other])}


def run_ssp(ssd_path, step: float, duration: float, *, isolated: bool = False) -> np.ndarray:
    """Run the system of an SSP ``.ssd`` file (two components: SloshTank and the FMU it
    rides on, :func:`ssd_roles`) with libcosim's fixed-step algorithm at ``step`` s (which
    overrides the file's own) for ``duration`` s. Returns the array of :func:`run_by_hand`."""
    path = Path(ssd_path)
    if not path.is_file():
        raise ParameterError(f"ssd_path = {str(ssd_path)!r} is not a file")
    step_ns, n_steps = _steps(step, duration)
    roles = ssd_roles(path)
    params = ssd_parameters(path)
    rigid_name, rigid_path = roles["rigid"]
    is_rigid_tank = read_model_description(str(rigid_path)).modelName == RIGID_MODEL
    check_parameters(params.get(roles["slosh"][0], {}), params.get(rigid_name, {}),
                     None if is_rigid_tank else rigid_path)
    if isolated:
        return _run_isolated("run_ssp", ssd_path=str(path), step=step, duration=duration)
    try:
        execution = _libcosim().Execution.from_ssp_file(str(path.resolve()), step_ns)
    except AssertionError:
        raise _fail(f"loading {path}") from None
    indices = {}
    for role, (name, _) in roles.items():
        indices[role] = execution.slave_index_from_instance_name(name)
        if indices[role] is None:
            names = [s.name.decode() for s in execution.slave_infos()]
            raise LibcosimError(f"{path} has no component {name!r}; it has {names}")
    return _simulate(execution, indices, n_steps, step_ns)


# --------------------------------------------------------------------------------------
# The .ssd's parameters
# --------------------------------------------------------------------------------------
def _parameter_sets(root: ET.Element):
    """(component name, ssv:Parameters element) of every inline parameter set."""
    for comp in root.iter(f"{{{SSD_NS['ssd']}}}Component"):
        for params in comp.iter(f"{{{SSD_NS['ssv']}}}Parameters"):
            yield comp.get("name"), params


def ssd_parameters(ssd_path) -> dict:
    """The inline parameter values of an ``.ssd``: ``{component: {name: value}}``, Real as
    float, Integer as int, Boolean as bool, String as str."""
    casts = {"Real": float, "Integer": int, "Boolean": lambda s: s.lower() == "true", "String": str}
    out: dict = {}
    for comp, params in _parameter_sets(ET.parse(ssd_path).getroot()):
        values = out.setdefault(comp, {})
        for p in params:
            typed = p[0]
            values[p.get("name")] = casts[typed.tag.split("}")[1]](typed.get("value"))
    return out


def ssd_with_parameters(ssd_path, out_path, parameters: dict) -> Path:
    """Write a copy of ``ssd_path`` to ``out_path`` (in the same folder, so that the FMU
    sources stay valid) with ``parameters`` = ``{component: {name: value}}`` replacing or
    adding inline parameter values (a new one takes its FMI type from the component's
    modelDescription.xml)."""
    src, dst = Path(ssd_path), Path(out_path)
    if src.resolve().parent != dst.resolve().parent:
        raise ParameterError(f"out_path = {str(out_path)!r} must be in the folder of {src}, whose "
                             "component sources are relative to it")
    for prefix, uri in SSD_NS.items():
        ET.register_namespace(prefix, uri)
    tree = ET.parse(src)
    sets = dict(_parameter_sets(tree.getroot()))
    unknown = sorted(set(parameters) - set(sets))
    if unknown:
        raise ParameterError(f"{src} has no parameter set for component(s) {unknown}; it has {sorted(sets)}")
    sources = {c.get("name"): src.parent / c.get("source")
               for c in tree.getroot().iter(f"{{{SSD_NS['ssd']}}}Component")}
    types = {comp: _fmu_parameter_types(sources[comp]) for comp in parameters}
    for comp, values in parameters.items():
        existing = {p.get("name"): p for p in sets[comp]}
        for name, value in values.items():
            p = existing.get(name)
            if p is None:
                if name not in types[comp]:
                    raise ParameterError(f"{comp} ({sources[comp]}) has no parameter {name!r}")
                p = ET.SubElement(sets[comp], f"{{{SSD_NS['ssv']}}}Parameter", {"name": name})
                ET.SubElement(p, f"{{{SSD_NS['ssv']}}}{types[comp][name]}")
            typed = p[0]
            typed.set("value", _ssv_text(typed.tag.split("}")[1], value))
    ET.indent(tree)
    tree.write(dst, encoding="UTF-8", xml_declaration=True)
    return dst


def _ssv_text(kind: str, value) -> str:
    """An ssv value attribute: Real by repr (round-trips exactly), Boolean lower case."""
    if kind == "Real":
        return repr(float(value))
    if kind == "Boolean":
        return str(bool(value)).lower()
    return str(int(value)) if kind == "Integer" else str(value)


def _fmu_parameter_types(fmu: Path) -> dict:
    """name -> FMI type (Real, Integer, Boolean, String) of an FMU's parameters."""
    with zipfile.ZipFile(fmu) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
    return {v.get("name"): next(c.tag for c in v if c.tag in FMI_TYPES)
            for v in root.iter("ScalarVariable") if v.get("causality") == "parameter"}


# --------------------------------------------------------------------------------------
# Child process
# --------------------------------------------------------------------------------------
_CHILD = """
import json, sys
import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave, defaultCallbacks, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE
from slosh_fmu.cosim import libcosim as r
args = json.loads(sys.argv[1])
out = args.pop("_out")
np.save(out, getattr(r, args.pop("_func"))(**args))
"""


def libpython() -> Path | None:
    """The shared libpython of this interpreter, or None if it has none."""
    name = sysconfig.get_config_var("LDLIBRARY") or ""
    libdir = sysconfig.get_config_var("LIBDIR") or ""
    path = Path(libdir, name)
    return path if (name.endswith(".so") or ".so." in name) and path.is_file() else None


def _run_isolated(func: str, **kwargs) -> np.ndarray:
    """Run ``func`` of this module with ``kwargs`` in a child Python with libpython preloaded;
    the result comes back through a .npy file."""
    env = dict(os.environ)
    lib = libpython()
    if lib is not None:
        env["LD_PRELOAD"] = " ".join(filter(None, [str(lib), env.get("LD_PRELOAD", "")]))
    package_root = str(Path(__file__).resolve().parents[2])
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [package_root, env.get("PYTHONPATH", "")]))
    with tempfile.TemporaryDirectory(prefix="slosh_libcosim_") as tmp:
        out = Path(tmp, "result.npy")
        args = json.dumps(dict(kwargs, _func=func, _out=str(out)))
        proc = subprocess.run([sys.executable, "-c", _CHILD, args], env=env, capture_output=True,
                              text=True)
        if proc.returncode != 0 or not out.is_file():
            hint = "" if lib else " (this interpreter has no shared libpython, which pythonfmu FMUs need)"
            raise LibcosimError(f"libcosim child process for {func} exited with {proc.returncode}"
                                f"{hint}:\n{proc.stderr[-2000:]}")
        return np.load(out)
