"""Master algorithms that couple the slosh FMU and the rigid-tank FMU (theory.md §8).

The masters know the FMUs only through FMI 2.0 co-simulation calls on a handle
(:class:`~slosh_fmu.cosim.handle.FMUHandle`; :class:`~slosh_fmu.cosim.fmpy_component.FMUComponent`
over fmpy's low-level API is one). Time comes from an integer step count, t_n = t0 + n H.

Schemes (:data:`MASTERS`; theory.md eqs. (70)-(76)):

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

Tank-wall limit (theory.md §8.4, eq. (77)): a light tank rattles against the liquid's wall
layer at omega_w = sqrt(k_w / m) (:mod:`slosh_fmu.simulation.tank_wall`), and an exchange held
over H grows once omega_w H is not small, whatever the master (the iterative ones converge,
but to a tank that follows the liquid's acoustic ringing within each step). With
``wall_limit`` (default) the master connects the slosh FMU's ``wall_stiffness_*`` outputs to
the rigid FMU's inputs of those names and splits each communication step into the fewest equal
substeps no longer than ``wall_span`` times the rigid FMU's ``max_communication_step``
(omega_w h <= 0.25 kappa: kappa = 1 for the explicit masters, whose one-step-late exchange
feeds the mode, :data:`IMPLICIT_WALL_SPAN` = 4 for the iterative ones, which take it
implicitly); rows stay on the t0 + n H grid, the ``substeps`` column says how many were
taken. FMUs without these variables are coupled as before.

Exchanged force: the step-averaged slosh load ``slosh_F*_mean`` (impulse over the last step
divided by H: free of aliased acoustic noise, momentum-exact when exchanged) or, with
``force="instant"``, the instantaneous ``slosh_F*``. Extrapolation (explicit schemes):
``constant`` holds the last value; ``linear`` holds the value extrapolated to mid-step.
"""

from __future__ import annotations

import math
import time as _time
import warnings
from dataclasses import dataclass

import numpy as np
from tqdm import tqdm

from ..errors import (
    ComponentCallError,
    CouplingError,
    CouplingWarning,
    SloshError,
    check_choice,
    check_positive,
)
from ..fmi.variables import KINEMATICS, LOADS, MEAN_LOADS, STIFFNESS
from ..timeseries import CsvRows, Result, rows_to_table
from .handle import FMUHandle
from .watch import RingingWatch

MASTERS = ("jacobi", "gauss-seidel", "iterative", "aitken", "iqn-ils")
EXPLICIT = ("jacobi", "gauss-seidel")
#: kappa of theory.md eq. (77) for the iterative masters: a substep may span this many
#: times the rigid FMU's max_communication_step (the explicit masters: 1)
IMPLICIT_WALL_SPAN = 4.0
EXTRAPOLATIONS = ("constant", "linear")
IQN_COLUMNS = 9  # secant pairs IQN-ILS keeps, this step's and earlier steps' (3 unknowns)
#: most substeps the tank-wall limit may split one communication step into
MAX_WALL_SUBSTEPS = 100_000


@dataclass
class CosimResult(Result):
    """A co-simulation's record (:class:`~slosh_fmu.timeseries.Result`): one row per
    communication point with the columns :data:`ROW` (the iterations, residual, halvings
    and substeps of each step among them)."""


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

    def __init__(self, slosh: FMUHandle, rigid: FMUHandle, step: float,
                 master: str = "gauss-seidel", extrapolation: str = "constant", force: str = "mean",
                 tol: float = 1e-6, max_iter: int = 30, relaxation: float = 0.5,
                 max_halvings: int = 3, wall_limit: bool = True,
                 wall_span: float | None = None):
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
        #: the ringing watch on the tank's accelerations (slosh_fmu.cosim.watch)
        self.watch = RingingWatch(master, step)
        #: the tank-wall limit (module docstring), when both FMUs have its variables
        self.wall_limit = bool(wall_limit) and all(n in slosh.variables for n in STIFFNESS) \
            and all(n in rigid.variables for n in STIFFNESS + ("max_communication_step",))
        #: kappa of eq. (77): how many times the rigid FMU's max_communication_step one
        #: substep may span (the iterative masters take the tank-wall mode implicitly)
        self.wall_span = (float(wall_span) if wall_span is not None else
                          1.0 if master in EXPLICIT else IMPLICIT_WALL_SPAN)
        check_positive("wall_span", self.wall_span)

    def _wall_substeps(self, t, h) -> int:
        """The fewest equal substeps of [t, t + h] no longer than ``wall_span`` times the
        rigid FMU's ``max_communication_step`` (theory.md eq. (77); 1 without the tank-wall
        limit)."""
        if not self.wall_limit:
            return 1
        limit = float(self.rigid.get(("max_communication_step",))[0])
        if not (limit > 0.0):  # NaN or non-positive: a stiffness the rigid FMU refused
            raise CouplingError(f"at t = {t:.6g} s the rigid FMU's max_communication_step = "
                                f"{limit!r}; it must be a number > 0 (check the slosh FMU's "
                                f"wall_stiffness outputs {self.slosh.get(STIFFNESS).tolist()})")
        n = max(1, math.ceil(h / (self.wall_span * limit) - 1e-9))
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

        n_steps = int(round((t_end - t0) / self.H))
        rows = []
        writer = CsvRows(out_csv, ROW) if out_csv is not None else None
        wall0 = _time.perf_counter()
        success, message = True, "completed"
        bar = None
        if progress:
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
                news = self.watch.push(t + self.H, k_out[6:9])
                if news:
                    warnings.warn(news, CouplingWarning, stacklevel=2)
                self._record(rows, writer, self._row(t0 + (n + 1) * self.H, its, res, halvings,
                                                     subs))
                if bar is not None:
                    bar.update(1)
        except ComponentCallError as exc:
            success, message = False, (f"stopped at t = {t:.6g} s: an FMU call failed: {exc}; "
                                       f"slosh log: {self.slosh.messages[-2:]}; rigid log: "
                                       f"{self.rigid.messages[-2:]}")
        except (CouplingError, SloshError) as exc:
            success, message = False, str(exc)
        finally:
            if bar is not None:
                bar.close()
            if writer is not None:
                writer.close()
        return CosimResult(rows_to_table(rows, ROW), success, message, _time.perf_counter() - wall0,
                           extra={"master": self.master, "step": self.H,
                                  "warnings": [self.watch.warning] if self.watch.warning else []})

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
                    if self.master in EXPLICIT:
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


