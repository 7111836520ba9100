"""Two numba threads against one, per threading layer, on an idle machine and with a busy
loop holding the other core.

Tank B under case B's sway with the default liquid (the sway's automatic sound speed) at each spacing, stepped by the
compiled multi-step path (SPHSolver.advance_prescribed) for a fixed simulated time per
batch; one and two threads alternate within each repeat (numba.set_num_threads; the
solver's threaded pair loops are used when it has at least PARALLEL_MIN_PARTICLES
particles and more than one thread). Each threading layer runs in its own process
(NUMBA_THREADING_LAYER; ``omp-passive``: OpenMP with OMP_WAIT_POLICY=PASSIVE), once with
the other core idle and once with a pure-Python busy loop holding it. Reported: the median wall time per particle-step of each, and the speed-up
one thread / two threads.

    python benchmarks/threads.py [--dx 0.012,0.006] [--layers workqueue,omp,omp-passive] [--repeats 5]

writes benchmarks/results/threads.md.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "benchmarks" / "results"

WORKER = r"""
import json, statistics, sys, time
import numba
sys.path.insert(0, sys.argv[1])
from slosh_fmu import load_scene
from slosh_fmu.simulation.prescribed import motion_from_scene
from slosh_fmu.scene.derive import sph_config
from slosh_fmu.sph.solver import SPHSolver
dx, repeats, batch = float(sys.argv[2]), int(sys.argv[3]), float(sys.argv[4])
scene = load_scene("paper-b").replace(sph={"dx": dx})
motion = motion_from_scene(scene)
cfg = sph_config(scene.tank, scene.liquid, scene.sph, motion.max_accel, motion.max_speed)
full = numba.config.NUMBA_NUM_THREADS
solvers = {}
for n in (1, full):
    numba.set_num_threads(n)
    s = SPHSolver(cfg, kinematics=motion.kinematics(0.0))
    s.advance_prescribed(0.01, motion)          # compile
    solvers[n] = s
cost = {1: [], full: []}
for r in range(repeats):
    for n in (1, full):
        numba.set_num_threads(n)
        s = solvers[n]
        steps0, t0 = s.step_count, time.perf_counter()
        s.advance_prescribed(s.time + batch, motion)
        cost[n].append((time.perf_counter() - t0) / ((s.step_count - steps0) * s.state.n))
print(json.dumps({"layer": numba.threading_layer(), "n": solvers[1].state.n,
                  "one": statistics.median(cost[1]), "two": statistics.median(cost[full]),
                  "parallel": solvers[full].parallel}))
"""


def run(layer: str, dx: float, repeats: int, batch: float, busy: bool) -> dict:
    """One worker process; ``layer`` a numba threading layer, or ``omp-passive``: the
    OpenMP layer with OMP_WAIT_POLICY=PASSIVE (idle threads sleep instead of spinning)."""
    env = dict(os.environ, NUMBA_THREADING_LAYER=layer.split("-")[0], NUMBA_NUM_THREADS="2")
    if layer.endswith("-passive"):
        env["OMP_WAIT_POLICY"] = "PASSIVE"
    hog = subprocess.Popen([sys.executable, "-c", "while True: pass"]) if busy else None
    try:
        out = subprocess.run([sys.executable, "-c", WORKER, str(ROOT), str(dx), str(repeats),
                              str(batch)], env=env, capture_output=True, text=True, check=True)
    finally:
        if hog is not None:
            hog.kill()
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--dx", default="0.012,0.006")
    ap.add_argument("--layers", default="workqueue,omp,omp-passive")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--batch", type=float, default=0.05, help="simulated s per timed batch")
    ap.add_argument("--out", default=str(OUT))
    args = ap.parse_args(argv)
    lines = ["# Two numba threads against one", "",
             f"Tank B, case B's sway, the default liquid, {args.batch:g} s simulated per batch, "
             f"median of {args.repeats}, wall time per particle-step. Rerun: "
             f"`python benchmarks/threads.py --dx {args.dx} --layers {args.layers} "
             f"--repeats {args.repeats}`.", "",
             "| layer | other core | particles | one thread (µs) | two threads (µs) | speed-up |",
             "|---|---|---|---|---|---|"]
    for layer in args.layers.split(","):
        for busy in (False, True):
            for dx in (float(v) for v in args.dx.split(",")):
                r = run(layer, dx, args.repeats, args.batch, busy)
                lines.append(f"| {layer} | {'busy loop' if busy else 'idle'} | {r['n']} | "
                             f"{r['one'] * 1e6:.3f} | {r['two'] * 1e6:.3f} | "
                             f"{r['one'] / r['two']:.2f} |")
                print(lines[-1], flush=True)
    Path(args.out).mkdir(parents=True, exist_ok=True)
    (Path(args.out) / "threads.md").write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
