"""Fidelity ``auto``: the linear modal liquid until the liquid leaves the linear regime,
then SPH from the modal solution, never back."""

from __future__ import annotations

import numpy as np

from ..component import StepOutcome
from ..mechanics.frame import Kinematics
from ..sph.eos import density
from ..sph.solver import ParticleState, SPHSolver, hydrostatic_lattice
from .contract import SloshSetup
from .modal import LinearSloshModel, ModalLiquid
from .sph_model import SPHSloshModel

#: 'auto' leaves 'linear' when |omega| > AUTO_SPIN_LIMIT * omega_1: the modal ODEs drop
#: the centrifugal and Coriolis terms, relatively (omega / omega_1)^2 of the restoring
#: force (9 % at the limit). The other criterion, on the wall elevation, has the FMU
#: parameter ``auto_wall_fraction``.
AUTO_SPIN_LIMIT = 0.3



def sph_state_from_modal(setup: SloshSetup, liquid: ModalLiquid, kin):
    """SPH particles (:class:`~slosh_fmu.sph.solver.ParticleState`) carrying the linear
    solution: the hydrostatic lattice's columns stretched to the modal surface d + eta(x)
    (masses scaled with the cell areas), the relative velocity of the modal potential flow and
    its pressure (:meth:`ModalLiquid.fields`; density from the inverted Tait equation,
    theory.md eq. (9)); theory.md eq. (67), so that the SPH wall load starts close to the
    linear load."""
    cfg = setup.config
    lat = hydrostatic_lattice(cfg)
    d = cfg.fill_depth
    eta = liquid.elevation_at(lat.x)
    stretch = 1.0 + eta / d
    y = lat.y * stretch
    vx, vy, p = liquid.fields(kin, lat.x, y)
    floor = -0.999 * cfg.p0                      # the inverse needs p > -P0
    rho = np.array([density(max(float(pk), floor), cfg.rho0, cfg.c0) for pk in p])
    m = rho * cfg.dx_x * cfg.dx_y * stretch
    return ParticleState(lat.x.copy(), y, vx, vy, rho, m)


class AutoSloshModel:
    """Fidelity 'auto': the cheapest adequate model, switching up when needed.

    Starts in 'linear' (as cheap as 'frozen', measured in ``benchmarks/fidelity.py``, and
    exact where 'frozen' is: 'frozen' is never chosen). After each step it checks, on the
    state at the step's end, (1) max(|eta_left|, |eta_right|) > auto_wall_fraction *
    min(fill_depth, tank_height - fill_depth) and (2) |omega| > AUTO_SPIN_LIMIT * omega_1
    (theory.md eq. (66)).
    When one holds, it hands over to 'sph' at the step's end: particles from the modal
    solution (:func:`sph_state_from_modal`), the SPH probes measuring eta against the
    still lattice (as a pure SPH run does), the step's mean load the linear one (its
    impulse was linear). The switch is reported in the step's :class:`StepOutcome`
    message (the FMU logs it with the time and the reason) and kept in ``switch``
    (time, reason). It never switches back.
    """

    name = "auto"

    def __init__(self, setup: SloshSetup, kin0, t0: float = 0.0):
        self.setup = setup
        self.kin0, self.t0 = Kinematics(*kin0), float(t0)
        self.linear = LinearSloshModel(setup, kin0, t0)
        self.sph = None
        self.active = self.linear
        self.switch = None
        d, height = setup.liquid.fill_depth, setup.tank.height
        self.wall_limit = setup.auto_wall_fraction * min(d, height - d)
        self.spin_limit = AUTO_SPIN_LIMIT * float(self.linear.emm.omega[0])

    def criterion(self) -> str:
        """Why the linear model no longer fits the state at its time ('' if it does)."""
        out = self.linear.outputs()
        wall = max(abs(out["eta_left"]), abs(out["eta_right"]))
        if wall > self.wall_limit:
            return (f"wall elevation |eta| = {wall:.4g} m > auto_wall_fraction * "
                    f"min(fill_depth, freeboard) = {self.wall_limit:.4g} m")
        spin = abs(self.linear.kin.omega)
        if spin > self.spin_limit:
            return (f"|omega| = {spin:.4g} rad/s > {AUTO_SPIN_LIMIT} omega_1 = "
                    f"{self.spin_limit:.4g} rad/s")
        return ""

    def advance(self, t: float, H: float, kin) -> StepOutcome:
        if self.active is self.sph:
            return self.sph.advance(t, H, kin)
        outcome = self.linear.advance(t, H, kin)
        if not outcome.ok:
            return outcome
        reason = self.criterion()
        if not reason:
            return outcome
        before = self.linear.outputs()
        self._hand_over()
        after = self.sph.outputs()
        jump = max(abs(after[n] - before[n]) for n in ("slosh_Fx", "slosh_Fy", "slosh_Mz"))
        self.switch = (self.linear.time, reason, jump)
        return StepOutcome(True, f"fidelity auto: switched from linear to sph at t = "
                                 f"{self.linear.time:.6g} s: {reason}; largest load jump "
                                 f"{jump:.3g} (N, N.m)", 0, 0)

    def _hand_over(self) -> None:
        lin = self.linear
        model = SPHSloshModel(self.setup, lin.kin, lin.time)   # probes: the still lattice
        state = sph_state_from_modal(self.setup, lin.liquid, lin.kin)
        model.solver = SPHSolver(self.setup.config, state=state, kinematics=lin.kin,
                                 time=lin.time)
        model._load = model._slosh_load()
        model._mean = lin._mean
        model._outputs = None
        self.sph = model
        self.active = model

    def outputs(self) -> dict:
        return self.active.outputs()

    def get_state(self) -> dict:
        on_sph = self.active is self.sph
        return {"linear": self.linear.get_state(), "switch": self.switch,
                "sph": self.sph.get_state() if on_sph else None}

    def set_state(self, state: dict) -> None:
        self.linear.set_state(state["linear"])
        self.switch = state["switch"]
        if state["sph"] is None:
            self.active = self.linear
            return
        if self.sph is None:
            self.sph = SPHSloshModel(self.setup, self.kin0, self.t0)
        self.sph.set_state(state["sph"])
        self.active = self.sph
