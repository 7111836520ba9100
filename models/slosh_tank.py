"""SloshTank: the liquid in a moving rigid tank as an FMI 2.0 co-simulation slave.

Inputs: the tank's centre-of-mass kinematics ``x, y, phi, vx, vy, omega, ax, ay, alpha``
(inertial frame); outputs: the slosh force and torque ``slosh_Fx, slosh_Fy, slosh_Mz``, their
step averages ``slosh_*_mean``, surface elevations, diagnostics and the status outputs
``status_code``, ``status_message``. The variables, units and defaults are the table
``SLOSH_TANK_VARIABLES`` of ``slosh_fmu/fmi/variables.py``; the physics is the liquid model
its ``fidelity`` names (``slosh_fmu/liquid``). The FMI glue is the base class
``FmuSlave`` of ``fmu_slave.py``; what is here is the liquid's part.

``python build_fmu.py`` turns this script into ``SloshTank.fmu``. Inside the FMU it runs from
the resources folder, next to a bundled copy of the slosh_fmu package whose name
``slosh_fmu_bundle.txt`` gives; it imports that copy, never an installed one. Keep numba
kernels out of this file: pythonfmu executes it twice, and a ``cache=True`` kernel defined
here crashed the host at instantiation.

Status codes: a step that fails (blow-up after the retries, non-finite inputs, a step
before initialisation, a time beyond ``MAX_TIME`` or a step needing more than
``MAX_SPH_STEPS`` SPH steps) returns Discard and logs why; the instance then stays at the
step's start and keeps working. Bad parameters raise at exitInitializationMode (pythonfmu
turns any exception into fmi2Fatal); the message names the parameter, its value and what
is allowed. No other exception leaves this class.
"""

from fmu_slave import FmuSlave, balance_wrapper_globals
from pythonfmu.default_experiment import DefaultExperiment
from pythonfmu.enums import Fmi2Status

#: Largest |t| (s) of a step: beyond it a time step of the SPH (~1e-4 s) falls below the
#: spacing of doubles near t, and the step loop would never reach t + H.
MAX_TIME = 1e9
#: Most SPH steps one doStep may need (estimated from the still liquid's step): a
#: communication step far too long is refused instead of computing for hours.
MAX_SPH_STEPS = 1_000_000


class SloshTank(FmuSlave):
    """The slosh FMU's slave: a liquid model (``slosh_fmu.liquid``) behind the FMI glue."""

    author = "slosh-fmu"
    description = ("Liquid sloshing in a rigid tank (2D weakly-compressible SPH in the tank "
                   "frame, Zhang & Liu 2020): tank kinematics in, slosh force and torque out")
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=1.0, step_size=0.005)
    variable_table = "SLOSH_TANK_VARIABLES"
    subject = "the liquid"
    built_from_inputs = True      # the liquid settles in the initially tilted tank

    def _make_model(self):
        sup = self._support
        self._setup = sup.slosh_setup(self._values)
        bad = sup.non_finite(self._values, self._inputs)
        if bad:
            raise sup.ParameterError(f"initial input(s) {bad} are not finite")
        return sup.compute(self._setup.num_threads, sup.make_slosh_model, self._setup,
                           sup.kinematics_from(self._values), self._t0)

    def _compute_outputs(self):
        sup = self._support
        return {**sup.compute(self._setup.num_threads, self._model.outputs),
                **sup.setup_outputs(self._setup)}

    def _step_checks(self, t, H):
        if abs(t) > MAX_TIME:
            return (f"doStep(t = {t!r}): |t| must be <= {MAX_TIME:g} s, where the SPH steps "
                    "still advance the time; step refused")
        cfg = self._setup.config
        n_est = H / (cfg.dt if cfg.dt > 0.0 else cfg.cfl * cfg.h / cfg.c0)
        if self._setup.fidelity in ("sph", "auto") and n_est > MAX_SPH_STEPS:
            return (f"doStep(t = {t!r}, H = {H!r}): H needs about {n_est:.3g} SPH steps, "
                    f"more than the {MAX_SPH_STEPS:.0e} allowed per call; use a smaller "
                    "communication step. Step refused")
        return None

    def _advance(self, t, H):
        sup = self._support
        return sup.compute(self._setup.num_threads, self._model.advance, t, H,
                           sup.kinematics_from(self._values))

    def _lost_on_failure(self):
        return self._setup.max_retries == 0     # no snapshot was taken: the liquid is lost

    def _stepped(self, t, outcome):
        if outcome.retries:
            self.log(f"step from t = {t!r} needed the SPH step halved {outcome.retries} "
                     "time(s)", Fmi2Status.warning)
        if outcome.message:          # a successful step's news (fidelity auto's switch)
            self.log(outcome.message, Fmi2Status.ok)


balance_wrapper_globals(globals(), locals())
