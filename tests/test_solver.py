"""The SPH core in the tank frame (theory.md §1-§4): rest, load consistency, frame terms.

Reduced resolutions keep the suite fast; each tolerance says what that resolution can
resolve. Full-size comparisons are in benchmarks/validate_core.py.
"""

import dataclasses
import math

import numpy as np
import pytest
from gather_oracle import evaluate_gather

from slosh_fmu.mechanics.frame import Kinematics
from slosh_fmu.mechanics.motion import (
    RampedAcceleration,
    RampedPitch,
    RampedSpin,
    SwayCosine,
    SwaySine,
)
from slosh_fmu.scene.derive import sph_config
from slosh_fmu.scene.loader import load_scene
from slosh_fmu.scene.model import Liquid, SPHSettings, Tank
from slosh_fmu.simulation.prescribed import advance_to, simulate
from slosh_fmu.sph.solver import DT_COLLAPSE, SPHSolver, hydrostatic_lattice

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
    # theory.md §4: sum m a_abs - sum m g' equals the ghosts' force on the fluid, and the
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
    # 0.02 s (the torque mismatch grows with time: 3.5e-6 scale there, measured)
    while s.time < 0.02:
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
    from slosh_fmu.sph.surface import surface_profile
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


# -- the symmetric pair loops against the gather loops (independent code path) -------------
def _scrambled_state(kernel, viscosity=0.5, av=0.05, delta=0.1, seed=1):
    """A perturbed, moving, compressed liquid touching all four walls (lid ghosts too)."""
    from slosh_fmu.sph import pair_loop as forces  # noqa: F401
    tank = Tank(0.5, 0.16, cm_x=0.2, cm_y=0.1)
    cfg = sph_config(tank, Liquid(0.13, viscosity=viscosity),
                     SPHSettings.from_dict({"preset": "paper", "dx": 0.01, "kernel": kernel,
                                            "artificial_viscosity": av, "delta_sph": delta}),
                     max_accel=2.0)  # theory.md §1's terms (the schemes: tests/test_schemes.py)
    s = SPHSolver(cfg)
    rng = np.random.default_rng(seed)
    st = s.state
    n = st.n
    x = np.clip(st.x + rng.uniform(-0.3, 0.3, n) * cfg.dx, 1e-4, tank.length - 1e-4)
    y = np.clip(st.y + 0.025 + rng.uniform(-0.3, 0.3, n) * cfg.dx, 1e-4, tank.height - 1e-4)
    vx, vy = 0.1 * rng.normal(size=n), 0.1 * rng.normal(size=n)
    rho = st.rho * (1 + 1e-3 * rng.normal(size=n))
    return s, (x, y, vx, vy, rho, st.m, cfg.length, cfg.height)


@pytest.mark.threads
@pytest.mark.parametrize("kernel", ["wendland-c2", "gaussian", "cubic-spline"])
@pytest.mark.parametrize("noslip", [False, True])
def test_symmetric_pair_loop_equals_the_gather_loop(kernel, noslip):
    # Same sums in another order (each pair once, Newton's third law): every rate of every
    # particle, with AV, delta-SPH, viscosity (strain-rate pass) and XSPH, agrees to
    # round-off: 1e-12 of each column's largest value (measured ~1e-15), serial and
    # threaded (coloured column blocks).
    from slosh_fmu.sph import pair_loop as forces
    s, args = _scrambled_state(kernel)
    pp = tuple(s.pair_params(0.1))
    ref, ng_ref = evaluate_gather(*args, noslip, pp, False)
    assert np.any(args[1] > s.cfg.height - s.cfg.support_radius)  # lid ghosts exercised
    scale = np.max(np.abs(ref), axis=0)
    assert np.all(scale > 0)
    for parallel in (False, True):
        out, ng = forces.evaluate(*args, noslip, pp, parallel)
        assert ng == ng_ref
        assert np.max(np.abs(out - ref) / scale) < 1e-12


def test_symmetric_pair_loop_without_optional_terms():
    # the paper preset's path (no AV, no delta-SPH, inviscid) against the gather loop
    from slosh_fmu.sph import pair_loop as forces
    s, args = _scrambled_state("wendland-c2", viscosity=0.0, av=0.0, delta=0.0, seed=2)
    pp = tuple(s.pair_params(-0.3))
    ref, _ = evaluate_gather(*args, False, pp, False)
    out, _ = forces.evaluate(*args, False, pp, False)
    assert np.max(np.abs(out - ref) / np.max(np.abs(ref), axis=0)) < 1e-12


def test_column_blocks_colouring():
    # every block at least two columns wide, blocks cover the grid in order: the even
    # blocks (and the odd ones) then never write into the same columns
    from slosh_fmu.sph.pair_loop import column_blocks
    rng = np.random.default_rng(0)
    for ncx in (4, 5, 9, 40):
        ncy = 7
        counts = rng.integers(0, 5, ncx * ncy)
        counts[: ncx * ncy // 2] = 0  # empty half: boundaries still valid
        start = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
        for nblocks in (2, 4, 8):
            b = column_blocks(start, ncx, ncy, nblocks)
            assert b[0] == 0 and b[-1] == ncx and (len(b) - 1) % 2 == 0
            assert np.all(np.diff(b) >= 2)


def test_resorting_by_cell_keeps_the_physics():
    # Re-sorting the particle arrays by cell changes only the order of the sums: a run
    # re-sorted every step and one never re-sorted give the same loads and the same
    # set of particles to round-off after 30 steps of a moving, rotating tank.
    runs = []
    for interval in (1, 0):
        s, kin = _moving_solver(artificial_viscosity=0.05)
        s.resort_interval = interval
        for _ in range(30):
            dt = 2e-4
            s.step(dt, kin(s.time + dt))
        runs.append(s)
    a, b = runs
    assert not np.array_equal(a.state.x, b.state.x)  # the order did change
    scale = a.liquid_mass() * G
    for la, lb in ((a.dalembert_load(), b.dalembert_load()), (a.wall_load(), b.wall_load())):
        assert la.fx == pytest.approx(lb.fx, abs=1e-9 * scale)
        assert la.fy == pytest.approx(lb.fy, abs=1e-9 * scale)
        assert la.mz == pytest.approx(lb.mz, abs=1e-9 * scale)
    # the same particles: sort both states by (m, x, y) and compare
    ka = np.lexsort((a.state.y, a.state.x))
    kb = np.lexsort((b.state.y, b.state.x))
    for name in ("x", "y", "vx", "vy", "rho"):
        np.testing.assert_allclose(getattr(a.state, name)[ka], getattr(b.state, name)[kb],
                                   rtol=1e-9, atol=1e-12)
    # and every per-particle array moved with its particle: a's frame accelerations are
    # those of b's particles
    np.testing.assert_allclose(a.ax[ka], b.ax[kb], rtol=1e-7, atol=1e-9)


@pytest.mark.parametrize("omega, alpha", [(0.0, 0.0), (0.7, 0.0), (0.0, -1.3), (0.4, 2.0)])
def test_fused_frame_terms_equal_eq_9(omega, alpha):
    # the solver's one-pass frame terms (with the no-rotation shortcut) against eq. 9 as
    # frame.relative_acceleration writes it (round-off)
    from slosh_fmu.mechanics.frame import relative_acceleration, relative_acceleration_from_rates
    rng = np.random.default_rng(3)
    n = 50
    x, y, vx, vy = rng.uniform(0, 1, n), rng.uniform(0, 1, n), rng.normal(size=n), rng.normal(size=n)
    rates = rng.normal(size=(n, 7))
    a1, b1, a2, b2 = (np.empty(n) for _ in range(4))
    args = (0.3, -9.7, 0.4, -0.2, omega, alpha)
    relative_acceleration(x - 0.45, y - 0.3, vx, vy, rates[:, 0].copy(), rates[:, 1].copy(), *args, a1, b1)
    relative_acceleration_from_rates(x, y, 0.45, 0.3, vx, vy, rates, *args, a2, b2)
    np.testing.assert_allclose(a2, a1, rtol=0, atol=1e-13)
    np.testing.assert_allclose(b2, b1, rtol=0, atol=1e-13)


def test_serial_and_threaded_builds_have_their_own_cache_entries():
    # numba's disk cache keys a function by qualified name and line, not by compile
    # flags: the serial build of a threaded loop must be a differently named function,
    # or one build's cached code is loaded for both (the serial path ran threaded)
    import gather_oracle

    from slosh_fmu.sph import pair_loop as forces
    pairs = [(gather_oracle.interactions, gather_oracle.interactions_serial),
             (gather_oracle.velocity_gradient, gather_oracle.velocity_gradient_serial),
             (forces.interactions_sym, forces.interactions_sym_serial),
             (forces.gradient_sym, forces.gradient_sym_serial)]
    for threaded, serial in pairs:
        assert threaded.targetoptions.get("parallel") and not serial.targetoptions.get("parallel")
        assert threaded.py_func.__qualname__ != serial.py_func.__qualname__


# --------------------------------------------------------------------------------------
# the multi-step path (SPHSolver.advance_prescribed) against the step-by-step loop
# --------------------------------------------------------------------------------------
def _state_arrays(s):
    st = s.state
    return {"x": st.x, "y": st.y, "vx": st.vx, "vy": st.vy, "rho": st.rho, "m": st.m, "ax": s.ax,
            "ay": s.ay, "rates": s.rates, "eval_vx": s.evaluated_velocity()[0],
            "eval_vy": s.evaluated_velocity()[1]}


def _pair_of_solvers(motion, tank=None, **sph):
    tank = tank or Tank(0.96, 1.0, cm_x=0.4, cm_y=0.3)
    cfg = sph_config(tank, Liquid(0.192), SPHSettings.from_dict({"dx": 0.024, **sph}),
                     max_accel=max(motion.max_accel, 1.0))
    return [SPHSolver(cfg, kinematics=motion.kinematics(0.0)) for _ in range(2)]


@pytest.mark.parametrize("motion, sph", [
    # paper case B's sway, the paper preset (Gaussian, XSPH, inviscid)
    (SwaySine(0.005, 4.387), {"preset": "paper"}),
    # a pitching tank (gravity's body components change every step), AV, delta-SPH,
    # a no-slip viscous liquid (the strain-rate pass)
    (RampedPitch(0.3, 0.2), {"preset": "clean", "wall": "no-slip"}),
    (SwayCosine(0.02, 12.0), {"preset": "clean", "kernel": "cubic-spline"}),
])
def test_multi_step_path_equals_the_step_by_step_loop(motion, sph):
    # The multi-step path runs the same compiled kernels in the same order as
    # simulate.advance_to's loop of SPHSolver.step (stable dt, landing exactly on each
    # target, re-sort every 10 steps, health checks): the same particle state to
    # round-off (allowed 1e-12 of each array's largest value; measured bit-identical)
    # after 400-550 steps to 20 sample times.
    ref, fast = _pair_of_solvers(motion, **sph)
    if sph.get("wall") == "no-slip":  # a viscous liquid: the strain-rate pass runs
        for s in (ref, fast):
            s.cfg = dataclasses.replace(s.cfg, viscosity=0.05)
    targets = 0.01 * np.arange(1, 21)
    for t in targets:
        n_ref = advance_to(ref, t, motion.kinematics)
        n_fast = fast.advance_prescribed(t, motion)
        assert n_fast == n_ref
        assert fast.time == ref.time == t
    assert ref.step_count > 300 and fast.step_count == ref.step_count
    a, b = _state_arrays(ref), _state_arrays(fast)
    for name in a:
        scale = np.max(np.abs(a[name])) + 1e-300
        assert np.max(np.abs(b[name] - a[name])) <= 1e-12 * scale, name
    assert fast.kin == ref.kin and fast.info == ref.info and fast.total_guard == ref.total_guard
    assert fast.stable_dt() == pytest.approx(ref.stable_dt(), rel=1e-12)
    la, lb = ref.slosh_load(), fast.slosh_load()
    assert lb == pytest.approx(la, rel=1e-10, abs=1e-12 * ref.liquid_mass() * G)


def test_user_motions_take_the_step_by_step_path():
    # a Prescribed motion (Python callables) has no compiled kinematics: advance_prescribed
    # declines without stepping, simulate.advance_motion falls back to advance_to
    from slosh_fmu.mechanics.motion import Prescribed
    from slosh_fmu.simulation.prescribed import advance_motion
    w = 4.0
    motion = Prescribed(lambda t: (0.005 * math.sin(w * t), 0.0, 0.0),
                        lambda t: (0.005 * w * math.cos(w * t), 0.0, 0.0),
                        lambda t: (-0.005 * w * w * math.sin(w * t), 0.0, 0.0), max_accel=0.08)
    ref, s = _pair_of_solvers(motion)
    assert s.advance_prescribed(0.01, motion) is None and s.step_count == 0
    assert advance_motion(s, 0.02, motion) == advance_to(ref, 0.02, motion.kinematics) > 0
    np.testing.assert_array_equal(s.state.x, ref.state.x)


def _diverging_pair(what):
    """Two equal solvers whose run fails one health check a few dozen steps in."""
    motion = SwaySine(0.005, 4.387)
    ref, fast = _pair_of_solvers(motion, preset="clean")
    for s in (ref, fast):
        if what == "density":  # the start's acoustic ringing crosses this limit ~30 steps in
            s.cfg = dataclasses.replace(s.cfg, density_error_limit=1.012 * s.density_error_max())
        elif what == "non-finite":  # an infinite velocity: inf - inf in the sums -> NaN
            s.state.vx[7] = math.inf
        elif what == "dt":  # a particle at 2000 c0: dt collapses (first step)
            s.state.vx[0] = 2.0 / DT_COLLAPSE * s.cfg.c0
    return motion, ref, fast


@pytest.mark.parametrize("what, check", [("density", "max |rho/rho0 - 1|"),
                                         ("non-finite", "non-finite"),
                                         ("dt", "time step dt (s)")])
def test_multi_step_path_reports_a_blow_up_like_the_step_path(what, check):
    # the same check fails at the same step, with the same time, check name and value,
    # and the state is left as the step-by-step path leaves it
    from slosh_fmu.errors import SimulationDiverged
    motion, ref, fast = _diverging_pair(what)
    errs = []
    for s, adv in ((ref, lambda t: advance_to(ref, t, motion.kinematics)),
                   (fast, lambda t: fast.advance_prescribed(t, motion))):
        with pytest.raises(SimulationDiverged) as info:
            for t in 0.01 * np.arange(1, 21):
                adv(t)
        errs.append(info.value)
    e_ref, e_fast = errs
    assert e_ref.check.startswith(check)
    assert (e_fast.time, e_fast.check, e_fast.value, str(e_fast)) == \
        (e_ref.time, e_ref.check, e_ref.value, str(e_ref))
    assert f"t = {e_ref.time:.6g} s" in str(e_fast)
    assert fast.step_count == ref.step_count and fast.time == ref.time
    if what == "density":
        assert ref.step_count > 10  # failed mid-batch, not on the first step
    np.testing.assert_array_equal(fast.state.x, ref.state.x)


def test_int_kinematics_compile_nothing_new():
    # Kinematics(ax=1) with ints: the solver takes them as floats, so the compiled loops
    # keep the signatures a float run made (an int typed the pair parameters anew: a
    # second cold compile of the pair loop, some 45 s)
    from slosh_fmu.mechanics import frame as frame_module
    from slosh_fmu.sph import pair_loop
    cfg = sph_config(Tank(0.4, 0.4), Liquid(0.1), SPHSettings.from_dict({"dx": 0.025}))
    kernels = (pair_loop.evaluate, frame_module.relative_acceleration_from_rates)
    floats = SPHSolver(cfg, kinematics=Kinematics(ax=0.5, omega=0.1))
    floats.step(1e-4, Kinematics(ax=0.5, omega=0.1))
    before = [len(k.signatures) for k in kernels]
    ints = SPHSolver(cfg, kinematics=Kinematics(ax=1, omega=0))
    ints.step(1e-4, Kinematics(ax=1, omega=0))
    ints.set_kinematics(Kinematics(ax=2, alpha=1))
    assert [len(k.signatures) for k in kernels] == before
    assert all(type(v) is float for v in ints.kin)
