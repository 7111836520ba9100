"""The master algorithms (slosh_fmu.cosim.masters) against closed forms, on in-process
models behind the masters' FMU handle: the frozen liquid (its load is -m_l times the tank's
held acceleration, so every scheme reduces to a linear recurrence that can be solved by
hand) and the rigid tank of paper case C (prismatic-x, F0 sin(pi t), F0 = 30 N/m).

Notation: m the empty tank's mass, m_l = 184.32 kg/m the liquid's, r = m_l / m, a*(t) =
F0 sin(pi t) / (m + m_l) the fully filled tank's acceleration. The discrete reference is
the implicit fixed point (test_iterative_master_*): the same rigid-tank quadrature as the
explicit runs, so that their difference is the exchange's error alone.

The leading errors of the explicit schemes (docs/theory.md eqs. 70-72), from the
recurrences of the held accelerations with F = -m_l a (derivation: a load lagging the
exact one by a time tau changes the tank's acceleration by r tau a*'; solve for the lag
each scheme settles at):

- Gauss-Seidel, constant:  v - v* = + r / (1 + r) H (a*(t) - a*(0))
- Jacobi, constant:        v - v* = + r (3/2 - 2 r / (1 + r)) H (a*(t) - a*(0))
- Jacobi, linear:          v - v* = - r^2 / (2 (1 + r)) H (a*(t) - a*(0))
- Gauss-Seidel, linear:    a - a* = + r / (1 + r) H^2 a*''  (second order)

(Jacobi stays first order with linear extrapolation: the rigid FMU's acceleration at t_n
is computed with the load it held over the step before, a half step old.)
"""

import functools
import math

import numpy as np
import pytest

from slosh_fmu.cosim.in_process import RigidModelHandle, SloshModelHandle, scene_models
from slosh_fmu.cosim.masters import Master
from slosh_fmu.errors import ParameterError
from slosh_fmu.fmi.variables import KINEMATICS, LOADS, RIGID_LOAD_INPUTS, STIFFNESS
from slosh_fmu.mechanics.frame import Kinematics
from slosh_fmu.scene.loader import load_scene
from slosh_fmu.theory.references import coupled_references

F0, M_LIQ = 30.0, 184.32
SCENE = load_scene("paper-c-30N-1000kg")


class SloshHandle:
    """The masters' FMU handle (slosh_fmu.cosim.handle.FMUHandle) over an in-process
    SloshModel; the state it saves holds the model's state and the inputs, as an FMU's."""

    can_save_state = True

    def __init__(self, model):
        self.model = model
        self.inputs = dict.fromkeys(KINEMATICS, 0.0)
        self.variables = set(self.inputs) | set(self._outputs())
        self.messages = []

    def _outputs(self):
        return self.model.outputs()

    def set(self, names, values):
        self.inputs.update(zip(names, (float(v) for v in values)))

    def get(self, names):
        out = self._outputs()
        return np.array([float(out[n]) for n in names])

    def step(self, t, h):
        outcome = self._advance(t, h)
        if not outcome.ok:
            self.messages.append(outcome.message)
        return outcome.ok

    def _advance(self, t, h):
        return self.model.advance(t, h, Kinematics(*(self.inputs[n] for n in KINEMATICS)))

    def get_state(self):
        return self.model.get_state(), dict(self.inputs)

    def set_state(self, state):
        self.model.set_state(state[0])
        self.inputs = dict(state[1])

    def free_state(self, state):
        pass

    def close(self):
        pass


class RigidHandle(SloshHandle):
    """The same over the rigid tank's model; records every slosh_Fx it is given."""

    def __init__(self, model):
        self.loads_given = []
        self.model = model
        self.inputs = dict.fromkeys(RIGID_LOAD_INPUTS + STIFFNESS, 0.0)
        self.variables = set(self.inputs) | set(self._outputs())
        self.messages = []

    def _outputs(self):
        return self.model.outputs(tuple(self.inputs[n] for n in RIGID_LOAD_INPUTS),
                                  tuple(self.inputs[n] for n in STIFFNESS))

    def set(self, names, values):
        if tuple(names) == LOADS:
            self.loads_given.append(float(values[0]))
        super().set(names, values)

    def _advance(self, t, h):
        return self.model.advance(t, h, tuple(self.inputs[n] for n in RIGID_LOAD_INPUTS))


def run(master, step, *, mass=1000.0, duration=1.0, fidelity="frozen", **options):
    """Case C with a tank of ``mass`` under ``master``; returns (result, rigid handle)."""
    slosh, rigid = scene_models(SCENE.replace(body={"mass": mass}), fidelity, n_modes=20)
    rigid_handle = RigidHandle(rigid)
    result = Master(SloshHandle(slosh), rigid_handle, step, master=master, **options).run(duration)
    assert result.success, result.message
    return result, rigid_handle


@functools.cache
def implicit(step, mass=1000.0, duration=1.0):
    """The implicit fixed point, converged to round-off (the discrete reference; IQN-ILS,
    which solves this linear interface map in two sweeps)."""
    return run("iqn-ils", step, mass=mass, duration=duration, tol=1e-13, max_iter=50)[0].table


# --------------------------------------------------------------------------------------
# iterative: constant under-relaxation
# --------------------------------------------------------------------------------------
@pytest.mark.parametrize("mass", [1000.0, 100.0])
def test_iterative_master_contracts_by_one_minus_omega_times_one_plus_r(mass):
    # A sweep with the load x held gives the tank the mean acceleration (P + x) / m (P the
    # push's mean over the step) and the frozen liquid answers F(x) = -r (P + x): the
    # relaxed update x + omega (F(x) - x) shrinks the distance to the fixed point by
    # q = 1 - omega (1 + r) per iteration, exactly (a linear map): 0.408 for the 1000 kg
    # tank, -0.42 for the 100 kg one (where plain Gauss-Seidel, factor -r = -1.84,
    # diverges). Successive load updates keep the ratio q to round-off.
    omega = 0.5
    r = M_LIQ / mass
    q = 1.0 - omega * (1.0 + r)
    tol = 1e-12
    result, rigid = run("iterative", 0.01, mass=mass, duration=0.01, tol=tol,
                        relaxation=omega, max_iter=100)
    # loads given: t0's initial one, then the iterates of the one step
    iterates = np.array(rigid.loads_given[1:])
    d = np.diff(iterates)
    big = np.abs(d) > 1e-9 * np.max(np.abs(iterates))   # above round-off
    assert big.sum() >= 6
    np.testing.assert_allclose(d[big][1:] / d[big][:-1], q, rtol=1e-6)
    # the sweeps: the residual r_k = r_1 q^(k-1) (|r_1| = |x_2 - x_1| / omega) first
    # below tol (1 + |x|), |x| = the weight m_l g (the y load; Fx is far smaller)
    r1 = abs(d[0]) / omega
    expected = 1 + math.ceil(math.log(tol * (1 + M_LIQ * 9.81) / r1) / math.log(abs(q)))
    assert abs(result.table["iterations"][1] - expected) <= 1


@pytest.mark.parametrize("mass", [1000.0, 100.0])
def test_iterative_master_converges_to_the_fully_filled_tank(mass):
    # The fixed point: (m + m_l) (v_n+1 - v_n) = the rigid FMU's quadrature of the push,
    # the trapezoidal rule on substeps h = max_step = 5 ms (4 per H = 20 ms). Its error on
    # int F0 sin(pi t) is (h^2 / 12) (f'(t) - f'(0)) (Euler-Maclaurin): relative to max |v|
    # = 2 F0 / (pi (m + m_l)) at t = 1 s, h^2 pi^2 / 12 = 2.06e-5, whatever H and m. The
    # fixed point itself is met to tol: |x - x*| <= tol (1 + |x|) / (1 + r), x ~ m_l g in
    # y, adding t tol (1 + m_l g) / (m + m_l) to v.
    tol = 1e-8
    result, _ = run("iterative", 0.02, mass=mass, tol=tol, max_iter=100)
    T = result.table
    v_ref = coupled_references(SCENE.replace(body={"mass": mass}), T["time"], M_LIQ)["vx_rigid"]
    scale = np.max(np.abs(v_ref))
    bound = 0.005**2 * np.pi**2 / 12 * scale + tol * (1 + M_LIQ * 9.81) / (mass + M_LIQ)
    assert np.max(np.abs(T["vx"] - v_ref)) < 1.01 * bound
    assert np.max(T["residual"]) <= tol


def test_the_implicit_masters_share_their_fixed_point():
    # iterative, aitken and iqn-ils update the load by three different rules to the same
    # fixed point; each stops within tol (1 + |x|) = 1e-12 x 1800 N of it, so the tank's
    # velocities agree to 0.2 s x 2e-9 N / 1000 kg = 4e-13 m/s (1e-10 of the velocity).
    runs = {m: run(m, 0.01, duration=0.2, tol=1e-12, max_iter=100)[0].table
            for m in ("iterative", "aitken", "iqn-ils")}
    scale = np.max(np.abs(runs["iterative"]["vx"]))
    for m in ("aitken", "iqn-ils"):
        assert np.max(np.abs(runs[m]["vx"] - runs["iterative"]["vx"])) < 1e-9 * scale, m
        # the secant methods need fewer sweeps than the relaxation (q = 0.41: ~30 sweeps)
        assert runs[m]["iterations"][1:].mean() < runs["iterative"]["iterations"][1:].mean(), m


# --------------------------------------------------------------------------------------
# explicit masters, constant and linear extrapolation
# --------------------------------------------------------------------------------------
R = M_LIQ / 1000.0
LEADING = {("gauss-seidel", "constant"): R / (1 + R),
           ("jacobi", "constant"): R * (1.5 - 2 * R / (1 + R)),
           ("jacobi", "linear"): -R * R / (2 * (1 + R))}


@pytest.mark.parametrize("master, extrapolation", sorted(LEADING))
def test_explicit_master_error_is_its_leading_term_plus_second_order(master, extrapolation):
    # The velocity error against the implicit fixed point minus the leading term of the
    # module docstring must fall as H^2 (its next order; transients from t0 decay as
    # r^n per step): halving H divides it by 4. Measured 3.999 for each; 4 +- 0.2 allows
    # the third-order part, O(pi H) = 3 % of the second at H = 10 ms. A wrong leading
    # coefficient would leave an O(H) remainder, ratio 2.
    remainders, leading = [], []
    for h in (0.01, 0.005):
        ref = implicit(h)
        T = run(master, h, extrapolation=extrapolation)[0].table
        a_star = F0 * np.sin(np.pi * T["time"]) / (1000.0 + M_LIQ)
        pred = LEADING[(master, extrapolation)] * h * a_star
        remainders.append(np.max(np.abs(T["vx"] - ref["vx"] - pred)))
        leading.append(np.max(np.abs(pred)))
    assert remainders[0] / remainders[1] == pytest.approx(4.0, abs=0.2)
    # and at H = 5 ms the leading term is most of the error (remainder measured 0.6 %,
    # 0.9 % and 44 % of it: Jacobi's linear coefficient is small, r / 2 of the others')
    assert remainders[1] < 0.5 * leading[1]


def test_gauss_seidel_with_linear_extrapolation_is_second_order():
    # 2 x_n - x_n-1 predicts the step mean to O(H^2): the mean acceleration's error is
    # r / (1 + r) H^2 a*'' once the start-up transient (roots of l^2 + 2 r l - r: |l| <=
    # 0.65 per step) has decayed (t > 0.5 s); the remainder is third order: halving H
    # divides it by 8 (measured 7.998; 8 +- 0.5 for the fourth-order part, O(pi H)), and
    # the velocity error by 4 (measured 3.99; transient and steady parts both O(H^2)).
    rem, err = [], []
    for h in (0.01, 0.005):
        ref = implicit(h)
        T = run("gauss-seidel", h, extrapolation="linear")[0].table
        t_mid = 0.5 * (T["time"][1:] + T["time"][:-1])
        accel_error = np.diff(T["vx"] - ref["vx"]) / h
        pred = R / (1 + R) * h**2 * (-F0 * np.pi**2 * np.sin(np.pi * t_mid)) / (1000.0 + M_LIQ)
        late = t_mid > 0.5
        rem.append(np.max(np.abs(accel_error[late] - pred[late])))
        err.append(np.max(np.abs(T["vx"] - ref["vx"])))
    assert rem[0] / rem[1] == pytest.approx(8.0, abs=0.5)
    assert err[0] / err[1] == pytest.approx(4.0, abs=0.3)
    # and it is more accurate than the held load at the same H (ratio ~ H a*'/(H^2 a*''))
    const = run("gauss-seidel", 0.005)[0].table
    assert err[1] < 0.1 * np.max(np.abs(const["vx"] - implicit(0.005)["vx"]))


def test_linear_extrapolation_destabilises_gauss_seidel_above_one_third():
    # With x_n = 2 F_n-1 - F_n-2 and F = -m_l a the error obeys e_n + 2 r e_n-1 - r e_n-2
    # = forcing: roots -r +- sqrt(r^2 + r), outside the unit circle once r > 1/3 (held
    # load: root -r, stable up to r = 1). At r = 1/2 the error grows by -1 - sqrt(3)/2
    # per step (to round-off once it dominates), while the held load's stays bounded.
    mass, h = 2 * M_LIQ, 0.01
    ref = implicit(h, mass=mass, duration=1.0)
    lin = run("gauss-seidel", h, mass=mass, duration=1.0, extrapolation="linear")[0].table
    e = np.diff(lin["vx"] - ref["vx"]) / h
    np.testing.assert_allclose((e[1:] / e[:-1])[-10:], -0.5 - math.sqrt(0.75), rtol=1e-6)
    const = run("gauss-seidel", h, mass=mass, duration=1.0)[0].table
    # the held load's error: r / (1 + r) H (a*(t) - a*(0)) as for the heavier tank, with
    # its next order (the test above): within 10 % of max |a*| r H / (1 + r)
    scale = (1 / 3) * h * F0 / (mass + M_LIQ)
    assert np.max(np.abs(const["vx"] - ref["vx"])) < 1.1 * scale


def test_tank_wall_substeps_take_kappa_times_the_limit_for_the_iterative_masters():
    """theory.md eq. (77): n_sub = ceil(H / (kappa H_max)), kappa = 1 for the explicit masters
    (their one-step-late exchange feeds the tank-wall mode), 4 for the iterative ones, or the
    ``wall_span`` given. H_max is the rigid model's own max_communication_step for the slosh
    model's wall stiffness (paper case C's 100 kg/m tank, dx = 48 mm)."""
    scene = load_scene("paper-c-30N-100kg").replace(sph={"dx": 0.048})
    slosh, rigid = scene_models(scene, "sph")
    s, r = SloshModelHandle(slosh), RigidModelHandle(rigid)
    r.set(STIFFNESS, s.get(STIFFNESS))
    h_max = float(r.get(("max_communication_step",))[0])
    H = 0.005
    assert 1.0 < H / h_max < 100.0
    expected = {"jacobi": 1.0, "gauss-seidel": 1.0, "iterative": 4.0, "aitken": 4.0, "iqn-ils": 4.0}
    for master, kappa in expected.items():
        m = Master(s, r, H, master=master)
        assert m._wall_substeps(0.0, H) == math.ceil(H / (kappa * h_max) - 1e-9)
    assert Master(s, r, H, master="iqn-ils", wall_span=1.0)._wall_substeps(0.0, H) \
        == math.ceil(H / h_max - 1e-9)
    with pytest.raises(ParameterError, match=r"wall_span = 0.0 must be > 0"):
        Master(s, r, H, master="iqn-ils", wall_span=0.0)
