"""Speed of the SPH core: microseconds per particle per time step, and what each part costs.

Case B geometry (tank 0.96 m x 1.0 m, depth 0.192 m) under the case-B sway
(:class:`slosh_fmu.mechanics.motion.SwaySine`, D = 5 mm, omega = 4.387 rad/s), the paper preset
(XSPH 0.3, inviscid, no AV, no delta-SPH, free-slip), at dx = 10 mm and 5 mm, for the
Wendland C2 kernel (support 2h) and the paper's Gaussian (support 3h), both at h = 1.3 dx.

1. The whole ``SPHSolver.step`` (kick, drift, wall guard, ``pair_loop.evaluate``, frame
   terms, second kick) and ``pair_loop.evaluate`` alone, per mode, interleaved within each
   repeat so that ratios are measured under the same conditions on the machine:

   - ``1 thread``: the symmetric pair loops, serial build;
   - ``2 threads``: the symmetric pair loops, threaded (coloured column blocks);
   - ``1 thread, gather``: the tests' gather oracle ``tests/gather_oracle.py`` (every pair
     visited from both sides) in the same solver;
   - ``2 threads, gather``: the reference path threaded (prange over particles).

   Each repeat restarts from the same state (``snapshot``/``restore``), so every batch
   does the same work. Reported: the median and the best repeat, in CPU time for one
   thread (time spent waiting for a core on the shared machine is not counted) and wall
   time for two threads.
2. Compute only what the scene needs: what each skipped piece would cost —
   rotation terms (omega = alpha = 0), the viscous terms (mu = 0), lid ghosts (no particle
   near the lid), the ghost-load diagnostic — and what the optional terms (AV, delta-SPH)
   and the periodic cell re-sort cost, on the same state.

3. ``--crossover``: where two threads start to pay (``pair_loop.PARALLEL_MIN_PARTICLES``):
   wall time of ``pair_loop.evaluate`` and of a whole ``SPHSolver.step``, serial build on one
   thread against the threaded build on two, at about 500 to 4000 particles (case B
   geometry, both kernels), interleaved, median of the repeats. Run it while no other work
   shares the cores (two threads on a two-core machine that other work keeps busy stall).

    python benchmarks/speed_core.py            # 1 and 2 (about 5 min on 2 cores)
    python benchmarks/speed_core.py --quick    # dx = 10 mm only, fewer repeats
    python benchmarks/speed_core.py --crossover  # 3 (about 2 min)

Writes ``benchmarks/results/speed_core.md`` (``speed_core_quick.md`` with --quick,
``realtime_threads_crossover.md`` with --crossover).
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import sys
import time
from pathlib import Path

import numba as nb
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:  # run from a checkout without `pip install -e .`
    sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))  # the gather loop, the tests' oracle

from gather_oracle import evaluate_gather  # noqa: E402

from slosh_fmu.mechanics.frame import frame_terms, relative_acceleration_from_rates  # noqa: E402
from slosh_fmu.mechanics.motion import SwaySine  # noqa: E402
from slosh_fmu.scene.derive import sph_config
from slosh_fmu.scene.loader import load_scene
from slosh_fmu.sph import pair_loop as forces  # noqa: E402
from slosh_fmu.sph import solver as solver_mod
from slosh_fmu.sph.solver import SPHSolver  # noqa: E402

RESULTS = ROOT / "benchmarks" / "results"
KERNELS = ("wendland-c2", "gaussian")
H_OVER_DX = 1.3
TARGETS = "≤ 0.35 µs (1 thread), ≤ 0.2 µs (2 threads), Wendland C2, h = 1.3 dx"
SCALE = ("PySPH 1.0b2: 1.13 µs (1 thread, its sloshing example); DualSPHysics 5.4 CPU: "
         "0.7-0.8 µs (1 thread), 0.42 µs (2 threads)")
ALL_THREADS = nb.config.NUMBA_NUM_THREADS
MODES = ("1 thread", "2 threads", "1 thread, gather", "2 threads, gather")


# --------------------------------------------------------------------- set-up
def case_b_solver(dx: float, kernel: str, **sph) -> tuple[SPHSolver, SwaySine]:
    scene = load_scene("paper-b").replace(sph={"dx": dx, "kernel": kernel, "h_over_dx": H_OVER_DX, **sph})
    motion = SwaySine(amplitude=scene.motion["amplitude"], omega=scene.motion["omega"])
    cfg = sph_config(scene.tank, scene.liquid, scene.sph, max_accel=motion.max_accel)
    return SPHSolver(cfg, kinematics=motion.kinematics(0.0)), motion


def set_mode(solver: SPHSolver, mode: str) -> None:
    """Threads, the solver's choice of threaded loops and which evaluate it calls."""
    two = mode.startswith("2") and ALL_THREADS > 1
    nb.set_num_threads(ALL_THREADS if two else 1)
    solver.parallel = two
    solver_mod.evaluate = evaluate_gather if "gather" in mode else forces.evaluate


def timed(fn, n: int) -> tuple[float, float]:
    """(wall, cpu) seconds per call over n calls."""
    w0, c0 = time.perf_counter(), time.process_time()
    for _ in range(n):
        fn()
    return (time.perf_counter() - w0) / n, (time.process_time() - c0) / n


def stepper(solver: SPHSolver, motion: SwaySine, dt: float):
    def one():
        t_next = solver.time + dt
        solver.step(dt, motion.kinematics(t_next))
    return one


def evaluate_call(solver: SPHSolver):
    s, c = solver.state, solver.cfg
    args = (s.x, s.y, s.vx, s.vy, s.rho, s.m, c.length, c.height, c.noslip,
            tuple(solver.pair_params(solver.kin.phi)))
    return lambda: solver_mod.evaluate(*args, solver.parallel)


def settle(solver: SPHSolver, motion: SwaySine, steps: int = 30) -> float:
    """Advance a few steps (moving liquid, compiled code) and return the step size."""
    for _ in range(steps):
        dt = solver.stable_dt()
        solver.step(dt, motion.kinematics(solver.time + dt))
    return solver.stable_dt()


# --------------------------------------------------------------------- 1. modes
def measure(dx: float, kernel: str, repeats: int, target: float) -> dict:
    solver, motion = case_b_solver(dx, kernel)
    for mode in MODES:  # compile every path
        set_mode(solver, mode)
        settle(solver, motion, 3)
    set_mode(solver, "1 thread")
    dt = settle(solver, motion)
    snap = solver.snapshot()
    t1 = timed(stepper(solver, motion, dt), 5)[0]
    nsteps = max(3, int(target / max(t1, 1e-6)))
    samples = {m: {"step": [], "step_cpu": [], "eval": [], "eval_cpu": []} for m in MODES}
    for _ in range(repeats):
        for mode in MODES:
            set_mode(solver, mode)
            solver.restore(snap)
            w, c = timed(stepper(solver, motion, dt), nsteps)
            samples[mode]["step"].append(w)
            samples[mode]["step_cpu"].append(c)
            solver.restore(snap)
            w, c = timed(evaluate_call(solver), nsteps)
            samples[mode]["eval"].append(w)
            samples[mode]["eval_cpu"].append(c)
    set_mode(solver, "1 thread")
    solver.restore(snap)
    out = {"dx": dx, "kernel": kernel, "n": solver.state.n, "steps": nsteps, "solver": solver,
           "motion": motion, "dt": dt}
    for mode in MODES:
        d = samples[mode]
        out[mode] = {k: (statistics.median(v), min(v)) for k, v in d.items()}
    return out


# --------------------------------------------------------------------- 2. what is skipped
def savings(solver: SPHSolver, motion: SwaySine, dt: float, repeats: int, n: int) -> list[tuple]:
    """Rows (piece, when it is skipped, cost when computed (µs/particle), cost skipped
    (µs/particle), share of the step) on the solver's state, one thread, CPU time."""
    set_mode(solver, "1 thread")
    s, c = solver.state, solver.cfg
    np_ = s.n
    snap = solver.snapshot()
    pp = solver.pair_params(solver.kin.phi)
    ev_args = (s.x, s.y, s.vx, s.vy, s.rho, s.m, c.length, c.height, c.noslip)

    def ev(p, height=c.height):
        a = list(ev_args)
        a[7] = height
        t = tuple(p)
        return lambda: forces.evaluate(*a, t, False)

    gx, gy, acx, acy, _, _ = frame_terms(solver.kin, c.gravity)
    ax, ay = np.empty(np_), np.empty(np_)
    vx, vy = solver._eval_v

    def frame(om, al):
        return lambda: relative_acceleration_from_rates(s.x, s.y, c.cm_x, c.cm_y, vx, vy, solver.rates,
                                                        gx, gy, acx, acy, om, al, ax, ay)

    r = solver.rates

    def wall_numpy():  # the ghost load as it was computed before (numpy)
        fx = float(np.sum(r[:, 5]))
        fy = float(np.sum(r[:, 6]))
        return fx, fy, float(np.sum((s.x - c.cm_x) * r[:, 6] - (s.y - c.cm_y) * r[:, 5]))

    # a tank whose lid is half a support radius above the top particles: lid ghosts made
    lid_h = float(np.max(s.y)) + 0.5 * pp.rs
    lid_pp = pp._replace(ncy=solver_mod.grid_for_tank(c.length, lid_h, pp.rs).ncy)
    fns = {
        "step": stepper(solver, motion, dt),
        "evaluate": ev(pp),
        "evaluate mu>0": ev(pp._replace(mu=1e-3)),
        "evaluate AV": ev(pp._replace(alpha=0.01)),
        "evaluate delta": ev(pp._replace(delta=0.1)),
        "evaluate lid ghosts": ev(lid_pp, lid_h),
        "frame no rotation": frame(0.0, 0.0),
        "frame rotation": frame(1e-30, 1e-30),
        "wall_load": solver.wall_load,
        "wall_load numpy": wall_numpy,
        "resort": lambda: solver._resort(np.arange(np_)[::-1].copy(), ()),
    }
    for fn in fns.values():
        fn()
    samples = {k: [] for k in fns}
    for _ in range(repeats):
        for k, fn in fns.items():
            solver.restore(snap)
            samples[k].append(timed(fn, n)[1])
    solver.restore(snap)
    med = {k: statistics.median(v) for k, v in samples.items()}
    step = med["step"]
    us = lambda v: 1e6 * v / np_  # noqa: E731
    nlid = int(np.sum(s.y > lid_h - pp.rs))
    rows = [
        ("rotation terms (frame, theory.md eq. (20))", "omega = alpha = 0",
         us(med["frame rotation"]), us(med["frame rotation"] - med["frame no rotation"])),
        ("viscous terms (strain-rate pass + term, theory.md eqs. (7)-(8))", "mu = 0",
         us(med["evaluate mu>0"]), us(med["evaluate mu>0"] - med["evaluate"])),
        (f"lid ghosts ({nlid} particles within r_s of a lid)", "no particle within r_s of the lid",
         us(med["evaluate lid ghosts"]), us(med["evaluate lid ghosts"] - med["evaluate"])),
        ("ghost-load diagnostic (wall_load, every step)", "fused sum (was numpy)",
         us(med["wall_load numpy"]), us(med["wall_load numpy"] - med["wall_load"])),
        ("artificial viscosity (alpha = 0.01)", "alpha = 0", us(med["evaluate AV"]),
         us(med["evaluate AV"] - med["evaluate"])),
        ("delta-SPH (delta = 0.1)", "delta = 0", us(med["evaluate delta"]),
         us(med["evaluate delta"] - med["evaluate"])),
    ]
    rows = [(a, b, cc, d, d * np_ / 1e6 / step) for a, b, cc, d in rows]
    k = max(solver.resort_interval, 1)
    per_step = us(med["resort"]) / k
    rows.append((f"cell re-sort of every particle array (one permutation {us(med['resort']):.4f} µs/p)",
                 f"(a cost: every {k} steps)", per_step, 0.0, per_step * np_ / 1e6 / step))
    return rows, us(step)


# --------------------------------------------------------------------- 3. thread crossover
CROSSOVER_N = (500, 1000, 1500, 2000, 3000, 4000)


def crossover(kernel: str, n_target: int, repeats: int, target: float) -> dict:
    """Wall seconds per evaluate and per step, serial (1 thread) and threaded (2 threads),
    at about ``n_target`` particles of case B's geometry."""
    dx = (0.96 * 0.192 / n_target) ** 0.5
    solver, motion = case_b_solver(dx, kernel)
    for mode in ("2 threads", "1 thread"):  # compile both, settle serially
        set_mode(solver, mode)
        settle(solver, motion, 3)
    dt = settle(solver, motion, 20)
    snap = solver.snapshot()
    t1 = timed(stepper(solver, motion, dt), 5)[0]
    nsteps = max(5, int(target / max(t1, 1e-6)))
    samples = {m: {"eval": [], "step": []} for m in ("1 thread", "2 threads")}
    for _ in range(repeats):
        for mode in samples:
            set_mode(solver, mode)
            solver.restore(snap)
            samples[mode]["eval"].append(timed(evaluate_call(solver), nsteps)[0])
            solver.restore(snap)
            samples[mode]["step"].append(timed(stepper(solver, motion, dt), nsteps)[0])
    set_mode(solver, "1 thread")
    return {"kernel": kernel, "n": solver.state.n, "dx": dx,
            **{f"{k} {m}": statistics.median(v) for m, d in samples.items() for k, v in d.items()}}


def crossover_report(rows, argv) -> str:
    L = ["# Where two threads start to pay (pair_loop.PARALLEL_MIN_PARTICLES)", "",
         f"`python benchmarks/speed_core.py {' '.join(argv)}`".replace(" `", "`"), "",
         f"{os.cpu_count()} cores; threshold in force: {forces.PARALLEL_MIN_PARTICLES} particles.", "",
         "Case B geometry, paper preset, h = 1.3 dx; wall time per call, median of the "
         "repeats (interleaved): the serial build on one thread against the threaded build "
         "(coloured column blocks) on two. Ratio > 1: two threads pay.", ""]
    hdr = ["kernel", "particles", "evaluate 1 thread (µs)", "evaluate 2 threads (µs)",
           "evaluate ratio", "step 1 thread (µs)", "step 2 threads (µs)", "step ratio"]
    body = []
    for r in rows:
        e1, e2 = r["eval 1 thread"], r["eval 2 threads"]
        s1, s2 = r["step 1 thread"], r["step 2 threads"]
        body.append([r["kernel"], r["n"], f"{1e6 * e1:.0f}", f"{1e6 * e2:.0f}", f"{e1 / e2:.2f}",
                     f"{1e6 * s1:.0f}", f"{1e6 * s2:.0f}", f"{s1 / s2:.2f}"])
    L += md_table(hdr, body) + [""]
    return "\n".join(L)


def main_crossover(args, argv) -> int:
    rows = []
    for kernel in KERNELS:
        for n in CROSSOVER_N:
            r = crossover(kernel, n, args.repeats or 7, args.target)
            rows.append(r)
            print(f"  {kernel:12s} N = {r['n']:5d}: evaluate 1 thread {1e6 * r['eval 1 thread']:.0f} us, "
                  f"2 threads {1e6 * r['eval 2 threads']:.0f} us; step {1e6 * r['step 1 thread']:.0f} / "
                  f"{1e6 * r['step 2 threads']:.0f} us", flush=True)
    text = crossover_report(rows, argv)
    args.out.mkdir(parents=True, exist_ok=True)
    path = args.out / "realtime_threads_crossover.md"
    path.write_text(text + "\n")
    print(text)
    print(f"\nwritten: {path}")
    return 0


# --------------------------------------------------------------------- report
def md_table(header, rows) -> list[str]:
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(str(x) for x in r) + " |" for r in rows]
    return out


def report(runs, saves, argv) -> str:
    L = ["# SPH core speed (case B geometry, paper preset, h = 1.3 dx)", "",
         f"`python benchmarks/speed_core.py {' '.join(argv)}`".replace(" `", "`"), "",
         f"Machine: {platform.machine()}, {os.cpu_count()} cores, numba {nb.__version__} "
         f"(threading layer {nb.config.THREADING_LAYER}), numpy {np.__version__}.", "",
         f"Targets: {TARGETS}. For scale: {SCALE}.", "",
         "µs per particle-step = time of one step / fluid particles (ghosts not counted): "
         "median over repeats (best repeat in brackets); one-thread modes in CPU time (the "
         "machine is shared: waiting for a core is not counted), two-thread modes in wall "
         "time. `evaluate` = `pair_loop.evaluate` (or the tests' `evaluate_gather`) alone on the same "
         "state; rest = step − evaluate.", ""]
    hdr = ["dx (mm)", "kernel", "particles", "mode", "step µs/p", "evaluate µs/p", "rest µs/p",
           "speed-up vs gather (same threads)"]
    rows = []
    for run in runs:
        for mode in MODES:
            d = run[mode]
            one = mode.startswith("1")
            st = d["step_cpu"] if one else d["step"]
            ev = d["eval_cpu"] if one else d["eval"]
            n = run["n"]
            ref = run[mode if "gather" in mode else mode + ", gather"]
            ref_st = ref["step_cpu"] if one else ref["step"]
            rows.append([f"{1e3 * run['dx']:g}", run["kernel"], n, mode,
                         f"{1e6 * st[0] / n:.3f} ({1e6 * st[1] / n:.3f})",
                         f"{1e6 * ev[0] / n:.3f} ({1e6 * ev[1] / n:.3f})",
                         f"{1e6 * (st[0] - ev[0]) / n:.3f}",
                         "–" if "gather" in mode else f"{ref_st[0] / st[0]:.2f}"])
    L += md_table(hdr, rows) + [""]
    L += ["## Compute only what the scene needs (one thread, CPU time, dx = "
          f"{1e3 * saves[0]['dx']:g} mm, {saves[0]['kernel']})", "",
          f"The step costs {saves[0]['step']:.3f} µs per particle here. Each row: what the "
          "piece costs when it is computed, and what skipping it saves (as µs per particle "
          "per step and as a share of the step). The optional terms' rows are what turning "
          "them on costs.", ""]
    rows = [[a, b, f"{c:.4f}", f"{d:.4f}", f"{e:.1%}"] for a, b, c, d, e in saves[0]["rows"]]
    L += md_table(["piece", "skipped when", "cost when computed (µs/p)", "saved (µs/p)",
                   "share of step"], rows) + [""]
    return "\n".join(L)


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="dx = 10 mm only, 3 repeats")
    ap.add_argument("--repeats", type=int, default=None, help="repeats per configuration (default 7, quick 3)")
    ap.add_argument("--target", type=float, default=0.3, help="seconds per timed batch (default 0.3)")
    ap.add_argument("--crossover", action="store_true",
                    help="only the 1-vs-2-thread crossover (realtime_threads_crossover.md)")
    ap.add_argument("--out", type=Path, default=RESULTS)
    args = ap.parse_args(argv)
    if args.crossover:
        return main_crossover(args, argv)
    repeats = args.repeats or (3 if args.quick else 7)
    dxs = (0.01,) if args.quick else (0.01, 0.005)
    runs, saves = [], []
    for dx in dxs:
        for kernel in KERNELS:
            print(f"dx = {dx}, {kernel} ...", flush=True)
            run = measure(dx, kernel, repeats, args.target)
            runs.append(run)
            for mode in MODES:
                d = run[mode]
                key = "step_cpu" if mode.startswith("1") else "step"
                print(f"  {mode:18s} step {1e6 * d[key][0] / run['n']:.3f} us/p", flush=True)
            if dx == dxs[0] and kernel == "wendland-c2":
                rows, step = savings(run["solver"], run["motion"], run["dt"], repeats, run["steps"])
                saves.append({"dx": dx, "kernel": kernel, "rows": rows, "step": step})
    text = report(runs, saves, argv)
    args.out.mkdir(parents=True, exist_ok=True)
    name = "speed_core_quick.md" if args.quick else "speed_core.md"
    (args.out / name).write_text(text + "\n")
    print()
    print(text)
    print(f"\nwritten: {args.out / name}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
