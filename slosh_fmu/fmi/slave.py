"""What the pythonfmu slaves of ``models/`` call: the variable tables and their
registration, the parameter checks, the liquid and tank models, and the compute thread.

A slave imports this module from its bundled copy of the package."""

from __future__ import annotations

import math

from pythonfmu import Integer, Real, String
from pythonfmu.enums import Fmi2Causality, Fmi2Initial, Fmi2Variability

from ..errors import ParameterError
from ..liquid.registry import make_slosh_model
from ..mechanics.frame import Kinematics
from ..mechanics.rigid_tank import RigidTankModel
from .compute_thread import compute
from .parameters import rigid_setup, setup_outputs, slosh_setup
from .variables import (
    KINEMATIC_INPUTS,
    RIGID_LOAD_INPUTS,
    RIGID_TANK_VARIABLES,
    SLOSH_TANK_VARIABLES,
    STATUS,
    STATUS_CALL_ERROR,
    STATUS_FAILED,
    STATUS_INIT_REFUSED,
    STATUS_OK,
    STATUS_REFUSED,
    STATUS_UNUSABLE,
    WALL_STIFFNESS,
    start_values,
)

__all__ = ["ParameterError", "RIGID_LOAD_INPUTS", "RIGID_TANK_VARIABLES", "RigidTankModel",
           "SLOSH_TANK_VARIABLES", "STATUS", "STATUS_CALL_ERROR", "STATUS_FAILED",
           "STATUS_INIT_REFUSED", "STATUS_OK", "STATUS_REFUSED", "STATUS_UNUSABLE",
           "WALL_STIFFNESS", "compute", "kinematics_from", "make_slosh_model", "non_finite",
           "register_variables", "rigid_setup", "setup_outputs", "slosh_setup", "start_values"]


def register_variables(slave, specs, getter, setter) -> None:
    """Register ``specs`` on a pythonfmu ``Fmi2Slave`` in table order.

    ``getter(name)`` / ``setter(name)`` return the closures for one variable. Parameters
    are fixed with initial exact, inputs continuous (Real) or discrete, outputs continuous
    (Real) or discrete (Integer, String) with initial calculated.
    """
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


def kinematics_from(values: dict):
    """The :class:`~slosh_fmu.mechanics.frame.Kinematics` of the inputs ``x, y, phi, vx,
    vy, omega, ax, ay, alpha`` in ``values``."""
    return Kinematics(*(float(values[n]) for n, _, _ in KINEMATIC_INPUTS))


def non_finite(values: dict, names) -> dict:
    """The entries of ``values`` among ``names`` that are not finite numbers."""
    return {n: values[n] for n in names if not math.isfinite(values[n])}
