"""The monolithic coupled solver on paper case C (SPEC §6-7), reduced to dx = 32 mm
(30 x 6 particles in tank B); full runs in benchmarks/validate_coupled.py."""

import numpy as np
import pytest

from slosh_fmu.monolithic import simulate_coupled
from slosh_fmu.references import coupled_references
from slosh_fmu.scene import load_scene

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
    # against the trapezoidal impulse sum dt/2 (F(t_n) + F(t_n+1)) ...
    scale = np.max(np.abs(T["applied_impulse"]))
    assert np.max(np.abs(T["total_px"] - T["applied_impulse"])) < 1e-11 * scale
    # ... which is F0 (1 - cos pi t) / pi to its O(dt^2) quadrature error (F0 pi^2 dt^2 t/12)
    F0 = scene.body["push_amplitude"]
    exact = F0 * (1 - np.cos(np.pi * T["time"])) / np.pi
    dt = 0.2 * 1.3 * DX / 13.7
    assert np.max(np.abs(T["total_px"] - exact)) < F0 * np.pi**2 * dt**2 * T["time"][-1] / 12 * 2


def test_small_amplitude_matches_the_linear_mechanical_model(runs):
    scene, r, refs = runs["30N-1000kg"]
    T = r.table
    # the part that sloshing adds (the frozen model alone gets v within 1 %)
    dv_sph = T["vx"] - refs["vx_rigid"]
    dv_lin = refs["vx_linear"] - refs["vx_rigid"]
    dx_sph = T["x"] - refs["x_rigid"]
    dx_lin = refs["x_linear"] - refs["x_rigid"]
    # over 10 s: the SPH sloshing contribution follows the linear model in phase
    # (correlation > 0.98) and amplitude (within 10 %: 6 layers resolve omega_1 to ~1 %)
    assert np.corrcoef(dv_sph, dv_lin)[0, 1] > 0.98
    assert np.corrcoef(dx_sph, dx_lin)[0, 1] > 0.98
    assert np.max(np.abs(dv_sph)) == pytest.approx(np.max(np.abs(dv_lin)), rel=0.10)
    assert np.max(np.abs(dx_sph)) == pytest.approx(np.max(np.abs(dx_lin)), rel=0.10)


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
    assert m["30N-100kg"]["rel_diff"] == pytest.approx(m["30N-100kg"]["rel_diff_linear"], rel=0.08)
    # ... at 500 N the nonlinear liquid departs from it by more than at 30 N
    dep30 = abs(m["30N-100kg"]["rel_diff"] / m["30N-100kg"]["rel_diff_linear"] - 1)
    dep500 = abs(m["500N-100kg"]["rel_diff"] / m["500N-100kg"]["rel_diff_linear"] - 1)
    assert dep500 > dep30 and dep500 > 0.05


def test_prismatic_constraint_holds(runs):
    for scene, r, _ in runs.values():
        assert np.max(np.abs(r.table["y"])) < 1e-12
        assert np.max(np.abs(r.table["phi"])) < 1e-12


def test_pendulum_period_lies_within_the_liquid_inertia_bounds():
    # A tank hanging 1 m below a pivot, swinging 0.034 rad at 2.98 rad/s, well below the
    # liquid's omega_1 = 7.98 rad/s: the surface follows the apparent gravity and the
    # liquid translates with the tank; only its own pitch inertia about its centroid is
    # uncertain (irrotational liquid: between 0 and the rigid value). The SPH period must
    # lie between the two frozen-liquid periods (0.47 % apart), to 0.1 % margin.
    import math
    scene = load_scene("pendulum").replace(sph={"dx": 0.02})
    r = simulate_coupled(scene, duration=4.5)
    assert r.success, r.message
    t, phi = r.table["time"], r.table["phi"]
    up = [t[i] - phi[i] * (t[i + 1] - t[i]) / (phi[i + 1] - phi[i])
          for i in range(len(t) - 1) if phi[i] < 0.0 <= phi[i + 1]]
    assert len(up) >= 2, up
    period = up[1] - up[0]
    b, g, ml = scene.body, scene.liquid.gravity, r.liquid_mass
    R = b["pivot_y"]                      # pivot to the tank's centre of mass
    Rl = R + scene.tank.cm_y - 0.5 * scene.liquid.fill_depth  # pivot to the liquid's
    j_rigid = ml * (scene.tank.length**2 + scene.liquid.fill_depth**2) / 12
    inertia = b["inertia"] + b["mass"] * R**2 + ml * Rl**2
    moment = (b["mass"] * R + ml * Rl) * g
    lo = 2 * math.pi * math.sqrt(inertia / moment)
    hi = 2 * math.pi * math.sqrt((inertia + j_rigid) / moment)
    print(f"pendulum period {period:.4f} s, frozen bounds {lo:.4f}-{hi:.4f} s")
    assert lo * 0.999 < period < hi * 1.001
    # the joint holds: the tank's centre of mass stays 1 m from the pivot
    x, y = r.table["x"], r.table["y"]
    assert np.max(np.abs(np.hypot(x - b["pivot_x"], y - b["pivot_y"]) - R)) < 1e-10
