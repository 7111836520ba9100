"""RigidTank: the tank, its joint and its loads as an FMI 2.0 co-simulation slave.

Inputs: the slosh force and torque ``slosh_Fx, slosh_Fy, slosh_Mz`` and applied loads
``ext_Fx, ext_Fy, ext_Mz`` (inertial, about the centre of mass); outputs: the kinematics
``x, y, phi, vx, vy, omega, ax, ay, alpha`` (the slosh FMU's input names, so that
same-named variables connect), the constraint reactions ``reaction_Fx, reaction_Fy,
reaction_Mz`` and the status outputs ``status_code``, ``status_message``. The accelerations
and reactions depend on the inputs at the same instant (they are recomputed whenever an
input is set); positions and velocities do not. The inputs ``wall_stiffness_x, _y, _phi``
(the slosh FMU's outputs of those names) give the outputs ``wall_omega`` and
``max_communication_step``: the tank-wall mode and the longest communication step an
explicit exchange with this tank stands. A built-in push ``push_amplitude * sin(push_omega
* t)`` along x lets paper case C run in any importer. Variables, units and defaults:
``RIGID_TANK_VARIABLES`` of ``slosh_fmu/fmi/variables.py``; the physics:
``slosh_fmu.mechanics.rigid_tank.RigidTankModel`` (the core's kick-drift-kick with the
inputs held over a step). The FMI glue is the base class ``FmuSlave`` of ``fmu_slave.py``.

``python build_fmu.py`` turns this script into ``RigidTank.fmu``; inside the FMU it imports
the bundled copy of slosh_fmu that ``slosh_fmu_bundle.txt`` names. Status codes as the slosh
FMU: a failed or refused step returns Discard and logs why, bad parameters raise at
exitInitializationMode with a message naming the parameter, its value and what is allowed.
"""

from fmu_slave import FmuSlave, balance_wrapper_globals
from pythonfmu.default_experiment import DefaultExperiment

#: Most internal substeps one doStep may take: a tiny max_step or a huge H is refused
#: instead of computing for hours (never hang the host).
MAX_SUBSTEPS = 100_000


class RigidTank(FmuSlave):
    """The rigid-tank FMU's slave: ``RigidTankModel`` behind the FMI glue."""

    author = "slosh-fmu"
    description = ("Rigid tank in plane motion with a joint (prismatic-x, revolute, free), "
                   "driven by slosh and applied loads and a built-in harmonic push")
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=2.0, step_size=0.005)
    variable_table = "RIGID_TANK_VARIABLES"
    subject = "the tank"
    feedthrough = True            # accelerations and reactions follow the loads at once

    def _held(self, names):
        return tuple(float(self._values[n]) for n in names)

    def _make_model(self):
        sup = self._support
        return sup.RigidTankModel(sup.rigid_setup(self._values), self._t0)

    def _compute_outputs(self):
        sup = self._support
        return self._model.outputs(self._held(sup.RIGID_LOAD_INPUTS),
                                   self._held(n for n, _, _ in sup.WALL_STIFFNESS))

    def _step_checks(self, t, H):
        n_sub = H / self._model.setup.max_step
        if n_sub > MAX_SUBSTEPS:
            return (f"doStep(t = {t!r}, H = {H!r}): H / max_step = {n_sub:.3g} substeps, "
                    f"more than the {MAX_SUBSTEPS:.0e} allowed per call; use a smaller "
                    "communication step or a larger max_step. Step refused")
        return None

    def _advance(self, t, H):
        return self._model.advance(t, H, self._held(self._support.RIGID_LOAD_INPUTS))


balance_wrapper_globals(globals(), locals())
