"""The trade study (slosh_fmu.tradeoff): the Pareto front and the recommendation rule on
a known set, the error measures on signals with known answers, one knob at a time, and
the quick study end to end (CSV, PNG, table) with its convergence check in dx."""

import csv
import math

import numpy as np
import pytest

from slosh_fmu.cli import main
from slosh_fmu.scene.loader import load_scene
from slosh_fmu.studies import tradeoff
from slosh_fmu.timeseries import table_dtype


def _row(i, cost, err, success=True):
    return dict(point_id=i, run_wall_s=cost, worst_rms_rel=err, status="ok", success=success)


KNOWN = [_row(0, 1.0, 0.5), _row(1, 2.0, 0.3), _row(2, 2.0, 0.4), _row(3, 3.0, 0.3),
         _row(4, 4.0, 0.1), _row(5, 0.5, math.inf), _row(6, 5.0, 0.2), _row(7, 0.2, None),
         _row(8, 6.0, 0.05, success=False)]


def test_pareto_front_of_a_known_set():
    front = tradeoff.pareto_front(KNOWN)
    # 2 and 3 are dominated by 1, 6 by 4; 5 and 7 have no finite error; 8 (a blow-up) is
    # on the raw front but not among the successful points
    assert [r["point_id"] for r in front] == [0, 1, 4, 8]
    ok = [r for r in KNOWN if r["success"]]
    assert [r["point_id"] for r in tradeoff.pareto_front(ok)] == [0, 1, 4]


def test_recommendation_rule_on_a_known_set():
    rec = tradeoff.recommend(KNOWN)
    # best error 0.1 (point 4); balanced: cheapest front point <= 1.5 x 0.1 -> 4;
    # fast: cheapest front point <= 3 x 0.1 -> 1 (0.3); the blow-up 8 never chosen
    assert rec["accurate"]["point_id"] == 4
    assert rec["balanced"]["point_id"] == 4
    assert rec["fast"]["point_id"] == 1
    assert tradeoff.recommend([_row(0, 1.0, math.inf)]) == {}


def _table(t, fx, eta, **extra):
    cols = ("time", "slosh_Fx", "eta_left") + tuple(extra)
    tab = np.zeros(len(t), dtype=table_dtype(cols))
    tab["time"], tab["slosh_Fx"], tab["eta_left"] = t, fx, eta
    for k, v in extra.items():
        tab[k] = v
    return tab


def test_errors_of_a_known_offset_and_scale():
    scene = load_scene("paper-a")
    t = np.linspace(0.0, 2.0, 201)
    f_ref, eta_ref = 20.0 * np.sin(3.0 * t), 0.002 * np.sin(3.0 * t)
    ref = {"time": t, "slosh_Fx": f_ref, "eta_left": eta_ref}
    tab = _table(t, f_ref + 1.0, 0.9 * eta_ref)
    e = tradeoff.errors_against(ref, tab, scene)
    assert e["Fx_max"] == pytest.approx(1.0, rel=1e-12)
    assert e["Fx_rms"] == pytest.approx(1.0, rel=1e-12)
    assert e["Fx_rms_rel"] == pytest.approx(1.0 / np.max(np.abs(f_ref[1:])), rel=1e-12)
    # eta: 10 % of a sine sampled over ~1 period: RMS of 0.1 * eta_ref over t > 0
    assert e["eta_rms"] == pytest.approx(0.1 * np.sqrt(np.mean(eta_ref[1:] ** 2)), rel=1e-12)
    assert e["eta_amplitude_ratio"] == pytest.approx(0.9, rel=1e-9)
    assert e["worst_rms_rel"] == max(e["Fx_rms_rel"], e["eta_rms_rel"])
    assert "x_rms" not in e and "Fxa_rms" not in e
    # with c0 the force is also compared over the acoustic period: a constant offset stays
    # whole, and the acoustic-mean error replaces the raw one in the worst error
    ea = tradeoff.errors_against(ref, tab, scene, c0=31.3)
    assert ea["Fxa_max"] == pytest.approx(1.0, rel=1e-9)
    assert ea["worst_rms_rel"] == max(ea["Fxa_rms_rel"], ea["eta_rms_rel"])
    assert tradeoff.errors_against(ref, tab, scene, complete=False)["worst_rms_rel"] == math.inf


def test_acoustic_mean_removes_the_ringing_of_the_lowest_acoustic_mode():
    scene = load_scene("paper-a")
    c0 = 31.3
    period = tradeoff.acoustic_period(scene, c0)
    assert period == pytest.approx(1 / (c0 * np.hypot(1 / 4.0, 1 / 4.0)), rel=1e-12)
    t = np.arange(0.0, 2.0, 0.001)
    f_ref = 20.0 * np.sin(3.0 * t)
    ring = 5.0 * np.sin(2 * np.pi * t / period)
    ref = {"time": t, "slosh_Fx": f_ref, "eta_left": 0.002 * np.sin(3.0 * t)}
    e = tradeoff.errors_against(ref, _table(t, f_ref + ring, ref["eta_left"]), scene, c0=c0)
    assert e["Fx_rms_rel"] == pytest.approx(5.0 / np.sqrt(2) / 20.0, rel=0.02)
    assert e["Fxa_rms_rel"] < 0.05 * e["Fx_rms_rel"]  # the ringing averages out


def test_force_noise_measures_what_is_faster_than_sloshing():
    scene = load_scene("paper-a")  # T1 = 1.67 s: window T1/8 = 21 samples at 0.01 s
    t = np.arange(0, 4.0, 0.01)
    smooth = 20.0 * np.sin(3.0 * t)
    noise = 0.5 * (-1.0) ** np.arange(len(t))  # alternating, the sample rate's Nyquist
    # a cubic follows the sine over T1/8 to ~1e-4 of its amplitude (2e-3 here): < 0.02;
    # the Savitzky-Golay cubic over 21 samples passes a few % of the Nyquist alternation,
    # so its RMS 0.5 comes out within 10 %
    assert tradeoff.force_noise(t, smooth, scene) < 0.02  # the sloshing itself is not noise
    assert tradeoff.force_noise(t, smooth + noise, scene) == pytest.approx(0.5, rel=0.1)


def test_study_varies_one_knob_family_at_a_time():
    study = tradeoff.make_study("paper-c-30N-1000kg", base_dx=0.016, duration=1.0)
    pts = tradeoff.study_points(study)
    base = pts[0]
    assert base["family"] == "base" and base["coupling"] == "monolithic"
    assert [p["point_id"] for p in pts] == list(range(len(pts)))
    knobs = tradeoff.SPH_KNOBS + ("coupling", "H", "fidelity")
    families = set()
    for p in pts[1:]:
        changed = {k for k in knobs if p[k] != base[k]}
        families.add(p["family"])
        if p["family"] in tradeoff.SPH_KNOBS:
            assert changed == {p["family"]}, p["label"]
        elif p["family"] == "H":
            assert changed == {"coupling", "H"} and p["coupling"] == "gauss-seidel"
        elif p["family"] == "master":
            assert "coupling" in changed and changed <= {"coupling", "H"}
    assert set(tradeoff.SPH_KNOBS) | {"H", "master"} <= families
    assert ("fidelity" in families) == (len(tradeoff.fidelities()) > 1)
    dxs = [p["dx"] for p in pts if p["family"] == "dx"]
    assert all(0.192 / d >= 4 for d in dxs) and 0.016 not in dxs


def test_quick_study_end_to_end_and_converges_in_dx(tmp_path, capsys):
    assert main(["tradeoff", "paper-a", "--quick", "--scheduler", "sync", "--out", str(tmp_path),
                 "--no-progress"]) == 0
    text = capsys.readouterr().out
    for name in ("fast", "balanced", "accurate"):
        assert f"| {name} |" in text
    assert (tmp_path / "pareto.png").stat().st_size > 10_000
    assert "| accurate |" in (tmp_path / "tradeoff.md").read_text()
    with open(tmp_path / "tradeoff.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) >= 4 and all(r["status"] == "ok" and r["success"] == "True" for r in rows)
    base = next(r for r in rows if r["family"] == "base")
    coarse = next(r for r in rows if r["family"] == "dx")
    assert float(coarse["dx"]) == pytest.approx(2 * float(base["dx"]))
    # against linear theory (case A is linear: s0/L = 1e-3): halving dx must reduce the
    # wall-elevation error (measured 9.6 % -> 5.0 %), the study's objective
    for key in ("eta_rms_rel", "worst_rms_rel"):
        assert float(base[key]) < float(coarse[key]), key
    # the force at 4 and 8 particles per depth is dominated by the liquid's acoustic
    # ringing (c0 = 62.6 m/s, the moving tank's automatic sound speed), which does not
    # fall with dx at a fixed c0: regression guards (measured 38 % for the instantaneous
    # force, 3.4 % for the step mean, at both spacings)
    assert float(base["Fx_rms_rel"]) < 0.5 and float(base["Fxa_rms_rel"]) < 0.1
    # and the base point is still a sloshing answer, not noise (regression guard: measured
    # 10 % RMS at dx = 0.125 m, 28 % at the coarse 0.25 m; 50 % would be half noise)
    assert float(base["eta_rms_rel"]) < 0.5
