"""The FMI glue both slave scripts (``slosh_tank.py``, ``rigid_tank.py``) share.

- :func:`load_support`: find and import the FMU's bundled copy of the package;
- :class:`FmuSlave`: the base class of both slaves, with everything but the model: the
  variables and their getters and setters, the modes, the initialisation, the step's
  common checks, the status outputs ``status_code`` and ``status_message``, the FMU state,
  and the exception boundary;
- :class:`HostLogger`: errors and discard reasons to the host's logger when debug logging
  is off (pythonfmu 0.7.0 passes messages only while it is on);
- :func:`keep_alive_for_wrapper`: the references pythonfmu 0.7.0's wrapper drops twice;
- :func:`balance_wrapper_globals`: the reference to a script's namespace it drops at each
  instantiation;
- :func:`guard_exit_teardown`: the heap corruption its binary causes at process exit.

The build ships this file beside each script in the FMU's resources folder (pythonfmu puts
that folder on ``sys.path`` before importing a script). pythonfmu exports the most-derived
``Fmi2Slave`` subclass of the script's module: its builder takes the class with the longest
method resolution order, its C++ wrapper the class whose order puts ``Fmi2Slave`` deepest.
For a script that imports :class:`FmuSlave` and subclasses it, both are the subclass.
"""

import atexit
import ctypes
import functools
import importlib
import math
import os
import pickle
import sys
import traceback
from pathlib import Path

from pythonfmu import Fmi2Slave
from pythonfmu.enums import Fmi2Status

BUNDLE_NAME_FILE = "slosh_fmu_bundle.txt"


def load_support(resources):
    """The bundled package's ``fmi.slave`` (what the slaves call) and its version, imported
    from the FMU's resources folder (the package's ``__init__`` installs the content-keyed
    numba cache before any kernel module loads); outside an FMU (``resources`` None) the
    installed ``slosh_fmu``'s."""
    if resources is None:
        name = "slosh_fmu"
    else:
        res = str(Path(resources))
        name = (Path(res) / BUNDLE_NAME_FILE).read_text().strip()
        if res not in sys.path:
            sys.path.insert(0, res)
        pkg = sys.modules.get(name)
        here = str(Path(res) / name)
        if pkg is not None and here not in pkg.__path__:
            # imported by an earlier instance whose unzipped folder the host may have
            # removed since: look for modules not imported yet in this live copy too
            pkg.__path__.insert(0, here)
    package = importlib.import_module(name)    # installs the content-keyed numba cache
    return importlib.import_module(name + ".fmi.slave"), package.__version__


def keep_alive_for_wrapper(slave):
    """Take the references that pythonfmu 0.7.0's C++ wrapper drops twice.

    When a Python exception reaches the wrapper, ``handle_py_exception`` releases the
    instance, its class and its log queue (``cleanPyObject``), and ``fmi2FreeInstance``
    releases them again: one Py_DECREF too many each, a use-after-free in the host. Called
    just before this slave raises on purpose, so that the counts come out right.
    """
    for obj in (slave, type(slave), slave.log_queue):
        ctypes.pythonapi.Py_IncRef(ctypes.py_object(obj))


def balance_wrapper_globals(module_globals, module_locals):
    """Take the reference to the script's module namespace that pythonfmu 0.7.0 drops.

    To find the slave class, the C++ wrapper executes the script once more at every
    ``fmi2Instantiate``, with the module's namespace as globals (``PyModule_GetDict``, a
    borrowed reference) and a fresh dict as locals, and then releases the globals as if it
    owned them: one reference short per instance (measured: the namespace's count grows by
    the number of functions of the class re-created there, kept alive by lists the wrapper
    leaks, minus one). A script calls this at the end of its module code; in the wrapper's
    execution, the only one whose locals are not its globals, it takes that reference, so
    that the namespace can never be freed under the module however few methods a slave has.
    """
    import pythonfmu

    if module_locals is not module_globals and pythonfmu.__version__ == "0.7.0":
        ctypes.pythonapi.Py_IncRef(ctypes.py_object(module_globals))


#: path -> handle of the FMU binaries loaded into this process whose exit-time teardown
#: :func:`guard_exit_teardown` defuses
_TEARDOWN_GUARDED = {}


def guard_exit_teardown(resources, model_identifier):
    """Defuse the heap corruption pythonfmu 0.7.0's binary causes when its process exits.

    The binary keeps a static ``std::shared_ptr<PyState> pyState`` and also resets it,
    ``pyState = nullptr``, in a library destructor (``__attribute__((destructor))
    onLibraryUnload`` -> ``finalizePythonInterpreter``). At exit the C++ static destructor
    runs first (``__run_exit_handlers``) and frees the PyState with its control block; the
    library destructor then runs (``_dl_fini``), finds the stale pointer in the destroyed
    ``shared_ptr`` and decrements the use count inside the freed block: a write into memory
    malloc has handed back, often the list pointer of a free chunk. The next malloc that
    takes that chunk aborts with "corrupted double-linked list" (SIGABRT), after the host
    has finished; whether one comes depends on the heap's layout.

    Calling the binary's exported ``finalizePythonInterpreter`` once the host's Python is
    finishing (an ``atexit`` handler, while the library is loaded and the interpreter whole)
    empties ``pyState`` first: both exit-time destructors then find nothing to free. Only
    where the host is a Python program (the interpreter not started by pythonfmu, whose
    worker thread would then finalise it), on Linux with pythonfmu 0.7.0; the handle taken
    here keeps the library loaded until then.
    """
    import pythonfmu

    if (not sys.platform.startswith("linux") or pythonfmu.__version__ != "0.7.0"
            or not getattr(sys, "orig_argv", None)):
        return
    path = str(Path(resources).parent / "binaries" / "linux64" / f"{model_identifier}.so")
    if path in _TEARDOWN_GUARDED:
        return
    try:
        lib = ctypes.CDLL(path, mode=os.RTLD_NOLOAD | os.RTLD_NOW)
        lib.finalizePythonInterpreter.restype = None
    except (OSError, AttributeError):    # not loaded under this name, or another binary
        return
    if not _TEARDOWN_GUARDED:
        atexit.register(_finalize_pythonfmu_states)
    _TEARDOWN_GUARDED[path] = lib


def _finalize_pythonfmu_states():
    for lib in _TEARDOWN_GUARDED.values():
        lib.finalizePythonInterpreter()


_LOGGER = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int,
                           ctypes.c_char_p, ctypes.c_char_p)


class HostLogger:
    """The host's ``fmi2CallbackLogger``, called past pythonfmu 0.7.0's wrapper.

    The wrapper forwards the slave's messages to the host only while debug logging is on
    (``loggingOn`` at instantiation, or ``fmi2SetDebugLogging``): with it off, no error and
    no discard reason reaches the host, although FMI 2.0 has the logger called whenever a
    function returns fmi2Discard, fmi2Error or fmi2Fatal (the Modelica Reference FMUs log
    errors whatever ``loggingOn`` says). The wrapper hands the slave the address of its
    logger object (the ``logger`` keyword of ``__init__``); this class reads from that
    object whether debug logging is on and the host's callbacks, and calls the host's
    logger itself. The offsets are those of pythonfmu 0.7.0's linux64 binary
    (``Fmi2Logger``: the debug flag at 8, the instance name, a ``std::string``, at 16, the
    callbacks pointer at 72); :meth:`find` checks the version and the instance name stored
    there before trusting them, and gives None elsewhere (then only the status outputs tell
    a host without debug logging what went wrong).
    """

    _DEBUG_FLAG, _NAME, _FUNCTIONS = 8, 16, 72
    _ENVIRONMENT = 32     # fmi2CallbackFunctions.componentEnvironment

    def __init__(self, address, functions, instance_name):
        self._address = address
        self._env = ctypes.c_void_p.from_address(functions + self._ENVIRONMENT).value
        self._call = _LOGGER(ctypes.c_void_p.from_address(functions).value)
        self._name = instance_name.encode("utf-8")

    @classmethod
    def find(cls, address, instance_name):
        """The host logger behind the wrapper's logger object at ``address``, or None where
        that object cannot be read safely (not pythonfmu 0.7.0 on 64-bit Linux, or the
        instance name not where it must be)."""
        import pythonfmu

        if (not isinstance(address, int) or address == 0 or pythonfmu.__version__ != "0.7.0"
                or not sys.platform.startswith("linux") or ctypes.sizeof(ctypes.c_void_p) != 8):
            return None
        name = instance_name.encode("utf-8")
        at = address + cls._NAME       # libstdc++: data pointer, size, local buffer
        data = ctypes.c_void_p.from_address(at).value
        size = ctypes.c_size_t.from_address(at + 8).value
        if size != len(name) or not data or (size < 16 and data != at + 16):
            return None
        if ctypes.string_at(data, size) != name:
            return None
        functions = ctypes.c_void_p.from_address(address + cls._FUNCTIONS).value
        if not functions or not ctypes.c_void_p.from_address(functions).value:
            return None
        return cls(address, functions, instance_name)

    def debug_logging(self):
        """Whether the wrapper forwards messages itself (debug logging on)."""
        return ctypes.c_bool.from_address(self._address + self._DEBUG_FLAG).value

    def __call__(self, status, category, message):
        # the message is a printf format for the host: a literal % is %%
        self._call(self._env, self._name, int(status), category.encode("utf-8"),
                   message.replace("%", "%%").encode("utf-8", errors="replace"))


def fmi_boundary(method):
    """Wrap an FMI entry point of the slave: an exception is logged, counted in the status
    outputs and re-raised with the references pythonfmu's wrapper will drop taken first
    (:func:`keep_alive_for_wrapper`), so that an error status never becomes a crash."""
    @functools.wraps(method)
    def wrapper(self, *args):
        try:
            return method(self, *args)
        except Exception as exc:
            msg = f"{method.__name__} failed: {type(exc).__name__}: {exc}"
            self._status = (self._support.STATUS_CALL_ERROR, msg)
            self.log(msg, Fmi2Status.error)
            self._raising()
            raise
    return wrapper


class FmuSlave(Fmi2Slave):
    """FMI glue around a model, shared by the slosh and the rigid-tank slaves.

    A subclass names its variable table and supplies the model: :meth:`_make_model` builds
    it from the parameters (and, with ``built_from_inputs``, the initial inputs),
    :meth:`_compute_outputs` gives its outputs, :meth:`_step_checks` refuses a step it
    cannot take, :meth:`_advance` steps it (returning a ``StepOutcome``),
    :meth:`_lost_on_failure` says whether a failed step leaves it unusable and
    :meth:`_stepped` reports a successful step.

    Every failure sets the outputs ``status_code`` (the kinds of
    ``slosh_fmu.fmi.variables.STATUS_CODES``) and ``status_message`` (its reason); the
    initialisation or a successful step sets them back to 0 and ''. They are part of the
    FMU state. Discard, error and fatal messages reach the host's logger whether or not
    debug logging is on (:class:`HostLogger`).
    """

    #: the name of this FMU's variable table in ``fmi.slave``
    variable_table = ""
    #: what stays at the step's start when a step is refused, for the messages
    subject = "the model"
    #: whether outputs depend on the inputs at the same instant (recomputed when one is set)
    feedthrough = False
    #: whether the model is built from the initial inputs as well as the parameters
    built_from_inputs = False

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self._in_wrapper = "logger" in kwargs    # instantiated by pythonfmu's C++ wrapper
        self._host_log = None
        if self._in_wrapper:
            self._host_log = HostLogger.find(kwargs["logger"], self.instance_name)
            guard_exit_teardown(self.resources, type(self).__name__)
        self._support, self.version = load_support(self.resources)
        sup = self._support
        specs = getattr(sup, self.variable_table)
        self._values = sup.start_values(specs)
        self._inputs = tuple(s.name for s in specs if s.causality == "input")
        self._params = tuple(s.name for s in specs if s.causality == "parameter")
        self._no_value = {s.name: {"Integer": 0, "String": ""}.get(s.type, 0.0)
                          for s in specs if s.causality == "output"}
        self._model = None
        self._out = None         # the model's outputs, computed once per state
        self._built_from = None
        self._t0 = 0.0
        self._mode = "instantiated"
        self._failure = None     # why the instance is unusable (refuses every step)
        self._status = (sup.STATUS_OK, "")
        sup.register_variables(self, specs, self._getter, self._setter)

    # -- what a subclass supplies --------------------------------------------------------
    def _make_model(self):
        """The model, from ``self._values`` and ``self._t0``; raises ``ParameterError``
        (a ``ValueError``) naming the parameter, its value and what is allowed."""
        raise NotImplementedError

    def _compute_outputs(self):
        """The model's outputs by name."""
        raise NotImplementedError

    def _step_checks(self, t, H):
        """Why a step from t over H cannot be taken (beyond the common checks), or None."""
        return None

    def _advance(self, t, H):
        """Step the model from t over H with the inputs set; a ``StepOutcome``."""
        raise NotImplementedError

    def _lost_on_failure(self):
        """Whether a failed step leaves the model unusable (not back at the step's start)."""
        return False

    def _stepped(self, t, outcome):
        """Report a successful step (warnings, news)."""

    # -- variables -----------------------------------------------------------------------
    def _getter(self, name):
        if name == "status_code":
            return lambda: self._status[0]
        if name == "status_message":
            return lambda: self._status[1]
        if name in self._values:
            return lambda: self._values[name]
        return lambda: self._output(name)

    def _setter(self, name):
        return lambda value: self._set(name, value)

    def _set(self, name, value):
        if name in self._params and self._mode == "running":
            self.log(f"parameter {name} is fixed after initialisation; {name} = {value!r} "
                     "ignored", Fmi2Status.warning)
            return
        self._values[name] = value
        if self.feedthrough:
            self._out = None

    def _output(self, name):
        try:
            if self._mode == "initialization" and self._stale():
                self._build()
            if self._model is None:
                return self._no_value[name]
            if self._out is None:
                self._out = self._compute_outputs()
            return self._out[name]
        except Exception as exc:  # the FMI boundary: log, never raise into the host
            msg = f"output {name} could not be computed: {type(exc).__name__}: {exc}"
            self._status = (self._support.STATUS_CALL_ERROR, msg)
            self.log(msg, Fmi2Status.error)
            return self._no_value[name] if isinstance(self._no_value[name], (int, str)) \
                else math.nan

    # -- model -----------------------------------------------------------------------------
    def _signature(self):
        """What the model is built from: the start time, the parameters and, with
        ``built_from_inputs``, the inputs (the initial kinematics), in that order."""
        sig = (self._t0,) + tuple(self._values[n] for n in self._params)
        if self.built_from_inputs:
            sig += tuple(self._values[n] for n in self._inputs)
        return sig

    def _stale(self, inputs=True):
        """Whether the model must be (re)built; ``inputs=False`` ignores the inputs (a
        restored state replaces the initial kinematics anyway)."""
        if self._model is None:
            return True
        sig = self._signature()
        n = len(sig) - (len(self._inputs) if self.built_from_inputs and not inputs else 0)
        return self._built_from[:n] != sig[:n]

    def _build(self):
        """(Re)build the model from the parameters (and the initial inputs)."""
        self._model = None
        self._out = None
        self._model = self._make_model()
        self._built_from = self._signature()

    # -- FMI calls -------------------------------------------------------------------------
    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        self._t0 = float(start_time)

    def enter_initialization_mode(self):
        self._mode = "initialization"

    def exit_initialization_mode(self):
        sup = self._support
        try:
            if self._stale():
                self._build()
        except Exception as exc:
            refused = isinstance(exc, ValueError)
            msg = f"{self.modelName} {'parameters refused' if refused else 'initialisation failed'}: {exc}"
            self._status = (sup.STATUS_INIT_REFUSED, msg)
            self.log(msg + ("" if refused else "\n" + traceback.format_exc()), Fmi2Status.error)
            self._raising()
            raise sup.ParameterError(msg) from None
        self._mode = "running"
        self._status = (sup.STATUS_OK, "")

    def do_step(self, current_time, step_size):
        try:
            return self._do_step(current_time, step_size)
        except Exception as exc:  # the FMI boundary: log, never raise into the host
            self._failure = f"{type(exc).__name__}: {exc}"
            msg = f"doStep at t = {current_time!r} failed unexpectedly: {self._failure}"
            self._status = (self._support.STATUS_UNUSABLE, msg)
            self.log(f"{msg}\n{traceback.format_exc()}", Fmi2Status.error)
            return False

    def _do_step(self, t, H):
        sup = self._support
        if self._mode != "running" or self._model is None:
            return self._refuse(f"doStep at t = {t!r} before initialisation; step refused")
        if self._failure is not None:
            return self._refuse(f"doStep refused: the instance failed earlier "
                                f"({self._failure}); restore a saved FMU state",
                                sup.STATUS_UNUSABLE)
        if not (math.isfinite(H) and H > 0.0 and math.isfinite(t)):
            return self._refuse(f"doStep(t = {t!r}, H = {H!r}): t must be finite and H a "
                                "finite number > 0; step refused")
        why = self._step_checks(t, H)
        if why:
            return self._refuse(why)
        bad = sup.non_finite(self._values, self._inputs)
        if bad:
            return self._refuse(f"doStep at t = {t!r}: non-finite input(s) {bad}; step "
                                f"refused, {self.subject} stays at t")
        self._out = None
        outcome = self._advance(t, H)
        self._out = None
        if not outcome.ok:
            if self._lost_on_failure():
                self._failure = outcome.message
                return self._refuse(outcome.message, sup.STATUS_UNUSABLE)
            return self._refuse(outcome.message, sup.STATUS_FAILED)
        self._status = (sup.STATUS_OK, "")
        self._stepped(t, outcome)
        return True

    def _refuse(self, msg, code=None):
        """Discard a step: count it in the status outputs, log why; False (fmi2Discard)."""
        self._status = (self._support.STATUS_REFUSED if code is None else code, msg)
        self.log(msg, Fmi2Status.discard)
        return False

    def _raising(self):
        if self._in_wrapper:
            keep_alive_for_wrapper(self)

    def log(self, msg, status=Fmi2Status.ok, category=None, debug=None):
        """Log ``msg``; a discard, error or fatal message goes to the host's logger at once
        when debug logging is off (pythonfmu would drop it), else to pythonfmu's queue."""
        host = self._host_log
        if status >= Fmi2Status.discard and host is not None and not host.debug_logging():
            if category is None:
                category = f"logStatus{status.name.capitalize()}"
                if category not in self.log_categories:
                    category = "logAll"
            host(status, category, msg)
            return
        super().log(msg, status, category)

    # pythonfmu's own accessors raise on a wrong value reference or type
    set_real = fmi_boundary(Fmi2Slave.set_real)
    set_integer = fmi_boundary(Fmi2Slave.set_integer)
    set_boolean = fmi_boundary(Fmi2Slave.set_boolean)
    set_string = fmi_boundary(Fmi2Slave.set_string)
    get_real = fmi_boundary(Fmi2Slave.get_real)
    get_integer = fmi_boundary(Fmi2Slave.get_integer)
    get_boolean = fmi_boundary(Fmi2Slave.get_boolean)
    get_string = fmi_boundary(Fmi2Slave.get_string)

    # -- FMU state: the whole model (for SPH the particle arrays, time, counters) ---------
    @fmi_boundary
    def _get_fmu_state(self):
        return {"values": dict(self._values), "mode": self._mode, "t0": self._t0,
                "failure": self._failure, "status": self._status,
                "built_from": self._built_from,
                "model": None if self._model is None else self._model.get_state()}

    def _set_fmu_state(self, state):
        try:
            self._values = dict(state["values"])
            self._t0 = state["t0"]
            if state["model"] is None:
                self._model = None
            else:
                if self._stale(inputs=False):
                    self._build()
                self._model.set_state(state["model"])
            self._out = None
            self._built_from = state["built_from"]
            self._mode = state["mode"]
            self._failure = state["failure"]
            self._status = state["status"]
        except Exception as exc:
            msg = f"setFMUstate failed: {type(exc).__name__}: {exc}"
            self._status = (self._support.STATUS_CALL_ERROR, msg)
            self.log(msg + "\n" + traceback.format_exc(), Fmi2Status.error)
            self._raising()
            raise RuntimeError(msg) from None

    @staticmethod
    def _fmu_state_to_bytes(state):
        return pickle.dumps(state, protocol=pickle.HIGHEST_PROTOCOL)

    @staticmethod
    def _fmu_state_from_bytes(state):
        return pickle.loads(state)
