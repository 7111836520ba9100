"""Every shipped scene run for its whole duration at its own dx with its own settings (the
default scheme unless the scene names a preset), one thread: whether it reaches its end,
the largest density error, the largest Mach number and whether the Mach watch warned, c0
and the CPU time (docs/liquid.md).

Writes benchmarks/results/scenes_default.md and scenes_default.csv.

    python benchmarks/scenes_default.py [--scenes paper-b,rest-b] [--dx-factor 1]
"""

from __future__ import annotations

import argparse
import csv
import time
import warnings
from pathlib import Path

import numpy as np
from tqdm import tqdm

from slosh_fmu.api import simulate
from slosh_fmu.errors import SoundSpeedWarning
from slosh_fmu.scene import available_scenes, load_scene


def run_one(name: str, dx_factor: float = 1.0) -> dict:
    scene = load_scene(name)
    if dx_factor != 1.0:
        scene = scene.replace(sph={"dx": scene.sph.dx * dx_factor})
    cpu0 = time.process_time()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", SoundSpeedWarning)
        r = simulate(scene, progress=True)
    cpu = time.process_time() - cpu0
    solver = r.extra.get("solver")
    solver = getattr(solver, "liquid", solver)
    cfg = r.extra["config"]
    t_end = float(r.table["time"][-1])
    return dict(scene=name, preset=scene.sph.preset, scheme=scene.sph.scheme,
                dx_m=scene.sph.dx, particles=solver.state.n, duration_s=scene.duration,
                t_end_s=t_end, completed=bool(r.success and t_end >= scene.duration - 1e-9),
                max_density_error=float(np.max(r.table["density_error_max"])),
                max_mach=solver.max_speed_seen / cfg.c0,
                mach_watch="warned" if any(issubclass(w.category, SoundSpeedWarning)
                                           for w in caught) else "quiet",
                c0_m_s=cfg.c0, cpu_s=cpu, outcome=r.message)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", default="", help="comma-separated names (default: all shipped)")
    ap.add_argument("--dx-factor", type=float, default=1.0,
                    help="dx times this factor (a coarse check; the table says so)")
    ap.add_argument("--out", default=str(Path(__file__).resolve().parent / "results"))
    args = ap.parse_args(argv)
    names = [n for n in args.scenes.split(",") if n] or list(available_scenes())
    rows = []
    for name in tqdm(names, desc="scenes", unit="scene"):
        rows.append(run_one(name, args.dx_factor))
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    tag = "" if args.dx_factor == 1.0 else f"_dx{args.dx_factor:g}"
    with open(out / f"scenes_default{tag}.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    lines = ["# The shipped scenes with their own settings", "",
             "`python benchmarks/scenes_default.py" + (f" --dx-factor {args.dx_factor:g}"
                                                       if args.dx_factor != 1.0 else "") + "`: "
             "each scene for its whole duration at "
             + ("its own dx" if args.dx_factor == 1.0 else f"{args.dx_factor:g} x its own dx")
             + ", one thread (CPU time, `time.process_time`), automatic c0 (theory.md eqs. "
             "(10), (78)) unless the scene gives one. Max Mach: the largest speed relative to "
             "the tank over c0; Mach watch: whether it warned (Mach 0.15 or half the density "
             "limit, eq. (79)).", "",
             "| scene | preset | scheme | dx (mm) | particles | simulated / total (s) | "
             "completed | max density error | max Mach | Mach watch | c0 (m/s) | CPU (s) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['scene']} | {r['preset']} | {r['scheme']} | {r['dx_m'] * 1000:g} | "
                     f"{r['particles']} | {r['t_end_s']:.2f} / {r['duration_s']:g} | "
                     f"{'yes' if r['completed'] else '**no**: ' + r['outcome'][:60]} | "
                     f"{r['max_density_error']:.4f} | {r['max_mach']:.3f} | {r['mach_watch']} | "
                     f"{r['c0_m_s']:.1f} | {r['cpu_s']:.0f} |")
    (out / f"scenes_default{tag}.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
