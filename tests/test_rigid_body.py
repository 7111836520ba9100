"""Tests of slosh_fmu.mechanics.rigid_body (docs/theory.md §6) against analytic references."""

import numpy as np
import pytest

from slosh_fmu.errors import ParameterError, SimulationDiverged
from slosh_fmu.mechanics.rigid_body import (
    JOINTS,
    RigidBody,
    RigidBodyParams,
    RigidBodyState,
    UserConstraint,
    constraint_violation,
    kinetic_energy,
    simulate,
    step,
)

G = 9.81

# Pendulum: CM at r below the pivot (origin), J_C about C (docs/theory.md §6, "rotation about
# a fixed axis"). Small-amplitude period T0 = 2 pi sqrt((J_C + m r^2) / (m g r)) = 1.554 s.
PM, PJ, PR = 2.0, 0.1, 0.5
T0 = 2.0 * np.pi * np.sqrt((PJ + PM * PR**2) / (PM * G * PR))


def pendulum(theta0, alpha=0.0, beta=0.0):
    params = RigidBodyParams(PM, PJ, G, "revolute", (0.0, 0.0), alpha, beta)
    q0 = [PR * np.sin(theta0), -PR * np.cos(theta0), theta0]
    return RigidBody(params, q0), RigidBodyState(q0, np.zeros(3))


def pendulum_energy(out):
    """T + V with V = m g y_C (J/m)."""
    kin = 0.5 * (PM * (out["vx"] ** 2 + out["vy"] ** 2) + PJ * out["omega"] ** 2)
    return kin + PM * G * out["y"]


def upward_crossings(t, x):
    """Times where x crosses 0 upwards, linearly interpolated."""
    i = np.nonzero((x[:-1] < 0.0) & (x[1:] >= 0.0))[0]
    return t[i] - x[i] * (t[i + 1] - t[i]) / (x[i + 1] - x[i])


# ------------------------------------------------------------------ prismatic-x (eq. 24)
TM, F0 = 100.0, 30.0   # the paper's case C tank (m = 100 kg/m, F0 = 30 N/m)


def sway_load(t, q, qd):
    return np.array([F0 * np.sin(np.pi * t), 0.0, 0.0])


def sway_errors(dt, t_end=2.0):
    body = RigidBody(RigidBodyParams(TM, 5.0, G, "prismatic-x"), [0.0, 0.3, 0.1])
    out = simulate(body, RigidBodyState([0.0, 0.3, 0.1], np.zeros(3)), dt,
                   round(t_end / dt), sway_load)
    t = out["time"]
    x_ref = F0 * (t / np.pi - np.sin(np.pi * t) / np.pi**2) / TM
    v_ref = F0 * (1.0 - np.cos(np.pi * t)) / (np.pi * TM)
    return out, np.max(np.abs(out["x"] - x_ref)), np.max(np.abs(out["vx"] - v_ref))


def test_prismatic_sway_second_order():
    """x, v against F0 (t/pi - sin(pi t)/pi^2)/m, F0 (1 - cos pi t)/(pi m); halving dt
    divides the error by 4 (velocity Verlet is O(dt^2)): ratio in [3.6, 4.4]."""
    errs = [sway_errors(dt)[1:] for dt in (0.02, 0.01, 0.005)]
    for (ex0, ev0), (ex1, ev1) in zip(errs, errs[1:]):
        assert 3.6 < ex0 / ex1 < 4.4 and 3.6 < ev0 / ev1 < 4.4
    # Leading error terms (trapezoidal rule on v, Stormer on x): max over [0, 2] s of
    # dt^2/12 F0/m pi (1 - cos pi t) and dt^2/12 F0/m (pi t - sin pi t), both pi F0 dt^2/(6m).
    lead = np.pi * F0 * 0.005**2 / (6 * TM)
    np.testing.assert_allclose(errs[-1], [lead, lead], rtol=1e-3)


def test_prismatic_constrained_coordinates_and_reactions():
    """y, phi stay put exactly (gamma = 0, Phi_q constant); F_N = [0, m g - L_y, -M_E]."""
    ly, mz = 50.0, 7.0
    body = RigidBody(RigidBodyParams(TM, 5.0, G, "prismatic-x"), [0.0, 0.3, 0.1])
    out = simulate(body, RigidBodyState([0.0, 0.3, 0.1], [0.0, 0.0, 0.0]), 0.01, 200,
                   lambda t, q, qd: sway_load(t, q, qd) + [0.0, ly, mz])
    assert np.all(out["y"] == 0.3) and np.all(out["phi"] == 0.1)
    np.testing.assert_allclose(out["Fy"], TM * G - ly, rtol=1e-14)
    np.testing.assert_allclose(out["Mz"], -mz, rtol=1e-14)
    np.testing.assert_allclose(out["Fx"], 0.0, atol=1e-12)
    # Without a y-load the reaction equals the weight.
    acc = body.solve_accelerations(RigidBodyState([0, 0.3, 0.1], [1, 0, 0]), 0.0, [3, 0, 0])
    np.testing.assert_allclose(acc.reaction, [0.0, TM * G, 0.0], atol=1e-12)
    np.testing.assert_allclose(acc.qdd, [3.0 / TM, 0.0, 0.0], atol=1e-15)


def test_added_mass_rigid_liquid():
    """Liquid point mass m_L at body offset (0, -d) moving with the tank: M_a (kinetic
    energy of the point) gives x'' = F/(m + m_L) (case C, fully filled model) and the torque
    reaction needed to keep phi fixed, M_N = m_L d x''."""
    ml, d, f = 184.3, 0.1, 30.0
    ma = ml * np.array([[1.0, 0.0, d], [0.0, 1.0, 0.0], [d, 0.0, d * d]])
    body = RigidBody(RigidBodyParams(TM, 5.0, 0.0, "prismatic-x"), np.zeros(3))
    acc = body.solve_accelerations(RigidBodyState(np.zeros(3), np.zeros(3)), 0.0,
                                   [f, 0.0, 0.0], added_mass=ma)
    xdd = f / (TM + ml)
    np.testing.assert_allclose(acc.qdd, [xdd, 0.0, 0.0], rtol=1e-14, atol=1e-16)
    np.testing.assert_allclose(acc.reaction, [0.0, 0.0, ml * d * xdd], atol=1e-12)


# --------------------------------------------------------------- revolute pendulum
def test_pendulum_small_amplitude_period():
    """theta0 = 0.01 rad: period within 0.1 % of T0 (amplitude correction theta0^2/16 =
    6e-6, Verlet's (omega dt)^2/24 = 1e-5 at dt = T0/400)."""
    body, s0 = pendulum(0.01)
    dt = T0 / 400
    out = simulate(body, s0, dt, round(5.3 * T0 / dt))
    periods = np.diff(upward_crossings(out["time"], out["phi"]))
    assert len(periods) >= 4
    assert np.max(np.abs(periods / T0 - 1.0)) < 1e-3
    assert np.max(np.abs(periods / T0 - 1.0)) < 5e-5   # measured -4e-6


@pytest.fixture(scope="module")
def swing80():
    """80 deg swing, 20 periods (the 80 deg period is 1.135 T0), dt = T0/200, projected."""
    body, s0 = pendulum(np.radians(80.0))
    dt = T0 / 200
    return body, simulate(body, s0, dt, round(20 * 1.14 * T0 / dt))


def test_pendulum_large_amplitude_energy(swing80):
    """Energy error over 20 periods, relative to the swing's energy m g r (1 - cos theta0):
    second order in dt (the velocity projection in the mass metric removes a little kinetic
    energy each step, so the error is a slow decrease, not a random walk): measured 1.05e-3,
    and 2.1e-4 at dt / 2 (ratio 4.9). Regression guard at 2e-3: twice the measured, well
    below the first-order error a broken kick or projection would leave (~(omega dt) =
    3 %)."""
    _, out = swing80
    assert upward_crossings(out["time"], out["phi"]).size >= 19
    e = pendulum_energy(out)
    rel = np.abs(e - e[0]) / (PM * G * PR * (1.0 - np.cos(np.radians(80.0))))
    assert rel.max() < 2e-3


def test_pendulum_constraint_drift_projection(swing80):
    """With the projection after each step |Phi| < 1e-11 m (tolerance 1e-12 (1 + |q|)) and
    |Phi_q q'| < 1e-12 m/s over the 20 periods (unprojected drift: 0.7 m)."""
    _, out = swing80
    assert out["constraint_pos"].max() < 1e-11
    assert out["constraint_vel"].max() < 1e-12


def test_pendulum_constraint_drift_baumgarte():
    """Baumgarte alpha = beta = 0.2/dt without projection, 20 periods: |Phi| < 1e-4 m
    (regression guard: measured 3.3e-5 m; the stabilised drift has no closed form, 3x
    margin), against 0.04 m unstabilised in only 5 periods (the 100x asserted)."""
    dt = T0 / 200
    body, s0 = pendulum(np.radians(80.0), 0.2 / dt, 0.2 / dt)
    out = simulate(body, s0, dt, round(20 * 1.14 * T0 / dt), project=False)
    assert out["constraint_pos"].max() < 1e-4
    body, s0 = pendulum(np.radians(80.0))
    raw = simulate(body, s0, dt, round(5 * 1.14 * T0 / dt), project=False)
    assert raw["constraint_pos"].max() > 100 * out["constraint_pos"].max()


def test_pendulum_reaction_at_bottom(swing80):
    """At the bottom the pivot carries F_y = m g + m r omega^2 (centripetal), F_x = M_z = 0:
    exactly in the solve, and along the 80 deg swing with omega^2 from energy conservation,
    2 m g r (1 - cos theta0) / (J_C + m r^2), within 0.3 % (measured 0.1 %: the energy error
    1.05e-3 of the swing, as a relative error of omega^2 at the bottom, times the share
    m r omega^2 / F_y = 0.58 of the centripetal part, is 6e-4; 0.3 % = 5x that)."""
    body, out = swing80
    w = 3.0
    acc = body.solve_accelerations(RigidBodyState([0, -PR, 0], [PR * w, 0, w]), 0.0,
                                   np.zeros(3))
    np.testing.assert_allclose(acc.reaction, [0.0, PM * G + PM * PR * w**2, 0.0],
                               rtol=1e-14, atol=1e-12)
    np.testing.assert_allclose(acc.qdd, [0.0, PR * w**2, 0.0], atol=1e-12)
    w2 = 2 * PM * G * PR * (1 - np.cos(np.radians(80.0))) / (PJ + PM * PR**2)
    t_bottom = upward_crossings(out["time"], out["phi"])
    fy = np.interp(t_bottom, out["time"], out["Fy"])
    np.testing.assert_allclose(fy, PM * G + PM * PR * w2, rtol=3e-3)


# --------------------------------------------------------------------- free body
def test_free_body_ballistic():
    """Free body under gravity: parabola and constant omega exactly (Verlet is exact for
    constant accelerations); round-off only, 1e-12 relative over 500 steps."""
    q0, qd0 = np.array([1.0, 2.0, 0.3]), np.array([0.5, 3.0, 1.7])
    body = RigidBody(RigidBodyParams(3.0, 0.2, G, "free"), q0)
    out = simulate(body, RigidBodyState(q0, qd0), 0.004, 500)
    t = out["time"]
    np.testing.assert_allclose(out["x"], q0[0] + qd0[0] * t, rtol=1e-12)
    np.testing.assert_allclose(out["y"], q0[1] + qd0[1] * t - 0.5 * G * t**2, rtol=1e-12)
    np.testing.assert_allclose(out["phi"], q0[2] + qd0[2] * t, rtol=1e-12)
    np.testing.assert_allclose(out["vy"], qd0[1] - G * t, rtol=1e-12, atol=1e-12)
    assert np.all(out["omega"] == qd0[2]) and np.all(out["vx"] == qd0[0])
    assert np.all(out[["Fx", "Fy", "Mz"]].tolist() == np.zeros(3))


# ------------------------------------------------------------------ user constraints
def test_user_constraint_matches_prismatic():
    """A UserConstraint equal to prismatic-x gives the built-in joint's trajectory (to
    round-off), with a load depending on t, q and q'."""
    def load(t, q, qd):
        return np.array([F0 * np.sin(np.pi * t) - 20.0 * qd[0] - 50.0 * q[0], 3.0, 1.0])

    q0 = np.array([0.1, 0.3, 0.2])
    user = UserConstraint(lambda q, t: [q[1] - 0.3, q[2] - 0.2],
                          lambda q, t: [[0, 1, 0], [0, 0, 1]],
                          lambda q, qd, t: [0.0, 0.0])
    runs = [simulate(RigidBody(RigidBodyParams(TM, 5.0, G, joint), q0),
                     RigidBodyState(q0, [0.2, 0, 0]), 0.01, 300, load)
            for joint in ("prismatic-x", user)]
    for f in ("x", "vx", "y", "phi", "Fy", "Mz"):
        np.testing.assert_allclose(runs[1][f], runs[0][f], rtol=1e-13, atol=1e-15)


def test_rheonomic_user_constraint_prescribed_sway():
    """Prescribed sway s(t) = s0 (1 - cos W t) (case A) as a rheonomic user constraint:
    Phi = q - [s(t), y0, phi0], Phi_t = [-s', 0, 0], gamma = -Phi_tt = [s'', 0, 0].
    x follows s exactly, and the reaction is F_x = m s'' (no applied load)."""
    s0, w = 0.002, 0.8 * 3.759

    def s(t, k=0):
        return [s0 * (1 - np.cos(w * t)), s0 * w * np.sin(w * t),
                s0 * w * w * np.cos(w * t)][k]

    user = UserConstraint(lambda q, t: q - [s(t), 0.0, 0.0], lambda q, t: np.eye(3),
                          lambda q, qd, t: [s(t, 2), 0.0, 0.0],
                          phi_t=lambda q, t: [-s(t, 1), 0.0, 0.0], name="sway")
    body = RigidBody(RigidBodyParams(TM, 5.0, G, user), np.zeros(3))
    out = simulate(body, RigidBodyState(np.zeros(3), np.zeros(3)), 0.01, 200)
    t = out["time"]
    np.testing.assert_allclose(out["x"], s(t), atol=1e-14)
    np.testing.assert_allclose(out["vx"], s(t, 1), atol=1e-14)
    np.testing.assert_allclose(out["Fx"], TM * s(t, 2), rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(out["Fy"], TM * G, rtol=1e-14)


def test_redundant_constraint_reported():
    """Two identical equations make the augmented matrix singular: a physical failure,
    reported as SimulationDiverged (not a misuse)."""
    user = UserConstraint(lambda q, t: [q[1], q[1]], lambda q, t: [[0, 1, 0], [0, 1, 0]],
                          lambda q, qd, t: [0.0, 0.0])
    body = RigidBody(RigidBodyParams(1.0, 1.0, G, user), np.zeros(3))
    with pytest.raises(SimulationDiverged, match="augmented matrix"):
        body.solve_accelerations(RigidBodyState(np.zeros(3), np.zeros(3)), 0.0, np.zeros(3))


# ---------------------------------------------------------------- projection, energy
def test_projection_onto_constraints():
    """Gauss-Newton projection of a perturbed pendulum state onto |Phi| = 0 and Phi' = 0;
    in the mass metric it never raises the kinetic energy."""
    body, _ = pendulum(0.4)
    bad = RigidBodyState([0.25, -0.40, 0.45], [1.0, 0.7, 2.0])
    res = body.project(bad, 0.0)
    assert res.converged and res.iterations <= 6
    assert res.position_violation < 1e-12 and res.velocity_violation < 1e-12
    # the revolute joint by hand: C = (r sin phi, -r cos phi), C' = r omega (cos phi, sin phi)
    x, y, phi = res.state.q
    vx, vy, w = res.state.qd
    np.testing.assert_allclose([x, y], [PR * np.sin(phi), -PR * np.cos(phi)], rtol=0, atol=1e-12)
    np.testing.assert_allclose([vx, vy], [PR * w * np.cos(phi), PR * w * np.sin(phi)], rtol=0,
                               atol=1e-12)
    pos, vel = constraint_violation(body.constraint, bad.q, bad.qd, 0.0)
    assert pos > 0.01 and vel > 0.01    # and the violation measure sees the perturbed state
    assert body.kinetic_energy(res.state) <= body.kinetic_energy(bad)
    assert np.all(bad.q == [0.25, -0.40, 0.45])   # input untouched
    np.testing.assert_allclose(kinetic_energy(np.diag([2.0, 2.0, 0.5]), [1, 2, 2]), 6.0)


def test_steps_are_velocity_verlet_written_out():
    """A free body (no constraint, no projection at work) under a load that depends on t
    and q': the step written out from its definition (docs/theory.md §6): a0 = Q(t0, q0, q0') / M,
    q1 = q0 + dt q0' + dt^2/2 a0, a1 = Q(t1, q1, q0' + dt a0) / M (the predicted velocity),
    q1' = q0' + dt/2 (a0 + a1); three steps of simulate from t0 = 0.3 s likewise, with
    t_k = t0 + k dt (round-off only)."""
    mass, inertia, c = 3.0, 0.2, 0.7
    M = np.array([mass, mass, inertia])
    weight = np.array([0.0, -mass * G, 0.0])

    def load(t, q, qd):
        return np.array([5.0 * np.sin(3.0 * t), 2.0, 0.4 * np.cos(t)]) - c * np.asarray(qd)

    def by_hand(t, q, qd, dt):
        a0 = (load(t, q, qd) + weight) / M
        q1 = q + dt * qd + 0.5 * dt * dt * a0
        a1 = (load(t + dt, q1, qd + dt * a0) + weight) / M
        return q1, qd + 0.5 * dt * (a0 + a1)

    q0, qd0, dt, t0 = np.array([1.0, 2.0, 0.3]), np.array([0.5, -1.0, 1.7]), 0.01, 0.3
    body = RigidBody(RigidBodyParams(mass, inertia, G, "free"), q0)
    one = step(body, RigidBodyState(q0, qd0), t0, dt, load)
    q, qd = by_hand(t0, q0, qd0, dt)
    np.testing.assert_allclose(one.q, q, rtol=1e-15, atol=1e-15)
    np.testing.assert_allclose(one.qd, qd, rtol=1e-15, atol=1e-15)
    out = simulate(body, RigidBodyState(q0, qd0), dt, 3, load, t0=t0)
    q, qd = q0, qd0
    for k in range(3):
        q, qd = by_hand(t0 + k * dt, q, qd, dt)
    np.testing.assert_allclose([out[n][-1] for n in ("x", "y", "phi")], q, rtol=1e-14)
    np.testing.assert_allclose([out[n][-1] for n in ("vx", "vy", "omega")], qd, rtol=1e-14)
    np.testing.assert_allclose(out["time"], t0 + dt * np.arange(4), rtol=0, atol=1e-15)


# ------------------------------------------------------------------------ bad input
@pytest.mark.parametrize("kwargs, match", [
    (dict(mass=-1.0, inertia=1.0), "mass"),
    (dict(mass=float("inf"), inertia=1.0), "mass"),
    (dict(mass=1.0, inertia=0.0), "inertia"),
    (dict(mass=1.0, inertia=1.0, gravity=float("nan")), "gravity"),
    (dict(mass=1.0, inertia=1.0, gravity=-9.81), "gravity"),
    (dict(mass=1.0, inertia=1.0, joint="hinge"), "joint.*'prismatic-x'.*'revolute'.*'free'"),
    (dict(mass=1.0, inertia=1.0, joint="revolute"), "pivot"),
    (dict(mass=1.0, inertia=1.0, joint="revolute", pivot=(0.0, np.nan)), "pivot"),
    (dict(mass=1.0, inertia=1.0, joint="free", pivot=(0.0, 0.0)), "pivot"),
    (dict(mass=1.0, inertia=1.0, baumgarte_alpha=-1.0), "baumgarte_alpha"),
])
def test_bad_params(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        RigidBodyParams(**kwargs)


def test_bad_call_arguments():
    assert set(JOINTS) == {"prismatic-x", "revolute", "free"}
    body = RigidBody(RigidBodyParams(1.0, 1.0), np.zeros(3))
    s = RigidBodyState(np.zeros(3), np.zeros(3))
    with pytest.raises(ValueError, match="loads"):
        body.solve_accelerations(s, 0.0, [1.0, 2.0])
    with pytest.raises(ValueError, match="added_mass"):
        body.solve_accelerations(s, 0.0, np.zeros(3), added_mass=np.eye(2))
    with pytest.raises(ValueError, match="added_mass.*symmetric"):
        body.solve_accelerations(s, 0.0, np.zeros(3), added_mass=[[1, 1, 0], [0, 1, 0],
                                                                  [0, 0, 1]])
    with pytest.raises(ValueError, match="qd"):
        RigidBodyState(np.zeros(3), [0.0, np.inf, 0.0])
    with pytest.raises(ValueError, match="q0"):
        RigidBody(RigidBodyParams(1.0, 1.0), np.zeros(2))
    with pytest.raises(ValueError, match="dt"):
        step(body, s, 0.0, 0.0)
    with pytest.raises(ValueError, match="load"):
        step(body, s, 0.0, 0.1, load=lambda t, q, qd: [1.0])
    with pytest.raises(ValueError, match="n_steps"):
        simulate(body, s, 0.1, 2.5)
    bad_jac = UserConstraint(lambda q, t: [q[1]], lambda q, t: [[0, 1]],
                             lambda q, qd, t: [0.0])
    with pytest.raises(ValueError, match="jacobian"):
        RigidBody(RigidBodyParams(1.0, 1.0, joint=bad_jac), np.zeros(3))
    with pytest.raises(ValueError, match="gamma"):
        UserConstraint(lambda q, t: [q[1]], lambda q, t: [[0, 1, 0]], gamma=3.0)
