"""How the SPH core's cost grows with the particle count, and real-time factors.

1. Case B geometry (tank 0.96 m x 1.0 m, depth 0.192 m) with the package's default SPH
   settings, the case-B sway, at spacings giving about 1e3 to 1e6 particles: µs per
   particle-step (one thread, CPU time: the machine is shared) after a short settling
   run, and wall time per simulated second = (time per step) / (stable dt). At fixed
   geometry dt is proportional to dx (acoustic CFL), so with a flat cost per
   particle-step the time per simulated second grows as N * N^(1/2) = N^1.5. Each point
   runs in a process of its own, whose peak resident memory gives the memory per
   particle (the slope of peak memory against N over the largest points).
2. Real-time factors (wall time / simulated time, default threads) of whole runs through
   the ordinary drivers: case B at dx = 20 mm for 15 s (``paper-b-clean``: the paper's
   own settings blow up at 5.6 s), case A as shipped (``paper-a``, 2 s) and case C
   (``paper-c-30N-1000kg``, monolithic coupling, 10 s); ``B-paper`` is case B with the
   paper's settings (``paper-b``: at 20 mm it stops on the density check at 6.4 s, timed
   to there).

    python benchmarks/scaling.py            # both (about 6 min on 2 cores)
    python benchmarks/scaling.py --quick    # up to 3e4 particles, short real-time runs
    python benchmarks/scaling.py --no-realtime --max-particles 1000000
    python benchmarks/scaling.py --realtime-only --cases B,B-paper --threads 1 --tag after

Writes ``benchmarks/results/scaling.md``, ``scaling.csv`` and ``scaling.png``
(``scaling_realtime.md`` with --realtime-only, ``realtime_TAG.md`` and ``.json`` with --tag).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numba as nb
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from slosh_fmu.mechanics.motion import SwaySine  # noqa: E402
from slosh_fmu.scene.derive import sph_config
from slosh_fmu.scene.loader import load_scene
from slosh_fmu.simulation.monolithic import simulate_coupled  # noqa: E402
from slosh_fmu.simulation.prescribed import simulate  # noqa: E402
from slosh_fmu.sph.solver import SPHSolver  # noqa: E402

RESULTS = ROOT / "benchmarks" / "results"
AREA = 0.96 * 0.192


def point(n_target: int, repeats: int) -> dict:
    dx = math.sqrt(AREA / n_target)
    scene = load_scene("paper-b").replace(sph={"dx": dx})
    motion = SwaySine(amplitude=scene.motion["amplitude"], omega=scene.motion["omega"])
    cfg = sph_config(scene.tank, scene.liquid, scene.sph, max_accel=motion.max_accel)
    s = SPHSolver(cfg, kinematics=motion.kinematics(0.0))
    s.parallel = False
    for _ in range(5):
        dt = s.stable_dt()
        s.step(dt, motion.kinematics(s.time + dt))
    dt = s.stable_dt()
    snap = s.snapshot()
    t0 = time.process_time()
    s.step(dt, motion.kinematics(s.time + dt))
    one = time.process_time() - t0
    nsteps = max(3, int(0.3 / max(one, 1e-6)))
    samples = []
    for _ in range(repeats):
        s.restore(snap)
        c0 = time.process_time()
        for _ in range(nsteps):
            s.step(dt, motion.kinematics(s.time + dt))
        samples.append((time.process_time() - c0) / nsteps)
    step = statistics.median(samples)
    sph = scene.sph
    return {"dx": dx, "n": s.state.n, "dt": dt, "step_s": step, "us_per_particle_step": 1e6 * step / s.state.n,
            "wall_per_sim_s": step / dt, "peak_rss_kb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss,
            "settings": f"preset {sph.preset}, scheme {getattr(sph, 'scheme', 'standard')}, "
                        f"kernel {sph.kernel}, h = {sph.h_over_dx:g} dx"}


def point_in_subprocess(n_target: int, repeats: int) -> dict:
    """:func:`point` in a fresh process (one thread), so that its peak memory is its own."""
    env = {**os.environ, "NUMBA_NUM_THREADS": "1"}
    out = subprocess.run([sys.executable, __file__, "--point", str(n_target), "--repeats", str(repeats)],
                         check=True, capture_output=True, text=True, env=env).stdout
    return json.loads(out.strip().splitlines()[-1])


#: the real-time cases: label -> (scene, sph overrides, duration, quick duration, driver)
REALTIME_CASES = {
    "B": ("paper-b-clean", {"dx": 0.02}, 15.0, 3.0, simulate),
    "B-paper": ("paper-b", {"dx": 0.02}, 15.0, 3.0, simulate),  # blows up at 6.4 s (20 mm)
    "A": ("paper-a", {}, 2.0, 0.5, simulate),
    "C": ("paper-c-30N-1000kg", {}, 10.0, 1.0, simulate_coupled),
}


def realtime(quick: bool, cases=("B", "A", "C"), durations=None) -> list[dict]:
    """Whole runs through the ordinary drivers, compiled first (a 0.05 s run outside the
    timing); ``durations`` overrides the simulated time per case label. A run that stops
    on a health check is timed to where it stopped (``simulated`` is then that time)."""
    rows = []
    durations = durations or {}
    for label in cases:
        name, sph, full, short, fn = REALTIME_CASES[label]
        dur = durations.get(label, short if quick else full)
        scene = load_scene(name)
        if sph:
            scene = scene.replace(sph=sph)
        fn(scene, duration=min(dur, 0.05))  # compile outside the timing
        w0, c0 = time.perf_counter(), time.process_time()
        r = fn(scene, duration=dur)
        wall, cpu = time.perf_counter() - w0, time.process_time() - c0
        sim = dur if r.success else float(r.table["time"][-1])
        rows.append({"case": label, "scene": name, "dx": scene.sph.dx, "kernel": scene.sph.kernel,
                     "particles": r.particle_count, "steps": r.steps, "simulated": sim, "wall": wall,
                     "cpu": cpu, "rtf": wall / sim, "ok": r.success, "message": r.message,
                     "threads": nb.get_num_threads(), "load": os.getloadavg()[0]})
        print(f"  case {label}: {wall:.1f} s wall, {cpu:.1f} s CPU for {sim:g} s ({wall / sim:.2f} s per s), "
              f"{r.particle_count} particles, {r.steps} steps, {r.message}", flush=True)
    return rows


def realtime_table(rt, threads: str = "default threads") -> list[str]:
    L = [f"## Real-time factors (whole runs, {threads}, wall time)", "",
         "| case | scene | dx (mm) | kernel | particles | steps | simulated (s) | wall (s) | CPU (s) | "
         "wall / simulated | CPU / simulated | completed |", "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rt:
        L.append(f"| {r['case']} | {r['scene']} | {1e3 * r['dx']:g} | {r['kernel']} | {r['particles']} | "
                 f"{r['steps']} | {r['simulated']:g} | {r['wall']:.1f} | {r['cpu']:.1f} | {r['rtf']:.2f} | "
                 f"{r['cpu'] / r['simulated']:.2f} | "
                 f"{'yes' if r['ok'] else 'no: ' + r.get('message', '')} |")
    L.append("")
    return L


def plot(points, path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    n = np.array([p["n"] for p in points], float)
    us = np.array([p["us_per_particle_step"] for p in points])
    wps = np.array([p["wall_per_sim_s"] for p in points])
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
    a.semilogx(n, us, "o-")
    a.set_ylim(0, 1.2 * us.max())
    a.axhline(0.25, color="grey", ls=":", label="target 0.25 µs (1 thread)")
    a.set_xlabel("fluid particles N")
    a.set_ylabel("µs per particle-step (1 thread, CPU)")
    a.set_title("cost per particle-step")
    a.legend()
    b.loglog(n, wps, "o-", label="measured")
    b.loglog(n, wps[0] * (n / n[0]) ** 1.5, "--", color="grey", label="∝ N^1.5")
    b.set_xlabel("fluid particles N")
    b.set_ylabel("wall s per simulated s (1 thread)")
    b.set_title("case B geometry, default SPH settings")
    b.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--no-realtime", action="store_true")
    ap.add_argument("--realtime-only", action="store_true", help="only the real-time runs (scaling_realtime.md)")
    ap.add_argument("--cases", default="B,A,C",
                    help=f"real-time cases, comma-separated, of {','.join(REALTIME_CASES)} (default B,A,C)")
    ap.add_argument("--durations", default="",
                    help="simulated seconds per case, e.g. 'A=1,C=2' (default: 15 s B, 2 s A, 10 s C)")
    ap.add_argument("--threads", type=int, default=None,
                    help="numba threads for the real-time runs (default: all cores)")
    ap.add_argument("--tag", default=None,
                    help="write the real-time table to realtime_TAG.md (and .json) instead of scaling_realtime.md")
    ap.add_argument("--max-particles", type=int, default=100000,
                    help="largest particle count of the cost table (default 1e5; 1e6 takes minutes)")
    ap.add_argument("--point", type=int, default=None, help=argparse.SUPPRESS)
    ap.add_argument("--repeats", type=int, default=5, help=argparse.SUPPRESS)
    ap.add_argument("--out", type=Path, default=RESULTS)
    args = ap.parse_args(argv)
    if args.point:
        nb.set_num_threads(1)
        print(json.dumps(point(args.point, args.repeats)))
        return 0
    cases = tuple(c for c in args.cases.split(",") if c)
    durations = {k: float(v) for k, v in (kv.split("=") for kv in args.durations.split(",") if kv)}
    nb.set_num_threads(1)
    if args.realtime_only:
        nb.set_num_threads(args.threads or nb.config.NUMBA_NUM_THREADS)
        rt = realtime(args.quick, cases, durations)
        threads = f"{args.threads} thread{'s' if args.threads > 1 else ''}" if args.threads else "default threads"
        L = ["# Real-time factors", "", f"`python benchmarks/scaling.py {' '.join(argv)}`".replace(" `", "`"), "",
             f"Package {Path(sys.modules['slosh_fmu'].__file__).parent}.", ""]
        L += realtime_table(rt, threads)
        args.out.mkdir(parents=True, exist_ok=True)
        name = f"realtime_{args.tag}" if args.tag else "scaling_realtime"
        (args.out / f"{name}.md").write_text("\n".join(L) + "\n")
        if args.tag:
            (args.out / f"{name}.json").write_text(json.dumps(rt, indent=1) + "\n")
        print("\n".join(L))
        return 0
    ladder = (1000, 3000, 10000, 30000, 100000, 300000, 1000000)
    targets = [n for n in ladder if n <= (30000 if args.quick else args.max_particles)]
    points = []
    for nt in targets:
        p = point_in_subprocess(nt, 3 if args.quick else 5)
        points.append(p)
        print(f"N = {p['n']}: {p['us_per_particle_step']:.3f} us/p-step, dt = {p['dt']:.2e} s, "
              f"{p['wall_per_sim_s']:.1f} s per simulated s", flush=True)
    nb.set_num_threads(nb.config.NUMBA_NUM_THREADS)
    rt = [] if args.no_realtime else realtime(args.quick, cases, durations)
    args.out.mkdir(parents=True, exist_ok=True)
    with open(args.out / "scaling.csv", "w") as f:
        f.write("dx,particles,dt,step_s,us_per_particle_step,wall_per_simulated_s,peak_rss_kb\n")
        for p in points:
            f.write(f"{p['dx']:.6g},{p['n']},{p['dt']:.6g},{p['step_s']:.6g},{p['us_per_particle_step']:.6g},"
                    f"{p['wall_per_sim_s']:.6g},{p['peak_rss_kb']}\n")
    plot(points, args.out / "scaling.png")
    n0, n1 = points[0], points[-1]
    slope = math.log(n1["wall_per_sim_s"] / n0["wall_per_sim_s"]) / math.log(n1["n"] / n0["n"])
    L = ["# Cost against particle count, and real-time factors", "",
         f"`python benchmarks/scaling.py {' '.join(argv)}`".replace(" `", "`"), "",
         f"{os.cpu_count()} cores, possibly shared with other work (hence CPU time for one "
         "thread).", "",
         f"Case B geometry, the default SPH settings ({points[0]['settings']}), one thread "
         "(CPU time); wall per simulated second = time per step / stable dt; peak memory of "
         "the process that measured the point.", "",
         "| particles | dx (mm) | dt (s) | µs / particle-step | wall s per simulated s | peak memory (MB) |",
         "|---|---|---|---|---|---|"]
    for p in points:
        L.append(f"| {p['n']} | {1e3 * p['dx']:.2f} | {p['dt']:.2e} | {p['us_per_particle_step']:.3f} | "
                 f"{p['wall_per_sim_s']:.2f} | {p['peak_rss_kb'] / 1024:.0f} |")
    big = [p for p in points if p["n"] >= 0.3 * points[-1]["n"]] if len(points) > 2 else points
    if len(big) >= 2:
        per = ((big[-1]["peak_rss_kb"] - big[0]["peak_rss_kb"]) * 1024 / (big[-1]["n"] - big[0]["n"])
               if big[-1]["n"] > big[0]["n"] else float("nan"))
        L += ["", f"Memory per particle (slope of peak memory from {big[0]['n']} to {big[-1]['n']} "
              f"particles): {per:.0f} bytes."]
    L += ["", f"Fitted growth of wall time per simulated second from {n0['n']} to {n1['n']} "
          f"particles: N^{slope:.2f} (expected N^1.5 at a flat cost per particle-step).", "",
          "![scaling](scaling.png)", ""]
    if rt:
        L += realtime_table(rt)
    text = "\n".join(L)
    (args.out / "scaling.md").write_text(text + "\n")
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
