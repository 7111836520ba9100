"""The SPH core in the tank frame (SPEC §2-5): rest, load consistency, frame terms.

Reduced resolutions keep the suite fast; each tolerance says what that resolution can
resolve. Full-size comparisons are in benchmarks/validate_core.py.
"""

import math

import numpy as np
import pytest

from slosh_fmu.frame import Kinematics
from slosh_fmu.motion import RampedAcceleration, RampedPitch, RampedSpin
from slosh_fmu.scene import Liquid, SPHSettings, Tank, load_scene, sph_config
from slosh_fmu.simulate import advance_to, simulate
from slosh_fmu.solver import SPHSolver, hydrostatic_lattice

G = 9.81


@pytest.fixture(scope="module")
def rest_run():
    # tank B geometry at rest, 2 s, dx = 24 mm (40 x 8 particles)
    scene = load_scene("rest-b").replace(sph={"dx": 0.024})
    return scene, simulate(scene)


def test_rest_particles_stay_put(rest_run):
    scene, r = rest_run
    assert r.success, r.message
    # spurious motion from the lattice settling: kinetic energy -> rms speed; must be
    # small against sqrt(g d) = 1.37 m/s (measured 0.2 %; allowed 1 %)
    v_rms = np.sqrt(2 * r.table["liquid_kinetic_energy"].max() / r.liquid_mass)
    assert v_rms < 0.01 * math.sqrt(G * scene.liquid.fill_depth)
    # the free surface stays at the still level to a tenth of a spacing
    for col in ("eta_left", "eta_right", "eta_probe"):
        assert np.max(np.abs(r.table[col])) < 0.1 * scene.sph.dx


def test_rest_slosh_force_is_the_weight(rest_run):
    scene, r = rest_run
    W = r.liquid_mass * G
    fy = r.table["slosh_Fy"]
    # at t = 0 the hydrostatic lattice carries its weight to within the kernel's discrete
    # gradient error (Gaussian, h = 1.3 dx: < 1 %); the acoustic ringing that follows
    # (period ~ 4 d / c0) stays within 3 % and averages out:
    assert abs(fy[0] / -W - 1) < 0.01
    assert np.max(np.abs(fy / -W - 1)) < 0.03
    late = r.table["time"] >= 1.0
    assert np.mean(fy[late]) / -W == pytest.approx(1.0, abs=2e-3)
    # symmetry: no horizontal force, no torque about the tank's centre (round-off)
    assert np.max(np.abs(r.table["slosh_Fx"])) < 1e-9 * W
    assert np.max(np.abs(r.table["slosh_Mz"])) < 1e-9 * W * scene.tank.length


def test_no_particle_leaves_the_tank(rest_run):
    scene, r = rest_run
    snap = r.snapshots[-1]
    assert np.all((snap.x > 0) & (snap.x < scene.tank.length) & (snap.y > 0) & (snap.y < scene.tank.height))


def _moving_solver(**sph):
    tank = Tank(0.96, 1.0, cm_x=0.4, cm_y=0.3)  # off-centre C: torques non-trivial
    cfg = sph_config(tank, Liquid(0.192), SPHSettings.from_dict({"dx": 0.024, **sph}), max_accel=2.0)
    kin = lambda t: Kinematics(x=0.01 * t * t, phi=0.2 * t, vx=0.02 * t, omega=0.2 + 0.0 * t,
                               ax=0.02 + 1.5 * math.sin(9 * t), ay=-0.5, alpha=0.3 * math.cos(5 * t))
    s = SPHSolver(cfg, kinematics=kin(0.0))
    return s, kin


@pytest.mark.parametrize("sph", [{"artificial_viscosity": 0.05}, {"preset": "paper"}])
def test_dalembert_and_ghost_sum_agree_to_round_off(sph):
    # SPEC §5: sum m a_abs - sum m g' equals the ghosts' force on the fluid, and the
    # torques agree too when all pair forces are central (pressure, Monaghan AV).
    s, kin = _moving_solver(**sph)
    for _ in range(60):
        dt = s.stable_dt()
        s.step(dt, kin(s.time + dt))
        a, b = s.dalembert_load(), s.wall_load()
        scale = s.liquid_mass() * G
        assert a.fx == pytest.approx(b.fx, abs=1e-9 * scale)
        assert a.fy == pytest.approx(b.fy, abs=1e-9 * scale)
        assert a.mz == pytest.approx(b.mz, abs=1e-9 * scale)


def test_viscous_torque_is_not_central_but_forces_still_agree():
    s, kin = _moving_solver(wall="no-slip")
    s.cfg = s.cfg.__class__(**{**s.cfg.__dict__, "viscosity": 5.0})
    for _ in range(40):
        dt = s.stable_dt()
        s.step(dt, kin(s.time + dt))
    a, b = s.dalembert_load(), s.wall_load()
    scale = s.liquid_mass() * G
    assert a.fx == pytest.approx(b.fx, abs=1e-9 * scale)
    assert a.fy == pytest.approx(b.fy, abs=1e-9 * scale)
    # eqs. 6-7's viscous pair force is not along r_ab: fluid-fluid torques do not cancel
    assert abs(a.mz - b.mz) > 1e-6 * scale * 0.96


def _surface_fit(s, xb_from_c=True):
    """Least-squares line through the surface heights of the tank-frame surface."""
    from slosh_fmu.surface import surface_profile
    xs, ys = surface_profile(s, 41)
    keep = (xs > 0.1 * s.cfg.length) & (xs < 0.9 * s.cfg.length) & np.isfinite(ys)
    return np.polyfit(xs[keep], ys[keep], 1)


def _ramp_time(L, d, n_periods=2):
    # S(t/T) with T an integer number of sloshing periods leaves no residual sloshing
    w1 = math.sqrt(G * math.pi / L * math.tanh(math.pi * d / L))
    return n_periods * 2 * math.pi / w1


def test_constant_acceleration_tilts_the_surface_to_minus_a_over_g():
    L, d, a = 0.96, 0.192, 0.6
    T = _ramp_time(L, d)
    motion = RampedAcceleration(a, T)
    cfg = sph_config(Tank(L, 0.6), Liquid(d), SPHSettings.from_dict({"dx": 0.024}), max_accel=a)
    s = SPHSolver(cfg)
    slopes = []
    for t in np.linspace(T + 0.3, T + 1.5, 5):
        advance_to(s, t, motion.kinematics)
        slopes.append(_surface_fit(s)[0])
    # the slope settles to -a/g = -0.061; residual sloshing and the lattice's
    # discreteness (surface heights resolved to ~0.05 dx over 0.77 m) allow 5 %
    assert np.mean(slopes) == pytest.approx(-a / G, rel=0.05)


def test_slowly_pitched_tank_keeps_its_surface_level():
    L, d, angle = 0.96, 0.192, math.radians(4.0)
    T = _ramp_time(L, d)
    motion = RampedPitch(angle, T)
    cfg = sph_config(Tank(L, 0.6), Liquid(d), SPHSettings.from_dict({"dx": 0.024}))
    s = SPHSolver(cfg)
    slopes = []
    for t in np.linspace(T + 0.3, T + 1.5, 5):
        advance_to(s, t, motion.kinematics)
        slopes.append(_surface_fit(s)[0])
    # level in the inertial frame = slope -tan(phi) in the tank frame (5 %, as above)
    assert np.mean(slopes) == pytest.approx(-math.tan(angle), rel=0.05)


def test_spinning_tank_without_gravity_settles_to_rigid_rotation():
    # Gravity off, constant omega from t = 0 with the liquid co-rotating (v_r = 0): the
    # centrifugal force drives the liquid outward until a circular void sits on the axis;
    # artificial viscosity and delta-SPH dissipate the transient.
    L = H = 0.5
    omega = 4.0
    tank = Tank(L, H)
    cfg = sph_config(tank, Liquid(0.3, gravity=0.0),
                     SPHSettings.from_dict({"dx": 0.025, "preset": "clean", "kernel": "gaussian",
                                            "h_over_dx": 1.3, "artificial_viscosity": 0.2,
                                            "sound_speed": 12.0}))
    motion = RampedSpin(omega, 0.0)
    s = SPHSolver(cfg, kinematics=motion.kinematics(0.0))
    ke_rel = []
    for t in (5.0, 5.5, 6.0):
        advance_to(s, t, motion.kinematics)
        st = s.state
        ke_rel.append(0.5 * np.sum(st.m * (st.vx**2 + st.vy**2)))
    st = s.state
    r = np.hypot(st.x - L / 2, st.y - H / 2)
    void_radius = math.sqrt(L * (H - 0.3) / math.pi)
    # relative motion has died out: relative KE < 1 % of the rigid rotation's KE
    ke_rigid = 0.5 * omega**2 * np.sum(st.m * r**2)
    assert ke_rel[-1] < 0.01 * ke_rigid
    # a circular void centred on the axis: the innermost particles lie on a circle of
    # the void's radius to within a particle spacing (the surface layer's thickness)
    inner = np.sort(r)[:40]
    assert inner.min() == pytest.approx(void_radius, abs=1.5 * cfg.dx)
    centroid = np.array([np.sum(st.m * (st.x - L / 2)), np.sum(st.m * (st.y - H / 2))]) / np.sum(st.m)
    assert np.hypot(*centroid) < 0.1 * cfg.dx
    # the slosh torque about the axis vanishes (vs the scale m omega^2 r^2)
    fx, fy, mz = s.slosh_load()
    assert abs(mz) < 0.02 * ke_rigid * 2


def test_hydrostatic_lattice_fits_the_depth_exactly():
    cfg = sph_config(Tank(0.96, 1.0), Liquid(0.192), SPHSettings.from_dict({"dx": 0.01}))
    st = hydrostatic_lattice(cfg)
    assert (cfg.nx, cfg.ny) == (96, 19)
    # cell centres: the top row sits half a spacing below the still level
    assert st.y.max() + 0.5 * cfg.dx_y == pytest.approx(0.192, rel=1e-12)
    assert np.sum(st.m / st.rho) == pytest.approx(0.96 * 0.192, rel=1e-12)
