"""Master algorithms over the two FMUs against the monolithic solver.

Paper case C (30 N, 1000 kg) at dx = 32 mm over 0.6 s: weak enough coupling for the
explicit schemes to be in their asymptotic range, so their order shows.
"""

import math
import warnings

import numpy as np
import pytest

from shared_fmus import shared_fmu_dir  # noqa: F401  (the fixture fmu_dir)

from slosh_fmu.cosim.masters import IMPLICIT_WALL_SPAN
from slosh_fmu.cosim.run import cosimulate
from slosh_fmu.errors import CouplingWarning, ParameterError
from slosh_fmu.scene.loader import load_scene
from slosh_fmu.studies.compare import common_times, compare

DURATION = 0.6


@pytest.fixture(scope="module")
def sweep(fmu_dir):
    # the schemes' order in H: coupled at exactly each H (the tank-wall limit, 5.3 ms for
    # this 1000 kg/m tank, would split the longer steps; test_tank_wall_limit_* test it)
    scene = load_scene("paper-c-30N-1000kg").replace(sph={"dx": 0.032})
    rows, ref = compare(scene, steps=(0.02, 0.01, 0.005), masters=("jacobi", "gauss-seidel"),
                        duration=DURATION, fmu_dir=fmu_dir, wall_limit=False)
    rows_i, _ = compare(scene, steps=(0.02, 0.005), masters=("iqn-ils",), duration=DURATION,
                        fmu_dir=fmu_dir, reference=ref, wall_limit=False)
    rows_a, _ = compare(scene, steps=(0.01,), masters=("aitken",), duration=DURATION,
                        fmu_dir=fmu_dir, reference=ref, wall_limit=False)
    return {(r["master"], r["step"]): r for r in rows + rows_i[1:] + rows_a[1:]}


@pytest.mark.parametrize("master", ["jacobi", "gauss-seidel"])
def test_explicit_masters_converge_at_first_order(sweep, master):
    e = [sweep[(master, h)]["x"] for h in (0.02, 0.01, 0.005)]
    v = [sweep[(master, h)]["vx"] for h in (0.02, 0.01, 0.005)]
    # a held (zero-order) exchange is first order in H: halving H halves the error. The
    # next order moves the ratio by about its relative size at the coarser H: 0.03 for a
    # frozen liquid at H = 20 ms (tests/test_masters), omega_1 H = 0.085 for the sloshing
    # one. Measured ratios x 1.97-2.01, v 1.94-1.98 (both masters): 2 +- 0.15.
    for a, b in zip(e, e[1:]):
        assert a / b == pytest.approx(2.0, abs=0.15)
    for a, b in zip(v, v[1:]):
        assert a / b == pytest.approx(2.0, abs=0.15)


@pytest.mark.parametrize("master, h", [("iqn-ils", 0.02), ("iqn-ils", 0.005), ("aitken", 0.01)])
def test_iterative_masters_meet_their_tolerance_and_beat_explicit(sweep, master, h):
    r = sweep[(master, h)]
    assert r["success"]
    assert r["max_residual"] <= 1e-6  # the masters' tol, relative, at every step
    # regression guard: measured 2.0-2.1 sweeps (IQN-ILS), 3.2 (Aitken); for an affine
    # interface map they need 2 and 3 (tests/test_masters), the SPH liquid's is affine but
    # for its acoustic response: < 5
    assert r["iterations"] < 5
    # regression guard: the implicit error against monolithic measured 2.4-3.7 % of
    # Gauss-Seidel's in x, 0.7-1.2 % in v: what is left is the held mean load within a
    # step and the SPH's response to the exchange at t_n, which no closed form gives;
    # 10 % is three times the largest measured
    gs = sweep[("gauss-seidel", h)]
    assert r["x"] < 0.1 * gs["x"] and r["vx"] < 0.1 * gs["vx"]


def test_iterative_error_falls_with_h(sweep):
    # measured: a quarter of H gives 0.39 (x) and 0.50 (v) of the error, an order of 0.5-0.7
    # (the SPH's response to each exchange does not fall as H^2): asserted falls
    assert sweep[("iqn-ils", 0.005)]["x"] < sweep[("iqn-ils", 0.02)]["x"]
    assert sweep[("iqn-ils", 0.005)]["vx"] < sweep[("iqn-ils", 0.02)]["vx"]


def test_unknown_master_is_refused(fmu_dir):
    scene = load_scene("paper-c-30N-1000kg").replace(sph={"dx": 0.032})
    with pytest.raises(ParameterError, match="master = 'newton'.*gauss-seidel"):
        cosimulate(scene, master="newton", step=0.01, duration=0.02, fmu_dir=fmu_dir)


def test_tank_wall_limit_keeps_iqn_ils_right_for_a_light_tank(fmu_dir):
    """Tank B's liquid (184 kg/m) in a 1.84 kg/m tank (m_liq / m = 100) pushed by 30 N,
    dx = 48 mm, 0.3 s. The tank rattles against the liquid's wall layer at omega_w =
    sqrt(k_x / m) = 2920 rad/s; with the exchange held over H = 5 ms (omega_w H = 15)
    IQN-ILS converges (or, where a sweep is discarded, ends the step with its best
    iterate), yet to a tank that follows the liquid's acoustic ringing: its velocity is off
    the linear model's by 29 times the model's amplitude (measured; asserted: more than
    the amplitude). With the master's tank-wall limit
    (theory.md eq. (77): 15 substeps of omega_w h <= 0.25 kappa = 1) it is the monolithic
    solver's answer: the two differ by 2.0e-5 of the amplitude (measured; 1.0e-5 with
    kappa = 1, 59 substeps; regression guard 1e-4: two O(h) discretisations), and both by
    2.0 % from the linear mechanical model (the SPH liquid at 4 layers; regression guard 5 %, as
    test_monolithic's 2.9 % over 0.5 s). The explicit Gauss-Seidel master is not saved by
    the limit: m0 / m ~ 20 is past its added-mass limit (r > 1, tests/test_masters), and
    its tank rattles by 6.9 times the amplitude (measured)."""
    from slosh_fmu.simulation.monolithic import MonolithicSolver, simulate_coupled
    from slosh_fmu.theory.references import coupled_references

    scene = load_scene("paper-c-500N-100kg").replace(
        sph={"dx": 0.048}, body={"mass": 1.843, "push_amplitude": 30.0})
    duration = 0.3
    mono = simulate_coupled(scene, duration=duration)
    m_liq = mono.liquid_mass
    runs = {lim: cosimulate(scene, master="iqn-ils", step=0.005, duration=duration,
                            fmu_dir=fmu_dir, wall_limit=lim) for lim in (True, False)}
    omega_w = MonolithicSolver.from_scene(scene).tank_wall_omega
    for lim, r in runs.items():
        assert r.success, r.message
        assert r.table["substeps"][-1] == (
            math.ceil(0.005 * omega_w / (0.25 * IMPLICIT_WALL_SPAN) - 1e-9) if lim else 1)
    # with the limit: converged at every step. Without it the interface map is rough (the
    # tank rings with the wall layer) and a sweep may be discarded, the step then finished
    # with its best iterate (the master's safeguard), so no bound on its residual.
    assert runs[True].table["residual"].max() <= 1e-6
    T = runs[True].table
    v_lin = coupled_references(scene, T["time"], m_liq)["vx_linear"]
    scale = np.max(np.abs(v_lin))
    ia, ib = common_times(mono.table["time"], T["time"])
    assert np.max(np.abs(T["vx"] - v_lin)) < 0.05 * scale
    assert np.max(np.abs(T["vx"][ib] - mono.table["vx"][ia])) < 1e-4 * scale
    off = runs[False].table
    assert np.max(np.abs(off["vx"] - v_lin)) > 1.0 * scale
    gs = cosimulate(scene, master="gauss-seidel", step=0.005, duration=duration, fmu_dir=fmu_dir)
    assert np.max(np.abs(gs.table["vx"] - v_lin)) > 1.0 * scale


def test_main_job_scene_co_simulates_as_the_monolithic_solver(fmu_dir):
    """The README's main job (paper-c-30N-100kg with the default liquid, IQN-ILS, H = 5 ms)
    at dx = 48 mm instead of 12 mm, its first 2.5 s (the peak push and the first sloshing
    periods; the whole 10 s at 12 mm is the benchmark's), split by the tank-wall limit into
    ceil(omega_w H / (0.25 kappa)) substeps (theory.md eq. (77), kappa = 4), with the ringing watch quiet, and the tank's velocity
    that of the monolithic solver at the same dx (an independent code path: one process,
    liquid and tank in the same half steps). Bound: each substep the tank takes the
    converged load F~ while the liquid's momentum changes by its own F, within the residual
    tol (1 + |F|) (theory.md §8), so the velocities part by at most t tol (1 + max |F|) / m
    (4.6e-5 m/s over 2.5 s, the load's norm holding the liquid's weight; measured 1.3e-6
    m/s over the whole 10 s). (Gauss-Seidel feeds
    this light tank's tank-wall mode with the default liquid: tests/test_ringing.py.) The
    liquid's own accuracy against linear theory is test_monolithic's and test_paper_cases'."""
    from slosh_fmu.simulation.monolithic import MonolithicSolver, simulate_coupled

    scene = load_scene("paper-c-30N-100kg").replace(sph={"dx": 0.048})
    duration = 2.5
    with warnings.catch_warnings():
        warnings.simplefilter("error", CouplingWarning)
        r = cosimulate(scene, master="iqn-ils", step=0.005, duration=duration, fmu_dir=fmu_dir)
    assert r.success, r.message
    T = r.table
    omega_w = MonolithicSolver.from_scene(scene).tank_wall_omega
    assert T["time"][-1] == pytest.approx(duration)
    assert T["substeps"].max() == math.ceil(0.005 * omega_w / (0.25 * IMPLICIT_WALL_SPAN) - 1e-9)
    tol = 1e-6   # the master's default
    assert T["residual"].max() <= tol
    mono = simulate_coupled(scene, duration=duration).table
    ia, ib = common_times(mono["time"], T["time"])
    force = np.sqrt(T["slosh_Fx_mean"]**2 + T["slosh_Fy_mean"]**2 + T["slosh_Mz_mean"]**2)
    bound = duration * tol * (1.0 + force.max()) / scene.body.mass
    assert np.max(np.abs(T["vx"][ib] - mono["vx"][ia])) < bound
