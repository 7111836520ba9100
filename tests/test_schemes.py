"""The schemes of slosh_fmu/sph/schemes.py (docs/liquid.md): their names, the new pair terms
against the gather loop (an independent code path, every pair from both sides), their
conservation laws, the renormalised gradient's exactness, the two hydrostatic fixes, the
shifting's free-surface treatment, the lagged gradient on the multi-step path, and coarse
runs at rest and in free decay.

The new terms exist in the symmetric loop and in the gather loop alike, so the gather loop
is their oracle here; tests/test_solver.py's comparison covers theory.md §1's terms.
"""

import math

import numpy as np
import pytest
from gather_oracle import evaluate_gather
from potential_flow import mode1_amplitude, mode1_velocity

from slosh_fmu.errors import ParameterError
from slosh_fmu.mechanics.frame import Kinematics
from slosh_fmu.mechanics.motion import Rest, SwaySine
from slosh_fmu.scene import Liquid, SPHSettings, Tank, load_scene, sph_config
from slosh_fmu.simulation.prescribed import advance_motion, advance_to
from slosh_fmu.sph import pair_loop as forces
from slosh_fmu.sph.solver import SPHSolver
from slosh_fmu.sph.wall_field import field_table

G = 9.81
L, D = 0.96, 0.192
K1 = math.pi / L
OMEGA1 = math.sqrt(G * K1 * math.tanh(K1 * D))


def test_scheme_and_viscous_term_names_are_checked():
    for key, valid in (("scheme", "'standard', 'delta-sph', 'delta-plus', 'riemann'"),
                       ("viscous_term", "'strain-rate', 'laplacian'")):
        with pytest.raises(ParameterError) as info:
            SPHSettings.from_dict({"dx": 0.01, key: "bogus"})
        assert f"sph.{key} = 'bogus'" in str(info.value) and valid in str(info.value)
    with pytest.raises(ParameterError, match="riemann_limiter"):
        SPHSettings.from_dict({"dx": 0.01, "riemann_limiter": -1.0})
    s = load_scene("paper-b").replace(sph={"preset": "robust"}).sph
    assert (s.scheme, s.kernel, s.delta_sph, s.artificial_viscosity) == ("delta-sph", "wendland-c2",
                                                                         0.1, 0.0)
    # the shipped scenes run the default; the paper's settings are unchanged in its preset
    assert load_scene("paper-b").sph.scheme == "delta-sph"
    assert load_scene("paper-b").replace(sph={"preset": "paper"}).sph.scheme == "standard"


# ------------------------------------------------ the new pair terms against the gather loop
def _scrambled(sph, viscosity=0.0, kin=Kinematics(phi=0.05, ax=1.0, ay=-0.5, omega=0.7, alpha=-1.3),
               seed=1):
    """A perturbed, moving, compressed liquid touching all four walls (lid ghosts too) in a
    rotating, accelerating tank."""
    tank = Tank(0.5, 0.16, cm_x=0.2, cm_y=0.1)
    cfg = sph_config(tank, Liquid(0.13, viscosity=viscosity),
                     SPHSettings.from_dict({"dx": 0.01, **sph}), max_accel=2.0)
    s = SPHSolver(cfg, kinematics=kin)
    rng = np.random.default_rng(seed)
    st = s.state
    n = st.n
    x = np.clip(st.x + rng.uniform(-0.3, 0.3, n) * cfg.dx, 1e-4, tank.length - 1e-4)
    y = np.clip(st.y + 0.025 + rng.uniform(-0.3, 0.3, n) * cfg.dx, 1e-4, tank.height - 1e-4)
    vx, vy = 0.1 * rng.normal(size=n), 0.1 * rng.normal(size=n)
    rho = st.rho * (1 + 1e-3 * rng.normal(size=n))
    return s, (x, y, vx, vy, rho, st.m, cfg.length, cfg.height)


@pytest.mark.parametrize("sph, viscosity", [
    ({"scheme": "riemann", "kernel": "wendland-c2"}, 0.0),
    ({"scheme": "riemann", "artificial_viscosity": 0.02, "delta_sph": 0.05, "wall_pressure": "field"}, 0.0),
    ({"scheme": "delta-sph", "delta_sph": 0.1, "kernel": "wendland-c2"}, 0.0),
    ({"scheme": "delta-sph", "delta_sph": 0.1, "artificial_viscosity": 0.03, "wall_pressure": "field"}, 0.0),
    ({"scheme": "delta-plus", "delta_sph": 0.1}, 0.0),
    ({"scheme": "standard", "delta_sph": 0.1, "viscous_term": "laplacian"}, 0.3),
    ({"preset": "clean", "wall_pressure": "field"}, 0.0),
])
@pytest.mark.parametrize("noslip", [False, True])
def test_scheme_pair_terms_equal_the_gather_loop(sph, viscosity, noslip):
    # the same sums in another order: 1e-12 of each column's largest value (measured 1e-15)
    s, args = _scrambled(sph, viscosity)
    pp = tuple(s.pair_params(0.1))
    table = field_table(s.cfg.kernel_id) if s.cfg.wall_pressure == "field" else None
    ref, ng_ref = evaluate_gather(*args, noslip, pp, False, table)
    # the optional arguments as the solver passes them (None, the rates' column slice):
    # numba compiles the solver's builds of evaluate, not more
    out, ng = forces.evaluate(*args, noslip, pp, False, table, None)
    assert ng == ng_ref and out.shape == ref.shape
    scale = np.max(np.abs(ref), axis=0)
    scale[scale == 0.0] = 1.0
    assert np.max(np.abs(out - ref) / scale) < 1e-12
    if out.shape[1] > 7:  # the lagged gradient: given this state's, the same rates
        lag, _ = forces.evaluate(*args, noslip, pp, False, table, out[:, 7:9])
        assert np.max(np.abs(lag - out) / scale) < 1e-12


@pytest.mark.threads
@pytest.mark.parametrize("viscosity", [0.0, 0.3])
def test_default_scheme_threaded_equals_the_gather_loop(viscosity):
    # the default scheme's threaded pair loops (coloured column blocks, every numba
    # thread; no-slip walls) against the gather loop: 1e-12 as above
    s, args = _scrambled({}, viscosity)
    pp = tuple(s.pair_params(0.1))
    ref, _ = evaluate_gather(*args, True, pp, False)
    scale = np.max(np.abs(ref), axis=0)
    scale[scale == 0.0] = 1.0
    out, _ = forces.evaluate(*args, True, pp, True, None, None)
    assert np.max(np.abs(out - ref) / scale) < 1e-12
    lag, _ = forces.evaluate(*args, True, pp, True, None, out[:, 7:9])
    assert np.max(np.abs(lag - out) / scale) < 1e-12


# ----------------------------------------------------------- conservation (no walls near)
def _blob(sph, n_side=14, dx=0.02, seed=4, viscosity=0.0):
    """A jittered square of liquid in the middle of a 2 m x 2 m tank (no ghosts within
    reach), moving and compressed at random: every pair is a fluid-fluid pair."""
    cfg = sph_config(Tank(2.0, 2.0), Liquid(1.0, viscosity=viscosity),
                     SPHSettings.from_dict({"dx": dx, **sph}))
    solver = SPHSolver(cfg)
    rng = np.random.default_rng(seed)
    g = (np.arange(n_side) + 0.5) * dx + 1.0 - 0.5 * n_side * dx
    X, Y = np.meshgrid(g, g)
    x = X.ravel() + rng.uniform(-0.2, 0.2, X.size) * dx
    y = Y.ravel() + rng.uniform(-0.2, 0.2, X.size) * dx
    rho = 1000.0 * (1.0 + 2e-3 * rng.normal(size=x.size))
    m = np.full(x.size, 1000.0 * dx * dx)
    v = 0.2 * rng.normal(size=(2, x.size))
    return solver, cfg, (x, y, v[0], v[1], rho, m, cfg.length, cfg.height)


def _rates(solver, args, **pp_changes):
    pp = solver.pair_params(0.0)._replace(**pp_changes)
    out, ng = forces.evaluate(*args, False, tuple(pp), False)
    assert ng == 0
    return out


@pytest.mark.parametrize("sph", [{"scheme": "riemann"}, {"scheme": "delta-sph", "delta_sph": 0.1},
                                 {"scheme": "riemann", "artificial_viscosity": 0.05},
                                 {"scheme": "standard", "viscous_term": "laplacian"}])
def test_pair_terms_conserve_momentum_and_volume(sph):
    # Newton's third law: sum m a = 0 (pairwise antisymmetric forces); the pressure-like
    # terms (pressure, Riemann P*, AV) are central: sum m r x a = 0 too (the laplacian
    # viscosity acts along v_ab and is not). Round-off: 1e-12 of sum |m a|.
    viscous = sph.get("viscous_term") == "laplacian"
    solver, cfg, args = _blob(sph, viscosity=1.0 if viscous else 0.0)
    x, y, m = args[0], args[1], args[5]
    out = _rates(solver, args)
    fx, fy = m * out[:, 0], m * out[:, 1]
    scale = np.sum(np.hypot(fx, fy))
    assert abs(np.sum(fx)) < 1e-12 * scale and abs(np.sum(fy)) < 1e-12 * scale
    if not viscous:
        assert abs(np.sum(x * fy - y * fx)) < 1e-12 * scale * 2.0
    else:  # the viscous term only dissipates: its power sum m v . a <= 0
        base = _rates(solver, args, mu=0.0)
        pv = np.sum(m * ((out[:, 0] - base[:, 0]) * args[2] + (out[:, 1] - base[:, 1]) * args[3]))
        assert pv < 0.0
    # the dissipative density fluxes are pairwise antisymmetric: the delta-SPH term keeps
    # sum V_a drho_a = 0, the Riemann U* term the volume, sum (V_a / rho_a) drho_a = 0
    vol = m / args[4]
    if sph["scheme"] == "riemann":
        plain = _rates(solver, args, riemann=0)
        d = out[:, 2] - plain[:, 2]
        w = vol / args[4]
    elif sph["scheme"] == "delta-sph":
        plain = _rates(solver, args, delta=0.0)
        d = out[:, 2] - plain[:, 2]
        w = vol
    else:
        return
    assert np.max(np.abs(d)) > 0.0
    assert abs(np.sum(w * d)) < 1e-12 * np.sum(np.abs(w * d))


def test_renormalised_gradient_is_exact_for_a_linear_density():
    # <grad rho>^L = L sum V (rho_b - rho_a) grad W is exact for rho linear in x, y wherever
    # L exists, the blob's edges (truncated supports) included; and the renormalised
    # diffusion vanishes there, pair by pair (the standard one does not at the edges).
    # Without gravity: the gradient is then the density's own (with gravity, its departure
    # from the hydrostatic profile (85), next test).
    solver, cfg, args = _blob({"scheme": "delta-sph", "delta_sph": 0.1})
    x, y = args[0], args[1]
    a, b = 3.0, -7.0
    rho = 1000.0 + a * (x - 1.0) + b * (y - 1.0)
    args = args[:4] + (rho,) + args[5:]
    out = _rates(solver, args, gxb=0.0, gyb=0.0)
    np.testing.assert_allclose(out[:, 7], a, rtol=0, atol=1e-9 * abs(b))
    np.testing.assert_allclose(out[:, 8], b, rtol=0, atol=1e-9 * abs(b))
    plain = _rates(solver, args, delta=0.0, gxb=0.0, gyb=0.0)
    diff = np.abs(out[:, 2] - plain[:, 2])
    standard = np.abs(_rates(solver, args, diffusion=0, gxb=0.0, gyb=0.0)[:, 2] - plain[:, 2])
    assert np.max(diff) < 1e-9 * np.max(standard)


def _tait_profile(rho0, c0, depth):
    """Tait's exact hydrostatic density under gravity at ``depth`` below the surface: dp =
    rho g dz with dp = c(rho)^2 drho gives rho = rho0 (1 + 6 g depth / c0^2)^(1/6)."""
    return rho0 * (1.0 + 6.0 * G * depth / c0 ** 2) ** (1.0 / 6.0)


@pytest.mark.parametrize("c0", [5.0, 20.0])
def test_renormalised_diffusion_keeps_taits_hydrostatic_profile(c0):
    # The exact hydrostatic density of Tait's equation (9) under gravity, 1 m of liquid
    # above the blob's centre (_tait_profile). The renormalised diffusion
    # compares each pair's densities through the trapezoidal rule (85), whose error is the
    # profile's third derivative: its flux is a small fraction of the linearised hydrostatic
    # difference's (the standard scheme's), whose error is the profile's curvature:
    # measured 2.4e-5 (gradient) and 9e-6 (flux) at c0 = 5 m/s, 2e-6 and 5e-6 at 20 m/s.
    solver, cfg, args = _blob({"scheme": "delta-sph", "delta_sph": 0.1})
    x, y = args[0], args[1]
    rho = _tait_profile(cfg.rho0, c0, 2.0 - y)
    args = args[:2] + (0.0 * x, 0.0 * y, rho) + args[5:]
    plain = _rates(solver, args, delta=0.0, c0=c0)
    # the gradient of the departure from (85) is (almost) nil
    grad = _rates(solver, args, c0=c0)[:, 7:9]
    dgrad = cfg.rho0 * G / c0 ** 2          # the profile's own gradient, for scale
    assert np.max(np.abs(grad)) < 1e-4 * dgrad
    pp = solver.pair_params(0.0)._replace(c0=c0)
    out, _ = forces.evaluate(*args, False, tuple(pp), False, None, grad)
    flux = np.abs(out[:, 2] - plain[:, 2])
    linear = np.abs(_rates(solver, args, diffusion=0, c0=c0)[:, 2] - plain[:, 2])
    assert np.max(linear) > 0.0
    assert np.max(flux) < 1e-4 * np.max(linear)



def test_still_tank_has_no_diffusive_flux_at_its_walls():
    # Tank B's lattice with Tait's exact hydrostatic density (previous test) under the
    # default scheme: the ghosts' diffusion densities continue their parents' along the
    # profile (86), so the walls' rows and the free surface have a small fraction of the
    # flux of the linearised comparison (the standard diffusion's). The largest is the
    # floor row's, where the pairs' trapezoidal rule (85) meets the ghosts' exact profile:
    # an O(r^3) difference, measured 1.5e-3 of the linearised flux at dx = 24 mm.
    sc = load_scene("rest-b").replace(sph={"dx": 0.024})
    cfg = sph_config(sc.tank, sc.liquid, sc.sph)
    s = SPHSolver(cfg)
    st = s.state
    rho = _tait_profile(cfg.rho0, cfg.c0, cfg.fill_depth - st.y)
    pp = s.pair_params(0.0)
    args = (st.x, st.y, st.vx, st.vy, rho, st.m, cfg.length, cfg.height, False)
    off, _ = forces.evaluate(*args, tuple(pp._replace(delta=0.0)), False, None, None)
    grad = forces.evaluate(*args, tuple(pp), False, None, None)[0][:, 7:9]
    on, _ = forces.evaluate(*args, tuple(pp), False, None, grad)
    linear, _ = forces.evaluate(*args, tuple(pp._replace(diffusion=0)), False, None, None)
    flux = np.abs(on[:, 2] - off[:, 2])
    ref = np.abs(linear[:, 2] - off[:, 2])
    assert np.max(flux) < 1e-2 * np.max(ref)


# -------------------------------------------------------------- the hydrostatic fixes
def test_density_diffusion_takes_the_apparent_gravity():
    # A tank accelerating at a_x: the liquid's hydrostatic density follows b = g' - a_e,
    # rho = rho0 + rho0 b . r / c0^2. The standard diffusion with the hydrostatic part
    # from b has no flux in the blob's interior; from gravity alone it has.
    a_x = 3.0
    solver, cfg, args = _blob({"preset": "paper", "delta_sph": 0.1}, n_side=16)  # standard
    x, y = args[0], args[1]
    bx, by = -a_x, -G
    rho = cfg.rho0 * (1.0 + (bx * (x - 1.0) + by * (y - 1.0)) / cfg.c0 ** 2)
    args = args[:2] + (0.0 * x, 0.0 * y, rho) + args[5:]
    r = cfg.support_radius
    inner = (np.abs(x - 1.0) < 0.16 - r) & (np.abs(y - 1.0) < 0.16 - r)
    assert np.sum(inner) > 10
    with_b = _rates(solver, args, acx=a_x)[:, 2]
    gravity_only = _rates(solver, args, acx=0.0)[:, 2]
    assert np.max(np.abs(gravity_only[inner])) > 1e3 * np.max(np.abs(with_b[inner]))


def test_field_ghosts_have_no_diffusive_sink_at_rest():
    # Tank B's hydrostatic lattice, wall field (plain mirror ghosts), standard delta-SPH:
    # a first-row particle's diffusion compares it with the ghosts' parents continued
    # hydrostatically, so at rest its flux is as small as with theory.md §3's hydrostatic
    # ghosts, not the sink 2 delta h c0 sum_ghosts V (rho0 g . r / c0^2) F that subtracting
    # the hydrostatic difference from the plain mirrors' densities would make.
    sc = load_scene("rest-b").replace(sph={"preset": "clean", "dx": 0.012, "wall_pressure": "field"})
    cfg = sph_config(sc.tank, sc.liquid, sc.sph)
    s = SPHSolver(cfg)
    st = s.state
    pp = s.pair_params(0.0)
    args = (st.x, st.y, st.vx, st.vy, st.rho, st.m, cfg.length, cfg.height, False)
    table = field_table(cfg.kernel_id)
    on, _ = forces.evaluate(*args, tuple(pp), False, table, None)
    off, _ = forces.evaluate(*args, tuple(pp._replace(delta=0.0)), False, table, None)
    first = st.y < cfg.dx
    flux = np.abs(on[first, 2] - off[first, 2])
    # the sink's size: the hydrostatic part over the ghost pairs, 2 delta h c0 hydro g 2y F V
    from slosh_fmu.sph.kernels import w_and_f
    y1 = cfg.dx_y / 2
    _, f = w_and_f(cfg.kernel_id, 2 * y1, cfg.h)
    sink = 2 * cfg.delta_sph * cfg.h * cfg.c0 * (cfg.rho0 / cfg.c0 ** 2) * G * 2 * y1 * abs(f) * cfg.dx_x * cfg.dx_y
    assert np.max(flux) < 0.05 * sink


# ------------------------------------------------------------------------ shifting
def test_shifting_keeps_the_free_surface():
    # delta-plus: in the free-surface band (0.4 <= lambda <= 0.75) the shift has no normal
    # component; the flat top row of a jittered square: no vertical shift there, while
    # the interior shifts in both directions.
    solver, cfg, args = _blob({"scheme": "delta-plus", "delta_sph": 0.1}, n_side=16, seed=7)
    y0 = (np.arange(16) + 0.5) * 0.02 + 1.0 - 0.16
    x, y = args[0], args[1]
    y = y.copy()
    top = y > y0[-1] - 0.005
    y[top] = y0[-1]       # a flat top row
    args = args[:1] + (y,) + args[2:]
    out = _rates(solver, args)
    sx, sy = out[:, 9], out[:, 10]
    inner = (np.abs(x - 1.0) < 0.08) & (np.abs(y - 1.0) < 0.08)
    assert np.min(np.hypot(sx[inner], sy[inner])) > 0.0
    scale = np.max(np.hypot(sx, sy))
    middle_top = top & (np.abs(x - 1.0) < 0.08)
    assert np.max(np.abs(sy[middle_top])) < 0.05 * scale
    assert np.max(np.abs(sx[middle_top])) > 0.05 * scale


# ----------------------------------------------- the lagged gradient on the multi-step path
@pytest.mark.parametrize("preset", ["robust", "delta-plus"])
def test_multi_step_path_carries_the_lagged_gradient(preset):
    # the renormalised gradient of the step before (rate columns 7, 8) moves with its
    # particle when the compiled loop re-sorts them: the same state as the step-by-step
    # loop to round-off after 200-300 steps of case B's sway (measured bit-identical)
    sph = {"preset": "robust"} if preset == "robust" else {"preset": "robust", "scheme": "delta-plus"}
    motion = SwaySine(0.005, 4.387)
    cfg = sph_config(Tank(0.96, 1.0, cm_x=0.4, cm_y=0.3), Liquid(0.192),
                     SPHSettings.from_dict({"dx": 0.024, **sph}), max_accel=1.0)
    ref, fast = (SPHSolver(cfg, kinematics=motion.kinematics(0.0)) for _ in range(2))
    for t in 0.01 * np.arange(1, 11):
        advance_to(ref, t, motion.kinematics)
        fast.advance_prescribed(t, motion)
    assert ref.step_count == fast.step_count > 100
    for name in ("x", "y", "vx", "vy", "rho"):
        a, b = getattr(ref.state, name), getattr(fast.state, name)
        assert np.max(np.abs(a - b)) <= 1e-12 * np.max(np.abs(a)), name
    np.testing.assert_allclose(fast.rates, ref.rates, rtol=0, atol=1e-12 * np.max(np.abs(ref.rates)))


# ------------------------------------------------------------------ coarse dynamic runs
def _run(sph, duration, every, sample, mode_amplitude=0.0):
    cfg = sph_config(Tank(L, 1.0), Liquid(D), SPHSettings.from_dict({"dx": 0.032, **sph}))
    s = SPHSolver(cfg)
    if mode_amplitude:
        st = s.state
        u, v = mode1_velocity(st.x, st.y, L, D)
        st.vx, st.vy = mode_amplitude * OMEGA1 * u, mode_amplitude * OMEGA1 * v
        s.reframe(Kinematics())
    out = [sample(s)]
    for k in range(1, int(round(duration / every)) + 1):
        advance_motion(s, k * every, Rest())
        out.append(sample(s))
    return s, np.array(out)


def test_robust_liquid_at_rest_stays_quiet_coarse():
    # Tank B at rest, dx = 32 mm, 6 s: the criterion applied coarse, rms speed at
    # most 0.1 % of sqrt(g d) at every 0.25 s sample (measured 0.046 %); the paper's
    # inviscid settings grow past it by 4.5 s (the kick-drift-kick step's acoustic
    # growth, docs/liquid.md). Volume within 1e-4 (measured 1e-5).
    def sample(s):
        return math.sqrt(2 * s.kinetic_energy() / s.liquid_mass()), s.volume()
    s, a = _run({"preset": "robust"}, 6.0, 0.25, sample)
    assert np.max(a[:, 0]) < 1e-3 * math.sqrt(G * D)
    assert abs(a[-1, 1] / a[0, 1] - 1.0) < 1e-4
    s, a = _run({"preset": "paper", "xsph": 0.0}, 6.0, 0.25, sample)
    assert np.max(a[:, 0]) > 1e-3 * math.sqrt(G * D)


def test_robust_free_decay_against_linear_theory_coarse():
    # 5 mm of mode 1 at dx = 32 mm for 6 s (4 periods): the modal amplitude's zero
    # crossings give the frequency, its peaks the damping. Linear theory omega_1 =
    # 4.228 rad/s; measured +1.7 % (the Wendland kernel's lattice error, docs/liquid.md;
    # bound 2.5 %, a regression guard), damping ratio 0.16 % (bound 0.5 %; the clean
    # preset's artificial viscosity gives 1.1 % here).
    s, q = _run({"preset": "robust"}, 6.0, 0.01, lambda s: mode1_amplitude(s.state, L, D),
                mode_amplitude=0.005)
    t = 0.01 * np.arange(len(q))
    zc = [t[i] - q[i] * (t[i + 1] - t[i]) / (q[i + 1] - q[i]) for i in range(len(q) - 1)
          if q[i] * q[i + 1] < 0]
    omega = math.pi * (len(zc) - 1) / (zc[-1] - zc[0])
    assert abs(omega / OMEGA1 - 1.0) < 0.025
    peaks = [np.max(np.abs(q[(t >= a) & (t < a + 0.75)])) for a in (0.0, 4.5)]
    zeta = math.log(peaks[0] / peaks[1]) / (OMEGA1 * 4.5)
    assert 0.0 < zeta < 5e-3
