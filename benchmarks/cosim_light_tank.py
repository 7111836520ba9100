"""A light tank co-simulated: the explicit exchange against the tank-wall mode.

Paper case C with the 100 kg/m tank (lighter than its 184 kg/m of liquid) at dx = 32 mm,
10 s: the slosh and rigid-tank models coupled in one process by the project's masters
(slosh_fmu.cosim.in_process; the same models the FMUs wrap) against the monolithic solver
with the same liquid. Rows: Gauss-Seidel with the `standard` scheme (delta = 0.1) and with
the default `delta-sph`, IQN-ILS with the default, and Gauss-Seidel at shorter
communication steps (one substep each). Reported: the largest velocity difference over
the largest velocity, the rms of the tank acceleration's ringing (its part above a 40 ms
running mean) per second, the ringing watch's first warning (theory.md eq. (84)) and the
wall time.

A second table: IQN-ILS with substeps of kappa = 1, 2, 4 (the default), 8 times the
rigid FMU's max_communication_step (theory.md eq. (77)) and with one exchange per
communication step, against the same monolithic run: the largest velocity difference and
the CPU time (theory.md §8.4 quotes it).

    python benchmarks/cosim_light_tank.py [--dx 0.032] [--duration 10] [--spans-only]

writes benchmarks/results/cosim_light_tank.{md,csv,png} (docs/liquid.md quotes them; not
with --spans-only) and cosim_light_tank_spans_<dx in mm>mm.{md,csv}.
"""

from __future__ import annotations

import argparse
import sys
import time
import warnings
from pathlib import Path

import numpy as np
from tqdm import tqdm

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from slosh_fmu import load_scene, simulate  # noqa: E402
from slosh_fmu.cosim.in_process import RigidModelHandle, SloshModelHandle, scene_models  # noqa: E402
from slosh_fmu.cosim.masters import Master  # noqa: E402

OUT = ROOT / "benchmarks" / "results"
#: (label, scheme, master, communication step H)
RUNS = [("gauss-seidel, standard", "standard", "gauss-seidel", 0.005),
        ("gauss-seidel, delta-sph", "delta-sph", "gauss-seidel", 0.005),
        ("iqn-ils, delta-sph", "delta-sph", "iqn-ils", 0.005),
        ("gauss-seidel, delta-sph, H = 0.25 ms", "delta-sph", "gauss-seidel", 0.00025),
        ("gauss-seidel, delta-sph, H = 0.125 ms", "delta-sph", "gauss-seidel", 0.000125)]


def liquid(scheme: str, dx: float) -> dict:
    return {"dx": dx, "scheme": scheme, **({"delta_sph": 0.1} if scheme == "standard" else {})}


def ringing(t, a) -> np.ndarray:
    """The rms of a's part above a 40 ms running mean, per whole second."""
    dt = t[1] - t[0]
    w = max(int(round(0.04 / dt)), 3)
    hf = a - np.convolve(a, np.ones(w) / w, "same")
    return np.array([np.sqrt(np.mean(hf[(t >= s) & (t < s + 1)] ** 2))
                     for s in range(int(t[-1]))])


#: IQN-ILS's substep span kappa of theory.md eq. (77); None: one exchange per step
SPANS = (1.0, 2.0, 4.0, 8.0, None)


def spans(base, dx: float, duration: float, out: Path):
    """IQN-ILS at H = 5 ms with each substep span of :data:`SPANS` against the monolithic
    run: cosim_light_tank_spans_<dx>mm.{md,csv}. Returns the monolithic run's table."""
    scene = base.replace(sph=liquid("delta-sph", dx))
    ref = simulate(scene, duration=duration).table
    rows = []
    for span in tqdm(SPANS, desc="substep span", unit="run"):
        slosh, rigid = scene_models(scene, "sph", **liquid("delta-sph", dx))
        m = Master(SloshModelHandle(slosh), RigidModelHandle(rigid), 0.005, master="iqn-ils",
                   max_halvings=0, wall_limit=span is not None, wall_span=span)
        c0 = time.process_time()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            r = m.run(duration)
        cpu = time.process_time() - c0
        T = r.table
        v = np.interp(ref["time"], T["time"], T["vx"])
        rows.append(dict(kappa="" if span is None else span, substeps=int(T["substeps"].max()),
                         completed=r.success,
                         velocity_difference=float(np.max(np.abs(v - ref["vx"]))
                                                   / np.max(np.abs(ref["vx"]))),
                         cpu_s=cpu))
    tag = f"_{1000 * dx:g}mm"
    with open(out / f"cosim_light_tank_spans{tag}.csv", "w") as f:
        f.write(",".join(rows[0]) + "\n")
        for row in rows:
            f.write(",".join(str(row[k]) for k in row) + "\n")
    lines = ["# IQN-ILS on a light tank against the substep span", "",
             f"Paper case C, 100 kg/m, dx = {1000 * dx:g} mm, {duration:g} s, H = 5 ms, in one "
             "process, against the monolithic solver with the same liquid; substeps of kappa "
             "times the rigid FMU's max_communication_step (theory.md eq. (77)), or one "
             "exchange per step. CPU time, one thread. Rerun: `python "
             f"benchmarks/cosim_light_tank.py --dx {dx:g} --duration {duration:g} --spans-only`.",
             "", "| kappa | substeps per H | largest velocity difference / largest velocity | "
             "CPU (s) | CPU / kappa = 1's |", "|---|---|---|---|---|"]
    for row in rows:
        lines.append(f"| {row['kappa'] if row['kappa'] != '' else 'one exchange per step'} | "
                     f"{row['substeps']} | {100 * row['velocity_difference']:.2g} % | "
                     f"{row['cpu_s']:.1f} | {row['cpu_s'] / rows[0]['cpu_s']:.2f} |")
    (out / f"cosim_light_tank_spans{tag}.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return ref


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--dx", type=float, default=0.032)
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--out", default=str(OUT))
    ap.add_argument("--spans-only", action="store_true",
                    help="only the second table (IQN-ILS against the substep span kappa)")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    base = load_scene("paper-c-30N-100kg")
    ref = spans(base, args.dx, args.duration, out)
    if args.spans_only:
        return
    mono = {"delta-sph": ref}   # the same scene and liquid as the spans' reference
    rows, curves = [], {}
    for label, scheme, master, H in tqdm(RUNS, desc="light tank", unit="run"):
        scene = base.replace(sph=liquid(scheme, args.dx))
        if scheme not in mono:
            mono[scheme] = simulate(scene, duration=args.duration).table
        slosh, rigid = scene_models(scene, "sph", **liquid(scheme, args.dx))
        m = Master(SloshModelHandle(slosh), RigidModelHandle(rigid), H, master=master,
                   max_halvings=0)
        t0 = time.perf_counter()
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            r = m.run(args.duration)
        wall = time.perf_counter() - t0
        T = r.table
        ref = mono[scheme]
        v = np.interp(ref["time"], T["time"], T["vx"])
        diff = np.max(np.abs(v - ref["vx"])) / np.max(np.abs(ref["vx"]))
        ring = ringing(T["time"], T["ax"])
        curves[label] = ring
        fired = r.extra["warnings"][0].split("at t = ")[1].split(" s")[0] if r.extra["warnings"] else ""
        rows.append(dict(run=label, scheme=scheme, master=master, H=H,
                         substeps=int(T["substeps"].max()), completed=r.success,
                         velocity_difference=diff, ringing_last_s=float(ring[-1]),
                         watch_fired_at=fired, wall_s=wall))
        del caught
    ref_wall = rows[1]["wall_s"]
    with open(out / "cosim_light_tank.csv", "w") as f:
        keys = list(rows[0])
        f.write(",".join(keys) + "\n")
        for row in rows:
            f.write(",".join(str(row[k]) for k in keys) + "\n")
    lines = ["# A light tank co-simulated: the explicit exchange against the tank-wall mode", "",
             f"Paper case C, 100 kg/m, dx = {1000 * args.dx:g} mm, {args.duration:g} s, in one "
             "process, against the monolithic solver with the same liquid. Rerun: "
             f"`python benchmarks/cosim_light_tank.py --dx {args.dx:g} --duration {args.duration:g}`.", "",
             "| run | substep (ms) | largest velocity difference / largest velocity | "
             "ringing rms in the last second (m/s²) | watch fired at (s) | wall time / Gauss-Seidel's |",
             "|---|---|---|---|---|---|"]
    for row in rows:
        lines.append(f"| {row['run']} | {1000 * row['H'] / row['substeps']:.3g} | "
                     f"{100 * row['velocity_difference']:.3g} % | {row['ringing_last_s']:.3g} | "
                     f"{row['watch_fired_at'] or '—'} | {row['wall_s'] / ref_wall:.2f} |")
    (out / "cosim_light_tank.md").write_text("\n".join(lines) + "\n")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 4.3))
    for label, ring in curves.items():
        ax.semilogy(np.arange(len(ring)) + 0.5, np.maximum(ring, 1e-6), "o-", ms=3, label=label)
    ax.set_xlabel("time t (s)")
    ax.set_ylabel("ringing of the tank's acceleration, rms per second (m/s²)")
    ax.set_title(f"paper case C, 100 kg/m, dx = {1000 * args.dx:g} mm")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "cosim_light_tank.png", dpi=120)
    plt.close(fig)
    print("\n".join(lines))


if __name__ == "__main__":
    main()
