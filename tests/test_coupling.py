"""Master algorithms over the two FMUs against the monolithic solver (issue 4).

Paper case C (30 N, 1000 kg) at dx = 32 mm over 0.6 s: weak enough coupling for the
explicit schemes to be in their asymptotic range, so their order shows.
"""

import pytest

from slosh_fmu.coupling import compare, cosimulate, ensure_fmus
from slosh_fmu.errors import ParameterError
from slosh_fmu.scene import load_scene

DURATION = 0.6


@pytest.fixture(scope="module")
def fmu_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("dist")
    ensure_fmus(d)
    return d


@pytest.fixture(scope="module")
def sweep(fmu_dir):
    scene = load_scene("paper-c-30N-1000kg").replace(sph={"dx": 0.032})
    rows, ref = compare(scene, steps=(0.02, 0.01, 0.005), masters=("jacobi", "gauss-seidel"),
                        duration=DURATION, fmu_dir=fmu_dir)
    rows_i, _ = compare(scene, steps=(0.02, 0.005), masters=("iqn-ils",), duration=DURATION,
                        fmu_dir=fmu_dir, reference=ref)
    rows_a, _ = compare(scene, steps=(0.01,), masters=("aitken",), duration=DURATION,
                        fmu_dir=fmu_dir, reference=ref)
    return {(r["master"], r["step"]): r for r in rows + rows_i[1:] + rows_a[1:]}


@pytest.mark.parametrize("master", ["jacobi", "gauss-seidel"])
def test_explicit_masters_converge_at_first_order(sweep, master):
    e = [sweep[(master, h)]["x"] for h in (0.02, 0.01, 0.005)]
    v = [sweep[(master, h)]["vx"] for h in (0.02, 0.01, 0.005)]
    # a held (zero-order) exchange is first order in H: halving H halves the error
    # (ratio 2 +- 0.4 allows for the SPH's own step-size noise)
    for a, b in zip(e, e[1:]):
        assert a / b == pytest.approx(2.0, abs=0.4)
    for a, b in zip(v, v[1:]):
        assert a / b == pytest.approx(2.0, abs=0.5)


@pytest.mark.parametrize("master, h", [("iqn-ils", 0.02), ("iqn-ils", 0.005), ("aitken", 0.01)])
def test_iterative_masters_meet_their_tolerance_and_beat_explicit(sweep, master, h):
    r = sweep[(master, h)]
    assert r["success"]
    assert r["max_residual"] <= 1e-6  # the interface residual, relative, at every step
    assert r["iterations"] < 5        # IQN-ILS ~2, Aitken ~3.5 (measured)
    gs = sweep[("gauss-seidel", h)]
    assert r["x"] < 0.1 * gs["x"] and r["vx"] < 0.1 * gs["vx"]


def test_iterative_error_falls_with_h(sweep):
    assert sweep[("iqn-ils", 0.005)]["x"] < sweep[("iqn-ils", 0.02)]["x"]
    assert sweep[("iqn-ils", 0.005)]["vx"] < sweep[("iqn-ils", 0.02)]["vx"]


def test_unknown_master_is_refused(fmu_dir):
    scene = load_scene("paper-c-30N-1000kg").replace(sph={"dx": 0.032})
    with pytest.raises(ParameterError, match="master = 'newton'.*gauss-seidel"):
        cosimulate(scene, master="newton", step=0.01, duration=0.02, fmu_dir=fmu_dir)
