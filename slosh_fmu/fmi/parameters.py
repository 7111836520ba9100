"""The FMUs' parameters checked and turned into the core's objects.

:func:`slosh_setup` and :func:`rigid_setup` take the parameter values by FMU name and raise
:class:`~slosh_fmu.errors.ParameterError` naming the FMU parameter, its value and what is
allowed; :func:`setup_outputs` gives the slosh FMU's outputs that follow from its
parameters alone.
"""

from __future__ import annotations

import math
import re

from ..errors import ParameterError, check_choice, check_finite, check_positive, check_range
from ..liquid.contract import SloshSetup
from ..liquid.registry import FIDELITIES
from ..mechanics.rigid_body import RigidBodyParams
from ..mechanics.rigid_tank import RigidSetup
from ..scene.derive import max_tank_acceleration, max_tank_speed, sph_config
from ..scene.model import Liquid, Output, Scene, SPHSettings, Tank
from ..simulation.tank_wall import wall_stiffness
from .variables import WALL_STIFFNESS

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
    v = values
    check_choice("fidelity", v["fidelity"], tuple(FIDELITIES))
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
    check_range("max_speed", v.get("max_speed", 0.0), 0.0, 1e6)
    try:
        tank = Tank(v["tank_length"], v["tank_height"], v["tank_width"], v["cm_x"], v["cm_y"])
        liquid = Liquid(v["fill_depth"], v["rho"], v["viscosity"], v["gravity"])
        sph = SPHSettings.from_dict({k: v[k] for k in _SPH_KEYS})
        Scene("fmu", 1.0, tank, liquid, sph, output=Output(probe_x=v["probe_x"]))
        # the host moves the tank: the run-up term is always in (theory.md eq. (78))
        config = sph_config(tank, liquid, sph, max_accel=v["max_accel"],
                            max_speed=v.get("max_speed", 0.0), moving=True)
    except ParameterError as exc:
        raise ParameterError(fmu_message(str(exc))) from None
    check_size(config)
    return SloshSetup(tank, liquid, sph, config, float(v["probe_x"]), float(v["tank_width"]),
                      v["fidelity"], retries, threads, n_modes, wall_fraction)


_SPH_KEYS = ("dx", "kernel", "h_over_dx", "sound_speed", "dt", "cfl", "force_factor", "xsph",
             "artificial_viscosity", "delta_sph", "wall", "density_error_limit", "wall_pressure",
             "scheme")


#: Largest particle count and neighbour-grid size a slosh FMU accepts (a dx far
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


def rigid_setup(values: dict) -> RigidSetup:
    """Check the rigid-tank FMU's parameter ``values`` (by name); raise
    :class:`ParameterError` naming the parameter, its value and what is allowed."""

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


def setup_outputs(setup: SloshSetup) -> dict:
    """The slosh FMU's outputs that follow from its parameters alone: the wall-layer
    stiffness (:func:`~slosh_fmu.simulation.tank_wall.wall_stiffness`, times tank_width) of the
    models with an acoustic wall layer (sph, auto), zero for frozen and linear."""
    if setup.fidelity in ("frozen", "linear"):
        k = (0.0, 0.0, 0.0)
    else:
        k = tuple(setup.width * float(v) for v in wall_stiffness(setup.config).diagonal())
    return dict(zip((n for n, _, _ in WALL_STIFFNESS), k))


# A coupled scene's parameters for the two FMUs: the same physics as the monolithic solver
# (the same c0 from the same largest tank acceleration).
SLOSH_FROM_SPH = ("dx", "kernel", "h_over_dx", "sound_speed", "dt", "cfl", "force_factor", "xsph",
                  "artificial_viscosity", "delta_sph", "wall", "density_error_limit",
                  "wall_pressure", "scheme")
RIGID_FROM_BODY = ("mass", "inertia", "joint", "pivot_x", "pivot_y", "x0", "y0", "phi0", "vx0",
                   "vy0", "omega0", "push_amplitude", "push_omega")


def fmu_parameters(scene) -> tuple[dict, dict]:
    """The slosh and rigid-tank FMU parameters of a coupled scene (same physics as the
    monolithic solver: the same c0 from the same max_accel and max_speed)."""
    if scene.body is None:
        raise ParameterError(f"scene {scene.name!r} has no [body] table: a co-simulation "
                             "needs a coupled scene (a prescribed-motion scene runs with "
                             "slosh_fmu.simulation.prescribed)")
    spec = scene.body.with_inertia(scene.tank)
    t, liq = scene.tank, scene.liquid
    slosh = dict(tank_length=t.length, tank_height=t.height, fill_depth=liq.fill_depth,
                 tank_width=t.width, cm_x=t.cm_x, cm_y=t.cm_y, probe_x=scene.probe_x, rho=liq.rho,
                 viscosity=liq.viscosity, gravity=liq.gravity,
                 max_accel=max_tank_acceleration(scene), max_speed=max_tank_speed(scene))
    slosh.update({k: getattr(scene.sph, k) for k in SLOSH_FROM_SPH})
    rigid = {k: getattr(spec, k) for k in RIGID_FROM_BODY}
    rigid["gravity"] = liq.gravity
    return slosh, rigid


