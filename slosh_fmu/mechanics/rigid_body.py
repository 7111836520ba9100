"""The tank as a rigid body in plane motion with kinematic constraints (theory.md
eqs. (45)-(49), the paper's eqs. 16-24).

Generalised coordinates q = [x_C, y_C, phi] (inertial position of the centre of mass C in m,
angle body -> inertial in rad), mass matrix M = diag(m, m, J_C). The equations of motion
(theory.md eq. (45), the paper's eqs. 16-18) M q'' = F_L + F_E + F_N + F_W, with
F_W = [0, -m g, 0] the tank's own weight, are solved together with the acceleration form of
the constraints Phi(q, t) = 0 (theory.md eq. (46), the paper's eq. 19), Phi_q q'' = gamma,
gamma = -(Phi_q q')_q q' - 2 Phi_qt q' - Phi_tt (theory.md eq. (47), the paper's eq. 20), as
the augmented system (theory.md eq. (48))

    [[M, Phi_q^T], [Phi_q, 0]] [q''; lambda] = [Q; gamma],   F_N = -Phi_q^T lambda.

Drift of Phi and Phi' is controlled by a projection after each step (the default, see
:meth:`RigidBody.project`) and, optionally, by Baumgarte stabilisation of gamma
(``baumgarte_alpha``, ``baumgarte_beta``, default 0). The joints (theory.md eq. (49)) are
chosen by name from :data:`JOINTS` (``'prismatic-x'``: translation along x, the paper's
theory.md eq. (49); ``'revolute'``: rotation about a fixed pivot; ``'free'``: general plane motion), or
given as a :class:`UserConstraint`.

Units are SI per unit width (theory.md, Conventions and notation): m in kg/m, J_C in
kg m^2/m, forces in N/m, torques in N m/m. Plain numpy: the system has 3 degrees of freedom.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, NamedTuple, Union

import numpy as np

from ..errors import ParameterError, SimulationDiverged, check_choice, check_finite, check_positive
from .frame import rotation

LoadFunction = Callable[[float, np.ndarray, np.ndarray], np.ndarray]

PROJECTION_TOL = 1e-12      # |Phi| tolerance of the projection, relative to 1 + max|q|
PROJECTION_MAX_ITER = 25    # Gauss-Newton iterations before the projection gives up
ADDED_MASS_SYM_TOL = 1e-9   # relative asymmetry allowed in an added-mass matrix


def rotation_derivative(phi: float) -> np.ndarray:
    """dA/dphi = A(phi) k~ (2x2); d2A/dphi2 = -A(phi)."""
    c, s = np.cos(phi), np.sin(phi)
    return np.array([[-s, -c], [c, -s]])


# --------------------------------------------------------------------------------------
# Constraints
# --------------------------------------------------------------------------------------
class Constraint:
    """Contract of a set of m holonomic constraints Phi(q, t) = 0 on q = [x_C, y_C, phi].

    Subclasses provide, all as float arrays:
      ``phi(q, t)``       -> (m,)   the constraint residual Phi (m, rad, ...);
      ``jacobian(q, t)``  -> (m, 3) Phi_q;
      ``gamma(q, qd, t)`` -> (m,)   the right-hand side of theory.md eq. (47) (unstabilised);
      ``phi_t(q, t)``     -> (m,)   the explicit time derivative dPhi/dt (0 if scleronomic),
    so that Phi' = Phi_q q' + Phi_t and Phi'' = Phi_q q'' - gamma (theory.md eq. (46)).
    """

    name = "constraint"

    def phi(self, q: np.ndarray, t: float) -> np.ndarray:
        raise NotImplementedError

    def jacobian(self, q: np.ndarray, t: float) -> np.ndarray:
        raise NotImplementedError

    def gamma(self, q: np.ndarray, qd: np.ndarray, t: float) -> np.ndarray:
        raise NotImplementedError

    def phi_t(self, q: np.ndarray, t: float) -> np.ndarray:
        return np.zeros(len(self.phi(q, t)))


class FreeJoint(Constraint):
    """General plane motion: no constraint (m = 0)."""

    name = "free"

    def phi(self, q, t):
        return np.zeros(0)

    def jacobian(self, q, t):
        return np.zeros((0, 3))

    def gamma(self, q, qd, t):
        return np.zeros(0)

    def phi_t(self, q, t):
        return np.zeros(0)


class PrismaticX(Constraint):
    """Translation along inertial x (theory.md eq. (49), the paper's eq. 24):
    Phi = [y_C - y0, phi - phi0].

    Phi_q = [[0, 1, 0], [0, 0, 1]] is constant, so gamma = 0 (theory.md eq. (49): y'' = phi'' = 0).
    """

    name = "prismatic-x"
    _JAC = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])

    def __init__(self, y0: float, phi0: float):
        self.y0 = float(y0)
        self.phi0 = float(phi0)

    def phi(self, q, t):
        return np.array([q[1] - self.y0, q[2] - self.phi0])

    def jacobian(self, q, t):
        return self._JAC.copy()

    def gamma(self, q, qd, t):
        return np.zeros(2)

    def phi_t(self, q, t):
        return np.zeros(2)


class Revolute(Constraint):
    """Rotation about a fixed inertial pivot P: Phi = r_C + A(phi) s_P - r_P (2 equations).

    s_P is the pivot's body coordinates relative to C. Phi_q = [I_2 | A'(phi) s_P] and, with
    A'' = -A, gamma = -(Phi_q q')_q q' = A(phi) s_P phi'^2 (theory.md eqs. (47), (49); the
    centripetal term).
    """

    name = "revolute"

    def __init__(self, pivot: np.ndarray, s_p: np.ndarray):
        self.pivot = np.asarray(pivot, dtype=float).reshape(2)
        self.s_p = np.asarray(s_p, dtype=float).reshape(2)

    def phi(self, q, t):
        return q[:2] + rotation(q[2]) @ self.s_p - self.pivot

    def jacobian(self, q, t):
        jac = np.zeros((2, 3))
        jac[0, 0] = jac[1, 1] = 1.0
        jac[:, 2] = rotation_derivative(q[2]) @ self.s_p
        return jac

    def gamma(self, q, qd, t):
        return rotation(q[2]) @ self.s_p * qd[2] ** 2

    def phi_t(self, q, t):
        return np.zeros(2)


class UserConstraint(Constraint):
    """Constraints given as callables (theory.md eqs. (46), (47), (49)).

    ``phi(q, t) -> (m,)``, ``jacobian(q, t) -> (m, 3)``, ``gamma(q, qd, t) -> (m,)`` (the
    full right-hand side of theory.md eq. (47), including -2 Phi_qt q' - Phi_tt for a rheonomic
    constraint) and, for a rheonomic constraint only, ``phi_t(q, t) -> (m,)`` (default 0).
    Shapes are checked when a :class:`RigidBody` is built with it.
    """

    def __init__(self, phi: Callable, jacobian: Callable, gamma: Callable,
                 phi_t: Callable | None = None, name: str = "user"):
        for arg, fn in (("phi", phi), ("jacobian", jacobian), ("gamma", gamma)):
            if not callable(fn):
                raise ParameterError(f"UserConstraint {arg} = {fn!r} must be callable")
        if phi_t is not None and not callable(phi_t):
            raise ParameterError(f"UserConstraint phi_t = {phi_t!r} must be callable or None")
        self._phi, self._jac, self._gamma, self._phi_t = phi, jacobian, gamma, phi_t
        self.name = str(name)

    def phi(self, q, t):
        return np.asarray(self._phi(q, t), dtype=float).reshape(-1)

    def jacobian(self, q, t):
        jac = np.asarray(self._jac(q, t), dtype=float)
        return jac[None, :] if jac.shape == (3,) else jac

    def gamma(self, q, qd, t):
        return np.asarray(self._gamma(q, qd, t), dtype=float).reshape(-1)

    def phi_t(self, q, t):
        if self._phi_t is None:
            return np.zeros(len(self.phi(q, t)))
        return np.asarray(self._phi_t(q, t), dtype=float).reshape(-1)


def _make_free(params: "RigidBodyParams", q0: np.ndarray) -> Constraint:
    return FreeJoint()


def _make_prismatic_x(params: "RigidBodyParams", q0: np.ndarray) -> Constraint:
    return PrismaticX(y0=q0[1], phi0=q0[2])


def _make_revolute(params: "RigidBodyParams", q0: np.ndarray) -> Constraint:
    pivot = np.asarray(params.pivot, dtype=float)
    s_p = rotation(q0[2]).T @ (pivot - q0[:2])   # pivot in body coordinates, fixed at t0
    return Revolute(pivot, s_p)


#: Built-in joints by name: factory(params, q0) -> Constraint satisfied at q0.
JOINTS: dict[str, Callable[["RigidBodyParams", np.ndarray], Constraint]] = {
    "prismatic-x": _make_prismatic_x,
    "revolute": _make_revolute,
    "free": _make_free,
}


# --------------------------------------------------------------------------------------
# Parameters, state, results
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class RigidBodyParams:
    """Parameters of the empty tank (m and J_C of theory.md eq. (45)).

    mass:            m, kg/m, finite > 0.
    inertia:         J_C about the centre of mass, kg m^2/m, finite > 0.
    gravity:         g, m/s^2, finite >= 0; the weight m g acts in -y (inertial).
    joint:           a name in :data:`JOINTS` or a :class:`UserConstraint`.
    pivot:           (x_P, y_P) inertial pivot in m; required by 'revolute', else None.
    baumgarte_alpha: alpha in 1/s, finite >= 0; 0 = off (the default, drift is projected).
    baumgarte_beta:  beta in 1/s, finite >= 0; gamma_stab = gamma - 2 alpha Phi' - beta^2 Phi.

    Drift control (choice): by default Baumgarte is off and :func:`step` projects q and q'
    onto the constraints after each step (exact to 1e-12 (1 + |q|)). Measured on an 80 deg
    pendulum, 20 periods, dt = T0/200: projected |Phi| <= 2e-12 m, energy error 1.0e-3 of
    m g r (1 - cos theta0); unstabilised, |Phi| grows as dt^2 to 0.7 m; Baumgarte with
    alpha = beta = c/dt, c = 0.2 and no projection: |Phi| <= 3.3e-5 m, energy error 6.9e-3;
    with kick-drift-kick it is stable for c <= 0.5 and blows up at c = 1. Baumgarte gains
    must thus scale with the step: alpha = beta = 0.2/dt is a fair choice where it is used.
    """

    mass: float
    inertia: float
    gravity: float = 9.81
    joint: Union[str, UserConstraint] = "prismatic-x"
    pivot: tuple[float, float] | None = None
    baumgarte_alpha: float = 0.0
    baumgarte_beta: float = 0.0

    def __post_init__(self):
        check_positive("mass (kg/m)", self.mass)
        check_positive("inertia J_C (kg m^2/m)", self.inertia)
        for name in ("gravity", "baumgarte_alpha", "baumgarte_beta"):
            if check_finite(name, getattr(self, name)) < 0.0:
                raise ParameterError(f"{name} = {getattr(self, name)!r} must be >= 0")
        if not isinstance(self.joint, UserConstraint):
            if not isinstance(self.joint, str):
                raise ParameterError(f"joint = {self.joint!r} must be a name in "
                                     f"{sorted(JOINTS)} or a UserConstraint")
            check_choice("joint", self.joint, tuple(JOINTS))
        self._check_pivot()

    def _check_pivot(self):
        if self.joint != "revolute":
            if self.pivot is not None:
                raise ParameterError(f"pivot = {self.pivot!r} is only used by joint "
                                     f"'revolute'; give None for joint {self.joint!r}")
            return
        p = np.asarray(self.pivot if self.pivot is not None else (), dtype=float)
        if p.shape != (2,) or not np.all(np.isfinite(p)):
            raise ParameterError(f"pivot = {self.pivot!r} must be two finite inertial "
                                 "coordinates (x_P, y_P) in m for joint 'revolute'")

    @property
    def mass_matrix(self) -> np.ndarray:
        """M = diag(m, m, J_C) (theory.md eq. (45)), 3x3."""
        return np.diag([self.mass, self.mass, self.inertia])

    @property
    def weight(self) -> np.ndarray:
        """Generalised own weight [0, -m g, 0] (N/m)."""
        return np.array([0.0, -self.mass * self.gravity, 0.0])


@dataclass
class RigidBodyState:
    """Mutable state: q = [x_C, y_C, phi] (m, m, rad), qd = q' (m/s, m/s, rad/s)."""

    q: np.ndarray
    qd: np.ndarray

    def __post_init__(self):
        self.q = _as_vector("q", self.q, 3)
        self.qd = _as_vector("qd", self.qd, 3)

    def copy(self) -> "RigidBodyState":
        return RigidBodyState(self.q.copy(), self.qd.copy())


class Accelerations(NamedTuple):
    """Solution of the augmented system (theory.md eq. (48)).

    qdd: (3,) [x_C'', y_C'', phi''];  reaction: (3,) F_N = -Phi_q^T lambda = [Fx, Fy, Mz]
    (N/m, N/m, N m/m, about C);  multipliers: (m,) lambda.
    """

    qdd: np.ndarray
    reaction: np.ndarray
    multipliers: np.ndarray


class ProjectionResult(NamedTuple):
    """Result of :meth:`RigidBody.project`: the projected state, Gauss-Newton iterations,
    whether |Phi| met the tolerance, and the remaining |Phi| and |Phi'|."""

    state: RigidBodyState
    iterations: int
    converged: bool
    position_violation: float
    velocity_violation: float


def _as_vector(name: str, value, n: int) -> np.ndarray:
    try:
        v = np.array(value, dtype=float)
    except (TypeError, ValueError):
        v = None
    if v is None or v.shape != (n,) or not np.isfinite(v).all():
        raise ParameterError(f"{name} = {value!r} must be a finite vector of shape ({n},)")
    return v


def _as_added_mass(added_mass) -> np.ndarray:
    ma = np.asarray(added_mass, dtype=float)
    if ma.shape != (3, 3) or not np.all(np.isfinite(ma)):
        raise ParameterError(f"added_mass = {added_mass!r} must be a finite 3x3 matrix")
    if np.max(np.abs(ma - ma.T)) > ADDED_MASS_SYM_TOL * max(1.0, np.max(np.abs(ma))):
        raise ParameterError(f"added_mass = {added_mass!r} must be symmetric")
    return ma


# --------------------------------------------------------------------------------------
# Free functions on plain arrays
# --------------------------------------------------------------------------------------
def kinetic_energy(mass_matrix: np.ndarray, qd: np.ndarray) -> float:
    """T = 1/2 q'^T M q' (J/m) for a 3x3 mass matrix (M of theory.md eq. (45), optionally + added
    mass)."""
    qd = np.asarray(qd, dtype=float)
    return 0.5 * float(qd @ np.asarray(mass_matrix, dtype=float) @ qd)


def constraint_violation(constraint: Constraint, q: np.ndarray, qd: np.ndarray,
                         t: float) -> tuple[float, float]:
    """(|Phi(q, t)|, |Phi_q q' + Phi_t|): position and velocity drift (2-norms)."""
    pos = constraint.phi(q, t)
    vel = constraint.jacobian(q, t) @ qd + constraint.phi_t(q, t)
    return float(np.linalg.norm(pos)), float(np.linalg.norm(vel))


def solve_augmented(mass_matrix: np.ndarray, jac: np.ndarray, rhs: np.ndarray,
                    gamma: np.ndarray, t: float = float("nan")) -> tuple[np.ndarray, np.ndarray]:
    """Solve [[M, Phi_q^T], [Phi_q, 0]] [q''; lambda] = [rhs; gamma] (theory.md eq. (48)).

    Returns (q'' (3,), lambda (m,)). A singular matrix (redundant constraints or a singular
    configuration) raises :class:`SimulationDiverged`.
    """
    m = jac.shape[0]
    a = np.zeros((3 + m, 3 + m))
    a[:3, :3] = mass_matrix
    a[:3, 3:] = jac.T
    a[3:, :3] = jac
    b = np.concatenate([rhs, gamma])
    try:
        x = np.linalg.solve(a, b)
    except np.linalg.LinAlgError:
        raise SimulationDiverged(t, "augmented matrix condition", np.inf,
                                 "singular: redundant constraints or a singular "
                                 "configuration (theory.md eq. (48))") from None
    return x[:3], x[3:]


def _metric_correction(w_inv: np.ndarray, jac: np.ndarray, residual: np.ndarray,
                       t: float) -> np.ndarray:
    """W^-1 Phi_q^T (Phi_q W^-1 Phi_q^T)^-1 r: the least-W-norm change that removes r."""
    try:
        return w_inv @ jac.T @ np.linalg.solve(jac @ w_inv @ jac.T, residual)
    except np.linalg.LinAlgError:
        raise SimulationDiverged(t, "constraint Jacobian rank", np.linalg.matrix_rank(jac),
                                 "Phi_q W^-1 Phi_q^T is singular in the projection") from None


# --------------------------------------------------------------------------------------
# The body
# --------------------------------------------------------------------------------------
class RigidBody:
    """A constrained rigid tank in plane motion (theory.md eqs. (45)-(49)).

    ``RigidBody(params, q0, t0=0.0)`` builds the joint from the initial configuration q0
    (prismatic-x keeps y0, phi0; revolute fixes s_P = A(phi0)^T (r_P - r_C0)) and checks the
    shapes a user constraint returns at (q0, t0).
    """

    def __init__(self, params: RigidBodyParams, q0, t0: float = 0.0):
        if not isinstance(params, RigidBodyParams):
            raise ParameterError(f"params = {params!r} must be a RigidBodyParams")
        self.params = params
        q0 = _as_vector("q0", q0, 3)
        t0 = check_finite("t0", t0)
        if isinstance(params.joint, UserConstraint):
            self.constraint: Constraint = params.joint
        else:
            self.constraint = JOINTS[params.joint](params, q0)
        self.n_constraints = self._check_constraint(q0, t0)
        self.mass_matrix = params.mass_matrix
        self._mass_inv = np.linalg.inv(self.mass_matrix)

    def _check_constraint(self, q0: np.ndarray, t0: float) -> int:
        c = self.constraint
        phi = c.phi(q0, t0)
        m = len(phi)
        shapes = {"phi": (phi, (m,)), "jacobian": (c.jacobian(q0, t0), (m, 3)),
                  "gamma": (c.gamma(q0, np.zeros(3), t0), (m,)),
                  "phi_t": (c.phi_t(q0, t0), (m,))}
        if m > 3:
            raise ParameterError(f"joint {c.name!r} has {m} equations; at most 3 allowed")
        for name, (val, shape) in shapes.items():
            if val.shape != shape:
                raise ParameterError(f"joint {c.name!r}: {name} returned shape {val.shape}, "
                                     f"expected {shape}")
            if not np.all(np.isfinite(val)):
                raise ParameterError(f"joint {c.name!r}: {name} = {val!r} is not finite")
        return m

    def effective_mass(self, added_mass=None) -> np.ndarray:
        """M + M_a (3x3): M_a is the added mass of liquid moving rigidly with the tank."""
        if added_mass is None:
            return self.mass_matrix
        return self.mass_matrix + _as_added_mass(added_mass)

    def stabilised_gamma(self, q: np.ndarray, qd: np.ndarray, t: float) -> np.ndarray:
        """gamma - 2 alpha Phi' - beta^2 Phi (gamma_s of theory.md eq. (48): Baumgarte
        stabilisation)."""
        c, p = self.constraint, self.params
        g = c.gamma(q, qd, t)
        if p.baumgarte_alpha > 0.0:
            g = g - 2.0 * p.baumgarte_alpha * (c.jacobian(q, t) @ qd + c.phi_t(q, t))
        if p.baumgarte_beta > 0.0:
            g = g - p.baumgarte_beta ** 2 * c.phi(q, t)
        return g

    def solve_accelerations(self, state: RigidBodyState, t: float, loads,
                            added_mass=None) -> Accelerations:
        """Accelerations and constraint reactions at (state, t) (theory.md eqs. (45)-(48)).

        loads: (3,) generalised load [Fx, Fy, Mz] in N/m, N/m, N m/m about C, inertial
        components: the slosh load F_L plus the applied load F_E (theory.md eq. (45)). The
        tank's own weight m g (-y) is added here. added_mass: optional symmetric 3x3 M_a
        (kg/m, kg m/m, kg m^2/m) of liquid moving rigidly with the tank; the system solved is then
        [[M + M_a, Phi_q^T], [Phi_q, 0]] and ``loads`` must not contain -M_a q'' itself.
        """
        q, qd = state.q, state.qd
        rhs = _as_vector("loads", loads, 3) + self.params.weight
        jac = self.constraint.jacobian(q, t)
        gamma = self.stabilised_gamma(q, qd, t)
        qdd, lam = solve_augmented(self.effective_mass(added_mass), jac, rhs, gamma, t)
        return Accelerations(qdd, -jac.T @ lam, lam)

    def project(self, state: RigidBodyState, t: float, added_mass=None,
                tol: float = PROJECTION_TOL,
                max_iter: int = PROJECTION_MAX_ITER) -> ProjectionResult:
        """Project q onto Phi(q, t) = 0 and q' onto Phi_q q' + Phi_t = 0 (the projection
        of theory.md §6, after eq. (48)).

        Gauss-Newton in the metric W = M (+ M_a): dq = -W^-1 Phi_q^T (Phi_q W^-1 Phi_q^T)^-1
        Phi, repeated until |Phi| <= tol (1 + max|q|); then the velocity is projected once
        (exact, the velocity constraint being linear in q'). The input is not modified.
        """
        c = self.constraint
        q, qd = state.q.copy(), state.qd.copy()
        if self.n_constraints == 0:
            return ProjectionResult(RigidBodyState(q, qd), 0, True, 0.0, 0.0)
        w_inv = (self._mass_inv if added_mass is None
                 else np.linalg.inv(self.effective_mass(added_mass)))
        scale = tol * (1.0 + np.max(np.abs(q)))
        it, res = 0, c.phi(q, t)
        while np.linalg.norm(res) > scale and it < max_iter:
            q -= _metric_correction(w_inv, c.jacobian(q, t), res, t)
            it, res = it + 1, c.phi(q, t)
        qd -= _metric_correction(w_inv, c.jacobian(q, t), c.jacobian(q, t) @ qd
                                 + c.phi_t(q, t), t)
        pos, vel = constraint_violation(c, q, qd, t)
        return ProjectionResult(RigidBodyState(q, qd), it, pos <= scale, pos, vel)

    def kinetic_energy(self, state: RigidBodyState) -> float:
        """T = 1/2 q'^T M q' (J/m) of the empty tank."""
        return kinetic_energy(self.mass_matrix, state.qd)

    def constraint_violation(self, state: RigidBodyState, t: float) -> tuple[float, float]:
        """(|Phi|, |Phi'|) at (state, t)."""
        return constraint_violation(self.constraint, state.q, state.qd, t)


# --------------------------------------------------------------------------------------
# Standalone integration of the body alone
# --------------------------------------------------------------------------------------
def free_motion_frequency(body: RigidBody, stiffness: np.ndarray, q, t: float = 0.0) -> float:
    """The highest natural frequency (rad/s) of the body's free motions on springs of
    stiffness matrix ``stiffness`` (3 x 3 in q = [x, y, phi]; omega_w of theory.md
    eq. (41)): the free motions are the null space of the constraint Jacobian Phi_q at
    (q, t), the eigenvalues those of the mass and stiffness matrices reduced to it. 0 when
    the joint leaves no motion."""
    jac = body.constraint.jacobian(np.asarray(q, dtype=float), t)
    if jac.shape[0] == 0:
        basis = np.eye(3)
    else:
        _, sv, vt = np.linalg.svd(jac)
        rank = int(np.sum(sv > 1e-12 * max(1.0, sv[0])))
        basis = vt[rank:].T
    if basis.shape[1] == 0:
        return 0.0
    m_red = basis.T @ body.params.mass_matrix @ basis
    k_red = basis.T @ np.asarray(stiffness, dtype=float) @ basis
    lam = np.linalg.eigvals(np.linalg.solve(m_red, k_red))
    return float(np.sqrt(max(0.0, float(np.max(np.real(lam))))))


def _evaluate_load(load: LoadFunction | None, t: float, q: np.ndarray, qd: np.ndarray):
    if load is None:
        return np.zeros(3)
    return _as_vector("load(t, q, qd)", load(t, q.copy(), qd.copy()), 3)


def step(body: RigidBody, state: RigidBodyState, t: float, dt: float,
         load: LoadFunction | None = None, project: bool = True) -> RigidBodyState:
    """One kick-drift-kick (velocity Verlet) step of the body alone, t -> t + dt (theory.md
    §6, the tank alone).

    q'_{1/2} = q' + dt/2 q''(t);  q(t+dt) = q + dt q'_{1/2};  q''(t+dt) from the augmented
    system with the velocity predicted as q'_{1/2} + dt/2 q''(t) (for velocity-dependent
    gamma and loads; second order); q'(t+dt) = q'_{1/2} + dt/2 q''(t+dt); then, if
    ``project``, :meth:`RigidBody.project`. ``load(t, q, qd) -> (3,)`` is the applied
    generalised load (N/m, N/m, N m/m), without the own weight. Returns a new state; a
    projection that fails to converge raises :class:`SimulationDiverged`.
    """
    return _step(body, state, t, check_positive("dt (s)", dt), load, project, None)


def _step(body: RigidBody, state: RigidBodyState, t: float, dt: float,
          load: LoadFunction | None, project: bool, qdd0: np.ndarray | None) -> RigidBodyState:
    """:func:`step` without the input check; ``qdd0`` = q''(t) if already known."""
    q, qd = state.q, state.qd
    if qdd0 is None:
        qdd0 = body.solve_accelerations(state, t, _evaluate_load(load, t, q, qd)).qdd
    qd_half = qd + 0.5 * dt * qdd0
    q1 = q + dt * qd_half
    t1 = t + dt
    predicted = RigidBodyState(q1, qd_half + 0.5 * dt * qdd0)
    qdd1 = body.solve_accelerations(predicted, t1,
                                    _evaluate_load(load, t1, q1, predicted.qd)).qdd
    new = RigidBodyState(q1, qd_half + 0.5 * dt * qdd1)
    if not project:
        return new
    result = body.project(new, t1)
    if not result.converged:
        raise SimulationDiverged(t1, "constraint violation |Phi|", result.position_violation,
                                 f"projection not converged in {result.iterations} iterations")
    return result.state


#: Fields of the structured array returned by :func:`simulate` (SI units).
RESULT_DTYPE = np.dtype([(n, "f8") for n in (
    "time", "x", "y", "phi", "vx", "vy", "omega", "ax", "ay", "alpha",
    "Fx", "Fy", "Mz", "constraint_pos", "constraint_vel")])


def _record(out: np.ndarray, k: int, body: RigidBody, state: RigidBodyState, t: float,
            load) -> np.ndarray:
    """Fill row k of ``out`` at (state, t); return q''(t) for the next step's first kick."""
    acc = body.solve_accelerations(state, t, _evaluate_load(load, t, state.q, state.qd))
    out[k] = (t, *state.q, *state.qd, *acc.qdd, *acc.reaction,
              *body.constraint_violation(state, t))
    return acc.qdd


def simulate(body: RigidBody, state0: RigidBodyState, dt: float, n_steps: int,
             load: LoadFunction | None = None, t0: float = 0.0,
             project: bool = True) -> np.ndarray:
    """Integrate the body alone for ``n_steps`` steps of :func:`step` (theory.md eqs. (45)-(49)).

    Time comes from the step count, t_k = t0 + k dt. Returns a structured array of
    n_steps + 1 rows with :data:`RESULT_DTYPE` fields: q, q', q'', the reaction F_N and
    the constraint violation (|Phi|, |Phi'|) at each t_k.
    """
    dt = check_positive("dt (s)", dt)
    if int(n_steps) != n_steps or n_steps < 0:
        raise ParameterError(f"n_steps = {n_steps!r} must be an integer >= 0")
    t0 = check_finite("t0", t0)
    out = np.zeros(int(n_steps) + 1, dtype=RESULT_DTYPE)
    state = state0.copy()
    qdd = _record(out, 0, body, state, t0, load)
    for k in range(int(n_steps)):
        state = _step(body, state, t0 + k * dt, dt, load, project, qdd)
        qdd = _record(out, k + 1, body, state, t0 + (k + 1) * dt, load)
    return out
