"""Scenes: shipped files load, derived quantities, bad input named."""

import math

import pytest

from slosh_fmu.errors import ParameterError
from slosh_fmu.scene.derive import sph_config
from slosh_fmu.scene.loader import available_scenes, load_scene, scene_from_dict
from slosh_fmu.scene.model import Liquid, SPHSettings, Tank


def test_shipped_scenes_load():
    names = available_scenes()
    assert {"paper-a", "paper-b", "rest-b"} <= set(names)
    for n in names:
        load_scene(n)


def test_paper_settings_and_derived_sound_speed():
    a = load_scene("paper-a")
    cfg = sph_config(a.tank, a.liquid, a.sph)
    # docs/theory.md §1.3: c0 = 10 sqrt(g d) = 31.3 m/s for case A at rest; 80 x 40 particles
    # at 25 mm
    assert cfg.c0 == pytest.approx(10 * math.sqrt(9.81), rel=1e-12)
    assert (cfg.nx, cfg.ny) == (80, 40)
    # the shipped scene runs the default scheme; the paper's settings are the preset "paper"
    assert (a.sph.preset, a.sph.scheme, a.sph.kernel) == ("robust", "delta-sph", "wendland-c2")
    p = a.replace(sph={"preset": "paper", "dt": 2e-4}).sph
    assert (p.kernel, p.h_over_dx, p.xsph, p.scheme, p.delta_sph) == ("gaussian", 1.3, 0.3,
                                                                       "standard", 0.0)
    b = load_scene("paper-b")
    assert sph_config(b.tank, b.liquid, b.sph).c0 == pytest.approx(13.72, abs=0.01)


@pytest.mark.parametrize("build, match", [
    (lambda: Tank(-1.0, 1.0), r"tank.length = -1.0 must be > 0"),
    (lambda: Liquid(float("nan")), r"liquid.fill_depth = nan is not finite"),
    (lambda: SPHSettings.from_dict({"dx": 0.01, "kernel": "cubic"}), r"kernel = 'cubic' is unknown; valid names are 'gaussian'"),
    (lambda: SPHSettings.from_dict({"dx": 0.01, "wall": "sticky"}), r"sph.wall = 'sticky' is unknown"),
    (lambda: SPHSettings.from_dict({"dx": 0.01, "xsph": 2.0}), r"sph.xsph = 2.0 is outside the allowed range \[0, 1\]"),
    (lambda: SPHSettings.from_dict({"dx": 0.01, "foo": 1}), r"\[sph\] has unknown key\(s\) \['foo'\]"),
])
def test_bad_parameters_are_named(build, match):
    with pytest.raises(ParameterError, match=match):
        build()


def _scene_dict(**liquid):
    return {"scene": {"name": "t", "duration": 1.0}, "tank": {"length": 1.0, "height": 0.5},
            "liquid": {"fill_depth": 0.2, **liquid}, "sph": {"dx": 0.02}}


def test_fill_above_the_tank_and_too_coarse_dx_are_refused():
    with pytest.raises(ParameterError, match="fill_depth = 0.6 must be below tank.height = 0.5"):
        scene_from_dict(_scene_dict(fill_depth=0.6))
    d = _scene_dict()
    d["sph"]["dx"] = 0.1
    with pytest.raises(ParameterError, match="sph.dx = 0.1 is too coarse"):
        scene_from_dict(d)
