"""The fidelity ladder behind the slosh FMU (issue 5): 'frozen', 'linear' and 'auto'.

Each class here is a :class:`~slosh_fmu.fmu_support.SloshModel` (``advance``,
``outputs``, ``get_state``, ``set_state``) with the outputs of the SPH model
(:class:`~slosh_fmu.fmu_support.SPHSloshModel`) and their meanings:

- ``frozen`` (:class:`FrozenSloshModel`): the liquid as a rigid body
  (:mod:`slosh_fmu.frozen`); no state of its own, the surface stays flat (eta = 0);
- ``linear`` (:class:`LinearSloshModel`): the equivalent mechanical model of linear
  potential flow in translation and pitch (:mod:`slosh_fmu.modal`), ``n_modes``
  antisymmetric modes, eta reconstructed from the modal amplitudes;
- ``auto`` (:class:`AutoSloshModel`): ``linear`` until the liquid leaves the linear
  regime (:meth:`AutoSloshModel.criterion`), then ``sph`` from the modal solution, never back.

Direct feedthrough. The frozen and linear loads depend on the tank's acceleration at the
same instant, but the FMU declares its slosh outputs independent of the inputs at the
same instant (ModelStructure, as for SPH, where the load depends on the liquid's state
only: SPEC §5). Both hold: after ``doStep(t, H)`` the outputs are evaluated at t + H
with the kinematics held from the step's start, ``held(kin, H)`` (the accelerations given
at t); setting inputs without a step changes no output; before the first step (t0) the
loads are those of the liquid at rest in the still tank tilted by phi (its weight and its
moment, as the SPH lattice's hydrostatic load), not the inertial reaction to the initial
accelerations. ``slosh_*_mean`` are the impulses over the last step divided by H (the
force from the momentum change, exact; the torque by Gauss-Legendre quadrature), so
exchanged by a master they conserve momentum as the SPH model's do.

Outputs without meaning for a model: ``density_error_max`` 0, ``particle_count`` and
``step_count`` 0 until an SPH model runs (the SPH steps taken since the hand-over after).
"""

from __future__ import annotations

import math

import numpy as np

from . import surface as _surface  # noqa: F401  (SPHSloshModel's, see below)
from .fmu_support import SloshSetup, SPHSloshModel, StepOutcome, held
from .frame import Kinematics
from .frozen import RigidLiquid, mean_rigid_load, rigid_kinetic_energy, rigid_load, rigid_momentum
from .modal import ModalLiquid, pitch_emm
# Imported here, not at the hand-over: inside an FMU host the bundled package may have
# been imported from an earlier instance's folder that the host has since removed, so a
# module first imported later would not be found.
from .solver import ParticleState, SPHSolver, hydrostatic_lattice

#: 'auto' leaves 'linear' when |omega| > AUTO_SPIN_LIMIT * omega_1: the modal ODEs drop
#: the centrifugal and Coriolis terms, relatively (omega / omega_1)^2 of the restoring
#: force (9 % at the limit). The other criterion, on the wall elevation, has the FMU
#: parameter ``auto_wall_fraction``.
AUTO_SPIN_LIMIT = 0.3


def _static(kin: Kinematics) -> Kinematics:
    """The kinematics without accelerations and rotation rate: the load of the liquid at
    rest in the tank at angle phi (the outputs before the first step)."""
    return kin._replace(ax=0.0, ay=0.0, alpha=0.0, omega=0.0)


class _RigidKinematicsModel:
    """What the frozen and the linear model share: the kinematics at the model's time,
    the load there and the mean over the last step, outputs times the tank width."""

    name = ""

    def __init__(self, setup: SloshSetup, kin0, t0: float = 0.0):
        self.setup = setup
        self.gravity = setup.liquid.gravity
        self.time = float(t0)
        self.kin = Kinematics(*kin0)
        self._load = self._load_at(_static(self.kin))
        self._mean = self._load
        self._outputs = None

    def advance(self, t: float, H: float, kin) -> StepOutcome:
        kin = Kinematics(*kin)
        vals = (*kin, t, H)
        if not all(math.isfinite(v) for v in vals):
            return StepOutcome(False, f"{self.name} step from t = {t!r} over H = {H!r}: "
                                      "non-finite time or kinematics; step refused")
        mean = self._step(kin, H)
        self.kin = held(kin, H)
        self.time = t + H
        self._load = self._load_at(self.kin)
        self._mean = mean
        self._outputs = None
        return StepOutcome(True, "", 0, 0)

    def outputs(self) -> dict:
        if self._outputs is None:
            b = self.setup.width
            fx, fy, mz = self._load
            px, py = self._momentum()
            eta = self._eta()
            self._outputs = dict(
                slosh_Fx=b * float(fx), slosh_Fy=b * float(fy), slosh_Mz=b * float(mz),
                eta_left=float(eta[0]), eta_right=float(eta[1]), eta_probe=float(eta[2]),
                liquid_px=b * float(px), liquid_py=b * float(py),
                liquid_kinetic_energy=b * float(self._kinetic_energy()),
                density_error_max=0.0, particle_count=0, step_count=0,
                slosh_Fx_mean=b * float(self._mean[0]), slosh_Fy_mean=b * float(self._mean[1]),
                slosh_Mz_mean=b * float(self._mean[2]))
        return self._outputs

    def get_state(self) -> tuple:
        return (self.time, tuple(self.kin), self._load, self._mean, self._own_state())

    def set_state(self, state) -> None:
        self.time, kin, self._load, self._mean, own = state
        self.kin = Kinematics(*kin)
        self._set_own_state(own)
        self._outputs = None

    # hooks
    def _own_state(self):
        return None

    def _set_own_state(self, own) -> None:
        pass


class FrozenSloshModel(_RigidKinematicsModel):
    """Fidelity 'frozen': the liquid as a rigid body (:mod:`slosh_fmu.frozen`), from the
    tank and liquid geometry; eta = 0."""

    name = "frozen"

    def __init__(self, setup: SloshSetup, kin0, t0: float = 0.0):
        t, liq = setup.tank, setup.liquid
        self.body = RigidLiquid.from_geometry(t.length, liq.fill_depth, t.cm_x, t.cm_y, liq.rho)
        super().__init__(setup, kin0, t0)

    def _load_at(self, kin):
        return rigid_load(self.body, kin, self.gravity)

    def _step(self, kin, H):
        return mean_rigid_load(self.body, kin, H, self.gravity, held)

    def _momentum(self):
        return rigid_momentum(self.body, self.kin)

    def _kinetic_energy(self):
        return rigid_kinetic_energy(self.body, self.kin)

    def _eta(self):
        return (0.0, 0.0, 0.0)


class LinearSloshModel(_RigidKinematicsModel):
    """Fidelity 'linear': the EMM of linear potential flow in translation and pitch
    (:func:`slosh_fmu.modal.pitch_emm`, ``n_modes`` modes), integrated exactly over each
    step for the held kinematics; eta from the modal amplitudes at the walls and
    probe_x (elevation above the still level in the body frame, 0 at t0, as SPH's)."""

    name = "linear"

    def __init__(self, setup: SloshSetup, kin0, t0: float = 0.0):
        self.emm = pitch_emm(setup.tank, setup.liquid, setup.n_modes)
        self.liquid = ModalLiquid(self.emm, setup.liquid.gravity)
        self._probes = np.array([0.0, setup.tank.length, setup.probe_x])
        super().__init__(setup, kin0, t0)

    def _load_at(self, kin):
        return self.liquid.load(kin)

    def _step(self, kin, H):
        return self.liquid.step(kin, H, held)

    def _momentum(self):
        return self.liquid.momentum(self.kin)

    def _kinetic_energy(self):
        return self.liquid.kinetic_energy(self.kin)

    def _eta(self):
        return self.emm.elevation(self.liquid.q, self._probes)

    def _own_state(self):
        return (self.liquid.q.copy(), self.liquid.qd.copy())

    def _set_own_state(self, own) -> None:
        self.liquid.q, self.liquid.qd = own[0].copy(), own[1].copy()


# --------------------------------------------------------------------------------------
# auto
# --------------------------------------------------------------------------------------
def sph_state_from_modal(setup: SloshSetup, liquid: ModalLiquid, kin):
    """SPH particles (:class:`~slosh_fmu.solver.ParticleState`) carrying the linear
    solution: the hydrostatic lattice's columns stretched to the modal surface
    d + eta(x) (masses scaled with the cell areas), the relative velocity of the modal
    potential flow and its pressure (:meth:`ModalLiquid.fields`; density from the
    inverted eq. 12), so that the SPH wall load starts close to the linear load."""
    cfg = setup.config
    lat = hydrostatic_lattice(cfg)
    d = cfg.fill_depth
    eta = liquid.elevation_at(lat.x)
    stretch = 1.0 + eta / d
    y = lat.y * stretch
    vx, vy, p = liquid.fields(kin, lat.x, y)
    b = cfg.rho0 * cfg.c0**2 / 7.0
    rho = cfg.rho0 * np.maximum(1.0 + p / b, 1e-3) ** (1.0 / 7.0)      # eq. 12 inverted
    m = rho * cfg.dx_x * cfg.dx_y * stretch
    return ParticleState(lat.x.copy(), y, vx, vy, rho, m)


class AutoSloshModel:
    """Fidelity 'auto': the cheapest adequate model, switching up when needed.

    Starts in 'linear' (as cheap as 'frozen', measured in ``benchmarks/fidelity.py``, and
    exact where 'frozen' is: 'frozen' is never chosen). After each step it checks, on the
    state at the step's end, (1) max(|eta_left|, |eta_right|) > auto_wall_fraction *
    min(fill_depth, tank_height - fill_depth) and (2) |omega| > AUTO_SPIN_LIMIT * omega_1.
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


# --------------------------------------------------------------------------------------
# FMI-free coupling of a slosh model with the rigid tank (tests, benchmarks)
# --------------------------------------------------------------------------------------
COUPLED_FIELDS = ("time", "x", "vx", "ax", "slosh_Fx", "slosh_Fx_mean", "eta_left",
                  "eta_right", "iterations")


def scene_models(scene, fidelity: str, **slosh_overrides):
    """The slosh model ``fidelity`` and the :class:`~slosh_fmu.fmu_support.RigidTankModel`
    of a coupled scene, with the FMU parameters the masters use
    (:func:`slosh_fmu.coupling.fmu_parameters`); ``slosh_overrides`` replace slosh FMU
    parameters (e.g. dx, n_modes)."""
    from . import fmu_support as fs
    from .coupling import fmu_parameters

    p_slosh, p_rigid = fmu_parameters(scene)
    vals = dict(fs.start_values(fs.SLOSH_TANK_VARIABLES), **p_slosh, fidelity=fidelity)
    vals.update(slosh_overrides)
    rvals = dict(fs.start_values(fs.RIGID_TANK_VARIABLES), **p_rigid)
    rigid = fs.RigidTankModel(fs.rigid_setup(rvals))
    q, qd = rigid.state.q, rigid.state.qd
    kin0 = Kinematics(q[0], q[1], q[2], qd[0], qd[1], qd[2])
    return fs.make_slosh_model(fs.slosh_setup(vals), kin0, 0.0), rigid


def run_coupled(slosh, rigid, H: float, t_end: float, max_iter: int = 20,
                tol: float = 1e-10):
    """Couple ``slosh`` (a SloshModel) and ``rigid`` (a RigidTankModel) over [0, t_end]
    with communication step H as the masters do (:mod:`slosh_fmu.coupling`): the tank
    steps with the slosh load held, the liquid follows with the tank's position and
    velocity at t and its mean acceleration over the step; the exchanged load is
    ``slosh_*_mean``. With ``max_iter`` > 1 each step is repeated from saved states with
    Aitken's relaxation until the load's residual is below ``tol`` relative (the
    'aitken' master; frozen and linear, affine in the acceleration, converge in 2-4
    sweeps); ``max_iter`` = 1 is Gauss-Seidel. Returns a structured array with fields
    :data:`COUPLED_FIELDS`, one row per communication point."""
    n_steps = int(round(t_end / H))
    names = ("slosh_Fx_mean", "slosh_Fy_mean", "slosh_Mz_mean")
    out = slosh.outputs()
    x = np.array([out[n] for n in ("slosh_Fx", "slosh_Fy", "slosh_Mz")])
    rows = np.zeros(n_steps + 1, dtype=[(f, "f8") for f in COUPLED_FIELDS])

    def record(i, its):
        o = slosh.outputs()
        r = rigid.outputs((*x, 0.0, 0.0, 0.0))
        rows[i] = (rigid.time, r["x"], r["vx"], r["ax"], o["slosh_Fx"], o["slosh_Fx_mean"],
                   o["eta_left"], o["eta_right"], its)

    record(0, 0)
    for n in range(n_steps):
        t = n * H
        q0, qd0 = rigid.state.q.copy(), rigid.state.qd.copy()
        saved = (slosh.get_state(), rigid.get_state()) if max_iter > 1 else None
        omega, r_prev = 0.5, None
        for it in range(1, max_iter + 1):
            ok = rigid.advance(t, H, (*x, 0.0, 0.0, 0.0))
            if not ok.ok:
                raise RuntimeError(ok.message)
            a = (rigid.state.qd - qd0) / H
            kin = Kinematics(*q0, *qd0, *a)
            ok = slosh.advance(t, H, kin)
            if not ok.ok:
                raise RuntimeError(ok.message)
            o = slosh.outputs()
            xt = np.array([o[nm] for nm in names])
            r = xt - x
            if it == max_iter or np.linalg.norm(r) <= tol * (1.0 + np.linalg.norm(x)):
                x = xt
                break
            slosh.set_state(saved[0])
            rigid.set_state(saved[1])
            if r_prev is not None:
                dr = r - r_prev
                denom = float(dr @ dr)
                if denom > 0.0:
                    omega = -omega * float(r_prev @ dr) / denom
            x, r_prev = x + omega * r, r
        record(n + 1, it)
    return rows
