"""The SPH liquid model behind the slosh FMU steps a communication step in one compiled
call (the multi-step path) where it can: the same steps, state and step-averaged load as
its step-by-step loop, to round-off."""

import math

import numpy as np
import pytest

from slosh_fmu import load_scene
from slosh_fmu.cosim.in_process import scene_models
from slosh_fmu.mechanics.frame import Kinematics


def _models(scheme):
    scene = load_scene("paper-c-30N-100kg").replace(sph={"dx": 0.048, "scheme": scheme})
    a, _ = scene_models(scene, "sph", dx=0.048, scheme=scheme)
    b, _ = scene_models(scene, "sph", dx=0.048, scheme=scheme)
    b.solver.advance_compiled = lambda *args, **kw: None   # b: the step-by-step loop
    return a, b


@pytest.mark.parametrize("scheme", ["delta-sph", "standard"])
def test_compiled_step_equals_the_step_by_step_loop(scheme):
    """20 communication steps of 5 ms with inputs that jump at every step (a tank swayed
    and pitched, as a master's held kinematics): particle arrays, time, step counts and the
    step-averaged load agree to 1e-12 relative (the same operations in the same order;
    measured: bit for bit or a few ulp through the re-sorts)."""
    a, b = _models(scheme)
    H = 0.005
    for n in range(20):
        t = n * H
        kin = Kinematics(0.01 * math.sin(3 * t), 0.0, 0.02 * math.sin(2 * t),
                         0.03 * math.cos(3 * t), 0.0, 0.04 * math.cos(2 * t),
                         -0.09 * math.sin(3 * t) + 0.1 * (n % 2), 0.0,
                         -0.08 * math.sin(2 * t))
        oa, ob = a.advance(t, H, kin), b.advance(t, H, kin)
        assert oa.ok and ob.ok and oa.steps == ob.steps > 0
        for name in ("slosh_Fx_mean", "slosh_Fy_mean", "slosh_Mz_mean", "slosh_Fx", "eta_left"):
            va, vb = a.outputs()[name], b.outputs()[name]
            assert va == pytest.approx(vb, rel=1e-12, abs=1e-12), name
    sa, sb = a.solver, b.solver
    assert sa.time == sb.time and sa.step_count == sb.step_count
    for name in ("x", "y", "vx", "vy", "rho"):
        np.testing.assert_allclose(getattr(sa.state, name), getattr(sb.state, name),
                                   rtol=1e-12, atol=1e-14)
