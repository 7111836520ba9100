"""Side by side with PySPH 1.0b2's WCSPH on its own sloshing example, in one run.

PySPH's ``pysph.examples.sloshing_tank_horizontal`` (Faltinsen et al. 2000: tank 1.73 m x
1.15 m, depth 0.6 m, horizontal excitation of amplitude 32 mm and period 1.3 s) at
dx = 20 mm, c0 = 48.5 m/s, h = 1.3 dx, cubic spline (support 2h), Monaghan AV alpha = 0.1,
serial (no --openmp), against this package on the same case with kernel, support, h/dx,
c0, AV and the time step matched: PySPH's mean step (from its iteration count, its
adaptive CFL step) is used as our fixed dt, so both take the same number of steps.

PySPH runs in a subprocess with its own interpreter (``--pysph-python``, default this
one): it is an optional benchmark dependency (``pip install pysph==1.0b2``; the
``bench`` extra). Each code's fixed costs (start-up, compilation, particle set-up) are
removed by timing two run lengths and taking the difference: wall time per simulated
second = (wall(T2) - wall(T1)) / (T2 - T1). Both codes on one thread.

    python benchmarks/pysph_compare.py --pysph-python /path/to/venv/bin/python
    python benchmarks/pysph_compare.py --t1 0.1 --t2 0.4    # shorter

Writes ``benchmarks/results/pysph_compare.md``.
"""

from __future__ import annotations

import argparse
import glob
import math
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

RESULTS = ROOT / "benchmarks" / "results"
DX = 0.02
C0 = 10.0 * 2.0 * math.sqrt(9.81 * 0.6)  # the example's c0 = 10 Umax = 48.5 m/s
AMP, PERIOD = 0.032, 1.3


def run_pysph(python: str, tf: float, workdir: str) -> dict:
    """One PySPH run to ``tf``: wall time, iterations (from the last output's name) and
    fluid particle count."""
    out = os.path.join(workdir, f"pysph_tf{tf:g}")
    cmd = [python, "-m", "pysph.examples.sloshing_tank_horizontal", "--dx", str(DX), "--tf", str(tf),
           "-d", out, "--pfreq", "1000000000", "-q"]
    env = dict(os.environ, OMP_NUM_THREADS="1", MPLBACKEND="Agg")
    w0 = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=workdir)
    wall = time.perf_counter() - w0
    if p.returncode != 0:
        raise RuntimeError(f"PySPH failed ({p.returncode}): {p.stderr[-2000:]}")
    files = glob.glob(os.path.join(out, "sloshing_tank_horizontal_*.*"))
    iters = max(int(re.search(r"_(\d+)\.\w+$", f).group(1)) for f in files if re.search(r"_(\d+)\.\w+$", f))
    nfluid = None
    try:
        code = ("import sys; from pysph.solver.utils import load; d = load(sys.argv[1]); "
                "print(d['arrays']['fluid'].get_number_of_particles())")
        last = max(files, key=lambda f: int(re.search(r"_(\d+)\.\w+$", f).group(1)))
        q = subprocess.run([python, "-c", code, last], capture_output=True, text=True)
        nfluid = int(q.stdout.strip().splitlines()[-1])
    except Exception:  # noqa: BLE001 - the count is informative only
        pass
    return {"tf": tf, "wall": wall, "iters": iters, "nfluid": nfluid}


def our_scene(dt: float, duration: float):
    from slosh_fmu.scene.loader import scene_from_dict
    return scene_from_dict({
        "scene": {"name": "pysph-sloshing", "duration": duration},
        "tank": {"length": 1.73, "height": 1.15},
        "liquid": {"fill_depth": 0.6, "rho": 1000.0, "viscosity": 0.0, "gravity": 9.81},
        "sph": {"dx": DX, "kernel": "cubic-spline", "h_over_dx": 1.3, "sound_speed": C0, "dt": dt,
                "xsph": 0.0, "artificial_viscosity": 0.1, "delta_sph": 0.0},
        "motion": {"kind": "sway-sine", "amplitude": AMP, "omega": 2 * math.pi / PERIOD},
        "output": {"sample_interval": 0.05, "probe_x": 0.05, "snapshot_times": []},
    })


def run_ours(dt: float, tf: float) -> dict:
    import numba as nb

    from slosh_fmu.simulation.prescribed import simulate
    nb.set_num_threads(1)
    scene = our_scene(dt, tf)
    w0 = time.perf_counter()
    r = simulate(scene)
    wall = time.perf_counter() - w0
    return {"tf": tf, "wall": wall, "iters": r.steps, "nfluid": r.particle_count, "ok": r.success,
            "message": r.message}


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--pysph-python", default=sys.executable, help="interpreter with pysph 1.0b2 installed")
    ap.add_argument("--t1", type=float, default=0.1, help="short run (s simulated)")
    ap.add_argument("--t2", type=float, default=0.6, help="long run (s simulated)")
    ap.add_argument("--out", type=Path, default=RESULTS)
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as wd:
        print("PySPH: compiling (short run) ...", flush=True)
        run_pysph(args.pysph_python, 0.01, wd)
        py = [run_pysph(args.pysph_python, t, wd) for t in (args.t1, args.t2)]
    dt = (py[1]["tf"] - py[0]["tf"]) / (py[1]["iters"] - py[0]["iters"])
    print(f"PySPH: {py}, mean dt {dt:.3e} s", flush=True)
    run_ours(dt, 0.01)  # compile
    ours = [run_ours(dt, t) for t in (args.t1, args.t2)]
    print(f"ours: {ours}", flush=True)
    rate = lambda r: (r[1]["wall"] - r[0]["wall"]) / (r[1]["tf"] - r[0]["tf"])  # noqa: E731
    per_step = lambda r: (r[1]["wall"] - r[0]["wall"]) / (r[1]["iters"] - r[0]["iters"])  # noqa: E731
    rp, ro = rate(py), rate(ours)
    L = ["# Against PySPH 1.0b2 (WCSPH) on its sloshing_tank_horizontal example", "",
         f"`python benchmarks/pysph_compare.py {' '.join(argv)}`".replace(" `", "`"), "",
         "Both codes one thread, in the same run, on the same cores (when other work shares "
         "them, both slow down: the ratio is the figure to compare).", "",
         f"Case: tank 1.73 m x 1.15 m, depth 0.6 m, sway amplitude {AMP} m, period {PERIOD} s, "
         f"dx = {DX} m, h = 1.3 dx, cubic spline (support 2h), c0 = {C0:.1f} m/s, Monaghan AV "
         f"alpha = 0.1; PySPH's adaptive step averaged {dt:.3e} s, used as our fixed dt "
         "(same number of steps). PySPH walls: 3 layers of solid particles; ours: mirror "
         "ghosts. Wall time per simulated second from the difference of two run lengths "
         f"({args.t1} s and {args.t2} s simulated), so start-up and compilation drop out.", "",
         "| code | fluid particles | steps (long run) | wall (short, long) s | "
         "wall s per simulated s | ms per step | µs per fluid particle-step |",
         "|---|---|---|---|---|---|---|"]
    for name, r in (("PySPH 1.0b2 WCSPH", py), ("slosh_fmu", ours)):
        nf = r[1]["nfluid"]
        ps = per_step(r)
        L.append(f"| {name} | {nf if nf else '?'} | {r[1]['iters']} | {r[0]['wall']:.1f}, {r[1]['wall']:.1f} | "
                 f"{rate(r):.2f} | {1e3 * ps:.2f} | {1e6 * ps / nf:.3f} |" if nf else
                 f"| {name} | ? | {r[1]['iters']} | {r[0]['wall']:.1f}, {r[1]['wall']:.1f} | {rate(r):.2f} | "
                 f"{1e3 * ps:.2f} | ? |")
    L += ["", f"**Ratio: PySPH takes {rp / ro:.1f}x the wall time per simulated second of slosh_fmu** "
          "(target ≥ 3x).", ""]
    if not ours[1]["ok"]:
        L += [f"Our long run did not complete: {ours[1]['message']}", ""]
    text = "\n".join(L)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "pysph_compare.md").write_text(text + "\n")
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
