"""The scripts of examples/ run as a user runs them (coarse settings), and what they
compute agrees with an independent path."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from slosh_fmu.api import cosimulate
from slosh_fmu.fmi.build import build_fmu
from slosh_fmu.fmi.parameters import _SPH_KEYS
from slosh_fmu.fmi.variables import SLOSH_TANK_VARIABLES, start_values
from slosh_fmu.fmi.ssp import write_ssd

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
sys.path.insert(0, str(EXAMPLES))

import fmpy_gauss_seidel  # noqa: E402
import motion_signal  # noqa: E402


@pytest.fixture(scope="module")
def dist(tmp_path_factory):
    out = tmp_path_factory.mktemp("dist")
    for name in ("SloshTank", "RigidTank"):
        build_fmu(name, out)
    write_ssd(out / "paper-c.ssd", out)
    return out


def test_hand_written_gauss_seidel_equals_the_projects_master(dist):
    # the same scheme by two codes: the example's loop (plain fmpy) and the project's
    # Gauss-Seidel master over the same FMUs, same H and substeps (the tank-wall limit):
    # the tank's motion agrees to round-off
    rows = np.array(fmpy_gauss_seidel.main(duration=0.2, dx=0.048, fmu_dir=str(dist)))
    fmu_defaults = {k: v for k, v in start_values(SLOSH_TANK_VARIABLES).items() if k in _SPH_KEYS}
    r = cosimulate("paper-c-30N-100kg", master="gauss-seidel", step=0.005, duration=0.2,
                   fmu_dir=dist, slosh_parameters={**fmu_defaults, "dx": 0.048})
    assert r.success, r.message
    t = np.round(rows[:, 0], 9)
    idx = np.nonzero(np.isin(t, np.round(r["time"], 9)))[0]
    assert len(idx) == 40
    ref = {round(tt, 9): (x, vx) for tt, x, vx in zip(r["time"], r["x"], r["vx"])}
    for i in idx:
        x, vx = ref[t[i]]
        assert rows[i, 1] == pytest.approx(x, rel=1e-9, abs=1e-12)
        assert rows[i, 2] == pytest.approx(vx, rel=1e-9, abs=1e-12)


def test_motion_signal_impulse_equals_the_liquids_momentum_change(dist, tmp_path):
    # the slosh FMU under the braking signal: the impulse of the step-mean load over the
    # run equals minus the change of the liquid's momentum (the mean load is the impulse
    # over each step divided by H, eq. (35) of docs/theory.md), an independent path
    # through the particles' momentum; round-off of ~1e3 steps on 1.8e3 N s/m
    res, _ = motion_signal.main(duration=1.5, dx=0.048, out=str(tmp_path),
                                fmu=str(dist / "SloshTank.fmu"))
    H = 0.005
    impulse = H * np.sum(res["slosh_Fx_mean"][1:])
    change = res["liquid_px"][-1] - res["liquid_px"][0]
    assert res["liquid_px"][0] == pytest.approx(1000 * 0.96 * 0.192 * 10.0, rel=2e-2)
    assert impulse == pytest.approx(-change, rel=1e-6)
    assert (tmp_path / "motion_signal.png").is_file()


def test_libcosim_runs_the_shipped_ssp_file(dist):
    # libcosim's fixed-step master (a Jacobi exchange of the instantaneous loads) against
    # the project's Gauss-Seidel at the same 1 ms substeps: they differ by O(H) in the
    # exchange; regression guard: vx(0.2 s) measured 0.18 % apart (dx = 12 mm), margin 10x
    done = subprocess.run([sys.executable, str(EXAMPLES / "libcosim_ssp.py"), "--ssd",
                           str(dist / "paper-c.ssd"), "--duration", "0.2"],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    last = done.stdout.strip().splitlines()[-1]
    assert last.startswith("t = 0.20 s")
    vx = float(last.split("vx = ")[1].split(" m/s")[0])
    r = cosimulate("paper-c-30N-100kg", master="gauss-seidel", step=0.005, duration=0.2,
                   fmu_dir=dist)
    assert vx == pytest.approx(r["vx"][-1], rel=0.02)


def _tld_example():
    import importlib.util
    spec = importlib.util.spec_from_file_location("tld_example", EXAMPLES / "tld.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_tld_example_linear_liquid_lowers_the_resonance_as_theory_predicts(tmp_path):
    # the example's system with the slosh FMU's modal liquid: the same linear model as the
    # closed form (T4), so the FMUs' peak ratio differs from theory's only by the iqn-ils
    # master's error of holding the accelerations over H = 0.02 s, second order in H and
    # measured 2.2e-3 of the peak (docs/tld.md, which master); two peaks in the ratio: 1e-2
    tld_example = _tld_example()
    r = tld_example.main(["--duration", "20", "--liquid", "linear", "--out", str(tmp_path)])
    assert r["peak"]["none"] == pytest.approx(r["theory"]["none"], rel=1e-6)
    assert r["reduction"] == pytest.approx(r["reduction_theory"], rel=1e-2)
    assert r["reduction_theory"] > 5.0         # 6.1: the damper's effect, not round-off
    assert r["figure"].is_file() and r["ssd"].is_file()


def test_tld_example_sph_damper_lowers_the_resonance_within_linear_theorys_band(tmp_path):
    # the SPH liquid at a coarse 4 particle layers, 12 s from rest at the bare structure's
    # resonance. Linear theory with an equivalent damper ((T1), first mode's frequency
    # omega_d and damping ratio zeta_d) predicts the ratio of the bare structure's peak to
    # the damped one over the last quarter; the SPH liquid's own omega_d and zeta_d are
    # measured in docs/tld.md (frequency sweeps and free decays, dx = 12-32 mm and 2-100 N:
    # omega_d within -1.1 % .. +1.3 % of omega_1, zeta_d 0.2 % .. 2.4 %), so the band is
    # linear theory's over omega_d / omega_1 in [0.98, 1.02] and zeta_d in [0, 0.03]
    tld_example = _tld_example()
    r = tld_example.main(["--duration", "12", "--dx", "0.036", "--out", str(tmp_path)])
    from slosh_fmu.theory import tld
    system, omega = r["system"], r["omega"]
    t = r["runs"]["sph"].table["time"]
    bare = tld_example.late_peak(t, tld.forced_response(system, t, tld_example.FORCE, omega, "none"), 12.0)
    band = []
    for zeta in (0.0, 0.005, 0.01, 0.02, 0.03):
        for ratio in (0.98, 0.99, 1.0, 1.01, 1.02):
            damper = system.with_damper(ratio * float(system.tank.omega[0]), zeta)
            x = tld.forced_response(damper, t, tld_example.FORCE, omega)
            band.append(bare / tld_example.late_peak(t, x, 12.0))
    # 4.07 .. 9.98 over 12 s (4.7 .. 21 over 20 s, the resonance still building up):
    # the band is a reduction
    assert min(band) > 3.0
    # measured: 5.85 with the default liquid (7.0 over 20 s)
    assert min(band) <= r["reduction"] <= max(band), (r["reduction"], min(band), max(band))
