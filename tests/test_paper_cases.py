"""Paper cases A and B (docs/theory.md §9) against linear potential flow (§7.1), reduced.

Case A at dx = 50 mm (20 layers in the 1 m depth) and 100 mm for the convergence check;
case B at dx = 24 mm (8 layers), first 5 s. Full resolution: benchmarks/validate_core.py.
"""

import numpy as np
import pytest

from slosh_fmu.scene.loader import load_scene
from slosh_fmu.simulation.prescribed import simulate
from slosh_fmu.theory.references import sway_reference


def _run(name, dx, duration=None, **sph):
    scene = load_scene(name).replace(sph={"dx": dx, **sph})
    r = simulate(scene, duration=duration)
    assert r.success, r.message
    ref = sway_reference(scene, r.extra["motion"], r.table["time"], r.liquid_mass)
    return scene, r, ref


@pytest.fixture(scope="module")
def case_a():
    # the paper's settings (preset "paper") with its c0 = 10 sqrt(g d) = 31.3 m/s and its dt
    # = 2e-4 s at dx = 25 mm, scaled with dx (same CFL number): the fixed step belongs to
    # that c0 (with the moving tank's automatic 62.6 m/s the Gaussian at this dt diverges
    # at 0.96 s). The default scheme at the scene's 25 mm: benchmarks/scenes_default.py.
    return {dx: _run("paper-a", dx, preset="paper", sound_speed=10 * np.sqrt(9.81),
                     dt=2e-4 * dx / 0.025) for dx in (0.1, 0.05)}


def _at(table, t):
    return int(np.argmin(np.abs(table["time"] - t)))


def test_case_a_wall_elevation_follows_linear_theory(case_a):
    scene, r, ref = case_a[0.05]
    T = r.table
    amp = np.max(np.abs(ref.eta_left))  # 4.2 mm
    # the surface resolves far below the spacing (2 mm forcing, 50 mm particles).
    # Regression guard: errors measured 0.4 % (1 s) and 2.5 % (2 s) of the amplitude at
    # both walls, correlation 0.9995; the error grows with t (a phase drift of the SPH
    # wave) and falls with dx (test_case_a_error_falls_as_dx_halves), so no closed form
    # bounds it: 5 % is twice the measured at 2 s, 0.999 a phase error of 0.045 rad
    for t in (1.0, 2.0):
        i = _at(T, t)
        assert abs(T["eta_left"][i] - ref.eta_left[i]) < 0.05 * amp
        assert abs(T["eta_right"][i] - ref.eta_right[i]) < 0.05 * amp
    assert np.corrcoef(T["eta_left"], ref.eta_left)[0, 1] > 0.999


def _acoustic_mean(signal, dt, period):
    n = max(int(round(period / dt)), 1)
    return np.convolve(signal, np.ones(n) / n, mode="same"), n


def test_case_a_slosh_force_follows_linear_theory(case_a):
    scene, r, ref = case_a[0.05]
    T = r.table
    # The step of s'' at t = 0 rings the compressible liquid's lowest acoustic mode
    # (f = c0 sqrt(1/(2L)^2 + 1/(4d)^2) = 11 Hz), which incompressible theory lacks and
    # the inviscid paper settings never damp. Compare means over that acoustic period
    # (both signals filtered alike). Regression guard: measured correlation 0.9997 and
    # error 4.4 % of the amplitude filtered, correlation 0.96 unfiltered; bounds 0.99,
    # 10 % (twice the measured) and 0.9.
    c0 = r.extra["config"].c0
    period = 1.0 / (c0 * np.hypot(1 / (2 * scene.tank.length), 1 / (4 * scene.liquid.fill_depth)))
    fs, n = _acoustic_mean(T["slosh_Fx"], scene.output.sample_interval, period)
    fl, _ = _acoustic_mean(ref.force_x, scene.output.sample_interval, period)
    inner = slice(n, -n)
    amp = np.max(np.abs(ref.force_x))
    assert np.corrcoef(fs[inner], fl[inner])[0, 1] > 0.99
    assert np.max(np.abs(fs[inner] - fl[inner])) < 0.10 * amp
    # unfiltered, the sloshing still dominates the acoustic noise
    assert np.corrcoef(T["slosh_Fx"], ref.force_x)[0, 1] > 0.9


def test_case_a_error_falls_as_dx_halves(case_a):
    rms = {}
    for dx, (scene, r, ref) in case_a.items():
        e = r.table["eta_left"] - ref.eta_left
        rms[dx] = np.sqrt(np.mean(e**2))
    # measured 1.05e-4 against 1.75e-4 (ratio 0.60, an order of 0.74 in dx): 0.8 asserts
    # that the error falls by a fifth at least, an order above 0.3
    assert rms[0.05] < 0.8 * rms[0.1]


@pytest.fixture(scope="module")
def case_b():
    return _run("paper-b", 0.024, duration=5.0)


def _window(T, ref, t_end):
    k = T["time"] <= t_end + 1e-9
    return T["eta_left"][k], ref.eta_left[k], T["slosh_Fx"][k], ref.force_x[k]


def test_case_b_follows_linear_theory_until_the_wave_steepens(case_b):
    scene, r, ref = case_b
    # The scene as shipped: the default scheme, automatic c0 = 44.3 m/s (theory.md eq. (78)).
    # Over 0-4 s (8 layers of particles, near resonance omega / omega_1 = 1.04) the wave
    # is still linear but for its second-order harmonic: a standing wave's second order
    # raises the wall crest and the trough alike (Stokes), which max |eta| would count but
    # the wave height max - min cancels. Measured: crest 1.211 and trough 0.782 of linear
    # theory's, height 0.973, correlation 0.978 (the paper's settings at c0 = 13.7 m/s:
    # 1.175, 0.846, 0.993, 0.990). Regression guard on the height: 4 % (validate_core at
    # dx = 12 mm, paper settings: 0.988); the correlation 0.97.
    eta, eta_lin, f, f_lin = _window(r.table, ref, 4.0)
    assert np.ptp(eta) == pytest.approx(np.ptp(eta_lin), rel=0.04)
    assert eta.max() > 1.05 * eta_lin.max() and eta.min() > 0.95 * eta_lin.min()   # 2nd order
    assert np.corrcoef(eta, eta_lin)[0, 1] > 0.97
    # the force, the liquid's inertia (rigid and first-mode masses): measured amplitude
    # +0.3 %, correlation 0.987 (acoustic ripple at c0 = 44.3 m/s with no artificial
    # viscosity; the paper's settings 0.999); 3 % and 0.98
    assert np.max(np.abs(f)) == pytest.approx(np.max(np.abs(f_lin)), rel=0.03)
    assert np.corrcoef(f, f_lin)[0, 1] > 0.98
    # From 4 s the wave steepens: up to 5 s the crest reaches 1.33 of linear theory's
    # (measured; the nonlinear frequency hardens towards the forcing, d / L = 0.2 below the
    # critical depth), correlation 0.956, the force within 5.5 % (measured) and in phase
    # (correlation 0.981).
    eta, eta_lin, f, f_lin = _window(r.table, ref, 5.0)
    assert eta.max() > 1.15 * eta_lin.max()
    assert np.corrcoef(eta, eta_lin)[0, 1] > 0.95
    assert np.max(np.abs(f)) == pytest.approx(np.max(np.abs(f_lin)), rel=0.10)
    assert np.corrcoef(f, f_lin)[0, 1] > 0.975
