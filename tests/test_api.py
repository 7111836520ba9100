"""The public entry points slosh_fmu.simulate, slosh_fmu.cosimulate and slosh_fmu.load_scene:
the result's fields against closed forms, a failure reported with every row up to it, and
misuse refused by a ParameterError that names the parameter, its value and what is allowed.
Coarse settings: each run takes seconds."""

import math

import numpy as np
import pytest
from shared_fmus import shared_fmu_dir  # noqa: F401  (the fixture fmu_dir)

import slosh_fmu
from slosh_fmu.cosim.masters import ROW
from slosh_fmu.errors import ParameterError
from slosh_fmu.simulation.recorder import COLUMNS
from slosh_fmu.theory.references import coupled_references
from slosh_fmu.timeseries import read_csv

G = 9.81


# --------------------------------------------------------------------------------------
# simulate
# --------------------------------------------------------------------------------------
def test_simulate_a_prescribed_scene(tmp_path):
    # paper-a (tank A, 2 m x 1 m of water) at dx = 0.1 m: 20 x 10 particles
    r = slosh_fmu.simulate("paper-a", dx=0.1, duration=0.3)
    assert r.success and r.message == "completed"
    assert r.table.dtype.names == COLUMNS and r.particle_count == 20 * 10
    # the samples: every sample_interval = 0.01 s from 0 to 0.3 s, from an integer count
    np.testing.assert_allclose(r.time, 0.01 * np.arange(31), rtol=0, atol=1e-12)
    # the tank follows the scene's motion s0 (1 - cos W t), W = 0.8 omega_1 (closed form
    # of the linear tank A, omega_1^2 = g pi / L tanh(pi d / L)): to round-off
    w = 0.8 * math.sqrt(G * math.pi / 2.0 * math.tanh(math.pi / 2.0))
    np.testing.assert_allclose(r["x"], 0.002 * (1 - np.cos(w * r.time)), rtol=0, atol=1e-15)
    np.testing.assert_allclose(r["vx"], 0.002 * w * np.sin(w * r.time), rtol=0, atol=1e-15)
    # the liquid's mass: rho L d compressed by its hydrostatic pressure; the lattice's mean
    # compression is g d / (2 c0^2) = d / (400 H) = 1/800 at the moving tank's c0 =
    # 10 sqrt(2 g H) (theory.md eq. (78); H = 2 m)
    assert r.liquid_mass == pytest.approx(2000.0 * (1 + 1 / 800), rel=1e-4)
    # and the weight it puts on the tank at t = 0 (the lattice at rest)
    assert r["slosh_Fy"][0] == pytest.approx(-r.liquid_mass * G, rel=0.01)
    r.to_csv(tmp_path / "a.csv")
    back = read_csv(tmp_path / "a.csv")
    assert back.dtype.names == COLUMNS
    for name in COLUMNS:   # written with 10 significant digits
        np.testing.assert_allclose(back[name], r[name], rtol=1e-9, atol=1e-300)


def test_simulate_a_coupled_scene_runs_the_monolithic_solver():
    # a Scene object with a [body] table: the liquid and the tank in one process; the
    # total momentum is the applied impulse int F0 sin(pi t) dt to round-off (the paper's
    # kick-drift-kick with the same load on both; tests/test_monolithic)
    scene = slosh_fmu.load_scene("paper-c-30N-1000kg")
    r = slosh_fmu.simulate(scene, dx=0.048, duration=0.2)
    assert r.success, r.message
    assert r.particle_count == 20 * 4
    T = r.table
    assert {"total_px", "applied_impulse"} <= set(T.dtype.names)
    scale = np.max(T["applied_impulse"])
    assert np.max(np.abs(T["total_px"] - T["applied_impulse"])) < 1e-11 * scale


def test_simulate_keeps_every_row_up_to_a_failure():
    # the density check set just below the largest density error an unchecked run meets:
    # the checked run must stop on it, say so, and keep exactly the rows the unchecked run
    # has up to then (the same deterministic steps)
    scene = slosh_fmu.load_scene("paper-a").replace(sph={"dx": 0.1})
    free = slosh_fmu.simulate(scene, duration=0.3)
    limit = 0.999 * float(np.max(free["density_error_max"][1:]))
    r = slosh_fmu.simulate(scene.replace(sph={"density_error_limit": limit}), duration=0.3)
    assert not r.success
    assert "max |rho/rho0 - 1|" in r.message and f"limit {limit}" in r.message
    n = len(r.table)
    assert 1 <= n < len(free.table)
    assert r.table.tobytes() == free.table[:n].tobytes()
    t_fail = float(r.message.split("t = ")[1].split(" s")[0])
    assert r.time[-1] < t_fail <= free.time[n] + 1e-9


# --------------------------------------------------------------------------------------
# cosimulate
# --------------------------------------------------------------------------------------
def test_cosimulate_the_frozen_liquid_through_the_fmus(fmu_dir, tmp_path):
    # case C 30 N, 1000 kg/m, the frozen liquid under IQN-ILS: the fully filled tank,
    # (m + m_l) x'' = F0 sin(pi t). The rigid FMU integrates the push by the trapezoidal
    # rule on substeps h = max_step = 5 ms, which misses int_0^t by (h^2 / 12) (f'(t) -
    # f'(0)) (Euler-Maclaurin): h^2 pi^2 / 12 = 2.1e-5 of max v at t = 1 s; the interface
    # is met to tol = 1e-8 of 1 + |x| (2e-5 N): 1e-8 m/s more (tests/test_masters)
    out = tmp_path / "rows.csv"
    r = slosh_fmu.cosimulate("paper-c-30N-1000kg", master="iqn-ils", step=0.01,
                             fidelity="frozen", duration=1.0, fmu_dir=fmu_dir, tol=1e-8,
                             out_csv=out)
    assert r.success and r.message == "completed"
    assert r.table.dtype.names == ROW
    assert r.extra == {"master": "iqn-ils", "step": 0.01, "warnings": []}
    np.testing.assert_allclose(r.time, 0.01 * np.arange(101), rtol=0, atol=1e-12)
    scene = slosh_fmu.load_scene("paper-c-30N-1000kg")
    v_ref = coupled_references(scene, r.time, 184.32)["vx_rigid"]
    scale = np.max(np.abs(v_ref))
    assert np.max(np.abs(r["vx"] - v_ref)) < 1.01 * 0.005**2 * np.pi**2 / 12 * scale + 1e-8
    # the frozen liquid's load: its weight, and -m_l times the tank's acceleration
    np.testing.assert_allclose(r["slosh_Fy"], -184.32 * G, rtol=1e-12)
    assert np.max(r["residual"]) <= 1e-8
    # the rows written as they came are the table (10 significant digits)
    back = read_csv(out)
    for name in ROW:
        np.testing.assert_allclose(back[name], r[name], rtol=1e-9, atol=1e-300)


@pytest.mark.filterwarnings("ignore:overflow encountered:RuntimeWarning",
                            "ignore:invalid value encountered:RuntimeWarning")
def test_cosimulate_reports_an_added_mass_divergence_with_its_rows(fmu_dir):
    # the frozen liquid (184 kg/m) in a 10 kg/m tank under plain Gauss-Seidel: the load
    # held from the step before makes the acceleration's error e_n = -r e_n-1, r = m_l / m
    # = 18.4 (tests/test_masters), so the run grows from round-off until the numbers
    # overflow (1e308 / 1e-17 ~ 18.4^245), the rigid FMU refuses its step even with H / 8,
    # and the run stops: success False, the reason, and every row up to it
    scene = slosh_fmu.load_scene("paper-c-30N-100kg").replace(body={"mass": 10.0})
    r = slosh_fmu.cosimulate(scene, master="gauss-seidel", step=0.01, fidelity="frozen",
                             duration=5.0, fmu_dir=fmu_dir)
    assert not r.success
    assert "discarded even with H / 8" in r.message
    n = len(r.table)
    assert 100 < n < 500
    np.testing.assert_allclose(r.time, 0.01 * np.arange(n), rtol=0, atol=1e-9)
    t_fail = float(r.message.split("t = ")[1].split(" s")[0])
    assert t_fail == pytest.approx(r.time[-1])
    assert np.all(np.isfinite(r["vx"]))
    # the growth factor of the velocity's steps, once the error dominates: -r
    dv = np.diff(r["vx"])[-20:]
    np.testing.assert_allclose(dv[1:] / dv[:-1], -184.32 / 10.0, rtol=1e-6)


# --------------------------------------------------------------------------------------
# misuse
# --------------------------------------------------------------------------------------
@pytest.mark.parametrize("call, match", [
    (lambda: slosh_fmu.cosimulate("paper-c-30N-1000kg", master="newton"),
     (r"master = 'newton' is unknown; valid names are 'jacobi', 'gauss-seidel', 'iterative', "
      r"'aitken', 'iqn-ils'")),
    (lambda: slosh_fmu.cosimulate("paper-c-30N-1000kg", fidelity="cfd"),
     r"fidelity = 'cfd' is unknown; valid names are .*'sph'.*'frozen'"),
    (lambda: slosh_fmu.cosimulate("paper-c-30N-1000kg", extrapolation="quadratic"),
     r"extrapolation = 'quadratic' is unknown; valid names are 'constant', 'linear'"),
    (lambda: slosh_fmu.cosimulate("paper-c-30N-1000kg", step=0.0), r"step = 0.0 must be > 0"),
    (lambda: slosh_fmu.cosimulate("paper-c-30N-1000kg", wall_span=-1.0),
     r"wall_span = -1.0 must be > 0"),
    (lambda: slosh_fmu.cosimulate(42),
     r"scene = 42 must be a Scene, a shipped scene's name or a path"),
    (lambda: slosh_fmu.simulate(3.5), r"scene = 3.5 must be a Scene"),
    (lambda: slosh_fmu.simulate("no-such-scene"),
     r"scene 'no-such-scene' is unknown; shipped scenes are \[.*'paper-a'.*\]"),
    (lambda: slosh_fmu.load_scene("missing/file.toml"),
     r"scene file 'missing/file.toml' does not exist"),
    (lambda: slosh_fmu.simulate("paper-a", dx=-0.1), r"dx = -0.1 must be > 0"),
])
def test_misuse_is_refused_by_name(call, match):
    # refused before any FMU is built or any particle moves
    with pytest.raises(ParameterError, match=match):
        call()


def test_load_scene_and_the_shipped_names():
    names = slosh_fmu.available_scenes()
    assert "paper-c-30N-100kg-dsph" in names and names == sorted(names)
    s = slosh_fmu.load_scene("paper-c-30N-100kg-dsph")
    assert s.body is not None and s.body.mass == 100.0 and s.sph.delta_sph == 0.1
    assert slosh_fmu.load_scene("paper-a").body is None
