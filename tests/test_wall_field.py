"""The conservative wall field (slosh_fmu/sph/wall_field.py): its tables against the
kernel's normalisation, the numba and numpy paths against each other, the force and the
torque against finite differences of the potential, the hydrostatic rest state, and the
pendulum's energy budget closing without the mirror ghosts' non-conservative work."""

import math

import numpy as np
import pytest

from slosh_fmu.scene.derive import sph_config
from slosh_fmu.scene.loader import load_scene
from slosh_fmu.simulation.energy import EnergyLedger
from slosh_fmu.simulation.monolithic import MonolithicSolver
from slosh_fmu.sph.kernels import KERNELS
from gather_oracle import evaluate_gather

from slosh_fmu.sph.pair_loop import evaluate
from slosh_fmu.sph.solver import SPHSolver
from slosh_fmu.sph.wall_field import (
    add_wall_field,
    field_table,
    wall_field_acceleration,
    wall_field_energy,
    wall_field_torque,
)


@pytest.mark.parametrize("kernel", sorted(KERNELS))
def test_tables(kernel):
    """Gt(0) = 1: the image half of a normalised kernel (2 x 1/2); 0 at the support;
    decreasing; Psi' = -Gt (F2) to the trapezoidal rule's order."""
    info = KERNELS[kernel]
    gt, psi = field_table(info.id)
    assert gt[0] == pytest.approx(1.0, abs=1e-8)
    assert gt[-1] == 0.0 and psi[-1] == 0.0
    assert np.all(np.diff(gt) <= 1e-15)
    s = np.linspace(0.0, info.support, gt.size)
    np.testing.assert_allclose(np.gradient(psi, s)[1:-1], -gt[1:-1], atol=2e-4)


def _tilted_state(kernel="gaussian", h_over_dx=1.3):
    """Tank B's liquid at rest, jittered, with the tank tilted by 0.2 rad (gravity has a
    component along every wall)."""
    sc = load_scene("rest-b").replace(sph={"dx": 0.03, "kernel": kernel, "h_over_dx": h_over_dx,
                                           "wall_pressure": "field"})
    cfg = sph_config(sc.tank, sc.liquid, sc.sph)
    s = SPHSolver(cfg).state
    rng = np.random.default_rng(3)
    s.x += rng.uniform(-0.2, 0.2, s.n) * cfg.dx
    s.y += rng.uniform(-0.2, 0.2, s.n) * cfg.dx
    return cfg, s, 0.2


def test_numba_and_numpy_paths_agree_and_the_force_is_minus_grad_v():
    cfg, s, phi = _tilted_state()
    out = np.zeros((s.n, 7))
    from slosh_fmu.mechanics.frame import to_body
    gxb, gyb = to_body(phi, 0.0, -cfg.gravity)
    add_wall_field(s.x, s.y, s.m, cfg.length, cfg.height, gxb, gyb, cfg.h, cfg.support_radius,
                   field_table(cfg.kernel_id), out)
    ax, ay = wall_field_acceleration(s.x, s.y, cfg, phi)
    np.testing.assert_allclose(out[:, 0], ax, atol=1e-12)
    np.testing.assert_allclose(out[:, 1], ay, atol=1e-12)
    np.testing.assert_allclose(out[:, 5:7], s.m[:, None] * out[:, 0:2], rtol=1e-14)
    # -dV/dr of the particles near the floor and the left wall, by central differences
    near = np.flatnonzero((s.y < cfg.support_radius) | (s.x < cfg.support_radius))[:20]
    eps = 1e-7
    for i in near:
        for arr, acc in ((s.x, ax), (s.y, ay)):
            arr[i] += eps
            vp = wall_field_energy(s.x, s.y, s.m, cfg, phi)
            arr[i] -= 2 * eps
            vm = wall_field_energy(s.x, s.y, s.m, cfg, phi)
            arr[i] += eps
            # Psi is the exact integral of the interpolated Gt: V is the force's potential
            # (abs: the difference quotient's round-off, 1e-16 V / eps ~ 1e-8 here)
            assert -(vp - vm) / (2 * eps) == pytest.approx(s.m[i] * acc[i], rel=1e-6, abs=1e-6)
    # (F3): the torque is -dV/dphi
    d = 1e-6
    dv = (wall_field_energy(s.x, s.y, s.m, cfg, phi + d) - wall_field_energy(s.x, s.y, s.m, cfg, phi - d)) / (2 * d)
    assert wall_field_torque(s.x, s.y, s.m, cfg, phi) == pytest.approx(-dv, rel=1e-6)


def test_evaluate_with_the_field_symmetric_equals_gather():
    cfg, s, phi = _tilted_state()
    solver = SPHSolver(cfg, state=s)
    pp = tuple(solver.pair_params(phi))
    tab = field_table(cfg.kernel_id)
    a, _ = evaluate(s.x, s.y, s.vx, s.vy, s.rho, s.m, cfg.length, cfg.height, cfg.noslip, pp, False, tab, None)
    b, _ = evaluate_gather(s.x, s.y, s.vx, s.vy, s.rho, s.m, cfg.length, cfg.height, cfg.noslip, pp, False, tab)
    np.testing.assert_allclose(a, b, rtol=0.0, atol=1e-11 * np.max(np.abs(a)))


@pytest.mark.parametrize("kernel, h_over_dx, bound", [("gaussian", 1.3, 0.03), ("wendland-c2", 1.5, 0.05)])
def test_rest_state_the_field_holds_the_bottom_layers(kernel, h_over_dx, bound):
    """Tank B's hydrostatic lattice at dx = 10 mm: the plain mirror leaves the first layer
    with 0.4 g too little support (continuum: 1 - Gt(dx / 2 h) = 0.41 for the Gaussian);
    the field restores it to within a few % of g. Regression guard: measured 2.5 %
    (Gaussian) and 4.8 % (Wendland C2) on the fixed lattice (no time stepping: only a
    change of the field's tables or kernels moves them), bounds 3 % and 5 %; the
    hydrostatic mirror ghosts give 1.6-1.8 %."""
    sc = load_scene("rest-b").replace(sph={"dx": 0.01, "kernel": kernel, "h_over_dx": h_over_dx})
    cfg = sph_config(sc.tank, sc.liquid, sc.sph)
    solver = SPHSolver(cfg)
    s = solver.state
    pp = solver.pair_params(0.0)
    plain = tuple(pp._replace(gxb=0.0, gyb=0.0))
    bottom = s.y < cfg.dx
    a_plain, _ = evaluate(s.x, s.y, s.vx, s.vy, s.rho, s.m, cfg.length, cfg.height, cfg.noslip, plain, False)
    a_field, _ = evaluate(s.x, s.y, s.vx, s.vy, s.rho, s.m, cfg.length, cfg.height, cfg.noslip,
                          tuple(pp), False, field_table(cfg.kernel_id), None)
    g = cfg.gravity
    assert 1.0 - a_plain[bottom, 1].mean() / g > 0.3
    assert abs(1.0 - a_field[bottom, 1].mean() / g) < bound


def test_pendulum_energy_budget_closes_with_the_field():
    """The pendulum scene (XSPH off, inviscid) at dx = 20 mm over one swing with
    wall_pressure = field (plain mirror ghosts, their pressures not clamped, the wall
    field): E + V_field changes only by what the time integration does not conserve;
    P_nc's work stays below 0.5 % of the swing's kinetic energy (regression guard:
    measured 0.03 % over the 2.3 s here, 0.2 % over 4.5 s, 0.00 % at dt / 2; with the
    ghosts' hydrostatic pressure 6.6 % over 4.5 s: test_monolithic), and the budget closes
    to 0.5 % (measured 0.03 % here, 0.2 % over 4.5 s, 0.01 % at dt / 2: the time
    integration's error). The slosh torque the tank feels includes (F3): both load paths
    agree to round-off (measured 2.5e-10 of the load)."""
    # the conservative pair terms alone: the paper's (standard scheme, no density diffusion,
    # which moves energy outside the ledger's terms), XSPH off, at the measured values' c0 =
    # 10 sqrt(g d) = 12.1 m/s (the moving tank's automatic 28 m/s raises the pressures, and
    # the two load paths' round-off with them, 5-fold: 1.8e-8 of the load measured)
    scene = load_scene("pendulum").replace(sph={"preset": "paper", "xsph": 0.0, "dx": 0.02,
                                                "wall_pressure": "field",
                                                "sound_speed": 10 * math.sqrt(9.81 * 0.15)})
    mono = MonolithicSolver.from_scene(scene)
    ledger = EnergyLedger(mono)
    for k in range(1, 231):
        ledger.advance_to(0.01 * k)
        ledger.sample()
    T = ledger.table()
    swing = np.max(T["tank_kinetic"] + T["liquid_kinetic"])
    assert np.max(np.abs(T["wall_field"])) > 0.0
    assert np.max(np.abs(T["work_nc"])) < 5e-3 * swing
    assert np.max(np.abs(T["residual"])) < 5e-3 * swing
    ghost_sum = mono.slosh_load()
    dalembert = mono.liquid.slosh_load()
    scale = np.max(np.abs(ghost_sum))
    np.testing.assert_allclose(ghost_sum, dalembert, rtol=0.0, atol=1e-9 * scale)
    assert abs(mono.liquid.wall_field_torque()) > 1e-6 * abs(ghost_sum[2])
