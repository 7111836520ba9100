"""The command line: each command writes the promised files with the promised columns, and
what it writes obeys the physics (momentum balance, closed forms, order in H); bad input
ends with exit code 2 and a message naming it. Coarse settings: seconds per command."""

import csv
import math

import numpy as np
import pytest
from shared_fmus import shared_fmu_dir  # noqa: F401  (the fixture fmu_dir)

from slosh_fmu.cli import main
from slosh_fmu.cosim.masters import MASTERS, ROW
from slosh_fmu.scene.loader import SCENE_DIR, load_scene
from slosh_fmu.simulation.recorder import COLUMNS
from slosh_fmu.timeseries import read_csv

REFERENCES = ("x_rigid", "vx_rigid", "x_linear", "vx_linear")


def _header(path):
    with open(path) as f:
        return tuple(next(csv.reader(f)))


def test_run_writes_csv_and_plots(tmp_path):
    rc = main(["run", "paper-a", "--out", str(tmp_path), "--duration", "0.3", "--dx", "0.1",
               "--no-progress"])
    assert rc == 0
    with open(tmp_path / "timeseries.csv") as f:
        rows = list(csv.reader(f))
    assert tuple(rows[0]) == COLUMNS
    assert len(rows) == 1 + 31  # 0 to 0.3 s every 0.01 s
    for png in ("elevation.png", "force.png"):
        assert (tmp_path / png).stat().st_size > 10_000


def test_unknown_scene_is_a_clear_error(tmp_path, capsys):
    assert main(["run", "no-such-scene", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "no-such-scene" in err and "paper-a" in err


# --------------------------------------------------------------------------------------
# list
# --------------------------------------------------------------------------------------
def test_list_prints_every_shipped_scene_with_its_description(capsys):
    assert main(["list"]) == 0
    lines = capsys.readouterr().out.splitlines()
    files = sorted(p.stem for p in SCENE_DIR.glob("*.toml"))
    assert len(lines) == len(files) >= 10
    for line, name in zip(lines, files):
        first, _, rest = line.partition(" ")
        assert first == name
        assert rest.strip() == load_scene(name).description.strip()


# --------------------------------------------------------------------------------------
# cosim
# --------------------------------------------------------------------------------------
def test_cosim_main_job_writes_csv_and_plots_and_keeps_momentum(fmu_dir, tmp_path, capsys):
    # The README's main job at a coarse dx (20 x 4 particles) over 0.2 s.
    out = tmp_path / "cosim"
    rc = main(["cosim", "paper-c-30N-100kg", "--master", "iqn-ils", "--step", "0.005",
               "--out", str(out), "--dx", "0.048", "--duration", "0.2", "--fmu-dir", str(fmu_dir),
               "--no-progress"])
    assert rc == 0
    assert "completed; 40 communication steps" in capsys.readouterr().out
    assert _header(out / "timeseries.csv") == ROW + REFERENCES
    for png in ("tank_motion.png", "coupling.png"):
        assert (out / png).stat().st_size > 10_000
    T = read_csv(out / "timeseries.csv")
    np.testing.assert_allclose(T["time"], 0.005 * np.arange(41), rtol=0, atol=1e-12)
    # The tank-wall limit splits H into equal substeps h (module docstring of masters),
    # each converged by IQN-ILS (at least one sweep, the residual within tol), none discarded.
    assert np.all(T["iterations"][1:] >= T["substeps"][1:]) and np.all(T["halvings"] == 0)
    tol = 1e-6   # the master's default
    assert T["residual"].max() <= tol
    subs = set(T["substeps"][1:])
    assert len(subs) == 1
    h = 0.005 / subs.pop()
    # Momentum: nothing but the push acts along x, so m v + p_liquid = int F0 sin(pi t) dt,
    # up to what follows from the schemes: (1) each substep the tank takes the converged
    # iterate F~ while the liquid's momentum changes by its own mean load F, and the two
    # differ by the interface residual, |F - F~| <= tol (1 + |F~|) (theory.md §8), so the
    # sum is within t tol (1 + max |F|); (2) the rigid FMU integrates the push by the
    # trapezoidal rule on h, which misses the integral by (h^2 / 12) F0 pi (cos(pi t) - 1)
    # (Euler-Maclaurin). Measured 1.7e-5 N s; the bound is 3.7e-4 N s (the load's norm
    # holds the liquid's weight, Fy = 1.8 kN).
    F0, m, t = 30.0, 100.0, T["time"]
    impulse = F0 * (1 - np.cos(np.pi * t)) / np.pi
    quadrature = h**2 / 12 * F0 * np.pi * (np.cos(np.pi * t) - 1)
    balance = m * T["vx"] + T["liquid_px"] - impulse - quadrature
    force = np.sqrt(T["slosh_Fx_mean"]**2 + T["slosh_Fy_mean"]**2 + T["slosh_Mz_mean"]**2)
    assert np.max(np.abs(balance)) < t[-1] * tol * (1.0 + force.max())
    # the reference columns: the fully filled tank's closed form
    np.testing.assert_allclose(T["vx_rigid"], F0 * (1 - np.cos(np.pi * t)) / (np.pi * (m + 184.32)),
                               rtol=2e-3, atol=1e-12)   # (the SPH liquid's mass, 0.1 % heavier)


def test_cosim_iterative_frozen_is_the_fully_filled_tank(fmu_dir, tmp_path):
    # --master iterative --fidelity frozen: the constant under-relaxation converges (factor
    # 1 - 0.5 (1 + 184.32/1000) = 0.41 per sweep, tests/test_masters) to the fully filled
    # tank, whose closed form the CSV carries as vx_rigid: equal to the rigid FMU's
    # trapezoidal quadrature of the push (h = 5 ms), h^2 pi^2 / 12 = 2.1e-5 of max v at
    # t = 1 s, and tol = 1e-6 of 1 + |x| (1.8e-3 N: 1.5e-6 m/s over 1 s, 1e-4 of max v)
    out = tmp_path / "iterative"
    rc = main(["cosim", "paper-c-30N-1000kg", "--master", "iterative", "--fidelity", "frozen",
               "--extrapolation", "linear", "--step", "0.01", "--duration", "1.0",
               "--out", str(out), "--fmu-dir", str(fmu_dir), "--no-progress"])
    assert rc == 0
    T = read_csv(out / "timeseries.csv")
    scale = np.max(np.abs(T["vx_rigid"]))
    bound = (0.005**2 * np.pi**2 / 12 + 1e-6 * (1 + 184.32 * 9.81) / (1184.32 * scale)) * scale
    assert np.max(np.abs(T["vx"] - T["vx_rigid"])) < 1.01 * bound
    # sweeps per step: the residual shrinks by 0.41 per sweep from the extrapolated load
    assert np.max(T["residual"]) <= 1e-6
    assert 2 <= np.median(T["iterations"][1:]) <= 1 + math.log(1e-6) / math.log(0.41)


@pytest.mark.parametrize("args, message", [
    (["cosim", "paper-a", "--no-progress"],
     "scene 'paper-a' has no [body] table: co-simulation needs a coupled scene"),
    (["compare", "rest-b"],
     "scene 'rest-b' has no [body] table: co-simulation needs a coupled scene"),
    (["cosim", "paper-c-30N-1000kg", "--step", "-0.01", "--no-progress"],
     "step = -0.01 must be > 0"),
    (["compare", "paper-c-30N-1000kg", "--steps", "0.01,abc"],
     "--steps = '0.01,abc' must be comma-separated numbers (s)"),
    (["compare", "paper-c-30N-1000kg", "--steps", "0.01,0"], "--steps = 0.0 must be > 0"),
    (["compare", "paper-c-30N-1000kg", "--masters", "jacobi,newton"],
     "--masters = 'newton' is unknown; valid names are 'jacobi', 'gauss-seidel', 'iterative'"),
])
def test_cosim_and_compare_refuse_bad_input_with_exit_code_2(fmu_dir, tmp_path, capsys, args,
                                                             message):
    assert main(args + ["--out", str(tmp_path), "--fmu-dir", str(fmu_dir)]) == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "timeseries.csv").exists()


@pytest.mark.parametrize("option, value", [("--master", "newton"), ("--fidelity", "cfd"),
                                           ("--extrapolation", "quadratic")])
def test_cosim_refuses_an_unknown_choice_with_exit_code_2(tmp_path, capsys, option, value):
    with pytest.raises(SystemExit) as exc:
        main(["cosim", "paper-c-30N-1000kg", option, value, "--out", str(tmp_path)])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert f"invalid choice: '{value}'" in err
    if option == "--master":
        assert all(m in err for m in MASTERS)


# --------------------------------------------------------------------------------------
# compare
# --------------------------------------------------------------------------------------
def test_compare_writes_the_table_and_the_explicit_error_is_first_order(fmu_dir, tmp_path, capsys):
    # case C 30 N / 1000 kg at dx = 48 mm over 0.3 s, Gauss-Seidel at H = 10 and 5 ms
    # coupled at exactly H: its error against the monolithic solver is first order in H
    # (a held load: tests/test_masters derives the coefficient for a frozen liquid).
    # Measured ratio 1.98 for v and x; 2 +- 0.15 leaves the next order, O(omega_1 H) =
    # 4 % of the first at H = 10 ms, and the SPH's acoustic response to the exchange.
    out = tmp_path / "compare"
    rc = main(["compare", "paper-c-30N-1000kg", "--steps", "0.01,0.005", "--masters",
               "gauss-seidel", "--duration", "0.3", "--dx", "0.048", "--out", str(out),
               "--fmu-dir", str(fmu_dir), "--no-wall-limit"])
    assert rc == 0
    text = capsys.readouterr().out
    assert "| master | H (s) | max abs(x - x_mono) (m) |" in text
    assert (out / "compare.png").stat().st_size > 10_000
    with open(out / "compare.csv") as f:
        rows = list(csv.DictReader(f))
    assert list(rows[0]) == ["master", "step", "x", "vx", "slosh_Fx", "wall_time", "iterations",
                             "substeps", "success"]
    assert [(r["master"], float(r["step"])) for r in rows] == [
        ("monolithic", 0.0), ("gauss-seidel", 0.01), ("gauss-seidel", 0.005)]
    assert all(r["success"] == "True" for r in rows)
    coarse, fine = rows[1], rows[2]
    assert float(coarse["substeps"]) == float(fine["substeps"]) == 1.0
    for key in ("x", "vx"):
        assert float(coarse[key]) / float(fine[key]) == pytest.approx(2.0, abs=0.15), key
