"""The fidelity ladder: slosh_fmu/liquid/frozen.py, modal.py, auto.py and the slosh
FMU's ``fidelity`` parameter.

References: the SPH particle sums (d'Alembert, docs/theory.md §4.1), classical closed forms
(Lamb's Stokes-Joukowski inertia of a square, Housner's modal heights, the naval
architects' free-surface moment rho g L^3 phi / 12), theory/linear.py's independent modal
solutions (solve_ivp / closed forms, coupled EMM), the impulsive potential's series and the
multimodal potential flow of theory/pendulum.py, and SPH runs at coarse dx.
"""

import math

import numpy as np
import pytest
from potential_flow import impulsive_mass, modal_tail
from shared_fmus import shared_fmu_dir  # noqa: F401  (the fixture fmu_dir)

from slosh_fmu.cosim.in_process import run_coupled, scene_models
from slosh_fmu.fmi.parameters import slosh_setup
from slosh_fmu.fmi.variables import SLOSH_TANK_VARIABLES, start_values
from slosh_fmu.liquid.auto import AutoSloshModel
from slosh_fmu.liquid.contract import held
from slosh_fmu.liquid.frozen import RigidLiquid, rigid_load
from slosh_fmu.liquid.modal import (
    ModalLiquid,
    pendulum_frequencies,
    pitch_emm,
    rotation_potential,
    stokes_joukowski_inertia,
)
from slosh_fmu.liquid.registry import make_slosh_model
from slosh_fmu.mechanics.frame import Kinematics
from slosh_fmu.scene.derive import sph_config
from slosh_fmu.scene.loader import load_scene
from slosh_fmu.scene.model import Liquid, SPHSettings, Tank
from slosh_fmu.sph.solver import SPHSolver, hydrostatic_lattice
from slosh_fmu.theory.linear import LinearTank, sway_one_minus_cos
from slosh_fmu.theory.pendulum import pendulum_modes_for

G = 9.81
TANK_B, LIQ_B = Tank(0.96, 1.0), Liquid(0.192)
OMEGA1_B = math.sqrt(G * math.pi / 0.96 * math.tanh(math.pi * 0.192 / 0.96))


def model(fidelity, kin0=Kinematics(), **params):
    vals = dict(start_values(SLOSH_TANK_VARIABLES), fidelity=fidelity, **params)
    return make_slosh_model(slosh_setup(vals), kin0, 0.0)


def prescribed(m, kin_of, H, n_steps, names=("slosh_Fx", "slosh_Mz", "eta_left")):
    """Drive a SloshModel through kin_of(t) (position and velocity at t, the mean
    acceleration over the step held, as the masters give it); outputs at t_1..t_n. The
    kinematics are floats, as a master's are: an int among them would type the pair loop's
    parameters anew, and numba would compile the whole loop again for it."""
    rows = []
    for n in range(n_steps):
        t = n * H
        k0, k1 = kin_of(t), kin_of(t + H)
        acc = [(b - a) / H for a, b in zip(k0[3:6], k1[3:6])]
        out = m.advance(t, H, Kinematics(*k0[:6], *acc))
        assert out.ok, out.message
        o = m.outputs()
        rows.append([o[n] for n in names])
    return np.array(rows)


# --------------------------------------------------------------------------------------
# frozen
# --------------------------------------------------------------------------------------
def test_frozen_load_is_the_dalembert_sum_over_rigid_particles():
    # SPH particles with no relative motion are a rigid body: SPHSolver's per-particle
    # d'Alembert sums (eqs. 13-15) must equal Newton-Euler of their mass, centre and inertia
    tank = Tank(0.96, 1.0, cm_x=0.3, cm_y=0.62)
    cfg = sph_config(tank, LIQ_B, SPHSettings.from_dict({"dx": 0.032}))
    kin = Kinematics(0.1, -0.2, 0.3, 0.4, -0.5, 0.7, 1.3, -0.4, 2.1)
    s = SPHSolver(cfg, kinematics=kin)
    s.ax[:] = 0.0
    s.ay[:] = 0.0
    body = RigidLiquid.from_particles(s.state.x, s.state.y, s.state.m, tank.cm_x, tank.cm_y)
    sph, rigid = np.array(s.slosh_load()), np.array(rigid_load(body, kin, G))
    assert np.max(np.abs(sph - rigid)) < 1e-11 * body.mass * (G + 3.0)


def test_frozen_geometry_is_the_continuum_of_the_lattice():
    # cell-centred lattice of equal masses: same mass and centre, and I_G short of the
    # continuum by exactly m (dx^2 + dy^2) / 12 (midpoint rule for x^2 over each cell)
    cfg = sph_config(TANK_B, LIQ_B, SPHSettings.from_dict({"dx": 0.032}))
    lat = hydrostatic_lattice(cfg)
    m = np.full(lat.n, 1000.0 * cfg.dx_x * cfg.dx_y)
    p = RigidLiquid.from_particles(lat.x, lat.y, m, 0.48, 0.5)
    g = RigidLiquid.from_geometry(0.96, 0.192, 0.48, 0.5, 1000.0)
    assert p.mass == pytest.approx(g.mass, rel=1e-12)
    assert (p.gx, p.gy) == pytest.approx((g.gx, g.gy), abs=1e-12)
    assert p.inertia + g.mass * (cfg.dx_x**2 + cfg.dx_y**2) / 12 == pytest.approx(g.inertia, rel=1e-12)


def test_frozen_matches_sph_at_rest():
    # the still SPH lattice's load (ghost forces) is its weight and the weight's moment;
    # the weight differs from rho L d by the lattice's compression (mean g d / (2 c0^2),
    # 0.5 %) and the SPH wall sum by its discretisation (measured 0.3 %): 1 % margin
    m = model("sph", dx=0.032, cm_x=0.3)
    f = model("frozen", cm_x=0.3)
    sph, fro = m.outputs(), f.outputs()
    w = 1000.0 * 0.96 * 0.192 * G
    assert abs(sph["slosh_Fx"]) < 1e-3 * w
    assert sph["slosh_Fy"] == pytest.approx(fro["slosh_Fy"], rel=0.01)
    assert sph["slosh_Mz"] == pytest.approx(fro["slosh_Mz"], rel=0.01)
    assert fro["slosh_Fy"] == pytest.approx(-w, rel=1e-12)
    assert fro["slosh_Mz"] == pytest.approx(-w * 0.18, rel=1e-12)   # weight 0.18 m right of C


# --------------------------------------------------------------------------------------
# modal: the pitch potential and the EMM against classical results
# --------------------------------------------------------------------------------------
def test_rotation_potential_meets_its_boundary_conditions():
    L, d, e = 0.96, 0.192, 1e-6
    l = 0.5 * L
    for z in (-0.15, -0.05):      # side wall: dPsi/dxi = -z
        _, px, _ = rotation_potential(L, d, l - 1e-9, z)
        assert px == pytest.approx(-z, abs=2e-4 * d)
    for xi in (-0.3, 0.1, 0.4):   # floor and still surface: dPsi/dz = xi
        for z in (-d, 0.0):
            _, _, pz = rotation_potential(L, d, xi, z)
            assert pz == pytest.approx(xi, abs=1e-9)
    # the gradient is that of Psi (finite differences inside)
    p0, px, pz = rotation_potential(L, d, 0.2, -0.1)
    assert (rotation_potential(L, d, 0.2 + e, -0.1)[0] - p0) / e == pytest.approx(px, rel=1e-5)
    assert (rotation_potential(L, d, 0.2, -0.1 + e)[0] - p0) / e == pytest.approx(pz, rel=1e-5)


def test_irrotational_inertia_of_a_square_is_lambs():
    # Lamb, Hydrodynamics §72: a square's liquid has 0.1565 of its solid inertia
    a = 1.0
    assert stokes_joukowski_inertia(a, a, 1.0) / (a**4 / 6) == pytest.approx(0.1565, abs=1e-4)


def test_modal_heights_give_housners_moment_arm():
    # the EMM moment of mode n about the floor: m_n q'' at y_n plus gravity on the shifted
    # mass, m_n g q_n = -(g / omega_n^2) x modal force: the arm y_n + g / omega_n^2 is
    # Housner's height with the base pressure, d [1 - (cosh kd - 2) / (kd sinh kd)]
    e = pitch_emm(TANK_B, LIQ_B, 5)
    kd = e.wavenumbers * 0.192
    housner = 0.192 * (1 - (np.cosh(kd) - 2) / (kd * np.sinh(kd)))
    assert e.modal_heights_from_bottom + G / e.omega**2 == pytest.approx(housner, rel=1e-12)
    # The rigid part is what the modes leave (m0 = m - sum m_n, its height and inertia
    # chosen to keep the liquid's first moment and irrotational inertia, (M3)-(M4)): check
    # m0 against the impulsive potential's own series in vertical modes, which the modal
    # masses do not enter (0 < m0 - exact < the 5 modes' tail), and the heights and the
    # inertia where they act: the pendulum's frequencies against the multimodal potential
    # flow (test_pendulum_emm_matches_the_multimodal_potential_flow).
    exact = impulsive_mass(0.96, 0.192)
    assert 0 < e.rigid_mass - exact < modal_tail(184.32, 0.96, 0.192, 5)


def test_pendulum_emm_matches_the_multimodal_potential_flow():
    # the pendulum scene: the EMM on a pivot (pitch_emm + pendulum_frequencies) and the
    # multimodal potential flow with the Stokes-Joukowski potential (theory.pendulum, its
    # own mass and stiffness matrices, 40 modes): two formulations of the same linear
    # problem. Measured 4e-9 (swing) and 6e-6 (first sloshing mode) at 10 EMM modes, 3e-9
    # and 6e-7 at 20: the difference is the EMM's truncation; bounds 1e-7 and 1e-5.
    sc = load_scene("pendulum")
    b = sc.body
    w_emm = pendulum_frequencies(pitch_emm(sc.tank, sc.liquid, n_modes=10), b.mass, b.inertia,
                                 b.pivot_y, sc.liquid.gravity)
    w_pot = pendulum_modes_for(sc).omega
    assert w_emm[0] == pytest.approx(w_pot[0], rel=1e-7)
    assert w_emm[1] == pytest.approx(w_pot[1], rel=1e-5)


def test_linear_model_matches_the_closed_form_sway_of_case_a():
    # case A's motion, the same 20 modes as linear.sway_one_minus_cos (Duhamel closed
    # form): exact integration but the step's mean acceleration held, an O((Omega H)^2/24)
    # relative error (1e-4 at H = 0.01 s; measured 7.5e-5): 5e-4 of the amplitudes
    s0, W, H = 0.002, 0.8 * 3.7594, 0.01
    m = model("linear", tank_length=2.0, tank_height=2.0, fill_depth=1.0, cm_x=1.0, cm_y=1.0,
              probe_x=0.5, n_modes=20)
    kin = lambda t: (s0 * (1 - math.cos(W * t)), 0.0, 0.0, s0 * W * math.sin(W * t), 0.0, 0.0)  # noqa: E731
    rows = prescribed(m, kin, H, 200, ("eta_left", "slosh_Fx", "slosh_Fy"))
    t = H * np.arange(1, 201)
    ref = sway_one_minus_cos(LinearTank(2.0, 1.0, n_modes=20), t, s0, W)
    assert np.max(np.abs(rows[:, 0] - ref.eta_left)) < 5e-4 * np.max(np.abs(ref.eta_left))
    # the load at t_n sees the held mean acceleration of the step before, half a step
    # late: its impulsive part m0 a is off by m0 a' H / 2, (m0 / m_liq)(Omega H / 2) =
    # 0.75 % of the inertial force (m0 = m_liq / 2 for tank A; measured 0.48 %): 2 %
    assert np.max(np.abs(rows[:, 1] - ref.force_x)) < 0.02 * np.max(np.abs(ref.force_x))
    assert np.all(rows[:, 2] == pytest.approx(-2000.0 * G, rel=1e-12))


def test_frozen_and_linear_agree_at_low_frequency_in_translation():
    # a = A (1 - cos W t), W = omega_1 / 10: the modes add sum m_n (W/omega_n)^2 /
    # (1 - (W/omega_n)^2) A forced and as much again free (from rest): that bound
    W, A, H = 0.1 * OMEGA1_B, 0.5, 0.05       # exact modal integration: H may be long
    kin = lambda t: (0.0, 0.0, 0.0, A * (t - math.sin(W * t) / W), 0.0, 0.0)  # noqa: E731
    n = int(2 * 2 * math.pi / W / H)
    lin = prescribed(model("linear"), kin, H, n, ("slosh_Fx", "slosh_Fy", "eta_left"))
    fro = prescribed(model("frozen"), kin, H, n, ("slosh_Fx", "slosh_Fy", "eta_left"))
    e = pitch_emm(TANK_B, LIQ_B, 10)
    r2 = (W / e.omega) ** 2
    bound = 2 * np.sum(e.modal_masses * r2 / (1 - r2)) * 2 * A
    diff = np.max(np.abs(lin[:, 0] - fro[:, 0]))
    assert diff < bound
    assert diff < 0.01 * np.max(np.abs(fro[:, 0]))           # 1 % of the inertial force
    assert np.all(lin[:, 1] == pytest.approx(fro[:, 1], rel=1e-12))
    # the surface tilts quasi-statically: eta_left = a l / g to (W/omega_1)^2
    a = A * (1 - np.cos(W * H * np.arange(1, n + 1)))
    assert np.max(np.abs(lin[:, 2] - a * 0.48 / G)) < 0.05 * 2 * A * 0.48 / G


def test_frozen_and_linear_differ_in_pitch_by_the_free_surface_moment():
    # slow pitch about C, phi = phi0 (1 - cos W t), W = omega_1 / 10: the linear liquid's
    # surface stays level, its weight shifts by I_wp phi / A (i = L^3/12 per unit width),
    # giving the tank +rho g L^3 sin(phi) / 12 more torque than the frozen liquid (the
    # free-surface moment); the irrotational inertia J_C < I_C adds alpha (I_C - J_C).
    # Both to (W / omega_1)^2 = 1 %: 3 % of the largest predicted difference.
    W, p0, H = 0.1 * OMEGA1_B, 0.02, 0.05
    kin = lambda t: (0.0, 0.0, p0 * (1 - math.cos(W * t)), 0.0, 0.0, p0 * W * math.sin(W * t))  # noqa: E731
    n = int(2 * math.pi / W / H)
    lin = prescribed(model("linear", n_modes=20), kin, H, n, ("slosh_Mz",))
    fro = prescribed(model("frozen"), kin, H, n, ("slosh_Mz",))
    e = pitch_emm(TANK_B, LIQ_B, 20)
    t = H * np.arange(1, n + 1)
    phi = p0 * (1 - np.cos(W * t))
    alpha = p0 * W * (np.sin(W * t) - np.sin(W * (t - H))) / H    # held: the step's mean
    i_c = e.solid_inertia + 184.32 * e.gy**2
    j_c = e.irrotational_inertia + 184.32 * e.gy**2
    predicted = 1000.0 * G * 0.96**3 * np.sin(phi) / 12 + alpha * (i_c - j_c)
    diff = lin[:, 0] - fro[:, 0]
    assert np.max(np.abs(diff - predicted)) < 0.03 * np.max(np.abs(predicted))
    print(f"pitch: free-surface moment up to {np.max(np.abs(predicted)):.2f} N m/m, "
          f"I_C - J_C = {i_c - j_c:.3f} kg m^2/m ({(i_c - j_c) / i_c:.0%} of I_C)")


def test_mean_load_is_the_impulse_of_the_load():
    # held kinematics with rotation: slosh_*_mean * H = the integral of the instantaneous
    # load (the EMM's, evaluated on a fine trapezoidal grid), force from the momentum
    e = pitch_emm(TANK_B, LIQ_B, 10)
    liq = ModalLiquid(e, G)
    liq.q[:] = 0.003 * np.arange(1, 11) ** -2.0
    liq.qd[:] = -0.01
    kin, H = Kinematics(0.0, 0.0, 0.1, 0.2, 0.0, 0.5, 1.0, -0.3, 2.0), 0.02
    ts = np.linspace(0.0, H, 4001)
    q, qd, qdd = liq.solution(kin, H, held, ts)
    loads = np.array(liq.load(held(kin, ts), q, qd, qdd))
    integral = np.sum(0.5 * (loads[:, 1:] + loads[:, :-1]) * np.diff(ts), axis=1) / H
    mean = np.array(liq.step(kin, H, held))
    assert mean == pytest.approx(integral, rel=1e-6, abs=1e-9)


def test_get_and_set_state_are_bit_identical():
    kin = Kinematics(0.0, 0.0, 0.05, 0.1, 0.0, 0.2, 2.0, 0.0, 0.5)
    for fid in ("frozen", "linear", "auto"):
        m = model(fid, dx=0.048, auto_wall_fraction=1e-4)
        m.advance(0.0, 0.01, kin)
        saved = m.get_state()
        m.advance(0.01, 0.01, kin)
        first = m.outputs()
        m.advance(0.02, 0.01, kin._replace(ax=-5.0))
        m.set_state(saved)
        m.advance(0.01, 0.01, kin)
        assert m.outputs() == first, fid
    assert isinstance(m, AutoSloshModel) and m.switch is not None   # the last one on SPH


def test_pendulum_frequency_lies_within_the_frozen_bounds():
    # the pendulum scene (tank 0.4 x 0.4, 0.15 m of water, 1 m below the pivot): the EMM's
    # lowest frequency lies between the frozen liquid's with and without its own inertia
    # (tests/test_monolithic's bounds), nearer the inertia-free one, since J_G << I_G
    sc = load_scene("pendulum")
    e = pitch_emm(sc.tank, sc.liquid, 10)
    b, ml, R = sc.body, e.liquid_mass, 1.0
    w = pendulum_frequencies(e, b.mass, b.inertia, R)
    Rl = R + sc.tank.cm_y - 0.5 * sc.liquid.fill_depth
    inertia = b.inertia + b.mass * R**2 + ml * Rl**2
    moment = (b.mass * R + ml * Rl) * G
    hi_w, lo_w = math.sqrt(moment / inertia), math.sqrt(moment / (inertia + e.solid_inertia))
    assert lo_w < w[0] < hi_w
    assert w[1] > e.omega[0]          # the sloshing mode, stiffened by the swing


def test_pendulum_frequency_matches_a_coupled_linear_run():
    # independent path: the linear FMU model coupled to the rigid tank on its revolute
    # joint (run_coupled, implicit), zero crossings of phi over two periods
    sc = load_scene("pendulum")
    slosh, rigid = scene_models(sc, "linear")
    H = 0.02
    w = pendulum_frequencies(slosh.emm, sc.body.mass, sc.body.inertia, 1.0)[0]
    n = int(1.2 * 2 * math.pi / w / H)
    T = run_coupled(slosh, rigid, H, n * H, max_iter=20)
    phi = np.arcsin(T["x"] / 1.0)          # C swings on the 1 m circle: x = R sin(phi)
    t = T["time"]
    up = [t[i] - phi[i] * (t[i + 1] - t[i]) / (phi[i + 1] - phi[i])
          for i in range(len(t) - 1) if phi[i] < 0.0 <= phi[i + 1]]
    down = [t[i] - phi[i] * (t[i + 1] - t[i]) / (phi[i + 1] - phi[i])
            for i in range(len(t) - 1) if phi[i] > 0.0 >= phi[i + 1]]
    crossings = sorted(up + down)
    period = 2 * (crossings[-1] - crossings[0]) / (len(crossings) - 1)
    # regression guard: measured 9e-5 at H = 20 ms (5.4e-4 at 10 ms: not the coupling's
    # O(H^2) but the measure, the zero crossings of sampled phi over 1.2 periods, with the
    # second mode beating in at 1e-3 of the swing); 3e-3
    assert period == pytest.approx(2 * math.pi / w, rel=3e-3)


# --------------------------------------------------------------------------------------
# linear against SPH at small amplitude
# --------------------------------------------------------------------------------------
def test_linear_follows_sph_on_case_a():
    # case A's sway (s0 = 2 mm, Omega = 0.8 Omega_0) over its first 0.6 s, SPH at the
    # coarse dx = 0.1 m (20 x 10 particles; tests/test_paper_cases holds SPH at 0.05 m to
    # linear theory within 5 % of the amplitude, its error falling with dx). Regression
    # guard: measured 12.6 % (left wall) and 8.4 % (right) at this dx; the difference
    # between the walls, a wave of 4 mm seen by particles of 100 mm, shows the probe's
    # resolution error is of that size, so 25 % allows one more such amount (the force at
    # this dx is mostly acoustic noise, not compared)
    s0, W, H = 0.002, 0.8 * 3.7594, 0.01
    p = dict(tank_length=2.0, tank_height=2.0, fill_depth=1.0, cm_x=1.0, cm_y=1.0, probe_x=0.5,
             dx=0.1)
    kin = lambda t: (s0 * (1 - math.cos(W * t)), 0.0, 0.0, s0 * W * math.sin(W * t), 0.0, 0.0)  # noqa: E731
    n, names = 60, ("eta_left", "eta_right")
    lin = prescribed(model("linear", n_modes=20, **p), kin, H, n, names)
    sph = prescribed(model("sph", **p), kin, H, n, names)
    amp = np.max(np.abs(lin[:, 0]))
    print("case A, SPH - linear:", np.max(np.abs(sph - lin), axis=0) / amp)
    assert np.max(np.abs(sph[:, 0] - lin[:, 0])) < 0.25 * amp
    assert np.max(np.abs(sph[:, 1] - lin[:, 1])) < 0.25 * amp


@pytest.fixture(scope="module")
def case_c_small():
    """Paper case C 30 N / 1000 kg: SPH (monolithic, dx = 48 mm, 20 x 4 particles, 2 s)
    and auto (10 s, the scene's duration)."""
    from slosh_fmu.simulation.monolithic import simulate_coupled
    sc = load_scene("paper-c-30N-1000kg")
    mono = simulate_coupled(sc.replace(sph={"dx": 0.048}, output={"sample_interval": 0.01}),
                            duration=2.0)
    assert mono.success, mono.message
    slosh, rigid = scene_models(sc, "auto", dx=0.048, n_modes=20)
    T = run_coupled(slosh, rigid, 0.01, 10.0, max_iter=20, tol=1e-8)
    return sc, mono.table, T, slosh


def test_auto_never_leaves_linear_on_case_c_30n_1000kg(case_c_small):
    sc, _, T, auto = case_c_small
    assert auto.switch is None and auto.active is auto.linear
    # and it is the linear EMM (linear.coupled_emm, solve_ivp) to the coupling's error: the
    # rigid tank's trapezoidal quadrature of the push on h = 5 ms, h^2 pi^2 / 12 = 2.1e-5
    # of max v (tests/test_masters), plus the implicit exchange's O(H^2) on the modes,
    # which accumulates as a phase error (measured 3.5e-5 in all over 10 s at H = 10 ms;
    # 2.0e-5 over 1 s). Bound 1e-4: the H^2 part may triple before it fails.
    from slosh_fmu.theory.references import coupled_references
    ref = coupled_references(sc, T["time"], 184.32)
    assert np.max(np.abs(T["vx"] - ref["vx_linear"])) < 1e-4 * np.max(np.abs(ref["vx_linear"]))


def test_linear_follows_sph_on_case_c_30n_1000kg(case_c_small):
    # the part sloshing adds to the tank's velocity (over the rigid model's): the linear
    # model's against SPH's over 2 s. Regression guard: measured amplitude -5.4 % at
    # dx = 48 mm (4 layers) with the default scheme at the moving tank's c0 = 44.3 m/s
    # (the paper's settings at 13.7 m/s: correlation 0.999, +1.1 %; the c0 dependence:
    # tests/test_monolithic.py); the forced modal response 1/(1 - (pi/omega_1)^2) moves by
    # 2.5 % per 1 % of omega_1 (pi/omega_1 = 0.74), so 8 % fails an SPH frequency error of
    # 3 %; 0.99 a phase error of ~0.15 rad
    from slosh_fmu.theory.references import coupled_references
    sc, mono, T, _ = case_c_small
    n = len(mono["time"])
    ref = coupled_references(sc, mono["time"], 184.32)
    dv_sph = mono["vx"] - ref["vx_rigid"]
    dv_lin = T["vx"][:n] - ref["vx_rigid"]
    assert np.allclose(T["time"][:n], mono["time"])
    assert np.corrcoef(dv_sph, dv_lin)[0, 1] > 0.99
    assert np.max(np.abs(dv_sph)) == pytest.approx(np.max(np.abs(dv_lin)), rel=0.08)


# --------------------------------------------------------------------------------------
# auto on the violent case
# --------------------------------------------------------------------------------------
def test_auto_switches_on_case_c_500n_100kg():
    sc = load_scene("paper-c-500N-100kg")
    over = dict(dx=0.032, n_modes=20)
    lin, rl = scene_models(sc, "linear", **over)
    L = run_coupled(lin, rl, 0.01, 0.4, max_iter=1)
    auto, ra = scene_models(sc, "auto", **over)
    A = run_coupled(auto, ra, 0.01, 0.4, max_iter=1)
    limit = 0.1 * 0.192
    # the switch comes at the first communication point where the linear wall elevation
    # passes 10 % of the depth, the same point as in the pure linear run
    first = L["time"][np.argmax(np.maximum(np.abs(L["eta_left"]), np.abs(L["eta_right"])) > limit)]
    t_s, reason, jump = auto.switch
    assert t_s == pytest.approx(first, abs=1e-9) and "wall elevation" in reason
    assert 0.05 < t_s < 0.35        # (0.19 s: the push's first wave, not t0 nor later)
    before = A["time"] < t_s - 1e-9
    assert np.array_equal(A[before], L[before])      # auto is linear until then
    # the hand-over: the SPH liquid starts from the modal surface, velocity and pressure;
    # its load differs from the linear one by no more than the SPH lattice's own acoustic
    # ringing at rest, +-1 % of the weight (docs/validation.md, tank at rest). Regression
    # guard: measured 10.5 N = 0.6 % of the weight; 2 %.
    assert jump < 0.02 * 184.32 * G
    i = int(round(t_s / 0.01))
    assert abs(A["slosh_Fx"][i] - L["slosh_Fx"][i]) < 0.02 * 184.32 * G
    print(f"auto switched at t = {t_s:.2f} s ({reason}); load jump {jump:.2f}")


# --------------------------------------------------------------------------------------
# through the FMU (fmpy) and the masters
# --------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def fmus(fmu_dir):
    from slosh_fmu.cosim.run import ensure_fmus
    return ensure_fmus(fmu_dir)


@pytest.mark.parametrize("fidelity", ["frozen", "linear", "auto", "sph"])
def test_each_fidelity_validates_and_steps_through_fmpy(fmus, fidelity):
    from slosh_fmu.cosim.fmpy_component import FMUComponent
    p = dict(fidelity=fidelity, dx=0.048, auto_wall_fraction=1e-3)
    c = FMUComponent(fmus[0], "slosh", p)
    try:
        c.set(("ax",), [1.0])
        for n in range(3):
            c.set(("vx",), [0.01 * n])
            assert c.step(0.01 * n, 0.01), c.messages
        out = c.get(("slosh_Fx", "slosh_Fy", "slosh_Fx_mean", "eta_left"))
        assert np.all(np.isfinite(out))
        # the weight: exact without particles; SPH rings acoustically after the jolt
        # (regression guard: measured 2.3 % for sph, 0.3 % for auto, just switched)
        rel = 1e-12 if fidelity in ("frozen", "linear") else 0.05
        assert out[1] == pytest.approx(-184.32 * G, rel=rel)
        # a = 1 m/s^2 from rest: the frozen liquid reacts with -m a at once, the modal one
        # with its impulsive part m0 first (linear.py: m0 = 40 kg/m; measured -41.9 N after
        # 3 steps: the modes begin to follow), SPH likewise (measured -52.7 N, auto -46.0 N)
        # but ringing acoustically by as much as its weight's error (42 N): only the sign
        # and 1.5 m a bound it
        if fidelity == "frozen":
            assert out[0] == pytest.approx(-184.32, rel=1e-12)
        elif fidelity == "linear":
            assert -184.32 < out[0] < -0.9 * 40.0
        else:
            assert -1.5 * 184.32 < out[0] < 0.0
        if fidelity == "auto":
            assert any("switched from linear to sph" in m for m in c.messages), c.messages
    finally:
        c.close()


@pytest.mark.parametrize("fidelity", ["frozen", "linear"])
@pytest.mark.parametrize("master", ["iqn-ils", "aitken"])
def test_iterative_masters_converge_with_frozen_and_linear(fmus, fidelity, master):
    # case C 30 N / 100 kg: the liquid (184 kg/m, m0 = 40 kg/m) against a 100 kg/m tank, where
    # the frozen liquid's added mass exceeds the tank's and plain Gauss-Seidel diverges.
    # The errors: frozen, the rigid FMU's trapezoidal quadrature of the push on h = 5 ms,
    # (h^2 / 12)(f'(t) - f'(0)) (Euler-Maclaurin), h^2 pi^2 / 12 = 2.06e-5 of max v at
    # t = 1 s (measured 2.056e-5), plus tol (1e-8 of 1 + m_l g) / (m + m_l) t = 6e-11 m/s;
    # linear, that floor plus the implicit exchange's O(H^2) on the modes: 2.7e-4 at H =
    # 20 ms in process (tests/test_masters' handles), so (2.7e-4 - 2.1e-5) / 4 + 2.1e-5 =
    # 8e-5 at 10 ms (measured 5.7e-5): 1e-4. Sweeps: the interface map is affine, so
    # IQN-ILS is exact after one secant (measured 3 at most) and Aitken after two updates
    # (measured 7 at most for linear: its three load components): < 10.
    from slosh_fmu.cosim.fmpy_component import FMUComponent
    from slosh_fmu.cosim.masters import Master
    from slosh_fmu.fmi.parameters import fmu_parameters
    from slosh_fmu.theory.references import coupled_references
    sc = load_scene("paper-c-30N-100kg")
    p_slosh, p_rigid = fmu_parameters(sc)
    slosh = FMUComponent(fmus[0], "slosh", dict(p_slosh, fidelity=fidelity, n_modes=20))
    rigid = FMUComponent(fmus[1], "rigid", p_rigid)
    try:
        r = Master(slosh, rigid, 0.01, master=master, tol=1e-8).run(1.0)
    finally:
        slosh.close()
        rigid.close()
    assert r.success, r.message
    T = r.table
    assert np.max(T["residual"]) < 1e-8 and np.max(T["iterations"]) < 10
    ref = coupled_references(sc, T["time"], 184.32)
    key = "vx_rigid" if fidelity == "frozen" else "vx_linear"
    floor = 0.005**2 * np.pi**2 / 12
    bound = 1.01 * floor + 1e-10 if fidelity == "frozen" else 1e-4
    assert np.max(np.abs(T["vx"] - ref[key])) < bound * np.max(np.abs(ref[key]))
