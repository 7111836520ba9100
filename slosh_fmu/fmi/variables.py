"""The variable tables of both FMUs: the public contract of their names.

:data:`SLOSH_TANK_VARIABLES` and :data:`RIGID_TANK_VARIABLES` (units in :data:`UNITS`) give
each variable's name, causality, type, start value, unit, description and, for outputs,
which inputs it depends on at the same instant. The slaves register from them
(:mod:`slosh_fmu.fmi.slave`); the build writes the units, descriptions and ModelStructure
from them (:mod:`slosh_fmu.fmi.model_description`); the masters and the studies take the
names from here.
"""

from __future__ import annotations

import math
from typing import NamedTuple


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

#: The wall layer's stiffness against the tank's rigid motion: outputs of the
#: slosh FMU, inputs of the rigid FMU (same names connect), from which the rigid FMU
#: derives the tank-wall mode omega_w and the longest stable communication step.
WALL_STIFFNESS = (
    ("wall_stiffness_x", "N/m", "stiffness of the liquid's wall layer against the tank's x "
     "motion, rho0 c0^2 (wetted wall length) / dx, times tank_width (0: no acoustic wall "
     "layer, fidelity frozen or linear)"),
    ("wall_stiffness_y", "N/m", "the same against the tank's y motion"),
    ("wall_stiffness_phi", "N.m/rad", "the same against the tank's rotation about C"),
)

#: Names the masters exchange (the same names on both FMUs connect).
KINEMATICS = tuple(n for n, _, _ in KINEMATIC_INPUTS)
LOADS = ("slosh_Fx", "slosh_Fy", "slosh_Mz")
MEAN_LOADS = tuple(n + "_mean" for n in LOADS)
STIFFNESS = tuple(n for n, _, _ in WALL_STIFFNESS)

#: The failure kinds that the Integer output ``status_code`` of both FMUs reports; the
#: String output ``status_message`` holds the reason ('' while the code is 0). A host
#: without a logger reads them after any call that did not return fmi2OK.
STATUS_OK = 0
STATUS_REFUSED = 1
STATUS_FAILED = 2
STATUS_UNUSABLE = 3
STATUS_INIT_REFUSED = 4
STATUS_CALL_ERROR = 5
STATUS_CODES = {
    STATUS_OK: "ok: the initialisation or the last doStep succeeded",
    STATUS_REFUSED: "step refused before computing (a non-finite input, t or H out of range, "
                    "too long a step, a step before initialisation): the instance is "
                    "unchanged",
    STATUS_FAILED: "step failed (the liquid blew up after its retries, the tank's state "
                   "became non-finite): the instance is back at the step's start, usable",
    STATUS_UNUSABLE: "instance unusable (a step failed with max_retries = 0, or an "
                     "unexpected error inside a step): every doStep is refused until a "
                     "saved FMU state is restored",
    STATUS_INIT_REFUSED: "initialisation refused: exitInitializationMode refused the "
                         "parameters or the initial inputs (fmi2Fatal)",
    STATUS_CALL_ERROR: "an FMI call other than doStep failed (a wrong value reference or "
                       "type, an output that could not be computed, a state that could not "
                       "be restored)",
}
#: The two status outputs, last in both variable tables.
STATUS = ("status_code", "status_message")

_PHI = ("phi",)
_MOMENTUM = ("phi", "vx", "vy", "omega")


def _p(name, start, unit, description, vtype="Real"):
    return VarSpec(name, "parameter", vtype, start, unit, description)


def _o(name, unit, description, vtype="Real", init=_PHI, depends=()):
    return VarSpec(name, "output", vtype, None, unit, description, depends, init)


def _status_outputs():
    return (_o("status_code", None, "the last failure's kind: 0 ok, 1 step refused, 2 step "
               "failed, 3 instance unusable, 4 initialisation refused, 5 call error",
               "Integer", init=()),
            _o("status_message", None, "the last failure's reason ('' while status_code is 0)",
               "String", init=()))


#: The slosh FMU's variables, in value-reference order (the names are the public
#: contract). Defaults: the paper's tank B at dx = 0.02 m (48 x 10 = 480 particles),
#: with the default scheme of the scenes (the ``robust`` preset, docs/liquid.md: Wendland C2
#: at h = 1.5 dx, the renormalised delta-SPH 0.1, no artificial viscosity, no XSPH) and
#: the automatic c0 of a moving tank (theory.md eq. (78)).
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
    _p("sound_speed", 0.0, "m/s", "artificial sound speed c0 (0: automatic, 10 times the "
       "largest of max_speed, sqrt(g fill_depth), sqrt(max_accel tank_length) and the run-up "
       "sqrt(2 g tank_height)); the Mach watch logs the c0 the liquid needs"),
    _p("max_accel", 0.0, "m/s2", "largest |a_C| expected, for the automatic c0"),
    _p("max_speed", 0.0, "m/s", "largest |v_C| expected, for the automatic c0"),
    _p("dt", 0.0, "s", "fixed SPH time step (0: adaptive from cfl and force_factor)"),
    _p("cfl", 0.2, None, "acoustic CFL number of the adaptive step"),
    _p("force_factor", 0.25, None, "factor of the force condition of the adaptive step"),
    _p("xsph", 0.0, None, "XSPH factor of theory.md eq. (11) (paper 0.3)"),
    _p("artificial_viscosity", 0.0, None, "Monaghan's artificial viscosity alpha (paper 0)"),
    _p("delta_sph", 0.1, None, "delta-SPH density diffusion coefficient delta (paper 0)"),
    _p("scheme", "delta-sph", None, "SPH scheme: delta-sph (renormalised density diffusion, "
       "the default), standard (the paper's terms with Monaghan's viscosity and the "
       "hydrostatic density diffusion), delta-plus (delta-sph with particle shifting) or "
       "riemann (Riemann-solver pair terms with a low-dissipation limiter)", "String"),
    _p("wall", "free-slip", None, "wall condition: free-slip or no-slip", "String"),
    _p("wall_pressure", "ghost", None, "how the walls hold the hydrostatic pressure: ghost "
       "(hydrostatic mirror ghosts) or field (plain mirror ghosts plus a "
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
    *_status_outputs(),
)

#: The rigid FMU's load inputs, in the order ``RigidTankModel`` takes them.
RIGID_LOAD_INPUTS = ("slosh_Fx", "slosh_Fy", "slosh_Mz", "ext_Fx", "ext_Fy", "ext_Mz")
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
       "free motions on the wall_stiffness springs (0: none)", init=STIFFNESS,
       depends=STIFFNESS),
    _o("max_communication_step", "s", "longest communication step H that keeps "
       "omega_w H <= tank_step_factor (an explicit exchange with a light tank grows beyond; "
       "1e300: no limit)", init=STIFFNESS, depends=STIFFNESS),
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
    *_status_outputs(),
)


def start_values(specs) -> dict:
    """Parameter and input start values by name."""
    return {s.name: s.start for s in specs if s.causality != "output"}
