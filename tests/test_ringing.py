"""The masters' ringing watch (slosh_fmu.cosim.watch): the ratio against its closed form,
and the explicit exchange feeding a light tank's tank-wall mode."""

import math
import warnings

import pytest

from slosh_fmu import load_scene
from slosh_fmu.cosim.in_process import RigidModelHandle, SloshModelHandle, scene_models
from slosh_fmu.cosim.masters import Master
from slosh_fmu.cosim.watch import RINGING_THRESHOLD, RingingWatch
from slosh_fmu.errors import CouplingWarning


@pytest.mark.parametrize("f", [1.0, 20.0, 64.5])
def test_ratio_of_a_sinusoid_is_its_closed_form(f):
    """For a = A sin(omega t) sampled every H, a_n - 2 a_n-1 + a_n-2 = -4 sin^2(omega H / 2)
    a_n-1 exactly, so the ratio is sin^2(omega H / 2) up to the window's end effects
    (a relative 1/window at most; 1e-3 is far above round-off and below that)."""
    H = 0.005
    w = RingingWatch("gauss-seidel", H, window=4000)
    for n in range(4000):
        w.push(n * H, (math.sin(2 * math.pi * f * n * H + 0.3), 0.0, 0.0))
    assert w.ratio == pytest.approx(math.sin(math.pi * f * H) ** 2, rel=1e-3)
    assert bool(w.warning) == (math.sin(math.pi * f * H) ** 2 > RINGING_THRESHOLD)


def test_a_short_communication_step_is_sampled_near_5_ms():
    """At H = 0.25 ms the watch samples every 20th point (5 ms): a 64.5 Hz ringing gives
    sin^2(pi 64.5 0.005) = 0.72 (every point: sin^2(pi 64.5 0.00025) = 0.0026, unseen)."""
    H = 0.00025
    w = RingingWatch("gauss-seidel", H, window=400)
    assert w.stride == 20
    for n in range(20 * 400):
        w.push(n * H, (math.sin(2 * math.pi * 64.5 * n * H), 0.0, 0.0))
    assert w.ratio == pytest.approx(math.sin(math.pi * 64.5 * 0.005) ** 2, rel=1e-2)
    assert w.warning


def test_a_tank_at_rest_gives_no_ratio():
    w = RingingWatch("gauss-seidel", 0.005)
    assert not any(w.push(n * 0.005, (0.0, 0.0, 0.0)) for n in range(100))
    assert w.ratio == 0.0


def _cosim(scene, master, duration):
    slosh, rigid = scene_models(scene, "sph")
    m = Master(SloshModelHandle(slosh), RigidModelHandle(rigid), 0.005, master=master,
               max_halvings=0)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        r = m.run(duration)
    assert r.success, r.message
    return r, [w for w in caught if issubclass(w.category, CouplingWarning)]


def test_gauss_seidel_feeds_the_tank_wall_mode_and_the_watch_says_so():
    """Paper case C's light tank (100 kg/m under 184 kg/m of liquid) at dx = 48 mm with
    the default liquid, H = 5 ms in the tank-wall limit's substeps. Measured: under
    Gauss-Seidel the tank's acceleration rings at the tank-wall mode (64 Hz at 32 mm),
    the ratio growing from 0.013 at 0.5 s to 0.12 at 1.9 s and 0.68 at 3 s, while the
    tank's velocity stays within 0.3 % of the monolithic solver's up to 2 s (at 32 mm it
    is 22 % off by 10 s). Under IQN-ILS the ratio stays at the liquid's acoustic noise, at
    most 0.014 over 3 s, a 7-fold margin below the threshold (the main job's test,
    test_coupling.py, runs it with the watch's warning turned into an error). The watch
    must fire once, with the advice to use IQN-ILS, after the first second (the ratio is
    then still at the noise's 0.015)."""
    scene = load_scene("paper-c-30N-100kg").replace(sph={"dx": 0.048})
    duration = 2.4
    gs, gs_warn = _cosim(scene, "gauss-seidel", duration)
    assert len(gs_warn) == 1 and "iqn-ils" in str(gs_warn[0].message)
    assert gs.extra["warnings"] and 1.0 < _fired_at(gs) < duration


def _fired_at(result) -> float:
    text = result.extra["warnings"][0]
    return float(text.split("at t = ")[1].split(" s")[0])
