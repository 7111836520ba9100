"""The SPH liquid against a published sway-sloshing experiment.

Faltinsen, Rognebakke, Lukovsky & Timokha (2000), J. Fluid Mech. 407, 201-234, Fig. 7: a
tank 1.73 m long with water 0.6 m deep swayed from rest by s = s0 (1 - cos Omega t),
|s0| = 0.032 m, T = 1.3 s (Omega / omega_1 = 1.28, away from resonance: the response beats
between the forcing and the first mode), the wave elevation measured 0.05 m from the left
wall (``benchmarks/data/faltinsen2000_fig7.csv``, points digitised from the figure). The
scene (``benchmarks/scenes/faltinsen2000.toml``) runs with the package's default SPH
settings, nothing tuned to this case, at several spacings; linear potential flow
(docs/theory.md §7.1) is shown beside it: the measured crests exceed the troughs by up to
60 %, a nonlinearity linear theory cannot give.

Reported per spacing: the RMS difference from the measured points over 0-10 s, relative to
the largest measured |eta|; the highest crest and the deepest trough of each 1.3 s window
against the measured ones (the mean of the relative differences); the time shift that
minimises the RMS difference (phase error); the CPU time.

    python benchmarks/experiment_faltinsen.py                    # dx = 20 and 14 mm
    python benchmarks/experiment_faltinsen.py --dx 0.03 --duration 4   # quick look

Writes benchmarks/results/experiment_faltinsen.{md,csv,png}.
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
from slosh_fmu.theory.linear import LinearTank, sway_one_minus_cos  # noqa: E402

HERE = Path(__file__).resolve().parent
SCENE = HERE / "scenes" / "faltinsen2000.toml"
DATA = HERE / "data" / "faltinsen2000_fig7.csv"
RESULTS = HERE / "results"
PERIOD = 1.3


def measured() -> tuple[np.ndarray, np.ndarray]:
    """The digitised points (time s, elevation m), sorted by time."""
    d = np.loadtxt(DATA, delimiter=",", comments="#", skiprows=5)
    order = np.argsort(d[:, 0], kind="stable")
    return d[order, 0], d[order, 1]


def extremes(t, eta, t_end):
    """(crest, trough) of each forcing period [k T, (k+1) T) inside [0, t_end)."""
    out = []
    k = 0
    while (k + 1) * PERIOD <= t_end + 1e-9:
        w = (t >= k * PERIOD) & (t < (k + 1) * PERIOD)
        if w.any():
            out.append((float(eta[w].max()), float(eta[w].min())))
        k += 1
    return np.array(out)


def compare(t_sim, eta_sim, t_exp, eta_exp, t_end) -> dict:
    """The figures of merit of one simulated series against the measured points."""
    keep = t_exp <= t_end
    te, ee = t_exp[keep], eta_exp[keep]
    scale = float(np.abs(ee).max())
    rms = float(np.sqrt(np.mean((np.interp(te, t_sim, eta_sim) - ee) ** 2))) / scale
    shifts = np.linspace(-0.15, 0.15, 61)
    errs = [np.sqrt(np.mean((np.interp(te + s, t_sim, eta_sim) - ee) ** 2)) for s in shifts]
    best = float(shifts[int(np.argmin(errs))])
    ex_sim = extremes(t_sim, eta_sim, t_end)
    # the measured series is sparse: its extremes per window are the digitised peaks
    ex_exp = extremes(te, ee, t_end)
    n = min(len(ex_sim), len(ex_exp))
    crest = float(np.mean(ex_sim[:n, 0] / ex_exp[:n, 0] - 1.0)) if n else math.nan
    trough = float(np.mean(ex_sim[:n, 1] / ex_exp[:n, 1] - 1.0)) if n else math.nan
    return dict(rms=rms, shift=best, crest=crest, trough=trough, scale=scale)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dx", type=float, nargs="+", default=[0.02, 0.014])
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--out", type=Path, default=RESULTS)
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    t_exp, eta_exp = measured()
    scene = load_scene(SCENE)
    runs = {}
    for dx in args.dx:
        sc = scene.replace(sph={"dx": dx})
        c0 = time.process_time()
        res = simulate(sc, duration=args.duration, progress=True)
        cpu = time.process_time() - c0
        runs[dx] = (res, cpu, sc)
        print(f"dx = {dx}: success {res.success}, {res.time[-1]:.2f} s simulated, CPU {cpu:.0f} s"
              + ("" if res.success else f": {res.message}"))
    t_lin = np.arange(0.0, args.duration + 1e-9, 0.005)
    lin = sway_one_minus_cos(LinearTank(scene.tank.length, scene.liquid.fill_depth), t_lin,
                             scene.motion["amplitude"], scene.motion["omega"], probe_x=(0.05,))
    eta_lin = np.asarray(lin.eta_probe)[:, 0]

    rows = []
    t_end_all = min(args.duration, float(t_exp[-1]))
    m_lin = compare(t_lin, eta_lin, t_exp, eta_exp, t_end_all)
    rows.append(("linear potential flow", "-", "-", "yes", m_lin, math.nan))
    for dx, (res, cpu, sc) in runs.items():
        t_end = min(t_end_all, float(res.time[-1]))
        m = compare(res.time, res["eta_probe"], t_exp, eta_exp, t_end)
        n = int(round(sc.tank.length / dx)) * int(round(sc.liquid.fill_depth / dx))
        rows.append((f"SPH, dx = {dx * 1e3:g} mm", n, f"{res.time[-1]:.2f}",
                     "yes" if res.success else "no", m, cpu))

    s = sc.sph
    lines = ["# The SPH liquid against the experiment of Faltinsen et al. (2000), Fig. 7", "",
             f"`python benchmarks/experiment_faltinsen.py --dx {' '.join(str(d) for d in args.dx)}"
             f" --duration {args.duration:g}`", "",
             "Tank 1.73 m, water 0.6 m, sway s = s0 (1 - cos Omega t), |s0| = 0.032 m, T = 1.3 s; "
             "wave elevation 0.05 m from the left wall against the measured points (digitised "
             "from the paper's figure). The package's default SPH settings: "
             f"preset `{s.preset}`, scheme `{getattr(s, 'scheme', 'standard')}`, kernel "
             f"`{s.kernel}`, h = {s.h_over_dx:g} dx, delta = {s.delta_sph:g}, AV = "
             f"{s.artificial_viscosity:g}, XSPH = {s.xsph:g}, automatic c0.", "",
             "RMS: the RMS difference from the measured points, over the largest measured "
             f"|eta| ({m_lin['scale'] * 1e3:.0f} mm). Crest, trough: the mean relative "
             "difference of the highest crest and deepest trough of each 1.3 s window. Shift: "
             "the time shift of the simulated series that minimises the RMS difference.", "",
             "| model | particles | simulated (s) | completed | RMS | crest | trough | shift (s) | CPU (s) |",
             "|---|---|---|---|---|---|---|---|---|"]
    for name, n, sim, ok, m, cpu in rows:
        lines.append(f"| {name} | {n} | {sim} | {ok} | {m['rms']:.1%} | {m['crest']:+.1%} | "
                     f"{m['trough']:+.1%} | {m['shift']:+.3f} | "
                     + ("-" if math.isnan(cpu) else f"{cpu:.0f}") + " |")
    lines += ["", "![elevation against the experiment](experiment_faltinsen.png)", ""]
    (args.out / "experiment_faltinsen.md").write_text("\n".join(lines))

    with open(args.out / "experiment_faltinsen.csv", "w") as f:
        f.write("model,time_s,eta_m\n")
        for t, e in zip(t_exp, eta_exp):
            f.write(f"experiment,{t:.4f},{e:.5f}\n")
        for t, e in zip(t_lin, eta_lin):
            f.write(f"linear,{t:.4f},{e:.6f}\n")
        for dx, (res, _, _) in runs.items():
            for t, e in zip(res.time, res["eta_probe"]):
                f.write(f"sph_dx{dx:g},{t:.4f},{e:.6f}\n")

    fig, ax = plt.subplots(figsize=(10, 4))
    ax.plot(t_exp, eta_exp * 1e3, "ko", ms=3, label="experiment (Faltinsen et al. 2000)")
    ax.plot(t_lin, eta_lin * 1e3, color="0.6", lw=1, label="linear potential flow")
    for dx, (res, _, _) in runs.items():
        ax.plot(res.time, res["eta_probe"] * 1e3, lw=1.2, label=f"SPH, dx = {dx * 1e3:g} mm")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("elevation 0.05 m from the left wall (mm)")
    ax.legend(fontsize=8, ncol=2)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(args.out / "experiment_faltinsen.png", dpi=120)
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
