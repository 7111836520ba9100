"""The contract of a liquid model behind the slosh FMU, and its checked setup."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

from ..component import StepOutcome


class SloshModel(Protocol):
    """Contract of a liquid model behind the slosh FMU.

    ``advance(t, H, kin)`` advances from t to t + H with the tank's kinematics ``kin`` (a
    :class:`~slosh_fmu.mechanics.frame.Kinematics` at t, accelerations held over the step) and
    returns a :class:`StepOutcome`; on failure the model is back at t. ``outputs()`` maps
    every output name of :data:`~slosh_fmu.fmi.variables.SLOSH_TANK_VARIABLES` to its value at
    the model's time. ``get_state()`` returns an object that ``set_state`` restores
    bit-identically (any number of times).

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


def held(kin, s: float):
    """The tank's kinematics a time ``s`` after ``kin`` with its accelerations held:
    v + a s, x + v s + a s^2 / 2 (likewise phi, omega, alpha; theory.md eq. (69))."""
    h = 0.5 * s * s
    return type(kin)(kin.x + kin.vx * s + kin.ax * h, kin.y + kin.vy * s + kin.ay * h,
                      kin.phi + kin.omega * s + kin.alpha * h, kin.vx + kin.ax * s,
                      kin.vy + kin.ay * s, kin.omega + kin.alpha * s, kin.ax, kin.ay, kin.alpha)
