"""The tuned liquid damper: its linear theory, and the system of the Structure FMU (C)
carrying SloshTank.fmu in libcosim (from the SSP file) and in the fmpy masters.

The system is the project's example damper: tank B (184 kg of water, first sloshing mass
m_1 = 132 kg at omega_1 = 4.228 rad/s) on a 5000 kg structure tuned to omega_1, zeta 1 %
(:func:`slosh_fmu.theory.tld.tank_b_damper`). Tolerances are given at each test with the
reason and the measured value.
"""

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import dblquad, quad, solve_ivp

from slosh_fmu.cosim import libcosim as lr
from slosh_fmu.cosim.run import cosimulate_fmus, ensure_fmu, is_current
from slosh_fmu.errors import ParameterError
from slosh_fmu.fmi.tld import preset_parameters, tld_parameters
from slosh_fmu.scene.presets import PRESETS
from slosh_fmu.studies import tld as study
from slosh_fmu.studies.sweep import run_sweep
from slosh_fmu.theory import tld

ROOT = Path(__file__).resolve().parent.parent
SYSTEM = tld.tank_b_damper()


@pytest.fixture(scope="module")
def fmu_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("dist")
    subprocess.run([sys.executable, str(ROOT / "build_fmu.py"), "--out", str(d)], check=True,
                   capture_output=True)
    return d


# --------------------------------------------------------------------------------------
# linear theory
# --------------------------------------------------------------------------------------
def _ode_response(system, t, force, omega, x0=0.0):
    """x(t) of the structure with the liquid's mechanical model written as linear.py (L8)
    with the structure's spring and damper: (m + m0) x'' = F - c x' - k x +
    sum (k_n xi_n + c_n xi_n'), xi_n'' = -x'' - 2 zeta_n omega_n xi_n' - omega_n^2 xi_n,
    integrated by solve_ivp (DOP853, rtol 1e-11): an independent path to (T1)-(T4)."""
    mn, wn, zn = system.modal_masses, system.slosh_omega, system.slosh_zeta
    m, k, c, m0, n = system.mass, system.stiffness, system.damping, system.rigid_mass, mn.size

    def rhs(time, s):
        x, v, xi, xid = s[0], s[1], s[2:2 + n], s[2 + n:]
        a = (force * math.sin(omega * time) - c * v - k * x
             + np.sum(mn * wn**2 * xi + 2 * zn * wn * mn * xid)) / (m + m0)
        return np.concatenate(([v, a], xid, -a - 2 * zn * wn * xid - wn**2 * xi))

    s0 = np.zeros(2 + 2 * n)
    s0[0] = x0
    sol = solve_ivp(rhs, (0.0, float(t[-1])), s0, t_eval=t, method="DOP853", rtol=1e-11,
                    atol=1e-15)
    return sol.y[0]


@pytest.mark.parametrize("damper_zeta", [0.0, 0.03])
@pytest.mark.parametrize("omega", [3.9, SYSTEM.natural_omega, 4.6])
def test_closed_form_time_response_is_the_ode_solution(damper_zeta, omega):
    # (T4) by eigenvectors against solve_ivp of the ODEs in the other form: both exact but
    # for solve_ivp's tolerance (rtol 1e-11 on 30 s, ~130 periods: measured 1e-9 .. 2e-9)
    system = SYSTEM.with_damper(zeta=damper_zeta)
    t = np.linspace(0.0, 30.0, 601)
    x = tld.forced_response(system, t, 10.0, omega)
    ref = _ode_response(system, t, 10.0, omega)
    assert np.max(np.abs(x - ref)) <= 1e-7 * np.max(np.abs(ref))


def test_closed_form_free_decay_is_the_ode_solution():
    system = SYSTEM.with_damper(4.1, 0.02)
    t = np.linspace(0.0, 30.0, 601)
    x = tld.forced_response(system, t, 0.0, 0.0, x0=0.003)
    ref = _ode_response(system, t, 0.0, 1.0, x0=0.003)
    assert np.max(np.abs(x - ref)) <= 1e-7 * 0.003   # as above


@pytest.mark.parametrize("liquid", tld.LIQUIDS)
def test_frequency_response_is_the_steady_state_of_the_time_response(liquid):
    # (T2)/(T3) from the dynamic stiffness against the steady state of (T4) from the mass
    # matrices: a damped system (structure and its one sloshing mode 5 %) whose transient
    # has decayed to e^-30 by t = 150 s; the amplitude estimator is exact for a sinusoid
    # (1e-12). One mode: undamped higher modes would ring for ever and leak into the fit
    # (up to 1e-5 of the amplitude over 4 cycles with 10 modes)
    system = tld.TLDSystem(5000.0, SYSTEM.stiffness, 0.05, 0.96, 0.192, damper_zeta=0.05,
                           n_modes=1)
    t = np.arange(0.0, 150.0, 0.01)
    for omega in (3.0, 3.9, 4.228, 4.6, 6.0):
        x = tld.forced_response(system, t, 10.0, omega, liquid)
        amp, _ = tld.steady_amplitude(t, x, omega, cycles=4)
        assert amp == pytest.approx(10.0 * abs(tld.receptance(system, omega, liquid)), rel=1e-9)


def test_limits_of_the_frequency_response():
    s = SYSTEM
    # the structure alone and the frozen liquid are single oscillators (closed form)
    for omega in (1.0, 4.0, 8.0):
        sdof = 1.0 / (s.stiffness - s.mass * omega**2 + 1j * s.damping * omega)
        frozen = 1.0 / (s.stiffness - (s.mass + s.liquid_mass) * omega**2 + 1j * s.damping * omega)
        assert tld.receptance(s, omega, "none") == pytest.approx(sdof, rel=1e-14)
        assert tld.receptance(s, omega, "frozen") == pytest.approx(frozen, rel=1e-14)
    # far below the modes the liquid moves as a solid: linear -> frozen, to
    # sum m_n (W / omega_n)^2 of the liquid's inertia (1e-4 at W = omega_1 / 100)
    w = s.natural_omega / 100
    assert tld.receptance(s, w, "linear") == pytest.approx(tld.receptance(s, w, "frozen"), rel=1e-7)
    # far above them the sloshing masses stay behind: only m + m0 is accelerated,
    # to (omega_n / W)^2 (2e-4 for the first mode at W = 70 omega_1, the others smaller)
    w = 300.0
    high = -1.0 / ((s.mass + s.rigid_mass) * w**2)
    assert tld.receptance(s, w, "linear").real == pytest.approx(high, rel=3e-4)
    # a damper of infinite damping locks the first mode: its mass m_1 moves with the tank,
    # the other modes still slosh (to 1 / zeta_d: 1e-9)
    locked, w = s.with_damper(zeta=1e9), 3.0
    sq, wn = -(w**2), s.slosh_omega[1:]
    rest = np.sum(s.modal_masses[1:] * sq * wn**2 / (sq + wn**2))
    z = ((s.mass + s.rigid_mass + s.modal_masses[0]) * sq + 1j * s.damping * w + s.stiffness
         + rest)
    assert tld.receptance(locked, w) == pytest.approx(1.0 / z, rel=1e-6)


def test_peaks_and_modes_of_a_single_oscillator():
    # the structure alone: peak at omega_n sqrt(1 - 2 zeta^2), height 1 / (2 zeta sqrt(1 - zeta^2)),
    # mode omega_n sqrt(1 - zeta^2) with ratio zeta (exact; the peak's frequency found to
    # ~1e-8 where the curve is flat, measured 5e-9, its height to round-off)
    s, z, wn = SYSTEM, SYSTEM.zeta, SYSTEM.natural_omega
    (peak,) = tld.peaks(s, "none")
    assert peak.omega == pytest.approx(wn * math.sqrt(1 - 2 * z**2), rel=5e-8)
    assert peak.height == pytest.approx(1 / (2 * z * math.sqrt(1 - z**2)), rel=1e-12)
    ((wd, zeta),) = tld.modes(s, "none", 1)
    assert (wd, zeta) == (pytest.approx(wn * math.sqrt(1 - z**2), rel=1e-12), pytest.approx(z, rel=1e-10))


def test_the_undamped_liquid_splits_the_peak_and_a_damped_one_lowers_it():
    # the two peaks straddle the tuned frequency, where the undamped damper holds the
    # structure still (an antiresonance: the modal term of (T2) has its pole at omega_1)
    lo, hi = tld.peaks(SYSTEM)
    w1 = float(SYSTEM.tank.omega[0])
    assert lo.omega < w1 < hi.omega
    assert tld.amplification(SYSTEM, w1) < 1e-6
    # the peaks sit near the modes of (T1), damped by about zeta / 2 each
    (w_a, z_a), (w_b, z_b) = tld.modes(SYSTEM)
    assert lo.omega == pytest.approx(w_a, rel=1e-3) and hi.omega == pytest.approx(w_b, rel=1e-3)
    assert 0.3 * SYSTEM.zeta < z_a < 0.7 * SYSTEM.zeta and 0.3 * SYSTEM.zeta < z_b < 0.7 * SYSTEM.zeta
    # damping in the liquid lowers both peaks monotonically
    heights = [max(p.height for p in tld.peaks(SYSTEM.with_damper(zeta=z))) for z in (0, 0.01, 0.05)]
    assert heights[0] > heights[1] > heights[2]


def test_sizing_a_damper():
    s = tld.size_damper(2.0e5, 2.0e5 * (2 * math.pi * 0.5) ** 2, 0.01, mass_ratio=0.02,
                        depth_ratio=0.15, tuning=0.98)
    # the tank's first mode is at the tuning of the structure's frequency (T5), its first
    # sloshing mass is the mass ratio of the rest: both to the iteration's 1e-12
    assert tld.first_mode_omega(s.tank_length, s.fill_depth) == pytest.approx(0.98 * s.structure_omega, rel=1e-10)
    assert s.mass_ratio == pytest.approx(0.02, rel=1e-10)
    assert s.fill_depth / s.tank_length == pytest.approx(0.15, rel=1e-12)
    assert s.tuning == pytest.approx(0.98, rel=1e-10)
    # depth_for_omega inverts (T5)
    d = tld.depth_for_omega(s.tank_length, 0.98 * s.structure_omega)
    assert d == pytest.approx(s.fill_depth, rel=1e-9)
    with pytest.raises(ParameterError, match="out of reach for tank_length"):
        tld.depth_for_omega(1.0, 10.0)


def test_den_hartog_optimum_gives_equal_peaks_for_a_point_absorber():
    # Den Hartog's tuning and damping (T6) make the two peaks of an undamped structure with
    # a point-mass absorber nearly equal, at sqrt(1 + 2 / mu) (the optimum is derived from
    # the fixed points, so neither is exact: measured 0.15 % apart and 1e-5 from
    # sqrt(1 + 2 / mu); asserted to 1 %); the liquid's model reduced to its first mode on
    # a structure without damping is such an absorber
    shallow = tld.TLDSystem(1.0e4, 1.0e4, 0.0, 1.0, 0.05, tank_height=0.2, n_modes=1)
    width = 0.02 * 1.0e4 / float(shallow.modal_masses[0])
    s = tld.TLDSystem(1.0e4, 1.0e4, 0.0, 1.0, 0.05, tank_height=0.2, tank_width=width, n_modes=1)
    mu = s.mass_ratio
    f, z = tld.den_hartog(mu)
    omega_s = s.structure_omega
    s = s.with_damper(f * omega_s, z)
    lo, hi = tld.peaks(s, omega_range=(0.6 * omega_s, 1.4 * omega_s))
    assert lo.height == pytest.approx(hi.height, rel=0.01)
    assert lo.height == pytest.approx(math.sqrt(1 + 2 / mu), rel=0.01)


def test_boundary_layer_damping_is_the_stokes_dissipation_of_the_mode():
    # (T7) against the dissipation and energy integrals of the mode's potential flow
    # phi = cos(k x) cosh(k (y + d)) done by quadrature: the same physics, the algebra
    # checked (quadrature to 1e-10)
    L, d, nu = 0.96, 0.192, 1.0e-6
    k, w = math.pi / L, tld.first_mode_omega(L, d)
    u = lambda x, y: -k * math.sin(k * x) * math.cosh(k * (y + d))
    v = lambda x, y: k * math.cos(k * x) * math.sinh(k * (y + d)) 
    slip = quad(lambda x: u(x, -d) ** 2, 0, L)[0] + 2 * quad(lambda y: v(0.0, y) ** 2, -d, 0)[0]
    energy = 0.5 * dblquad(lambda y, x: u(x, y) ** 2 + v(x, y) ** 2, 0, L, -d, 0)[0]
    zeta = 0.5 * math.sqrt(nu * w / 2) * slip / (2 * w * energy)
    assert tld.boundary_layer_damping(L, d, nu) == pytest.approx(zeta, rel=1e-9)


def test_steady_amplitude_is_exact_for_a_sinusoid_and_refuses_short_signals():
    t = np.linspace(0.0, 20.0, 1237)
    x = 0.3 + 2.5 * np.sin(3.1 * t + 0.7)
    amp, phase = tld.steady_amplitude(t, x, 3.1, cycles=3)
    assert (amp, phase) == (pytest.approx(2.5, rel=1e-12), pytest.approx(0.7, rel=1e-12))
    with pytest.raises(ParameterError, match="less than cycles"):
        tld.steady_amplitude(t[:50], x[:50], 3.1, cycles=3)


def test_damper_impedance_from_the_motion_alone():
    # frozen liquid (no modes): G = -m_liq W^2; inviscid: Im G = 0 exactly; damped: the
    # impedance recovered from the floor's steady motion in the closed-form time response
    # (transient gone: 5 % damping, one mode, 150 s) equals (T2)'s, 1e-9
    s = SYSTEM
    frozen = tld.TLDSystem(s.mass, s.stiffness, s.zeta, 0.96, 0.192, n_modes=1)
    assert tld.damper_impedance(frozen.with_damper(zeta=1e12), 3.0) == pytest.approx(
        -frozen.liquid_mass * 9.0, rel=1e-9)
    assert np.all(tld.damper_impedance(s, np.linspace(3, 5, 7)).imag == 0.0)
    damped = tld.TLDSystem(s.mass, s.stiffness, 0.05, 0.96, 0.192, n_modes=1, damper_zeta=0.05)
    t = np.arange(0.0, 150.0, 0.01)
    for omega in (3.8, 4.2, 4.6):
        amp, phase = tld.steady_amplitude(t, tld.forced_response(damped, t, 10.0, omega), omega, 4)
        g = tld.motion_impedance(damped, omega, 10.0, amp, phase)
        assert g == pytest.approx(complex(tld.damper_impedance(damped, omega)), rel=1e-9)
        assert g.imag > 0


def test_invert_damper_recovers_the_damper_from_one_point():
    # one forcing frequency near the damper's resonance fixes both unknowns (1e-7)
    for omega_d, zeta_d, omega in ((4.15, 0.023, 3.9), (4.3, 0.004, 4.55), (4.228, 0.08, 4.0)):
        g = complex(tld.damper_impedance(SYSTEM.with_damper(omega_d, zeta_d), omega))
        w, z = tld.invert_damper(SYSTEM, omega, g)
        assert (w, z) == (pytest.approx(omega_d, rel=1e-7), pytest.approx(zeta_d, rel=1e-6))


def test_equivalent_damper_fits_recover_their_parameters():
    truth = SYSTEM.with_damper(4.15, 0.023)
    omegas = np.linspace(3.6, 4.9, 14)
    fit = tld.fit_damper(SYSTEM, omegas, tld.amplification(truth, omegas))
    assert (fit.omega, fit.zeta) == (pytest.approx(4.15, rel=1e-8), pytest.approx(0.023, rel=1e-6))
    t = np.arange(0.0, 30.0, 0.02)
    fit = tld.fit_decay(SYSTEM, t, tld.forced_response(truth, t, 0.0, 0.0, x0=0.002), 0.002)
    assert (fit.omega, fit.zeta) == (pytest.approx(4.15, rel=1e-8), pytest.approx(0.023, rel=1e-6))


def test_bad_input_is_refused_by_name():
    with pytest.raises(ParameterError, match="stiffness"):
        tld.TLDSystem(5000.0, -1.0, 0.01, 0.96, 0.192)
    with pytest.raises(ParameterError, match="fill_depth"):
        tld.TLDSystem(5000.0, 1e5, 0.01, 0.96, 1.5)
    with pytest.raises(ParameterError, match="liquid"):
        tld.receptance(SYSTEM, 4.0, "water")
    with pytest.raises(ParameterError, match="not slosh FMU parameters"):
        tld_parameters(SYSTEM, sph={"dxx": 0.02})
    with pytest.raises(ParameterError, match="preset = 'nonesuch'"):
        preset_parameters("nonesuch")


@pytest.mark.parametrize("name", sorted(PRESETS))
def test_a_preset_reaches_the_slosh_fmu_as_its_parameters(name):
    # a scene preset's settings become the slosh FMU's same-named parameters unchanged
    slosh, _ = tld_parameters(SYSTEM, sph=preset_parameters(name))
    assert {k: slosh[k] for k in PRESETS[name]} == PRESETS[name]


# --------------------------------------------------------------------------------------
# the system of the two FMUs
# --------------------------------------------------------------------------------------
def test_fmus_are_built_and_current(fmu_dir):
    for name in ("SloshTank", "Structure"):
        assert is_current(name, fmu_dir / f"{name}.fmu")
        assert ensure_fmu(name, fmu_dir) == fmu_dir / f"{name}.fmu"
    assert (fmu_dir / "tld.ssd").is_file()


def test_build_fmu_builds_the_structure_alone(tmp_path):
    # `--only Structure` compiles the C FMU only; no .ssd, whose other FMU is missing
    done = subprocess.run([sys.executable, str(ROOT / "build_fmu.py"), "--out", str(tmp_path),
                           "--only", "Structure"], capture_output=True, text=True, check=True)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["Structure.fmu"]
    assert done.stdout.strip() == str(tmp_path / "Structure.fmu")
    assert is_current("Structure", tmp_path / "Structure.fmu")


@pytest.fixture(scope="module")
def forced_run(fmu_dir):
    """run_forced of the system under 2 N at 3.9 rad/s for 20 s with (liquid, step), each
    run once per module (test_iterative_master_* reuses the linear liquid's at 0.01 s)."""
    runs = {}

    def run(liquid, step):
        if (liquid, step) not in runs:
            runs[liquid, step] = study.run_forced(SYSTEM, liquid, 2.0, 3.9, 20.0, fmu_dir=fmu_dir,
                                                  step=step)
        return runs[liquid, step]
    return run


@pytest.mark.parametrize("liquid, step, tol", [("none", 0.02, 1e-12), ("frozen", 0.02, 1e-3),
                                                 ("linear", 0.02, 5e-3), ("linear", 0.01, 1.5e-3)])
def test_fmpy_master_gives_the_closed_form(forced_run, liquid, step, tol):
    """iqn-ils on the frozen and linear liquids against (T4) from rest, F0 = 2 N at 3.9 rad/s
    (near the lower peak) over 20 s. The structure alone is exact (measured 1e-14). The
    coupled runs are second order in H: the liquid's FMU integrates its modes exactly under
    held accelerations, so the error is that of holding a(t) over a step, ~ (W H)^2 / 12
    relative (5e-4 at H = 0.02 s); measured 3.4e-4 (frozen), 2.2e-3 and 5.6e-4 (linear at
    0.02 and 0.01 s), whose ratio 3.9 shows the order."""
    run = forced_run(liquid, step)
    assert run.success, run.message
    t, x = run.table["time"], run.table["x"]
    ref = tld.forced_response(SYSTEM, t, 2.0, 3.9, liquid)
    assert np.max(np.abs(x - ref)) <= tol * np.max(np.abs(ref))


@pytest.fixture(scope="module")
def tld_ssd(fmu_dir):
    """tld.ssd as written (SPH at 32 mm, 2 N at the structure's frequency), run by libcosim
    for 1 s, and its parameters."""
    return lr.run_ssp(fmu_dir / "tld.ssd", 0.01, 1.0), lr.ssd_parameters(fmu_dir / "tld.ssd")


def test_ssp_system_runs_in_libcosim_and_equals_the_system_built_by_hand(fmu_dir, tld_ssd):
    table, params = tld_ssd
    assert set(params) == {"slosh", "structure"}
    assert params["structure"]["push_amplitude"] == 2.0 and params["slosh"]["fidelity"] == "sph"
    assert np.all(np.isfinite(table["x"])) and np.max(np.abs(table["x"])) > 0.0
    by_hand = lr.run_by_hand(fmu_dir, params["slosh"], params["structure"], 0.01, 1.0,
                             rigid_fmu="Structure.fmu")
    np.testing.assert_array_equal(table, by_hand)   # same importer, same system


def test_libcosim_equals_the_fmpy_jacobi_master(fmu_dir, tld_ssd):
    """libcosim's fixed-step algorithm is a Jacobi scheme: the fmpy Jacobi master with the
    instantaneous load and no tank-wall substeps runs the same exchange, so the two agree
    to round-off (the reasons they are not bit-identical are those of test_libcosim.py:
    libcosim's integer-nanosecond time and its propagated initial values, which the SPH
    liquid's particle dynamics then amplify over the run); tolerance 1e-8 of each signal's
    largest magnitude over 1 s, measured with the default liquid
    5e-12 (x) .. 2.6e-9 (slosh_Fx); exchanges one step apart differ by percents (Jacobi
    against Gauss-Seidel: 1.2e-2 .. 4.3e-2 in benchmarks/results/tld_libcosim.md)."""
    table, params = tld_ssd
    r = cosimulate_fmus(fmu_dir / "SloshTank.fmu", params["slosh"], fmu_dir / "Structure.fmu",
                        params["structure"], duration=1.0, master="jacobi", step=0.01,
                        force="instant", wall_limit=False, rigid_instance="structure")
    assert r.success, r.message
    ref = r.table[1:]
    np.testing.assert_allclose(table["time"], ref["time"], rtol=0, atol=1e-12)
    for name in ("x", "vx", "ax", "slosh_Fx", "eta_left"):
        scale = np.max(np.abs(ref[name]))
        assert np.max(np.abs(table[name] - ref[name])) <= 1e-8 * scale, name


def test_iterative_master_removes_the_lag_of_the_jacobi_exchange(fmu_dir, forced_run):
    """The linear liquid (cheap, with a closed form) under libcosim's Jacobi scheme and
    under fmpy's iqn-ils, 2 N at 3.9 rad/s for 20 s at H = 0.01 s: Jacobi holds the
    liquid's load a step behind, which shifts the coupled modes' damping (docstring of
    slosh_fmu.studies.tld), iqn-ils converges the exchange within each step. Measured: the
    Jacobi run is off by 4.8 % of the peak, iqn-ils by 5.6e-4; asserted: Jacobi > 1 %,
    iqn-ils < 1.5e-3 (test_fmpy_master_gives_the_closed_form)."""
    slosh, structure = tld_parameters(SYSTEM, "linear", 2.0, 3.9)
    jacobi = lr.run_by_hand(fmu_dir, slosh, structure, 0.01, 20.0, rigid_fmu="Structure.fmu")
    ref = tld.forced_response(SYSTEM, jacobi["time"], 2.0, 3.9)
    err_jacobi = np.max(np.abs(jacobi["x"] - ref)) / np.max(np.abs(ref))
    iqn = forced_run("linear", 0.01)
    ref = tld.forced_response(SYSTEM, iqn.table["time"], 2.0, 3.9)
    err_iqn = np.max(np.abs(iqn.table["x"] - ref)) / np.max(np.abs(ref))
    assert err_jacobi > 0.01 and err_iqn < 1.5e-3


def test_libcosim_refuses_bad_structure_parameters_before_starting(fmu_dir):
    slosh, structure = tld_parameters(SYSTEM, "linear", 2.0, 3.9)
    with pytest.raises(ParameterError, match="mass"):
        lr.run_by_hand(fmu_dir, slosh, {**structure, "mass": -1.0}, 0.01, 0.1,
                       rigid_fmu="Structure.fmu")
    with pytest.raises(ParameterError, match="zeta"):
        lr.run_by_hand(fmu_dir, slosh, {**structure, "zeta": float("nan")}, 0.01, 0.1,
                       rigid_fmu="Structure.fmu")


def test_sweep_points_give_the_frequency_response(fmu_dir, tmp_path):
    """Two points of the structure alone through run_sweep (in-process): the C FMU is exact
    and the amplitude estimator exact for a sinusoid, so after the transient (zeta 5 %:
    e^-20 by 100 s) the amplification is the closed form's to 1e-8."""
    system = tld.TLDSystem(5000.0, SYSTEM.stiffness, 0.05, 0.96, 0.192)
    base = dict(study.system_point(system), liquid="none", force=2.0, duration=100.0,
                cycles=4, fmu_dir=str(fmu_dir))
    points = [dict(base, omega=w) for w in (3.9, 4.3)]
    rows = run_sweep(study.sweep_point, points, tmp_path / "sweep.csv", scheduler="sync",
                     progress=False)
    for row in rows:
        assert row["status"] == "ok", row["error"]
        assert row["amplification"] == pytest.approx(
            float(tld.amplification(system, row["omega"], "none")), rel=1e-8)


def test_sph_damper_in_the_coupled_system_is_tuned_as_linear_theory(fmu_dir):
    """The coarse SPH liquid (dx = 32 mm, 30 x 6 particles) in the coupled system: the
    structure released from 2 mm with the liquid at rest, 10 s (seven periods of the
    structure, one beat of the two coupled modes), and the equivalent damper fitted to the
    decay (:func:`slosh_fmu.theory.tld.fit_decay`). Its frequency is linear theory's
    omega_1 within 2 %, the bound docs/tld.md sets on the damper's peak frequencies
    (measured +1.77 %; +1.66 % over 20 s: the fit's window barely moves it); its damping
    ratio is the SPH scheme's numerical damping (measured 0.14 %, 0.15 % over 20 s;
    asserted below 3 % as a regression guard) and the fit explains the motion (misfit
    measured 0.9 %, 1.7 % over 20 s; asserted < 10 %)."""
    run = study.run_forced(SYSTEM, "sph", 0.0, None, 10.0, fmu_dir=fmu_dir, dx=0.032, x0=0.002)
    assert run.success, run.message
    fit = tld.fit_decay(SYSTEM, run.table["time"], run.table["x"], 0.002)
    assert abs(fit.detuning) < 0.02
    assert 0.0 <= fit.zeta < 0.03
    assert fit.misfit < 0.1
