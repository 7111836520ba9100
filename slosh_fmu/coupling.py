"""Master algorithms that couple the slosh FMU and the rigid-tank FMU (issue 4).

The masters know the FMUs only through FMI 2.0 co-simulation calls (fmpy's low-level
API, :class:`FMUComponent`). Time comes from an integer step count, t_n = t0 + n H.

Schemes (:data:`MASTERS`):

- ``jacobi``: both FMUs step [t_n, t_n+1] from the outputs exchanged at t_n;
- ``gauss-seidel``: the tank steps first with the slosh force of t_n, then the liquid
  with the tank's new kinematics: the position and velocity at t_n and the tank's mean
  acceleration over the step, (v_n+1 - v_n)/H, held (which the slosh FMU integrates, so
  the liquid's tank follows the rigid FMU's tank exactly in velocity);
- ``iterative``, ``aitken``, ``iqn-ils``: Gauss-Seidel sweeps repeated from saved FMU
  states (get/set FMU state) until the force-torque interface residual
  r = F(F~) - F~ falls below ``tol``; F~ is updated by constant under-relaxation, Aitken's
  dynamic relaxation, or the interface quasi-Newton IQN-ILS (Degroote et al. 2009; the
  method preCICE uses), which keeps the secant information of earlier steps.

Tank-wall limit (issue 7): a light tank rattles against the liquid's wall layer at
omega_w = sqrt(k_w / m) (:mod:`slosh_fmu.monolithic`), and an exchange held over H grows
once omega_w H is not small, whatever the master (the iterative ones converge, but to a
tank that follows the liquid's acoustic ringing within each step). With ``wall_limit``
(default) the master connects the slosh FMU's ``wall_stiffness_*`` outputs to the rigid
FMU's inputs of those names and splits each communication step into the fewest equal
substeps no longer than the rigid FMU's ``max_communication_step`` (omega_w H <= 0.25, the
monolithic solver's own limit); rows stay on the t0 + n H grid, the ``substeps`` column
says how many were taken. FMUs without these variables are coupled as before.

Exchanged force: the step-averaged slosh load ``slosh_F*_mean`` (impulse over the last step
divided by H: free of aliased acoustic noise, momentum-exact when exchanged) or, with
``force="instant"``, the instantaneous ``slosh_F*``. Extrapolation (explicit schemes):
``constant`` holds the last value; ``linear`` holds the value extrapolated to mid-step.
"""

from __future__ import annotations

import math
import time as _time
from dataclasses import dataclass, field

import numpy as np

from .errors import ParameterError, SloshError, check_choice, check_positive

KINEMATICS = ("x", "y", "phi", "vx", "vy", "omega", "ax", "ay", "alpha")
LOADS = ("slosh_Fx", "slosh_Fy", "slosh_Mz")
MEAN_LOADS = tuple(n + "_mean" for n in LOADS)
MASTERS = ("jacobi", "gauss-seidel", "iterative", "aitken", "iqn-ils")
EXTRAPOLATIONS = ("constant", "linear")
IQN_COLUMNS = 9  # secant pairs IQN-ILS keeps, this step's and earlier steps' (3 unknowns)
STIFFNESS = ("wall_stiffness_x", "wall_stiffness_y", "wall_stiffness_phi")
#: most substeps the tank-wall limit may split one communication step into
MAX_WALL_SUBSTEPS = 100_000


class CouplingError(SloshError, RuntimeError):
    """A co-simulation could not continue (an FMU refused a step even with a smaller H)."""


class FMUComponent:
    """One FMI 2.0 co-simulation FMU, through fmpy (instantiate, parameters, init, step).

    ``parameters`` maps names to values (float, int, bool or str); messages the FMU logs
    are kept in ``messages``.
    """

    def __init__(self, path, instance_name: str, parameters: dict | None = None,
                 start_time: float = 0.0, unzip_dir=None):
        from fmpy import extract, read_model_description
        from fmpy import fmi2
        from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE

        self.path = str(path)
        self.md = read_model_description(self.path)
        self.variables = {v.name: v for v in self.md.modelVariables}
        self._owns_unzip = unzip_dir is None
        self.unzip_dir = unzip_dir or extract(self.path)
        self.messages: list[str] = []

        def _log(env, name, status, category, message):
            self.messages.append(f"[{name.decode() if name else ''}] {message.decode(errors='replace')}")

        self._logger = fmi2CallbackLoggerTYPE(_log)
        callbacks = fmi2CallbackFunctions()
        callbacks.logger = self._logger
        callbacks.allocateMemory = fmi2.defaultCallbacks.allocateMemory
        callbacks.freeMemory = fmi2.defaultCallbacks.freeMemory
        self._callbacks = callbacks
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self.unzip_dir,
                             modelIdentifier=self.md.coSimulation.modelIdentifier,
                             instanceName=instance_name)
        #: whether the FMU can save and restore its state (the masters' retries need it)
        self.can_save_state = bool(self.md.coSimulation.canGetAndSetFMUstate)
        self.fmu.instantiate(callbacks=callbacks, loggingOn=True)
        self.fmu.setupExperiment(startTime=start_time)
        for name, value in (parameters or {}).items():
            self.set_value(name, value)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()

    def _vr(self, names):
        try:
            return [self.variables[n].valueReference for n in names]
        except KeyError as exc:
            raise ParameterError(f"{self.md.modelName} has no variable {exc.args[0]!r}") from None

    def set_value(self, name: str, value) -> None:
        var = self.variables.get(name)
        if var is None:
            raise ParameterError(f"{self.md.modelName} has no variable {name!r}; it has "
                                 f"{sorted(self.variables)}")
        vr = [var.valueReference]
        if var.type == "Real":
            self.fmu.setReal(vr, [float(value)])
        elif var.type in ("Integer", "Enumeration"):
            self.fmu.setInteger(vr, [int(value)])
        elif var.type == "Boolean":
            self.fmu.setBoolean(vr, [bool(value)])
        else:
            self.fmu.setString(vr, [str(value)])

    def set(self, names, values) -> None:
        self.fmu.setReal(self._vr(names), [float(v) for v in values])

    def get(self, names) -> np.ndarray:
        return np.array(self.fmu.getReal(self._vr(names)))

    def step(self, t: float, h: float) -> bool:
        """doStep; True if OK, False if the FMU discarded the step (fmi2Discard)."""
        from fmpy.fmi1 import FMICallException
        try:
            self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        except FMICallException as exc:
            if getattr(exc, "status", None) == 2:  # fmi2Discard
                return False
            raise CouplingError(f"{self.md.modelName}: doStep({t:.6g}, {h:.3g}) failed: {exc}; "
                                f"log: {self.messages[-3:]}") from None
        return True

    def get_state(self):
        return self.fmu.getFMUState()

    def set_state(self, state) -> None:
        self.fmu.setFMUState(state)

    def free_state(self, state) -> None:
        self.fmu.freeFMUState(state)

    def close(self) -> None:
        """Terminate, free the instance and remove the folder it was unzipped into."""
        import shutil
        try:
            self.fmu.terminate()
        finally:
            self.fmu.freeInstance()
            if self._owns_unzip:
                shutil.rmtree(self.unzip_dir, ignore_errors=True)


@dataclass
class CosimResult:
    """A co-simulation's record: ``table`` (structured array, one row per communication
    point), ``iterations`` per step, ``success``/``message``, ``wall_time`` (s)."""

    table: np.ndarray
    success: bool = True
    message: str = "completed"
    wall_time: float = 0.0
    extra: dict = field(default_factory=dict)

    def to_csv(self, path) -> None:
        names = self.table.dtype.names
        data = np.column_stack([self.table[n] for n in names]) if len(self.table) else np.zeros((0, len(names)))
        np.savetxt(path, data, delimiter=",", header=",".join(names), comments="", fmt="%.10g")


ROW = ("time",) + KINEMATICS + LOADS + MEAN_LOADS + ("eta_left", "eta_right", "liquid_px",
                                                    "iterations", "residual", "halvings",
                                                    "substeps")


class _Interface:
    """The exchanged force-torque vector and its history for extrapolation and IQN-ILS."""

    def __init__(self, force: str):
        check_choice("force", force, ("mean", "instant"))
        self.names = MEAN_LOADS if force == "mean" else LOADS
        self.history: list[np.ndarray] = []

    def push(self, f: np.ndarray) -> None:
        self.history = (self.history + [np.asarray(f, dtype=float)])[-2:]

    def predict(self, extrapolation: str) -> np.ndarray:
        if extrapolation == "linear" and len(self.history) == 2:
            return 2.0 * self.history[-1] - self.history[-2]  # to the next mid-step
        return self.history[-1]


def _kin_with_mean_accel(k0: np.ndarray, k1: np.ndarray, h: float) -> np.ndarray:
    """Kinematics at t_n with the tank's mean acceleration over the step held."""
    k = k0.copy()
    k[6:9] = (k1[3:6] - k0[3:6]) / h
    return k


class Master:
    """One coupled run of a slosh and a rigid-tank FMU (see the module docstring)."""

    def __init__(self, slosh: FMUComponent, rigid: FMUComponent, step: float,
                 master: str = "gauss-seidel", extrapolation: str = "constant", force: str = "mean",
                 tol: float = 1e-6, max_iter: int = 30, relaxation: float = 0.5,
                 max_halvings: int = 3, wall_limit: bool = True):
        check_choice("master", master, MASTERS)
        check_choice("extrapolation", extrapolation, EXTRAPOLATIONS)
        check_positive("step", step)
        self.slosh, self.rigid = slosh, rigid
        self.H, self.master, self.extrapolation = float(step), master, extrapolation
        self.tol, self.max_iter, self.relaxation = tol, int(max_iter), relaxation
        self.max_halvings = max_halvings
        self.iface = _Interface(force)
        self.iqn_v: list[np.ndarray] = []
        self.iqn_w: list[np.ndarray] = []
        self._k_prev = None  # the tank's kinematics one step back (linear extrapolation)
        #: the tank-wall limit (module docstring), when both FMUs have its variables
        self.wall_limit = bool(wall_limit) and all(n in slosh.variables for n in STIFFNESS) \
            and all(n in rigid.variables for n in STIFFNESS + ("max_communication_step",))

    def _wall_substeps(self, t, h) -> int:
        """The fewest equal substeps of [t, t + h] no longer than the rigid FMU's
        ``max_communication_step`` (1 without the tank-wall limit)."""
        if not self.wall_limit:
            return 1
        limit = float(self.rigid.get(("max_communication_step",))[0])
        if not (limit > 0.0):  # NaN or non-positive: a stiffness the rigid FMU refused
            raise CouplingError(f"at t = {t:.6g} s the rigid FMU's max_communication_step = "
                                f"{limit!r}; it must be a number > 0 (check the slosh FMU's "
                                f"wall_stiffness outputs {self.slosh.get(STIFFNESS).tolist()})")
        n = max(1, math.ceil(h / limit - 1e-9))
        if n > MAX_WALL_SUBSTEPS:
            raise CouplingError(f"at t = {t:.6g} s the tank-wall limit max_communication_step = "
                                f"{limit:.3g} s would split H = {h:.3g} s into {n} substeps, "
                                f"more than the {MAX_WALL_SUBSTEPS} allowed: the tank is too "
                                "light for this liquid's wall layer (wall_omega = "
                                f"{float(self.rigid.get(('wall_omega',))[0]):.3g} rad/s)")
        return n

    # -- one communication step of each kind --------------------------------------------
    def _exchange_start(self):
        """Outputs at t_n: the tank's kinematics and the slosh load."""
        return self.rigid.get(KINEMATICS), self.slosh.get(self.iface.names)

    def _sweep(self, t, h, force, k0):
        """Tank step with ``force`` held, then the liquid with the tank's mean acceleration.
        Returns (ok, new force, tank kinematics at t + h)."""
        self.rigid.set(LOADS, force)
        if not self.rigid.step(t, h):
            return False, None, None
        k1 = self.rigid.get(KINEMATICS)
        self.slosh.set(KINEMATICS, _kin_with_mean_accel(k0, k1, h))
        if not self.slosh.step(t, h):
            return False, None, None
        return True, self.slosh.get(self.iface.names), k1

    def _explicit(self, t, h, k0):
        force = self.iface.predict(self.extrapolation)
        if self.master == "jacobi":
            kin = k0.copy()
            if self.extrapolation == "linear" and self._k_prev is not None:
                kin[6:9] = k0[6:9] + 0.5 * (k0[6:9] - self._k_prev[6:9])
            self.slosh.set(KINEMATICS, kin)
            self.rigid.set(LOADS, force)
            ok = self.slosh.step(t, h) and self.rigid.step(t, h)
            return ok, 1, 0.0
        ok, _, _ = self._sweep(t, h, force, k0)
        return ok, 1, 0.0

    def _implicit(self, t, h, k0):
        """Sweeps from the saved states until the interface residual is below ``tol``.
        Safeguard: when an iterate's sweep is discarded (an extrapolated force the liquid
        cannot take) or ``max_iter`` is reached, the step is finished with the best iterate
        so far (smallest residual, reported in the row) and the secant history is dropped.
        The wall guard's impulse makes the interface map jump when a particle touches a
        wall, so near such an instant a fixed point may not exist."""
        s_slosh, s_rigid = self.slosh.get_state(), self.rigid.get_state()
        try:
            x = self.iface.predict(self.extrapolation)
            r_prev = x_prev = xt_prev = None
            omega = self.relaxation
            scale = 1.0 + np.linalg.norm(x)
            best = None   # (residual, iterate) of the best sweep so far
            for k in range(1, self.max_iter + 1):
                ok, xt, _ = self._sweep(t, h, x, k0)
                if not ok:
                    if best is None:
                        return False, k, math.inf
                    return self._finish_with(best, t, h, k0, s_slosh, s_rigid, k)
                r = xt - x
                res = float(np.linalg.norm(r)) / scale
                if res <= self.tol:
                    return True, k, res
                if best is None or res < best[0]:
                    best = (res, x.copy())
                self.slosh.set_state(s_slosh)
                self.rigid.set_state(s_rigid)
                if k == self.max_iter:
                    return self._finish_with(best, t, h, k0, s_slosh, s_rigid, k)
                if self.master == "iterative":
                    x = x + omega * r
                elif self.master == "aitken":
                    if r_prev is not None:
                        dr = r - r_prev
                        denom = float(dr @ dr)
                        if denom > 0.0:
                            omega = -omega * float(r_prev @ dr) / denom
                    x = x + omega * r
                else:
                    x = self._iqn_update(x, xt, r, x_prev, xt_prev, r_prev)
                r_prev, x_prev, xt_prev = r, x, xt
        finally:
            self.slosh.free_state(s_slosh)
            self.rigid.free_state(s_rigid)

    def _finish_with(self, best, t, h, k0, s_slosh, s_rigid, k):
        """The step from the saved states with the best iterate (:meth:`_implicit`);
        returns (ok, sweeps, its residual)."""
        self.slosh.set_state(s_slosh)
        self.rigid.set_state(s_rigid)
        self.iqn_v.clear()
        self.iqn_w.clear()
        ok, _, _ = self._sweep(t, h, best[1], k0)
        return ok, k + 1, best[0] if ok else math.inf

    def _iqn_update(self, x, xt, r, x_prev, xt_prev, r_prev):
        """IQN-ILS: x+ = xt + W alpha with V alpha ~ -r (least squares); columns from this
        step's iterations (secant differences of residuals V and of outputs W)."""
        if r_prev is not None:
            self.iqn_v.insert(0, r - r_prev)
            self.iqn_w.insert(0, xt - xt_prev)
            del self.iqn_v[IQN_COLUMNS:], self.iqn_w[IQN_COLUMNS:]
        if not self.iqn_v:
            return x + self.relaxation * r
        V = np.column_stack(self.iqn_v)
        W = np.column_stack(self.iqn_w)
        alpha, *_ = np.linalg.lstsq(V, -r, rcond=None)
        return xt + W @ alpha

    # -- the run -----------------------------------------------------------------------------
    def run(self, t_end: float, t0: float = 0.0, progress: bool = False,
            out_csv=None) -> CosimResult:
        """Co-simulate from t0 to t_end. A step the FMUs discard is retried from saved
        states with H halved (:meth:`_advance`); when that fails too, or an FMU reports an
        error, the run stops: the result has ``success`` False, the reason in ``message``
        and every row computed so far. With ``out_csv`` each row is also appended to that
        CSV file as it is computed (flushed), so the file keeps them even if the host
        process dies."""
        from fmpy.fmi1 import FMICallException

        n_steps = int(round((t_end - t0) / self.H))
        rows = []
        writer = _CsvRows(out_csv) if out_csv is not None else None
        wall0 = _time.perf_counter()
        success, message = True, "completed"
        bar = None
        if progress:
            from tqdm import tqdm
            bar = tqdm(total=n_steps, desc=f"cosim {self.master}", unit="step")
        t = t0
        try:
            # the tank's accelerations at t0 see the liquid's load at t0 (as an SSP/libcosim
            # master's initialisation passes outputs to inputs)
            self.rigid.set(LOADS, self.slosh.get(self.iface.names))
            if self.wall_limit:
                self.rigid.set(STIFFNESS, self.slosh.get(STIFFNESS))
            self._record(rows, writer, self._row(t0, 1, 0.0))
            k_out, f_out = self._exchange_start()
            self.iface.push(f_out)
            for n in range(n_steps):
                t = t0 + n * self.H
                its, res, halvings, subs = self._advance(t, self.H, k_out)
                self._k_prev = k_out
                k_out, f_out = self._exchange_start()
                self.iface.push(f_out)
                self._record(rows, writer, self._row(t0 + (n + 1) * self.H, its, res, halvings,
                                                     subs))
                if bar is not None:
                    bar.update(1)
        except (CouplingError, SloshError) as exc:
            success, message = False, str(exc)
        except FMICallException as exc:
            success, message = False, (f"stopped at t = {t:.6g} s: an FMU call failed: {exc}; "
                                       f"slosh log: {self.slosh.messages[-2:]}; rigid log: "
                                       f"{self.rigid.messages[-2:]}")
        finally:
            if bar is not None:
                bar.close()
            if writer is not None:
                writer.close()
        table = np.zeros(len(rows), dtype=[(c, "f8") for c in ROW])
        for i, r in enumerate(rows):
            for c in ROW:
                table[c][i] = r[c]
        return CosimResult(table, success, message, _time.perf_counter() - wall0,
                           extra={"master": self.master, "step": self.H})

    @staticmethod
    def _record(rows, writer, row) -> None:
        rows.append(row)
        if writer is not None:
            writer.write(row)

    def _advance(self, t, h, k0):
        """One communication step, in the substeps the tank-wall limit asks for
        (:meth:`_wall_substeps`); returns (iterations, residual, halvings, substeps). On a
        discarded step, retry from the saved states with the substeps split in halves (up
        to ``max_halvings`` times) when both FMUs can save their state; otherwise, or when
        every retry is discarded too, raise :class:`CouplingError` (the FMUs are then
        back at t if they could be restored)."""
        can_retry = self.slosh.can_save_state and self.rigid.can_save_state
        attempts = self.max_halvings + 1 if can_retry else 1
        base = self._wall_substeps(t, h)
        for halving in range(attempts):
            states = (self.slosh.get_state(), self.rigid.get_state()) if can_retry else None
            try:
                n_sub = base * 2**halving
                hs = h / n_sub
                total_its, res, ok = 0, 0.0, True
                kin = k0
                for j in range(n_sub):
                    ts = t + j * hs
                    if j > 0:
                        kin = self.rigid.get(KINEMATICS)
                    if self.master in ("jacobi", "gauss-seidel"):
                        ok, its, r = self._explicit(ts, hs, kin)
                    else:
                        ok, its, r = self._implicit(ts, hs, kin)
                    total_its, res = total_its + its, max(res, r)
                    if not ok:
                        break
                    if j < n_sub - 1:
                        self.iface.push(self.slosh.get(self.iface.names))
                if ok:
                    return total_its, res, halving, n_sub
                if states is not None:
                    self.slosh.set_state(states[0])
                    self.rigid.set_state(states[1])
            finally:
                if states is not None:
                    self.slosh.free_state(states[0])
                    self.rigid.free_state(states[1])
        how = (f"even with H / {2**self.max_halvings:g}" if can_retry else
               "and the FMUs cannot save their state, so it cannot be retried")
        how = how if base == 1 else f"{how} (of the {base} substeps of the tank-wall limit)"
        raise CouplingError(f"step at t = {t:.6g} s (H = {h:.3g} s) discarded {how}; "
                            f"slosh log: {self.slosh.messages[-2:]}; rigid log: "
                            f"{self.rigid.messages[-1:]}")

    def _row(self, t, its, res, halvings=0, substeps=1) -> dict:
        k = self.rigid.get(KINEMATICS)
        f = self.slosh.get(LOADS)
        fm = self.slosh.get(MEAN_LOADS)
        e = self.slosh.get(("eta_left", "eta_right", "liquid_px"))
        row = dict(zip(KINEMATICS, k))
        row.update(zip(LOADS, f))
        row.update(zip(MEAN_LOADS, fm))
        row.update(time=t, eta_left=e[0], eta_right=e[1], liquid_px=e[2], iterations=its,
                   residual=res, halvings=halvings, substeps=substeps)
        return row


class _CsvRows:
    """A CSV file of :data:`ROW` columns written row by row, flushed after each."""

    def __init__(self, path):
        self._f = open(path, "w")
        self._f.write(",".join(ROW) + "\n")
        self._f.flush()

    def write(self, row: dict) -> None:
        self._f.write(",".join(f"{float(row[c]):.10g}" for c in ROW) + "\n")
        self._f.flush()

    def close(self) -> None:
        self._f.close()


# ------------------------------------------------------------------------------------------
# Scenes as co-simulations
# ------------------------------------------------------------------------------------------
SLOSH_FROM_SPH = ("dx", "kernel", "h_over_dx", "sound_speed", "dt", "cfl", "force_factor", "xsph",
                  "artificial_viscosity", "delta_sph", "wall", "density_error_limit",
                  "wall_pressure")
RIGID_FROM_BODY = ("mass", "inertia", "joint", "pivot_x", "pivot_y", "x0", "y0", "phi0", "vx0",
                   "vy0", "omega0", "push_amplitude", "push_omega")


def fmu_parameters(scene) -> tuple[dict, dict]:
    """The slosh and rigid-tank FMU parameters of a coupled scene (same physics as the
    monolithic solver: the same c0 from the same max_accel)."""
    from .monolithic import BodySpec
    spec = BodySpec.from_scene(scene)
    t, liq = scene.tank, scene.liquid
    m_liq = liq.rho * t.length * liq.fill_depth
    slosh = dict(tank_length=t.length, tank_height=t.height, fill_depth=liq.fill_depth,
                 tank_width=t.width, cm_x=t.cm_x, cm_y=t.cm_y, probe_x=scene.probe_x, rho=liq.rho,
                 viscosity=liq.viscosity, gravity=liq.gravity,
                 max_accel=abs(spec.push_amplitude) / (spec.mass + m_liq))
    slosh.update({k: getattr(scene.sph, k) for k in SLOSH_FROM_SPH})
    rigid = {k: getattr(spec, k) for k in RIGID_FROM_BODY}
    rigid["gravity"] = liq.gravity
    return slosh, rigid


def _fmu_bundle(path) -> str | None:
    """The bundle name an FMU carries (resources/slosh_fmu_bundle.txt), or None."""
    import zipfile
    from .fmu_support import BUNDLE_NAME_FILE
    try:
        with zipfile.ZipFile(path) as z:
            return z.read(f"resources/{BUNDLE_NAME_FILE}").decode().strip()
    except (OSError, KeyError, zipfile.BadZipFile):
        return None


def _current_bundle(script) -> str | None:
    """The bundle name build_fmu.py would give the package's sources now."""
    import importlib.util
    spec = importlib.util.spec_from_file_location("_slosh_build_fmu", script)
    module = importlib.util.module_from_spec(spec)
    try:
        spec.loader.exec_module(module)
        return module.bundle_name()
    except Exception:  # a broken checkout: build as before and let the build report it
        return None


def ensure_fmus(fmu_dir="dist"):
    """Paths of SloshTank.fmu and RigidTank.fmu in ``fmu_dir``, built there (with the
    project's build_fmu.py) if missing or if they bundle other sources than the package's
    current ones (stale FMUs from an earlier checkout)."""
    from pathlib import Path
    d = Path(fmu_dir)
    paths = (d / "SloshTank.fmu", d / "RigidTank.fmu")
    script = Path(__file__).resolve().parent.parent / "build_fmu.py"
    stale = not all(p.exists() for p in paths)
    if not stale and script.exists():
        current = _current_bundle(script)
        stale = current is not None and any(_fmu_bundle(p) != current for p in paths)
    if stale:
        import subprocess
        import sys
        if not script.exists():
            raise CouplingError(f"no FMUs in {d} and no build_fmu.py beside the package to build them")
        done = subprocess.run([sys.executable, str(script), "--out", str(d), "--no-ssd"],
                              capture_output=True, text=True)
        if done.returncode != 0 or not all(p.exists() for p in paths):
            raise CouplingError(f"building the FMUs into {d} failed: {done.stderr[-2000:]}")
    return paths


def cosimulate(scene, *, master="gauss-seidel", step=0.005, duration=None, fmu_dir="dist",
               extrapolation="constant", force="mean", tol=1e-6, max_iter=30,
               progress=False, out_csv=None, max_halvings=3, slosh_parameters=None,
               wall_limit=True) -> CosimResult:
    """Run a coupled scene as a co-simulation of the two FMUs under ``master``; with
    ``out_csv`` the rows are appended to that file as they are computed (:meth:`Master.run`).
    ``slosh_parameters`` override the slosh FMU's parameters from the scene (for example
    ``{"fidelity": "linear"}``); ``wall_limit`` the tank-wall limit on H (module
    docstring)."""
    slosh_path, rigid_path = ensure_fmus(fmu_dir)
    p_slosh, p_rigid = fmu_parameters(scene)
    p_slosh.update(slosh_parameters or {})
    slosh = FMUComponent(slosh_path, "slosh", p_slosh)
    rigid = FMUComponent(rigid_path, "rigid", p_rigid)
    try:
        m = Master(slosh, rigid, step, master=master, extrapolation=extrapolation, force=force,
                   tol=tol, max_iter=max_iter, max_halvings=max_halvings, wall_limit=wall_limit)
        return m.run(scene.duration if duration is None else duration, progress=progress,
                     out_csv=out_csv)
    finally:
        slosh.close()
        rigid.close()


def common_times(t_a: np.ndarray, t_b: np.ndarray, digits: int = 9):
    """Indices into a and b of the times both hold (rounded to ``digits``)."""
    ra = np.round(t_a, digits)
    rb = np.round(t_b, digits)
    common, ia, ib = np.intersect1d(ra, rb, return_indices=True)
    return ia, ib


def errors_against(reference: np.ndarray, table: np.ndarray) -> dict:
    """max |x - x_ref|, max |vx - vx_ref|, max |Fx - Fx_ref| at the common times."""
    ia, ib = common_times(reference["time"], table["time"])
    return {"x": float(np.max(np.abs(table["x"][ib] - reference["x"][ia]))),
            "vx": float(np.max(np.abs(table["vx"][ib] - reference["vx"][ia]))),
            "slosh_Fx": float(np.max(np.abs(table["slosh_Fx"][ib] - reference["slosh_Fx"][ia]))),
            "points": int(ia.size)}


def compare(scene, *, steps=(0.02, 0.01, 0.005, 0.0025), masters=MASTERS, duration=None,
            fmu_dir="dist", progress=False, reference=None, wall_limit=True):
    """The monolithic solver and each master over a range of H: a list of dicts with the
    errors against monolithic (:func:`errors_against`), wall times and iteration counts.
    ``wall_limit=False`` couples at exactly each H (an order-in-H study: the tank-wall
    limit would otherwise split the longer steps down to the same substep)."""
    from .monolithic import simulate_coupled
    duration = scene.duration if duration is None else duration
    if reference is None:
        reference = simulate_coupled(scene.replace(output={"sample_interval": min(steps)}),
                                     duration=duration, progress=progress)
    rows = [{"master": "monolithic", "step": 0.0, "wall_time": reference.wall_time,
             "iterations": 1.0, "success": reference.success, "x": 0.0, "vx": 0.0, "slosh_Fx": 0.0}]
    for master in masters:
        for h in steps:
            r = cosimulate(scene, master=master, step=h, duration=duration, fmu_dir=fmu_dir,
                           wall_limit=wall_limit)
            row = {"master": master, "step": h, "wall_time": r.wall_time,
                   "iterations": float(np.mean(r.table["iterations"][1:])) if len(r.table) > 1 else 0.0,
                   "success": r.success, "max_residual": float(np.max(r.table["residual"])),
                   "substeps": float(np.max(r.table["substeps"]))}
            row.update(errors_against(reference.table, r.table))
            rows.append(row)
            if progress:
                print(row, flush=True)
    return rows, reference
