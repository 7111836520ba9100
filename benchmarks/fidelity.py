"""The fidelity ladder: wall time per simulated second and error against the
best reference, per model and scene, measured in one run.

Scenes and references:

- case A (prescribed sway, 2 s): the linear potential-flow closed form
  (:func:`slosh_fmu.theory.linear.sway_one_minus_cos`, 20 modes: the paper's own reference,
  exact at this amplitude); error max |eta_left - ref| / max |ref|;
- case C 30 N / 1000 kg (10 s) and 500 N / 100 kg (3.5 s): the monolithic SPH solver
  (exact momentum exchange, no coupling lag) at the finest dx this script affords
  (REF_DX); error max |vx - vx_ref| / max |vx_ref - vx_rigid| (the part sloshing adds to
  the tank's velocity: 100 % is the frozen model's blindness) and max |vx - vx_ref| /
  max |vx_ref|.

The models run through the FMI-free coupling :func:`slosh_fmu.cosim.in_process.run_coupled`
(frozen and linear: implicit, Aitken; sph and auto: Gauss-Seidel, as one doStep each),
H = 0.01 s, SPH at MODEL_DX. Writes benchmarks/results/fidelity.csv and prints the table.

    python benchmarks/fidelity.py [--durations 2,10,3.5] [--ref-dx 0.016]
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
import time
from pathlib import Path

import numpy as np

from slosh_fmu.cosim.in_process import run_coupled, scene_models
from slosh_fmu.fmi.parameters import slosh_setup
from slosh_fmu.fmi.variables import SLOSH_TANK_VARIABLES, start_values
from slosh_fmu.liquid.registry import make_slosh_model
from slosh_fmu.mechanics.frame import Kinematics
from slosh_fmu.scene.loader import load_scene
from slosh_fmu.simulation.monolithic import simulate_coupled
from slosh_fmu.theory.linear import LinearTank, sway_one_minus_cos

OUT = Path(__file__).resolve().parent / "results" / "fidelity.csv"
H = 0.01
MODEL_DX = 0.032          # tank B: 30 x 6 particles
REF_DX = 0.016            # tank B: 60 x 12 particles (monolithic reference)
CASE_A_DX = 0.05          # tank A: 40 x 20 particles


def case_a(models, duration):
    s0, W = 0.002, 0.8 * 3.7594
    p = dict(tank_length=2.0, tank_height=2.0, fill_depth=1.0, cm_x=1.0, cm_y=1.0,
             probe_x=0.5, dx=CASE_A_DX, n_modes=20)
    n = int(round(duration / H))
    t = H * np.arange(1, n + 1)
    ref = sway_one_minus_cos(LinearTank(2.0, 1.0, n_modes=20), t, s0, W).eta_left
    rows = []
    for fid in models:
        vals = dict(start_values(SLOSH_TANK_VARIABLES), fidelity=fid, **p)
        m = make_slosh_model(slosh_setup(vals), Kinematics(), 0.0)
        eta = np.zeros(n)
        w0 = time.perf_counter()
        for k in range(n):
            tk = k * H
            v0, v1 = s0 * W * math.sin(W * tk), s0 * W * math.sin(W * (tk + H))
            m.advance(tk, H, Kinematics(s0 * (1 - math.cos(W * tk)), 0, 0, v0, 0, 0,
                                        (v1 - v0) / H, 0, 0))
            eta[k] = m.outputs()["eta_left"]
        wall = time.perf_counter() - w0
        rows.append(dict(scene="paper-a", model=fid, wall_per_s=wall / duration,
                         error=float(np.max(np.abs(eta - ref)) / np.max(np.abs(ref))),
                         error_kind="eta_left / amplitude", switch="", jump=""))
        print(rows[-1], flush=True)
    return rows


def case_c(name, models, duration, ref_dx=REF_DX):
    from slosh_fmu.theory.references import coupled_references
    sc = load_scene(name)
    w0 = time.perf_counter()
    mono = simulate_coupled(sc.replace(sph={"dx": ref_dx}, output={"sample_interval": H}),
                            duration=duration)
    wall_ref = time.perf_counter() - w0
    R = mono.table
    rigid = coupled_references(sc, R["time"], mono.liquid_mass)["vx_rigid"]
    scale_slosh = float(np.max(np.abs(R["vx"] - rigid)))
    scale_v = float(np.max(np.abs(R["vx"])))
    rows = [dict(scene=name, model=f"reference: monolithic sph dx={ref_dx}",
                 wall_per_s=wall_ref / duration, error=0.0, error_kind="", switch="", jump="")]
    print(rows[-1], flush=True)
    for fid in models:
        slosh, rig = scene_models(sc, fid, dx=MODEL_DX, n_modes=20)
        iters = 20 if fid in ("frozen", "linear") else 1
        w0 = time.perf_counter()
        T = run_coupled(slosh, rig, H, duration, max_iter=iters, tol=1e-8)
        wall = time.perf_counter() - w0
        n = min(len(T), len(R))
        err = np.max(np.abs(T["vx"][:n] - R["vx"][:n]))
        sw = getattr(slosh, "switch", None)
        rows.append(dict(scene=name, model=fid, wall_per_s=wall / duration,
                         error=float(err / scale_slosh), error_kind="vx / slosh part of vx",
                         error_v=float(err / scale_v),
                         switch="" if sw is None else f"{sw[0]:.2f}",
                         jump="" if sw is None else f"{sw[2]:.3g}"))
        print(rows[-1], flush=True)
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--durations", default="2,10,3.5",
                    help="simulated seconds of case A, C 30N/1000kg, C 500N/100kg")
    ap.add_argument("--ref-dx", type=float, default=REF_DX, help="dx of the monolithic reference")
    args = ap.parse_args(argv)
    da, d30, d500 = (float(v) for v in args.durations.split(","))
    print(f"durations {da}, {d30}, {d500} s; reference dx {args.ref_dx}", flush=True)
    rows = case_a(("frozen", "linear", "sph"), da)
    rows += case_c("paper-c-30N-1000kg", ("frozen", "linear", "auto", "sph"), d30, args.ref_dx)
    rows += case_c("paper-c-500N-100kg", ("frozen", "linear", "auto", "sph"), d500, args.ref_dx)
    OUT.parent.mkdir(parents=True, exist_ok=True)
    keys = ("scene", "model", "wall_per_s", "error", "error_v", "error_kind", "switch", "jump")
    with open(OUT, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow(r)
    print("\n| scene | model | wall s per simulated s | error | switch (s) | load jump |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        e = f"{r['error']:.3g}" + (f" ({r['error_v']:.2g} of v)" if "error_v" in r else "")
        print(f"| {r['scene']} | {r['model']} | {r['wall_per_s']:.3g} | {e} | {r['switch']} | {r['jump']} |")
    sph = {r["scene"]: r["wall_per_s"] for r in rows if r["model"] == "sph"}
    for r in rows:
        if r["model"] == "auto":
            print(f"{r['scene']}: auto costs {r['wall_per_s'] / sph[r['scene']]:.1%} of pure SPH")
    print(f"written {OUT}")


if __name__ == "__main__":
    sys.exit(main())
