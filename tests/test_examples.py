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
