"""The SPH damper's frequency and damping against particle spacing, from free decays.

The system of :func:`slosh_fmu.theory.tld.tank_b_damper` (tank B on a 5000 kg structure
tuned to its first sloshing mode, zeta 1 %) is released from a small displacement x0 with
the liquid at rest and runs free for ``--duration`` s under the iqn-ils master. The
equivalent damper (linear theory with the first mode's frequency omega_d and damping ratio
zeta_d free, :func:`slosh_fmu.theory.tld.fit_decay`) is fitted to the floor's motion; its
peaks (the frequency response it implies, (T2)) are compared with linear theory's with the
liquid undamped: the SPH damper's small-amplitude frequency response, spacing by spacing,
at the cost of one short run each. The linear liquid (the slosh FMU's modal model) is run
the same way as a check of the method (its fit must give zeta_d ~ 0 and omega_1).

    python benchmarks/tld_decay.py [--dx 0.032,0.024,0.016,0.012] [--duration 40] [--x0 0.002]
        [--preset NAME] [--sph KEY=VALUE ...]

writes ``benchmarks/results/tld_decay.md``, ``tld_decay.csv`` (the floor's motion of each
run) and ``tld_decay.png``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
from tqdm import tqdm

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from slosh_fmu.fmi.tld import preset_parameters  # noqa: E402
from slosh_fmu.studies import tld as study  # noqa: E402
from slosh_fmu.theory import tld  # noqa: E402

RESULTS = ROOT / "benchmarks" / "results"
SYSTEM = tld.tank_b_damper()
CSV_EVERY = 5     # rows of the time series kept (0.05 s)


def parse_sph(items) -> dict:
    out = {}
    for item in items or ():
        key, _, value = item.partition("=")
        try:
            out[key] = float(value)
        except ValueError:
            out[key] = value
    return out


def main(argv=None) -> int:
    global RESULTS
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default="dist", help="folder for the FMUs (default dist)")
    ap.add_argument("--dx", default="0.032,0.024,0.016,0.012", help="m, SPH spacings")
    ap.add_argument("--duration", type=float, default=40.0, help="s, simulated per run")
    ap.add_argument("--x0", type=float, default=0.002, help="m, initial displacement")
    ap.add_argument("--preset", default=None,
                    help="an SPH preset for the SPH runs (slosh_fmu.scene.presets; default: "
                         "the slosh FMU's own defaults); --sph overrides its keys")
    ap.add_argument("--sph", action="append", metavar="KEY=VALUE",
                    help="a slosh FMU setting for the SPH runs (repeatable)")
    ap.add_argument("--results", default=str(RESULTS), help="folder of the md, csv (and png)")
    args = ap.parse_args(argv)
    RESULTS = Path(args.results)
    sph = {**(preset_parameters(args.preset) if args.preset else {}), **parse_sph(args.sph)}
    cases = [("linear", None)] + [("sph", float(v)) for v in args.dx.split(",")]
    theory = sorted(tld.peaks(SYSTEM), key=lambda p: p.omega)
    rows, series = [], {}
    for liquid, dx in tqdm(cases, desc="tld decays", unit="run"):
        run = study.run_forced(SYSTEM, liquid, 0.0, None, args.duration, fmu_dir=args.out,
                               dx=dx, sph=sph if liquid == "sph" else None, x0=args.x0)
        t, x = run.table["time"], run.table["x"]
        fit = tld.fit_decay(SYSTEM, t, x, args.x0)
        eq = sorted(tld.peaks(SYSTEM.with_damper(fit.omega, fit.zeta)), key=lambda p: p.omega)
        label = liquid if dx is None else f"sph {1e3 * dx:g} mm"
        rows.append(dict(label=label, fit=fit, peaks=eq, ok=run.success, message=run.message,
                         cpu=run.cpu_s, sim=float(t[-1]),
                         eta=float(np.max(np.abs(run.table["eta_left"])))))
        series[label] = (t, x, tld.forced_response(SYSTEM.with_damper(fit.omega, fit.zeta), t, 0.0,
                                                   0.0, x0=args.x0))
        tqdm.write(f"{label}: {fit}, cpu {run.cpu_s:.0f} s")
    write(rows, series, theory, args, sph)
    return 0


def write(rows, series, theory, args, sph) -> None:
    RESULTS.mkdir(parents=True, exist_ok=True)
    lines = ["# Tuned liquid damper: the SPH damper's frequency and damping from free decays", "",
             "`python benchmarks/tld_decay.py " + " ".join(sys.argv[1:]) + "`", "",
             f"Tank B on the {SYSTEM.mass:g} kg structure (omega_1 = {SYSTEM.tank.omega[0]:.4f} "
             f"rad/s, zeta = {SYSTEM.zeta:g}), released from x0 = {1e3 * args.x0:g} mm with the "
             f"liquid at rest, {args.duration:g} s under iqn-ils; SPH settings: the slosh FMU's "
             f"defaults{'' if not sph else ' with ' + str(sph)}. omega_d, zeta_d: the equivalent "
             "damper fitted to x(t) (misfit: rms residual / rms x); peaks: those of the "
             "frequency response it implies, against linear theory's with the liquid undamped "
             f"({' / '.join(f'{p.omega:.4f}: {p.height:.2f}' for p in theory)}).", "",
             "| liquid | omega_d (rad/s) | detuning | zeta_d | misfit | lower peak W, A | error W, A "
             "| upper peak W, A | error W, A | max abs(eta_left) (mm) | CPU (s) | CPU per simulated s |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        f, (lo, hi) = r["fit"], r["peaks"]
        cells = [f"{f.omega:.4f}", f"{100 * f.detuning:+.2f} %", f"{f.zeta:.4f}",
                 f"{100 * f.misfit:.1f} %"]
        for p, q in ((lo, theory[0]), (hi, theory[1])):
            cells += [f"{p.omega:.4f}, {p.height:.2f}",
                      f"{100 * (p.omega / q.omega - 1):+.2f} %, {100 * (p.height / q.height - 1):+.1f} %"]
        cells += [f"{1e3 * r['eta']:.2f}", f"{r['cpu']:.0f}", f"{r['cpu'] / r['sim']:.2f}"]
        lines.append(f"| {r['label']} | " + " | ".join(cells) + " |")
        if not r["ok"]:
            lines.append(f"| | stopped: {r['message'][:120]} |")
    (RESULTS / "tld_decay.md").write_text("\n".join(lines) + "\n")
    names = list(series)
    n = min(len(s[0]) for s in series.values())
    header = ["time"] + [f"x[{k}]" for k in names] + [f"x_fit[{k}]" for k in names]
    table = np.column_stack([series[names[0]][0][:n]] + [series[k][1][:n] for k in names]
                            + [series[k][2][:n] for k in names])
    np.savetxt(RESULTS / "tld_decay.csv", table[::CSV_EVERY], delimiter=",",
               header=",".join(header), comments="", fmt="%.10g")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(len(names), 1, figsize=(9, 1.8 * len(names) + 1), sharex=True,
                             squeeze=False)
    for ax, k in zip(axes[:, 0], names):
        t, x, xf = series[k]
        ax.plot(t, 1e3 * x, lw=0.8, label=f"{k} (FMUs)")
        ax.plot(t, 1e3 * xf, lw=0.8, ls="--", label="equivalent damper fitted")
        ax.set_ylabel("x (mm)")
        ax.legend(fontsize=7, loc="upper right")
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("time (s)")
    fig.suptitle("Free decay of the structure with the tuned tank")
    fig.tight_layout()
    fig.savefig(RESULTS / "tld_decay.png", dpi=110)


if __name__ == "__main__":
    sys.exit(main())
