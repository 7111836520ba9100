"""The monolithic coupled solver on paper case C (docs/theory.md §5.2, §9), reduced to dx = 32 mm
(30 x 6 particles in tank B); full runs in benchmarks/validate_coupled.py."""

import math

import numpy as np
import pytest

from slosh_fmu.liquid.modal import pendulum_frequencies, pitch_emm
from slosh_fmu.scene.loader import load_scene
from slosh_fmu.simulation.energy import EnergyLedger
from slosh_fmu.simulation.monolithic import MonolithicSolver, simulate_coupled
from slosh_fmu.theory.pendulum import pendulum_modes_for
from slosh_fmu.theory.references import coupled_references

DX = 0.032


def _run(name, duration):
    scene = load_scene(name).replace(sph={"dx": DX})
    r = simulate_coupled(scene, duration=duration)
    assert r.success, r.message
    refs = coupled_references(scene, r.table["time"], r.liquid_mass)
    return scene, r, refs


@pytest.fixture(scope="module")
def runs():
    return {"30N-1000kg": _run("paper-c-30N-1000kg", 10.0),
            "30N-100kg": _run("paper-c-30N-100kg", 3.5),
            "500N-100kg": _run("paper-c-500N-100kg", 3.5)}


@pytest.mark.parametrize("case", ["30N-1000kg", "30N-100kg", "500N-100kg"])
def test_total_momentum_equals_the_applied_impulse(runs, case):
    scene, r, _ = runs[case]
    T = r.table
    # Kick-drift-kick with the tank kicked by the same slosh load as the liquid, the guard
    # impulse returned to the tank: the discrete momentum balance holds to round-off
    # against the trapezoidal impulse sum dt/2 (F(t_n) + F(t_n+1)): ~N eps = 2e-12 over
    # the 17,000 steps of 10 s (measured 1e-14) ...
    scale = np.max(np.abs(T["applied_impulse"]))
    assert np.max(np.abs(T["total_px"] - T["applied_impulse"])) < 1e-11 * scale
    # ... which is F0 (1 - cos pi t) / pi to the trapezoidal rule's error, at most
    # sum dt_k^3 / 12 max |F''| <= F0 pi^2 dt_max^2 t / 12 for any steps dt_k <= dt_max, the
    # acoustic step cfl h / c0 (0.2 x 1.3 dx / 13.7 m/s; the force condition and the
    # landing on samples only shorten it). Measured 5.5e-6 N s (30 N) against 3.4e-5 at
    # 3.5 s: with constant steps the error would be (dt^2 / 12) F0 pi (cos pi t - 1).
    F0 = scene.body.push_amplitude
    exact = F0 * (1 - np.cos(np.pi * T["time"])) / np.pi
    dt = 0.2 * 1.3 * DX / 13.7
    assert np.max(np.abs(T["total_px"] - exact)) < F0 * np.pi**2 * dt**2 * T["time"][-1] / 12


def test_small_amplitude_matches_the_linear_mechanical_model(runs):
    scene, r, refs = runs["30N-1000kg"]
    T = r.table
    # the part that sloshing adds (the frozen model alone gets v within 1 %)
    dv_sph = T["vx"] - refs["vx_rigid"]
    dv_lin = refs["vx_linear"] - refs["vx_rigid"]
    dx_sph = T["x"] - refs["x_rigid"]
    dx_lin = refs["x_linear"] - refs["x_rigid"]
    # over 10 s: the SPH sloshing contribution follows the linear model in phase and
    # amplitude. Regression guard, the scene as shipped (the default scheme, the moving
    # tank's c0 = 44.3 m/s, theory.md eq. (78)) at 6 layers: measured correlations 0.940
    # (v) and 0.961 (x), amplitudes -9.3 % (v) and -8.4 % (x). The gap is the sound speed's:
    # the same default at c0 = 13.7 m/s gives 0.975 and 0.984, -7.7 % and -5.6 % (at c0 =
    # 25 m/s 0.953 and 0.970), and it closes with dx (24 mm, c0 = 44.3 m/s: 0.962 and
    # 0.975); the paper's settings, 0.987 and 0.992 at c0 = 13.7 m/s, blow up at 44.3 m/s.
    # So correlation 0.93; the forced modal response 1/(1 - (pi/omega_1)^2) moves by 2.5 %
    # per 1 % of omega_1 (pi/omega_1 = 0.74), so 12 % fails an SPH frequency error of 5 %
    assert np.corrcoef(dv_sph, dv_lin)[0, 1] > 0.93
    assert np.corrcoef(dx_sph, dx_lin)[0, 1] > 0.93
    assert np.max(np.abs(dv_sph)) == pytest.approx(np.max(np.abs(dv_lin)), rel=0.12)
    assert np.max(np.abs(dx_sph)) == pytest.approx(np.max(np.abs(dx_lin)), rel=0.12)


def _metrics(run):
    scene, r, refs = run
    v, vr = r.table["vx"], refs["vx_rigid"]
    return {"abs_diff": np.max(np.abs(v - vr)),
            "rel_diff": np.max(np.abs(v - vr)) / np.max(np.abs(vr)),
            "rel_diff_linear": np.max(np.abs(refs["vx_linear"] - vr)) / np.max(np.abs(vr)),
            "amp": np.ptp(v[r.table["time"] >= 2.0]), "amp_rigid": np.ptp(vr[r.table["time"] >= 2.0])}


def test_paper_findings(runs):
    m = {k: _metrics(v) for k, v in runs.items()}
    print({k: {n: round(float(x), 5) for n, x in d.items()} for k, d in m.items()})
    # sloshing lowers the velocity's oscillation amplitude below the rigid model's
    for k in m:
        assert m[k]["amp"] < m[k]["amp_rigid"], k
    # the absolute difference grows as the tank mass falls and as F0 rises
    assert m["30N-100kg"]["abs_diff"] > m["30N-1000kg"]["abs_diff"]
    assert m["500N-100kg"]["abs_diff"] > m["30N-100kg"]["abs_diff"]
    # at 30 N the relative difference is the linear model's (about 35 % for tank B) ...
    # (regression guard: measured 32.43 % against 34.75 %, -6.7 %, with the default at
    # c0 = 44.3 m/s, as above; the paper's settings at 13.7 m/s gave 0.1 %; 10 % fails an
    # SPH frequency error of 4 %, by the forced response's 2.5 % per 1 % as above)
    assert m["30N-100kg"]["rel_diff"] == pytest.approx(m["30N-100kg"]["rel_diff_linear"], rel=0.10)
    # ... at 500 N the nonlinear liquid departs from it by more than at 30 N (measured
    # 14.2 % against 6.7 %; the paper's settings at c0 = 13.7 m/s: 13 % against 0.1 %)
    dep30 = abs(m["30N-100kg"]["rel_diff"] / m["30N-100kg"]["rel_diff_linear"] - 1)
    dep500 = abs(m["500N-100kg"]["rel_diff"] / m["500N-100kg"]["rel_diff_linear"] - 1)
    assert dep500 > dep30 and dep500 > 0.05


def test_prismatic_constraint_holds(runs):
    for scene, r, _ in runs.values():
        assert np.max(np.abs(r.table["y"])) < 1e-12
        assert np.max(np.abs(r.table["phi"])) < 1e-12


def _upward_zero_crossings(t, phi):
    return [t[i] - phi[i] * (t[i + 1] - t[i]) / (phi[i + 1] - phi[i])
            for i in range(len(t) - 1) if phi[i] < 0.0 <= phi[i + 1]]


@pytest.fixture(scope="module")
def pendulum_run():
    """The pendulum scene at dx = 20 mm for 4.5 s (two swings), stepped by the energy
    ledger, sampled every 10 ms."""
    scene = load_scene("pendulum").replace(sph={"dx": 0.02})
    mono = MonolithicSolver.from_scene(scene)
    ledger = EnergyLedger(mono)
    t, phi, radius = [], [], []
    b = scene.body
    for k in range(1, 451):
        ledger.advance_to(0.01 * k)
        ledger.sample()
        q = mono.state.q
        t.append(mono.time)
        phi.append(q[2])
        radius.append(math.hypot(q[0] - b.pivot_x, q[1] - b.pivot_y))
    return scene, mono, ledger, np.array(t), np.array(phi), np.array(radius)


def test_pendulum_period_matches_the_coupled_linear_modal_estimate(pendulum_run):
    # A tank hanging 1 m below a pivot, swinging 0.034 rad at 2.97 rad/s, below the
    # liquid's omega_1 = 7.98 rad/s. Two independent linear references: the multimodal
    # potential flow with the Stokes-Joukowski potential (slosh_fmu.theory.pendulum) and
    # the pitch equivalent mechanical model (slosh_fmu.liquid.modal, masses at heights that
    # include the bottom pressure); they agree to 1e-7. Both lie between the frozen-liquid periods
    # without and with the liquid's rigid pitch inertia (0.47 % apart).
    scene, mono, _, t, phi, _ = pendulum_run
    ml = mono.liquid.liquid_mass()
    ref = pendulum_modes_for(scene, liquid_mass=ml)
    b = scene.body
    w_emm = pendulum_frequencies(pitch_emm(scene.tank, scene.liquid, n_modes=10), b.mass,
                                 b.inertia, b.pivot_y, scene.liquid.gravity)[0]
    # (the EMM takes rho from the scene, the SPH liquid is 0.5 % heavier from its
    # compression: compare the two references at the same density)
    w_pot = pendulum_modes_for(scene).omega[0]
    assert w_emm == pytest.approx(w_pot, rel=1e-7)
    lo, hi = 2 * math.pi / ref.omega_frozen_translating, 2 * math.pi / ref.omega_frozen_rigid
    assert lo < ref.period < hi
    up = _upward_zero_crossings(t, phi)
    assert len(up) >= 2, up
    period = up[1] - up[0]
    print(f"pendulum period SPH {period:.5f} s, linear modal {ref.period:.5f} s, "
          f"frozen bounds {lo:.5f}-{hi:.5f} s")
    # within 0.1 %: a third of the modal value's distance to the lower frozen bound
    # (0.31 %), well above the period's measurement error here (zero crossings of 10 ms
    # samples: 1e-5; finite amplitude theta0^2/16 = 7e-5); measured -0.064 %
    assert period == pytest.approx(ref.period, rel=1e-3)


def test_pendulum_energy_budget_closes(pendulum_run):
    # XSPH off, inviscid: E = T + V of tank and liquid + the liquid's compression energy
    # changes only by the work of the terms that are not conservative pairs (the mirror
    # ghosts' hydrostatic pressure and clipping; slosh_fmu.simulation.energy, E1-E3).
    _, mono, ledger, *_ = pendulum_run
    T = ledger.table()
    swing = np.max(T["tank_kinetic"] + T["liquid_kinetic"])
    # The budget closes to the time integration's error, at least second order in dt:
    # measured 1.7e-3 of the swing energy, 1.5e-4 at dt / 2 (cfl 0.1), whose energy change
    # stays 6.7 %: that is the work below, not the integration. Regression guard 3e-3.
    assert np.max(np.abs(T["residual"])) < 3e-3 * swing
    # The work itself has no order in dx to bound it (2.0 % at 14 mm, 6.6 % here at 20 mm,
    # 87 % at 10 mm, where the inviscid liquid's spurious flow grows:
    # benchmarks/validate_coupled.py; 0.2 % with wall_pressure = field: test_wall_field).
    # Regression guard: measured 6.6 % over the 4.5 s; 8 % fails a growth of a fifth.
    assert np.max(np.abs(T["energy_change"])) < 0.08 * swing
    # wall-guard reflections: measured 3 (each one an impulse the ledger books); 5
    assert ledger.guards <= 5


def test_pendulum_constraint_holds(pendulum_run):
    # the projection keeps the tank's centre of mass 1 m from the pivot to round-off
    *_, radius = pendulum_run
    assert np.max(np.abs(radius - 1.0)) < 1e-10


def test_light_tank_is_stable_with_the_tank_wall_step_limit():
    # Tank A's liquid (2000 kg/m) in a 10 kg/m tank pushed by 500 N, dx = 0.1 m. The tank
    # rattles against the wall layer at omega_w = sqrt(k_w / m) ~ 1400 rad/s; at the
    # liquid's own step (omega_w dt = 1.2) the explicit exchange diverges within 0.2 s;
    # with omega_w dt <= 0.25 it runs, and the total momentum still equals the impulse.
    # (Measured: omega_w dt = 1.16, the density check at t = 0.16 s.)
    scene = load_scene("paper-c-heavy-500N-1000kg").replace(sph={"dx": 0.1}, body={"mass": 10.0})
    off = simulate_coupled(scene, duration=0.5,
                           solver=MonolithicSolver.from_scene(scene, tank_step_factor=0.0))
    assert not off.success and "rho" in off.message
    mono = MonolithicSolver.from_scene(scene)
    assert mono.tank_wall_omega * mono.liquid.stable_dt() > 1.0
    on = simulate_coupled(scene, duration=1.5, solver=mono)
    assert on.success, on.message
    T = on.table
    assert np.max(np.abs(T["total_px"] - T["applied_impulse"])) < 1e-11 * np.max(np.abs(T["applied_impulse"]))
    # and the physics is the linear mechanical model's (0.25 m/s^2: small amplitude): the
    # part that sloshing adds to the velocity, half of the rigid model's velocity for so
    # light a tank, follows it in phase and amplitude. Regression guard: measured
    # correlation 0.999 and amplitude +4.0 % with 10 x 10 particles; 0.99 and 10 %.
    refs = coupled_references(scene, T["time"], on.liquid_mass)
    dv_sph, dv_lin = T["vx"] - refs["vx_rigid"], refs["vx_linear"] - refs["vx_rigid"]
    assert np.corrcoef(dv_sph, dv_lin)[0, 1] > 0.99
    assert np.max(np.abs(dv_sph)) == pytest.approx(np.max(np.abs(dv_lin)), rel=0.10)


def test_light_tank_without_the_step_limit_is_wrong_before_it_diverges():
    # Tank B's liquid (184 kg/m) in a 1.84 kg/m tank (m_liq / m = 100) pushed by 30 N,
    # dx = 48 mm, 0.5 s: small amplitude, so the linear mechanical model is the reference.
    # At the liquid's own step (omega_w dt = 0.95, omega_w the tank-wall mode) the run
    # passes every health check but the tank-wall mode corrupts the exchange: the tank's
    # velocity is off the linear model's by 0.90 of its amplitude (measured; asserted:
    # more than half of it, ten times the limited run's tolerance). With the limit
    # omega_w dt <= 0.25 it is within 5 % (regression guard: measured 4.2 % with 20 x 4
    # particles; the SPH liquid at 4 layers against the linear model).
    scene = load_scene("paper-c-500N-100kg").replace(
        sph={"dx": 0.048}, body={"mass": 1.843, "push_amplitude": 30.0})
    errors = {}
    for factor in (0.0, 0.25):
        solver = MonolithicSolver.from_scene(scene, tank_step_factor=factor)
        if factor == 0.0:
            assert solver.tank_wall_omega * solver.liquid.stable_dt() > 0.5
        r = simulate_coupled(scene, duration=0.5, solver=solver)
        assert r.success, r.message
        v_lin = coupled_references(scene, r.table["time"], r.liquid_mass)["vx_linear"]
        errors[factor] = np.max(np.abs(r.table["vx"] - v_lin)) / np.max(np.abs(v_lin))
    assert errors[0.25] < 0.05, errors
    assert errors[0.0] > 0.5, errors
