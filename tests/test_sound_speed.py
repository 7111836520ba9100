"""The automatic sound speed (theory.md eqs. (10), (78)) against hand-computed values, and the
Mach watch (eq. (79)): it warns, naming the c0 the liquid needs and the parameter to set,
on a coarse violent run whose c0 is too low, stays quiet there with the automatic c0, and
the density check's failure names the same advice."""

import dataclasses
import math
import warnings

import pytest

from slosh_fmu.errors import SimulationDiverged, SoundSpeedWarning
from slosh_fmu.fmi.parameters import fmu_parameters, slosh_setup
from slosh_fmu.fmi.variables import SLOSH_TANK_VARIABLES, start_values
from slosh_fmu.scene import Liquid, SPHSettings, Tank, load_scene, sph_config
from slosh_fmu.scene.derive import sound_speed_terms
from slosh_fmu.simulation.prescribed import motion_from_scene, simulate
from slosh_fmu.sph.eos import auto_sound_speed, needed_sound_speed
from slosh_fmu.sph.solver import SPHSolver
from slosh_fmu.theory.linear import natural_frequencies

G = 9.81


def test_auto_sound_speed_each_term_by_hand():
    # at rest: 10 sqrt(g d); tank B: sqrt(9.81 * 0.192) = 1.37242 m/s
    assert auto_sound_speed(G, 0.192, 0.96) == pytest.approx(13.7242, abs=1e-4)
    # the run-up over H = 1 m dominates: 10 sqrt(2 * 9.81 * 1) = 44.2945 m/s
    assert auto_sound_speed(G, 0.192, 0.96, 0.0962, 0.0219, 1.0) == pytest.approx(44.2945, abs=1e-4)
    # the acceleration dominates: a = 20 m/s^2 over L = 2 m -> 10 sqrt(40) = 63.2456 m/s
    # (run-up over 0.3 m: 24.26 m/s)
    assert auto_sound_speed(G, 0.1, 2.0, 20.0, 1.0, 0.3) == pytest.approx(63.2456, abs=1e-4)
    # the tank's speed dominates: 8 m/s -> 80 m/s
    assert auto_sound_speed(G, 0.1, 0.5, 1.0, 8.0, 0.3) == pytest.approx(80.0, rel=1e-12)
    # the factor is 1 / Mach
    assert auto_sound_speed(G, 0.192, 0.96, factor=20.0) == pytest.approx(27.4483, abs=1e-4)


def test_auto_sound_speed_of_the_scenes_and_the_fmu():
    b = load_scene("paper-b")
    motion = motion_from_scene(b)
    # the sway's terms: D w = 0.005 * 4.387 = 0.0219 m/s, D w^2 L = 0.0924 m^2/s^2; the tank
    # moves, so the run-up over its 1 m height sets c0 = 44.29 m/s
    terms = sound_speed_terms(b, motion)
    assert terms["max_speed"] == pytest.approx(0.005 * 4.387, rel=1e-12)
    assert terms["max_accel"] == pytest.approx(0.005 * 4.387**2, rel=1e-12)
    assert terms["moving"] is True
    assert sph_config(b.tank, b.liquid, b.sph, **terms).c0 == pytest.approx(44.2945, abs=1e-4)
    # at rest: no run-up, c0 = 10 sqrt(g d)
    rest = load_scene("rest-b")
    assert sph_config(rest.tank, rest.liquid, rest.sph,
                      **sound_speed_terms(rest, motion_from_scene(rest))).c0 == pytest.approx(
                          13.7242, abs=1e-4)
    # a coupled scene: F0 = 500 N/m on M = 100 + 1000 * 0.96 * 0.192 = 284.32 kg/m at w = pi:
    # a = 1.7586 m/s^2, v = 2 F0 / (M w) = 1.1195 m/s; the run-up (44.29 m/s) still dominates
    c = load_scene("paper-c-500N-100kg")
    terms = sound_speed_terms(c)
    assert terms["max_accel"] == pytest.approx(500.0 / 284.32, rel=1e-12)
    assert terms["max_speed"] == pytest.approx(2 * 500.0 / (284.32 * math.pi), rel=1e-12)
    # the FMU derives the same c0 from the parameters fmu_parameters gives it
    slosh, _ = fmu_parameters(c)
    values = {**start_values(SLOSH_TANK_VARIABLES), **slosh, "sound_speed": 0.0}
    mono = sph_config(c.tank, c.liquid, dataclasses.replace(c.sph, sound_speed=0.0), **terms).c0
    assert slosh_setup(values).config.c0 == pytest.approx(mono, rel=1e-12)
    # the FMU's default tank B: the host moves the tank, the run-up is in
    assert slosh_setup(start_values(SLOSH_TANK_VARIABLES)).config.c0 == pytest.approx(44.2945,
                                                                                     abs=1e-4)


def test_needed_sound_speed_by_hand():
    # 10 x the largest speed: 1.2 m/s -> 12 m/s
    assert needed_sound_speed(5.0, 1.2, 0.0, 0.2) == pytest.approx(12.0)
    # the density error 0.2 scales as 1/c0^2: c0 sqrt(0.2 / 0.05) = 2 c0
    assert needed_sound_speed(5.0, 0.1, 0.2, 0.2) == pytest.approx(10.0)


def _shallow(c0):
    """A shallow tank (d = 0.06 m, H = 0.5 m) swayed at its omega_1 with D = 0.02 m: bores;
    coarse (dx = 12 mm, 400 particles)."""
    b = load_scene("paper-b")
    sc = b.replace(tank={"height": 0.5}, liquid={"fill_depth": 0.06},
                   motion={"kind": "sway-sine", "amplitude": 0.02,
                           "omega": float(natural_frequencies(0.96, 0.06, G, 1)[0])})
    return dataclasses.replace(sc, duration=6.5, sph=SPHSettings.from_dict(
        {"preset": "robust", "dx": 0.012, "sound_speed": c0}))


def test_mach_watch_warns_with_the_sound_speed_needed():
    # c0 = 5 m/s (the old rule gave this tank 7.7 m/s): the bores reach 0.76 m/s (measured),
    # Mach 0.15 at t = 5.7 s
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        r = simulate(_shallow(5.0))
    mine = [w for w in caught if issubclass(w.category, SoundSpeedWarning)]
    assert len(mine) == 1, [str(w.message) for w in caught]   # once per run
    msg = str(mine[0].message)
    assert "sph.sound_speed" in msg and "FMU parameter sound_speed" in msg
    need = int(msg.split("c0 >= ")[1].split(" m/s")[0])
    assert need > 5.0
    # the advice is 10 x the largest speed seen (the density error stays below half its
    # limit here), rounded up; the speed is printed to 3 digits
    v = float(msg.split("max |v| = ")[1].split(" m/s")[0])
    assert v > 0.15 * 5.0
    assert abs(need - 10.0 * v) <= 1.0
    assert r.success


def test_mach_watch_quiet_with_the_automatic_sound_speed():
    # the same run with the automatic c0 (run-up over the 0.5 m height: 31.3 m/s): Mach
    # stays near 0.025 (0.76 m/s), no warning
    sc = _shallow(0.0)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        r = simulate(sc)
    assert r.success
    assert r.extra["config"].c0 == pytest.approx(10 * math.sqrt(2 * G * 0.5), rel=1e-12)
    assert not [w for w in caught if issubclass(w.category, SoundSpeedWarning)]


def test_density_check_names_the_sound_speed_needed():
    s = SPHSolver(sph_config(Tank(0.96, 1.0), Liquid(0.192), SPHSettings.from_dict({"dx": 0.048})))
    s.state.rho[3] = 1.25 * s.cfg.rho0         # a density error of 0.25 > the limit 0.2
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SoundSpeedWarning)
        with pytest.raises(SimulationDiverged) as info:
            s.check_health()
    msg = str(info.value)
    # c0 sqrt(0.25 / (0.2 / 4)) = 13.72 * 2.236 = 30.7 -> 31 m/s
    assert "max |rho/rho0 - 1|" in msg and "sph.sound_speed" in msg
    assert "c0 >= 31 m/s" in msg and "c0 = 13.7 m/s" in msg


def test_the_watch_does_not_prescribe_a_sound_speed_for_a_supersonic_blow_up():
    # a state faster than its own sound speed is no liquid any more (a blow-up): the advice
    # says so instead of naming a c0 (10 x a blown-up speed would be absurd)
    tank, liquid = Tank(0.96, 0.5), Liquid(0.06)
    solver = SPHSolver(sph_config(tank, liquid, SPHSettings(dx=0.03)))
    c0 = solver.cfg.c0
    solver.watch_sound_speed(2.0 * c0, 0.01)
    assert "blown up" in solver.sound_speed_warning and "c0 >=" not in solver.sound_speed_warning
    fresh = SPHSolver(sph_config(tank, liquid, SPHSettings(dx=0.03)))
    fresh.watch_sound_speed(0.2 * c0, 0.01)
    assert f"c0 >= {math.ceil(2.0 * c0):.0f} m/s" in fresh.sound_speed_warning
