"""Coupling a liquid model with the rigid tank in one process, without FMUs (tests,
benchmarks)."""

from __future__ import annotations

import numpy as np

from ..errors import CouplingError
from ..fmi.parameters import fmu_parameters, rigid_setup, setup_outputs, slosh_setup
from ..fmi.variables import (
    KINEMATICS,
    RIGID_LOAD_INPUTS,
    RIGID_TANK_VARIABLES,
    SLOSH_TANK_VARIABLES,
    STIFFNESS,
    start_values,
)
from ..liquid.registry import make_slosh_model
from ..mechanics.frame import Kinematics
from ..mechanics.rigid_tank import RigidTankModel
from .masters import Master

COUPLED_FIELDS = ("time", "x", "vx", "ax", "slosh_Fx", "slosh_Fx_mean", "eta_left",
                  "eta_right", "iterations")


def scene_models(scene, fidelity: str, **slosh_overrides):
    """The slosh model ``fidelity`` and the :class:`~slosh_fmu.mechanics.rigid_tank.RigidTankModel`
    of a coupled scene, with the FMU parameters the masters use
    (:func:`slosh_fmu.fmi.parameters.fmu_parameters`); ``slosh_overrides`` replace slosh FMU
    parameters (e.g. dx, n_modes)."""
    p_slosh, p_rigid = fmu_parameters(scene)
    vals = dict(start_values(SLOSH_TANK_VARIABLES), **p_slosh, fidelity=fidelity)
    vals.update(slosh_overrides)
    rvals = dict(start_values(RIGID_TANK_VARIABLES), **p_rigid)
    rigid = RigidTankModel(rigid_setup(rvals))
    q, qd = rigid.state.q, rigid.state.qd
    kin0 = Kinematics(q[0], q[1], q[2], qd[0], qd[1], qd[2])
    return make_slosh_model(slosh_setup(vals), kin0, 0.0), rigid


class ModelHandle:
    """A component model in this process behind the handle the masters use
    (:class:`~slosh_fmu.cosim.handle.FMUHandle`), as an FMU would present it: ``set``
    stores inputs, ``step`` advances the model with the inputs held, ``get`` reads
    outputs (or the inputs, by name). Subclasses say how the model takes its inputs."""

    can_save_state = True

    def __init__(self, model, input_names, start):
        self.model = model
        self.inputs = dict(zip(input_names, start))
        self.messages: list[str] = []
        self._outputs = None

    @property
    def variables(self) -> set:
        return set(self.inputs) | set(self.outputs())

    def outputs(self) -> dict:
        raise NotImplementedError

    def _advance(self, t: float, h: float):
        raise NotImplementedError

    def set(self, names, values) -> None:
        for n, v in zip(names, values):
            if n not in self.inputs:
                raise KeyError(f"{type(self).__name__} has no input {n!r}")
            self.inputs[n] = float(v)
        self._outputs = None

    def get(self, names) -> np.ndarray:
        if self._outputs is None:
            self._outputs = self.outputs()
        return np.array([self.inputs[n] if n in self.inputs else self._outputs[n]
                         for n in names], dtype=float)

    def step(self, t: float, h: float) -> bool:
        outcome = self._advance(t, h)
        self._outputs = None
        if outcome.message:
            self.messages.append(outcome.message)
        return outcome.ok

    def get_state(self):
        return self.model.get_state(), dict(self.inputs)

    def set_state(self, state) -> None:
        self.model.set_state(state[0])
        self.inputs = dict(state[1])
        self._outputs = None

    def free_state(self, state) -> None:
        pass

    def close(self) -> None:
        pass


class SloshModelHandle(ModelHandle):
    """A liquid model (:class:`~slosh_fmu.liquid.contract.SloshModel`) as the slosh FMU:
    the tank's kinematics in (set by the master before each step), its outputs (with the
    wall-layer stiffness) out."""

    def __init__(self, model):
        super().__init__(model, KINEMATICS, (0.0,) * len(KINEMATICS))

    def outputs(self) -> dict:
        return {**self.model.outputs(), **setup_outputs(self.model.setup)}

    def _advance(self, t, h):
        return self.model.advance(t, h, Kinematics(*(self.inputs[n] for n in KINEMATICS)))


class RigidModelHandle(ModelHandle):
    """The rigid tank (:class:`~slosh_fmu.mechanics.rigid_tank.RigidTankModel`) as the
    rigid FMU: the loads and the wall-layer stiffness in, the kinematics out."""

    def __init__(self, model):
        super().__init__(model, RIGID_LOAD_INPUTS + STIFFNESS, (0.0,) * 9)

    def _loads(self):
        return tuple(self.inputs[n] for n in RIGID_LOAD_INPUTS)

    def outputs(self) -> dict:
        return self.model.outputs(self._loads(), tuple(self.inputs[n] for n in STIFFNESS))

    def _advance(self, t, h):
        return self.model.advance(t, h, self._loads())


def run_coupled(slosh, rigid, H: float, t_end: float, max_iter: int = 20,
                tol: float = 1e-10) -> np.ndarray:
    """Couple ``slosh`` (a SloshModel) and ``rigid`` (a RigidTankModel) over [0, t_end]
    with communication step H under the masters of :mod:`slosh_fmu.cosim.masters`, in
    this process: ``aitken`` (Gauss-Seidel sweeps from saved states with Aitken's
    relaxation until the exchanged load's residual is below ``tol`` relative, at most
    ``max_iter`` sweeps) or, with ``max_iter`` = 1, ``gauss-seidel``. Returns the
    structured array of :data:`COUPLED_FIELDS`, one row per communication point; raises
    :class:`~slosh_fmu.errors.CouplingError` if a step fails."""
    master = Master(SloshModelHandle(slosh), RigidModelHandle(rigid), H,
                    master="aitken" if max_iter > 1 else "gauss-seidel", tol=tol,
                    max_iter=max_iter, max_halvings=0, wall_limit=False)
    result = master.run(t_end)
    if not result.success:
        raise CouplingError(result.message)
    table = np.zeros(len(result.table), dtype=[(f, "f8") for f in COUPLED_FIELDS])
    for f in COUPLED_FIELDS:
        table[f] = result.table[f]
    return table
