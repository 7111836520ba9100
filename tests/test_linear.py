"""Physics checks of the linear references (slosh_fmu/theory/linear.py; docs/theory.md
§7.1, §9)."""

import math

import numpy as np
import pytest
from potential_flow import impulsive_mass, modal_tail

from slosh_fmu.errors import ParameterError
from slosh_fmu.theory.linear import (
    LinearTank,
    coupled_emm,
    harmonic_sway_response,
    modal_masses,
    mode_wavenumbers,
    natural_frequencies,
    rigid_mass,
    rigid_response,
    rigid_sine_response,
    sway_one_minus_cos,
    sway_response,
    sway_sine,
)

TANK_A = LinearTank(length=2.0, depth=1.0)  # the paper's tank A (docs/theory.md §9)
TANK_B = LinearTank(length=0.96, depth=0.192)  # tanks B and C
ODE_MATCH = 1e-6  # closed form vs solve_ivp (rtol 1e-10): the brief's bound; measured ~1e-13


def relative_error(value, reference):
    return np.max(np.abs(value - reference)) / np.max(np.abs(reference))


# -------------------------------------------------------------- modal properties


def test_first_natural_frequencies_match_spec():
    # the paper quotes 4.228 and 3.759 rad/s (4 digits): half a unit of the last digit.
    assert natural_frequencies(0.96, 0.192)[0] == pytest.approx(4.228, abs=5e-4)
    assert TANK_A.omega[0] == pytest.approx(3.759, abs=5e-4)
    # Independent form for case A: Omega0 = sqrt(g pi / (2l) tanh(pi d / (2l))).
    assert TANK_A.omega[0] == pytest.approx(math.sqrt(9.81 * math.pi / 2 * math.tanh(math.pi / 2)), rel=1e-14)


def test_modes_are_antisymmetric_and_satisfy_the_wall_condition():
    k = mode_wavenumbers(0.96, 4)
    np.testing.assert_allclose(k * 0.96 / np.pi, [1, 3, 5, 7], rtol=1e-14)
    # eta ~ sin(k xi): phi_x ~ cos(k l) must vanish at the walls xi = +-l (round-off only).
    np.testing.assert_allclose(np.cos(k * 0.48), 0.0, atol=1e-14)
    k = TANK_B.wavenumbers
    np.testing.assert_allclose(TANK_B.omega**2, 9.81 * k * np.tanh(k * 0.192), rtol=1e-14)


def test_rigid_masses_of_tanks_a_and_b():
    # docs/theory.md §7.1: about 40 of 184 kg/m (B) and about 1000 of 2000 kg/m (A).
    # At 20 modes: B 40.024, A 1000.161 kg/m.
    assert TANK_B.liquid_mass == pytest.approx(184.32)
    assert abs(TANK_B.rigid_mass - 40.0) < 2.0
    assert abs(TANK_A.rigid_mass - 1000.0) < 50.0


@pytest.mark.parametrize("tank", [TANK_A, TANK_B], ids=["A", "B"])
def test_modal_series_converges_to_the_impulsive_mass(tank):
    # m_n ~ 8 m_liq L / (pi^3 d (2n-1)^3) for large n, so the tail beyond N modes is below
    # 8 m_liq L / (pi^3 d) / (16 N^2 - ...); bound it by that with 4 N^2 (coarse, safe).
    def tail(n):
        return modal_tail(tank.liquid_mass, tank.length, tank.depth, n)

    # (m0 = m_liq - sum m_n by definition: the check is of the modal masses' sum against
    # the impulsive potential's series, written independently.)
    exact = impulsive_mass(tank.length, tank.depth, tank.rho)  # B: 39.9867, A: 1000.0000 kg/m
    assert 0 < tank.rigid_mass - exact < tail(20)
    m0 = rigid_mass(tank.liquid_mass, tank.length, tank.depth, n_modes=4000)
    assert abs(m0 - exact) < tail(4000)


def test_modal_masses_agree_with_the_potential_flow_force():
    # (L4) must equal rho w_n omega_n^2 c_n / g, which makes the EMM force equal (L7)
    # under (L9); two independently written formulas, equal to round-off.
    for tank in (TANK_A, TANK_B):
        from_flow = tank.rho * tank.first_moments * tank.surface_gains
        np.testing.assert_allclose(tank.modal_masses, from_flow, rtol=1e-13)


def test_surface_coefficients_are_the_sine_series_of_xi():
    # (L3) on [-l, l]: the series of xi converges like 1/N in the interior; with 4000
    # modes and |xi| <= 0.8 l the pointwise error is below 1e-3 l.
    tank = LinearTank(0.96, 0.192, n_modes=4000)
    xi = np.linspace(-0.8, 0.8, 33) * tank.half_length
    series = np.sin(np.outer(xi, tank.wavenumbers)) @ tank.surface_coefficients
    np.testing.assert_allclose(series, xi, atol=1e-3 * tank.half_length)


# ---------------------------------------------------------------- prescribed sway


def test_quasi_static_acceleration_tilts_the_surface_and_loads_the_tank():
    # s'' ramps to a0 as a Gaussian-smoothed step (width 1.5 s, centred at 9 s): the
    # modes are left ringing with relative amplitude ~exp(-(omega_1 1.5 s)^2 / 2) ~ 1e-9,
    # and the ramp starts at 1e-9 a0. At t = 18 s eta = -(a0/g) xi, but for the
    # truncation of the series of xi (L3), largest at the walls: there the N-mode sum
    # falls short of l by (8 l / pi^2) sum_{n>N} (2n-1)^-2, which the integral test
    # brackets between (8 l / pi^2) / (2 (2N + 1)) and (8 l / pi^2) / (2 (2N - 1)).
    # The force tends to -m_liq a0 whatever the truncation; the ringing sets 1e-6.
    a0, width, centre = 0.5, 1.5, 9.0
    erf = np.vectorize(math.erf)
    accel = lambda t: 0.5 * a0 * (1 + erf((np.asarray(t) - centre) / (width * math.sqrt(2))))
    tank, n = TANK_B, TANK_B.n_modes
    result = sway_response(tank, [17.0, 18.0], accel, probe_x=[0.24, 0.72])
    tilt, scale = -a0 / tank.gravity, 8 * tank.half_length / np.pi**2
    shortfall = (result.eta_left[-1] - tilt * -tank.half_length) / tilt  # = tail of the series
    assert scale / (2 * (2 * n + 1)) < shortfall < scale / (2 * (2 * n - 1))
    assert result.eta_right[-1] == pytest.approx(-result.eta_left[-1], rel=1e-12)
    probes = tilt * np.array([-0.24, 0.24])  # xi = -l/2, +l/2
    np.testing.assert_allclose(result.eta_probe[-1], probes, atol=abs(tilt) * shortfall)
    np.testing.assert_allclose(result.force_x, -tank.liquid_mass * a0, rtol=1e-6)
    np.testing.assert_allclose(result.force_y, -tank.liquid_mass * 9.81, rtol=1e-15)


def test_case_a_closed_form_matches_the_ode():
    # case A: s0 = 2 mm, Omega = 0.8 Omega0, 2 s.
    s0, freq = 0.002, 0.8 * TANK_A.omega[0]
    t = np.linspace(0.0, 2.0, 201)
    closed = sway_one_minus_cos(TANK_A, t, s0, freq, probe_x=[0.5])
    ode = sway_response(TANK_A, t, lambda time: s0 * freq**2 * np.cos(freq * time), probe_x=[0.5])
    for name in ("amplitudes", "eta_left", "eta_right", "eta_probe", "force_x"):
        assert relative_error(getattr(ode, name), getattr(closed, name)) < ODE_MATCH, name
    np.testing.assert_allclose(closed.eta_left, -closed.eta_right, rtol=1e-14)  # antisymmetry


def test_case_b_closed_form_matches_the_ode():
    # case B: D = 5 mm, omega = 4.387 rad/s near omega_1 = 4.228, 15 s.
    amplitude, freq = 0.005, 4.387
    t = np.linspace(0.0, 15.0, 751)
    closed = sway_sine(TANK_B, t, amplitude, freq)
    ode = sway_response(TANK_B, t, lambda time: -amplitude * freq**2 * np.sin(freq * time))
    for name in ("amplitudes", "eta_left", "force_x"):
        assert relative_error(getattr(ode, name), getattr(closed, name)) < ODE_MATCH, name
    # The beat near resonance: the wave at the left wall reaches several cm.
    assert 0.02 < np.max(np.abs(closed.eta_left)) < 0.2


def test_resonant_forcing_is_exact_and_grows_linearly():
    # freq = omega_1 exactly: the closed form's secular term must still match the ODE.
    tank = LinearTank(0.96, 0.192, n_modes=5)
    freq, t = float(tank.omega[0]), np.linspace(0.0, 6.0, 121)
    closed = harmonic_sway_response(tank, t, freq, cos_amp=0.03, sin_amp=-0.02)
    ode = sway_response(tank, t, lambda time: 0.03 * np.cos(freq * time) - 0.02 * np.sin(freq * time))
    assert relative_error(ode.amplitudes, closed.amplitudes) < ODE_MATCH
    # textbook resonant solution of mode 1 (secular growth, amplitude ~ t / (2 omega_1))
    w = freq
    secular = 0.03 * t * np.sin(w * t) / (2 * w) - 0.02 * (np.sin(w * t) / w - t * np.cos(w * t)) / (2 * w)
    expected = -tank.surface_gains[0] * secular
    np.testing.assert_allclose(closed.amplitudes[:, 0], expected, rtol=1e-12, atol=1e-17)


def test_scalar_only_forcing_matches_the_closed_form():
    # math.cos accepts scalars only (the forcing is then sampled point by point): the ODE
    # must still give the closed-form harmonic response, to ODE_MATCH.
    tank = LinearTank(2.0, 1.0, n_modes=4)
    t = np.linspace(0.0, 1.0, 11)
    scalar = sway_response(tank, t, lambda time: 0.01 * math.cos(3.0 * time))
    closed = harmonic_sway_response(tank, t, 3.0, cos_amp=0.01)
    for name in ("amplitudes", "force_x"):
        assert relative_error(getattr(scalar, name), getattr(closed, name)) < ODE_MATCH, name


def test_liquid_volume_is_conserved():
    # int_0^L eta dx = 0: trapezoid rule on 2001 points, exact for the odd sine modes
    # up to round-off relative to max|eta| L.
    result = sway_sine(TANK_B, np.linspace(0.0, 15.0, 31), 0.005, 4.387)
    x = np.linspace(0.0, TANK_B.length, 2001)
    volume = np.trapezoid(TANK_B.elevation(result.amplitudes, x), x, axis=1)
    assert np.max(np.abs(volume)) < 1e-12 * np.max(np.abs(result.eta_left)) * TANK_B.length


# --------------------------------------------------------------- coupled EMM (§7 C)

F0, FREQ = 30.0, np.pi  # case C: F = F0 sin(pi t)
T_C = np.linspace(0.0, 10.0, 501)


def push(time):
    return F0 * np.sin(FREQ * time)


@pytest.mark.parametrize("tank_mass", [100.0, 1000.0])
def test_emm_momentum_equals_the_applied_impulse(tank_mass):
    # No other horizontal force acts: (m + m0) v + sum m_n (v + xi_n') = int F dt.
    # Runge-Kutta methods keep linear invariants to round-off, so 1e-8 (the brief's
    # bound) tests the equations (L8), not the integrator's tolerance.
    result = coupled_emm(TANK_B, tank_mass, T_C, push)
    sloshing = (result.vx[:, None] + result.xi_dot) @ result.modal_masses
    momentum = (tank_mass + result.rigid_mass) * result.vx + sloshing
    impulse = F0 * (1 - np.cos(FREQ * T_C)) / FREQ
    assert relative_error(momentum, impulse) < 1e-8
    # The tank's own equation: m x'' = F + slosh force (round-off only).
    np.testing.assert_allclose(tank_mass * result.ax, push(T_C) + result.force_x, atol=1e-12 * F0)


def test_emm_force_agrees_with_the_potential_flow_force():
    # (L9) maps the EMM onto (L5) with s = x; (L7) on those amplitudes must give the
    # EMM's -(m0 x'' + sum m_n (x'' + xi_n'')): round-off apart, 1e-12.
    result = coupled_emm(TANK_B, 100.0, T_C, push)
    amplitude_accels = TANK_B.surface_gains * (-result.ax[:, None] - TANK_B.omega**2 * result.xi)
    from_flow = TANK_B.slosh_force_x(result.ax, amplitude_accels)
    assert relative_error(from_flow, result.force_x) < 1e-12
    np.testing.assert_allclose(result.eta_left, -result.eta_right, rtol=1e-13)


def test_heavy_tank_approaches_the_rigid_model():
    # m = 1e6 kg/m: forced at Omega = pi, mode n moves relative to the tank by
    # b_n = beta_n^2 / (1 - beta_n^2) of the tank's motion (beta_n = Omega / omega_n), so
    # the liquid lends the tank sum m_n b_n less inertia than the fully filled model: a
    # relative velocity difference of sum m_n b_n / m = 1.64e-4, to first order in m_n / m.
    # The free modes started from rest shift the maximum a little (measured 0.992 of the
    # estimate): 3 %. The position, which integrates the oscillating difference over a
    # growing drift, differs by less (measured 0.055 of it).
    heavy = 1e6
    emm = coupled_emm(TANK_B, heavy, T_C, push)
    rigid = rigid_sine_response(heavy + TANK_B.liquid_mass, T_C, F0)
    beta2 = (FREQ / TANK_B.omega) ** 2
    estimate = np.sum(TANK_B.modal_masses * beta2 / (1 - beta2)) / heavy
    assert relative_error(emm.vx, rigid.vx) == pytest.approx(estimate, rel=0.03)
    assert relative_error(emm.x, rigid.x) < estimate


def test_emm_without_modal_masses_is_the_fully_filled_model():
    # m_n = 0: m0 = m_liq and x'' = F / (m + m_liq) exactly; ODE tolerance 1e-10, so 1e-8.
    emm = coupled_emm(TANK_B, 100.0, T_C, push, modal_masses=np.zeros(TANK_B.n_modes))
    closed = rigid_sine_response(100.0 + TANK_B.liquid_mass, T_C, F0)
    general = rigid_response(100.0 + TANK_B.liquid_mass, T_C, push)
    for name in ("x", "vx", "ax"):
        assert relative_error(getattr(emm, name), getattr(closed, name)) < 1e-8, name
        assert relative_error(getattr(general, name), getattr(closed, name)) < 1e-8, name
    np.testing.assert_allclose(emm.force_x, -TANK_B.liquid_mass * closed.ax, atol=1e-12 * F0)


# --------------------------------------------------------------------- misuse


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: LinearTank(length=-1.0, depth=0.2), "length"),
        (lambda: LinearTank(length=1.0, depth=0.0), "depth"),
        (lambda: LinearTank(length=1.0, depth=0.2, rho=float("nan")), "rho"),
        (lambda: LinearTank(length=1.0, depth=0.2, gravity=float("inf")), "gravity"),
        (lambda: LinearTank(length=1.0, depth=0.2, n_modes=0), "n_modes"),
        (lambda: mode_wavenumbers(1.0, 2.5), "n_modes"),
        (lambda: modal_masses(-5.0, 1.0, 0.2), "liquid_mass"),
        (lambda: sway_sine(TANK_B, [0.0, 1.0], 0.005, 0.0), "freq"),
        (lambda: sway_response(TANK_B, [-1.0], np.cos), "t"),
        (lambda: sway_response(TANK_B, [1.0], np.cos, probe_x=[2.0]), "probe_x"),
        (lambda: coupled_emm(TANK_B, 0.0, [1.0], push), "tank_mass"),
        (lambda: coupled_emm(TANK_B, 1.0, [1.0], push, modal_masses=[1.0]), "modal_masses"),
        (lambda: rigid_sine_response(100.0, [1.0], float("nan")), "force_amplitude"),
    ],
)
def test_bad_input_is_rejected_by_name(call, name):
    with pytest.raises(ParameterError, match=name):
        call()
