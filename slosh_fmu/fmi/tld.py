"""A tuned liquid damper's system as FMU parameters: the Structure FMU (C) and SloshTank.fmu.

:func:`tld_parameters` maps a :class:`~slosh_fmu.theory.tld.TLDSystem` to the parameters of
the two FMUs (the tank centred on the floor, its centre of mass at mid-tank), the same way
for the SSP file (:func:`slosh_fmu.fmi.ssp.write_tld_ssd`) and the fmpy masters
(:mod:`slosh_fmu.studies.tld`), so both run the same physics.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import ParameterError, check_choice
from ..scene.presets import PRESETS
from ..theory.tld import LIQUIDS, TLDSystem, receptance
from .variables import SLOSH_TANK_VARIABLES

#: The slosh FMU's parameter names (a value outside them is refused by name).
SLOSH_PARAMETERS = tuple(s.name for s in SLOSH_TANK_VARIABLES if s.causality == "parameter")


def expected_acceleration(system: TLDSystem, push_amplitude: float, push_omega: float) -> float:
    """A bound on the floor's acceleration amplitude under F0 sin(W t): W^2 |X| (m/s^2), the
    largest of linear theory's steady states with the liquid's mechanical model, the liquid
    frozen and the structure alone (the last bounds the start-up transient near tuning,
    where the undamped mechanical model's X vanishes). The slosh FMU's ``max_accel``, from
    which its automatic sound speed follows."""
    if push_amplitude == 0.0 or push_omega == 0.0:
        return 0.0
    x = max(float(abs(receptance(system, push_omega, liquid))) for liquid in LIQUIDS)
    return float(push_omega**2 * abs(push_amplitude) * x)


def slosh_parameters(system: TLDSystem, fidelity: str = "sph", dx: float | None = None,
                     sph: dict | None = None, max_accel: float = 0.0) -> dict:
    """The slosh FMU's parameters of the system's tank and liquid; ``sph``: more slosh FMU
    parameters by name (the SPH scheme's settings, for example ``{"artificial_viscosity":
    0.02}``), which override the others."""
    p = dict(tank_length=system.tank_length, tank_height=system.tank_height,
             fill_depth=system.fill_depth, tank_width=system.tank_width,
             cm_x=0.5 * system.tank_length, cm_y=0.5 * system.tank_height,
             probe_x=0.5 * system.tank_length, rho=system.rho, gravity=system.gravity,
             fidelity=fidelity, n_modes=int(system.n_modes), max_accel=float(max_accel))
    if dx is not None:
        p["dx"] = float(dx)
    unknown = sorted(set(sph or {}) - set(SLOSH_PARAMETERS))
    if unknown:
        raise ParameterError(f"sph = {sph!r}: {unknown} are not slosh FMU parameters; they are "
                             f"{list(SLOSH_PARAMETERS)}")
    p.update(sph or {})
    return p


def preset_parameters(name: str) -> dict:
    """The slosh FMU settings of the SPH preset ``name`` (a scene's ``[sph] preset``,
    :data:`slosh_fmu.scene.presets.PRESETS`), for the ``sph`` argument of
    :func:`slosh_parameters`; a key the slosh FMU has no parameter for is an error."""
    check_choice("preset", name, tuple(PRESETS))
    values = dict(PRESETS[name])
    missing = sorted(set(values) - set(SLOSH_PARAMETERS))
    if missing:
        raise ParameterError(f"preset = {name!r}: the slosh FMU has no parameter for {missing}")
    return values


def structure_parameters(system: TLDSystem, push_amplitude: float = 0.0,
                         push_omega: float | None = None, x0: float = 0.0) -> dict:
    """The Structure FMU's parameters: mass, stiffness, zeta, the built-in force
    F0 sin(W t) (W default: the structure's natural frequency sqrt(k / m)) and the initial
    displacement ``x0`` (m)."""
    omega = system.natural_omega if push_omega is None else float(push_omega)
    for name, v in (("push_amplitude", push_amplitude), ("push_omega", omega), ("x0", x0)):
        if not math.isfinite(float(v)):
            raise ParameterError(f"{name} = {v!r} must be finite")
    return dict(mass=system.mass, stiffness=system.stiffness, zeta=system.zeta,
                push_amplitude=float(push_amplitude), push_omega=omega, x0=float(x0))


def tld_parameters(system: TLDSystem, fidelity: str = "sph", push_amplitude: float = 0.0,
                   push_omega: float | None = None, dx: float | None = None,
                   sph: dict | None = None, x0: float = 0.0) -> tuple[dict, dict]:
    """(slosh FMU parameters, Structure FMU parameters) of the system forced by
    F0 sin(W t); the slosh FMU's ``max_accel`` is :func:`expected_acceleration` (or, for a
    free decay from ``x0``, the structure's k x0 / m)."""
    structure = structure_parameters(system, push_amplitude, push_omega, x0)
    accel = max(expected_acceleration(system, structure["push_amplitude"], structure["push_omega"]),
                system.stiffness * abs(x0) / system.mass)
    return slosh_parameters(system, fidelity, dx, sph, float(np.round(accel, 12))), structure
