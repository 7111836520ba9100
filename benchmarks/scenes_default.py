"""Every shipped scene run for its whole duration at its own dx with its own settings (the
default scheme unless the scene names a preset), one thread: whether it reaches its end,
the largest density error, the largest Mach number and whether the Mach watch warned, c0
and the CPU time (docs/liquid.md). The prescribed sways (paper-a, paper-b) are set beside
linear theory (theory.md eqs. (53)-(55), the SPH liquid's own mass): the wall elevation's
largest error over the first 4 and 5 s relative to the linear amplitude, and the wave
height ratio.

Writes benchmarks/results/scenes_default.md, scenes_default.csv and, for each sway,
scenes_default_<scene>_eta.csv (t, eta_left SPH and linear).

    python benchmarks/scenes_default.py [--scenes paper-b,rest-b] [--dx-factor 1] [--cfl 0.3]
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
from slosh_fmu.theory.references import sway_reference

#: the windows (s) of the comparison with linear theory
WINDOWS = ((0.0, 4.0), (0.0, 5.0))


def linear_comparison(scene, r, out: Path, tag: str) -> dict:
    """eta_left against linear theory over :data:`WINDOWS` ({} if the motion is no sway)."""
    motion = r.extra.get("motion")
    if motion is None:
        return {}
    t = r.table["time"]
    ref = sway_reference(scene, motion, t, r.liquid_mass)
    if ref is None:
        return {}
    np.savetxt(out / f"scenes_default_{scene.name}{tag}_eta.csv",
               np.column_stack([t, r.table["eta_left"], ref.eta_left]), delimiter=",",
               header="time_s,eta_left_sph_m,eta_left_linear_m", comments="", fmt="%.6g")
    m = {}
    for a, b in WINDOWS:
        sel = (t >= a - 1e-9) & (t <= b + 1e-9)
        if t[-1] < b - 1e-9:
            continue
        sph, lin = r.table["eta_left"][sel], ref.eta_left[sel]
        amp = float(np.max(np.abs(lin)))
        m[f"eta_{a:g}_{b:g}_maxerr_rel"] = float(np.max(np.abs(sph - lin))) / amp
        m[f"eta_{a:g}_{b:g}_height_ratio"] = float(np.ptp(sph)) / float(np.ptp(lin))
        m[f"eta_{a:g}_{b:g}_amp_lin_m"] = amp
    return m


def run_one(name: str, out: Path, dx_factor: float = 1.0, tag: str = "",
            cfl: float | None = None) -> dict:
    scene = load_scene(name)
    if dx_factor != 1.0:
        scene = scene.replace(sph={"dx": scene.sph.dx * dx_factor})
    if cfl is not None:
        scene = scene.replace(sph={"cfl": cfl})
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
                c0_m_s=cfg.c0, cpu_s=cpu, outcome=r.message,
                **linear_comparison(scene, r, out, tag))


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", default="", help="comma-separated names (default: all shipped)")
    ap.add_argument("--dx-factor", type=float, default=1.0,
                    help="dx times this factor (a coarse check; the table says so)")
    ap.add_argument("--cfl", type=float, default=None,
                    help="every scene's acoustic CFL number (theory.md eq. (39)) instead of its own")
    ap.add_argument("--out", default=str(Path(__file__).resolve().parent / "results"))
    args = ap.parse_args(argv)
    names = [n for n in args.scenes.split(",") if n] or list(available_scenes())
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    tag = ("" if args.dx_factor == 1.0 else f"_dx{args.dx_factor:g}") + (
        "" if args.cfl is None else f"_cfl{args.cfl:g}")
    rows = []
    for name in tqdm(names, desc="scenes", unit="scene"):
        rows.append(run_one(name, out, args.dx_factor, tag, args.cfl))
    keys = []
    for r in rows:
        keys += [k for k in r if k not in keys]
    with open(out / f"scenes_default{tag}.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys, restval="")
        w.writeheader()
        w.writerows(rows)
    lines = ["# The shipped scenes with their own settings", "",
             "`python benchmarks/scenes_default.py" + (f" --dx-factor {args.dx_factor:g}"
                                                       if args.dx_factor != 1.0 else "")
             + (f" --cfl {args.cfl:g}" if args.cfl is not None else "") + "`: "
             "each scene for its whole duration at "
             + ("its own dx" if args.dx_factor == 1.0 else f"{args.dx_factor:g} x its own dx")
             + ("" if args.cfl is None else f", CFL {args.cfl:g}")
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
    lin = [r for r in rows if any(k.startswith("eta_") for k in r)]
    if lin:
        lines += ["", "## The sways against linear theory", "",
                  "eta_left of SPH against linear theory (theory.md eqs. (53)-(55), with the SPH "
                  "liquid's mass): the largest error over the window relative to the linear "
                  "amplitude max |eta_lin|, and the wave height ratio (max - min) SPH / linear "
                  "(insensitive to the second-order crest/trough shift). Time series: "
                  "`scenes_default_<scene>_eta.csv`.", "",
                  "| scene | window (s) | max |eta_lin| (mm) | max error / amplitude | "
                  "height ratio |", "|---|---|---|---|---|"]
        for r in lin:
            for a, b in WINDOWS:
                k = f"eta_{a:g}_{b:g}"
                if k + "_maxerr_rel" in r:
                    lines.append(f"| {r['scene']} | {a:g}-{b:g} | {1000 * r[k + '_amp_lin_m']:.1f} | "
                                 f"{100 * r[k + '_maxerr_rel']:.1f} % | {r[k + '_height_ratio']:.3f} |")
    (out / f"scenes_default{tag}.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
