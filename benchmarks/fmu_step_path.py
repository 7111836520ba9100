"""The slosh FMU's liquid model: one compiled call per communication step against the
step-by-step Python loop, side by side.

The SPH model behind the slosh FMU (slosh_fmu.liquid.sph_model) advances an inviscid
communication step in one call of the solver's compiled multi-step path; the Python loop
over the same kernels (the path a viscous liquid takes) is its reference. Both take the
same steps to round-off (tests/test_sph_model_paths.py). Scene: paper case B's sway
x = 5 mm sin(4.387 t) through the model's advance(t, H, kin) with H = 5 ms, tank B at the
given spacings, one numba thread; rounds alternate the two paths; CPU time
(time.process_time) per particle-step, median over the rounds.

    python benchmarks/fmu_step_path.py [--dx 0.02,0.012] [--rounds 6]

writes benchmarks/results/fmu_step_path.md.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import numba  # noqa: E402

from slosh_fmu import load_scene  # noqa: E402
from slosh_fmu.cosim.in_process import scene_models  # noqa: E402
from slosh_fmu.mechanics.motion import SwaySine  # noqa: E402

OUT = ROOT / "benchmarks" / "results"
H = 0.005


def models(dx: float):
    scene = load_scene("paper-c-30N-100kg").replace(sph={"dx": dx})
    compiled, _ = scene_models(scene, "sph", dx=dx)
    loop, _ = scene_models(scene, "sph", dx=dx)
    loop.solver.advance_compiled = lambda *args, **kwargs: None   # the step-by-step loop
    return compiled, loop


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--dx", default="0.02,0.012")
    ap.add_argument("--rounds", type=int, default=6)
    ap.add_argument("--steps", type=int, default=40, help="communication steps per round")
    ap.add_argument("--out", default=str(OUT))
    args = ap.parse_args(argv)
    numba.set_num_threads(1)
    motion = SwaySine(0.005, 4.387)
    lines = ["# The slosh FMU's liquid model: compiled communication step against the loop", "",
             f"Case B's sway, H = {H * 1000:g} ms, {args.steps} steps per round, {args.rounds} "
             "rounds alternating, one thread; CPU time per particle-step (median). Rerun: "
             f"`python benchmarks/fmu_step_path.py --dx {args.dx} --rounds {args.rounds}`.", "",
             "| dx (mm) | particles | SPH steps per H | compiled (µs) | loop (µs) | loop / compiled |",
             "|---|---|---|---|---|---|"]
    for dx in (float(v) for v in args.dx.split(",")):
        compiled, loop = models(dx)
        cost = {"compiled": [], "loop": []}
        per_h = 0.0
        for r in range(args.rounds + 1):          # round 0 warms the kernels
            for name, m in (("compiled", compiled), ("loop", loop)):
                c0 = time.process_time()
                steps = 0
                for n in range(args.steps):
                    t = (r * args.steps + n) * H
                    steps += m.advance(t, H, motion.kinematics(t)).steps
                if r:
                    cost[name].append((time.process_time() - c0) / (steps * m.solver.state.n))
                per_h = steps / args.steps
        c, lp = statistics.median(cost["compiled"]), statistics.median(cost["loop"])
        lines.append(f"| {dx * 1000:g} | {compiled.solver.state.n} | {per_h:.1f} | "
                     f"{c * 1e6:.3f} | {lp * 1e6:.3f} | {lp / c:.2f} |")
        print(lines[-1], flush=True)
    Path(args.out).mkdir(parents=True, exist_ok=True)
    (Path(args.out) / "fmu_step_path.md").write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
