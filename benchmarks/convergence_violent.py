"""Convergence of the default SPH liquid on violent scenes.

Two scenes with the package's default SPH settings (no per-scene knobs), each at three
spacings dx, dx/sqrt(2), dx/2: a shallow tank swayed hard at its first natural frequency
(bores; ``benchmarks/scenes/shallow-resonance.toml``) and a tank filled to 70 % swayed at
resonance until the liquid strikes the lid (``benchmarks/scenes/lid-impact.toml``). For each
pair of successive spacings: the RMS difference of the left-wall elevation and of the
horizontal slosh force over the run, relative to the finest run's largest value. A method
that converges gives differences that fall as dx falls.

    python benchmarks/convergence_violent.py                  # 10 s each (about 30 min)
    python benchmarks/convergence_violent.py --duration 4     # quicker

Writes benchmarks/results/convergence_violent.{md,csv,png}.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:  # run from a checkout without `pip install -e .`
    sys.path.insert(0, str(ROOT))

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from slosh_fmu import load_scene, simulate  # noqa: E402

HERE = Path(__file__).resolve().parent
SCENES = ("shallow-resonance", "lid-impact")
FIELDS = (("eta_left", "left-wall elevation", 1e3, "mm"), ("slosh_Fx", "slosh force Fx", 1.0, "N/m"))


def rms_difference(a, b, field, t_end):
    """RMS of a - b on a's sample times up to t_end (b interpolated)."""
    ta = a.time[a.time <= t_end]
    da = a[field][: ta.size]
    return float(np.sqrt(np.mean((da - np.interp(ta, b.time, b[field])) ** 2)))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--scenes", nargs="+", default=list(SCENES))
    ap.add_argument("--out", type=Path, default=HERE / "results")
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    lines = ["# Convergence on violent scenes", "",
             f"`python benchmarks/convergence_violent.py --duration {args.duration:g}`", "",
             "The package's default SPH settings at dx, dx/sqrt(2) and dx/2. Differences: the "
             "RMS difference between successive spacings over the common simulated time, over "
             "the finest run's largest |value|.", ""]
    csv = ["scene,dx,time,eta_left,slosh_Fx"]
    fig, axes = plt.subplots(len(args.scenes), 2, figsize=(11, 3.2 * len(args.scenes)), squeeze=False)
    for row, name in enumerate(args.scenes):
        base = load_scene(HERE / "scenes" / f"{name}.toml")
        dx0 = base.sph.dx
        runs = []
        for dx in (dx0, dx0 / math.sqrt(2.0), dx0 / 2.0):
            sc = base.replace(sph={"dx": dx})
            c0 = time.process_time()
            r = simulate(sc, duration=args.duration, progress=True)
            runs.append((dx, r, time.process_time() - c0))
            print(f"{name} dx = {dx * 1e3:.2f} mm: {r.time[-1]:.2f} s, {r.message}", flush=True)
            for t, e, f in zip(r.time, r["eta_left"], r["slosh_Fx"]):
                csv.append(f"{name},{dx:.6g},{t:.4f},{e:.6g},{f:.6g}")
        s = base.sph
        lines += [f"## {base.description}", "",
                  f"Settings: preset `{s.preset}`, scheme `{getattr(s, 'scheme', 'standard')}`, "
                  f"kernel `{s.kernel}`, h = {s.h_over_dx:g} dx; c0 = "
                  f"{runs[0][1].extra['config'].c0:.1f} m/s (automatic).", "",
                  "| dx (mm) | particles | simulated (s) | completed | max density error | CPU (s) |",
                  "|---|---|---|---|---|---|"]
        for dx, r, cpu in runs:
            err = float(np.max(r["density_error_max"]))
            lines.append(f"| {dx * 1e3:.2f} | {r.particle_count} | {r.time[-1]:.2f} | "
                         f"{'yes' if r.success else 'no: ' + r.message[:80]} | {err:.3f} | {cpu:.0f} |")
        t_end = min(r.time[-1] for _, r, _ in runs)
        fine = runs[-1][1]
        lines += ["", f"| quantity | dx vs dx/sqrt(2) | dx/sqrt(2) vs dx/2 | ratio | over 0-{t_end:.2f} s |",
                  "|---|---|---|---|---|"]
        for col, (field, label, scale, unit) in enumerate(FIELDS):
            ref = float(np.max(np.abs(fine[field])))
            d1 = rms_difference(runs[0][1], runs[1][1], field, t_end) / ref
            d2 = rms_difference(runs[1][1], runs[2][1], field, t_end) / ref
            lines.append(f"| {label} | {d1:.1%} | {d2:.1%} | {d2 / d1:.2f} | "
                         f"{'closer' if d2 < d1 else 'not closer'} |")
            ax = axes[row, col]
            for dx, r, _ in runs:
                ax.plot(r.time, r[field] * scale, lw=1, label=f"dx = {dx * 1e3:.1f} mm")
            ax.set_xlabel("time (s)")
            ax.set_ylabel(f"{label} ({unit})")
            ax.set_title(name, fontsize=9)
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7)
        lines.append("")
    fig.tight_layout()
    fig.savefig(args.out / "convergence_violent.png", dpi=110)
    lines += ["![convergence](convergence_violent.png)", ""]
    (args.out / "convergence_violent.md").write_text("\n".join(lines))
    (args.out / "convergence_violent.csv").write_text("\n".join(csv) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
