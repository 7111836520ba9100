"""Free decay of tank B's first mode with the liquid's viscosity: the damping the default
scheme adds with no-slip and free-slip walls against the boundary-layer estimate.

Tank B (L = 0.96 m, d = 0.192 m) starts flat with 5 mm of mode 1's velocity field
(liquid_common.start_mode); the modal amplitude is fitted by A exp(-zeta omega t)
sin(omega t + p). For each kinematic viscosity nu the run's damping ratio less the
inviscid run's with the same walls and dx (the scheme's own numerical damping) is compared
with linear theory's viscous damping of the mode:

- the Stokes boundary layers on the floor and the end walls (no-slip walls only),
  docs/tld.md eq. (T7), proportional to sqrt(nu);
- the interior's dissipation of the irrotational flow, zeta_int = 2 nu k^2 / omega_1
  (Lamb's 4 nu k^2 energy decay rate; for free-slip and no-slip walls alike).

The layers are sqrt(2 nu / omega_1) thick: 0.69 mm for water, 6.9 mm at nu = 1e-4 and
22 mm at 1e-3 m^2/s, so at dx = 12 mm only the most viscous liquid resolves them.

    python benchmarks/liquid_viscous.py                  # dx = 12 mm, 20 s each
    python benchmarks/liquid_viscous.py --dx 0.012,0.0085 --duration 20

writes benchmarks/results/liquid_viscous.{md,csv,png}.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np
from liquid_common import (
    H_TANK,
    OMEGA1,
    D,
    L,
    finish_plot,
    fit_decay,
    modal_amplitude,
    plt,
    run_series,
    start_mode,
)
from tqdm import tqdm

from slosh_fmu.scene import Liquid, SPHSettings, Tank, sph_config
from slosh_fmu.sph.solver import SPHSolver
from slosh_fmu.theory.tld import boundary_layer_damping

OUT = Path(__file__).resolve().parent / "results"
K1 = math.pi / L
#: (kinematic viscosity m^2/s, walls)
CASES = [(0.0, "free-slip"), (1e-3, "free-slip"), (0.0, "no-slip"), (1e-6, "no-slip"),
         (1e-4, "no-slip"), (1e-3, "no-slip")]


def interior_damping(nu: float) -> float:
    """zeta_int = 2 nu k^2 / omega_1 (Lamb)."""
    return 2.0 * nu * K1 * K1 / OMEGA1


def theory_damping(nu: float, wall: str) -> float:
    bl = boundary_layer_damping(L, D, nu) if (nu > 0.0 and wall == "no-slip") else 0.0
    return bl + interior_damping(nu)


def run_case(dx: float, nu: float, wall: str, duration: float, bar) -> dict:
    cfg = sph_config(Tank(L, H_TANK), Liquid(D, viscosity=1000.0 * nu),
                     SPHSettings.from_dict({"dx": dx, "wall": wall}))
    s = SPHSolver(cfg)
    start_mode(s, 0.005)
    t, q, msg, cpu = run_series(s, duration, 0.01, modal_amplitude, bar)
    (_, zeta, w, _), _ = fit_decay(t, q)
    return dict(dx=dx, nu=nu, wall=wall, t_end=float(t[-1]), zeta=zeta,
                freq_error=w / OMEGA1 - 1.0, cpu=cpu, outcome=msg[:60], t=t, q=q)


def _base(runs, r) -> dict:
    """The inviscid run with the walls and dx of ``r``."""
    return next(b for b in runs if b["dx"] == r["dx"] and b["wall"] == r["wall"]
                and b["nu"] == 0.0)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--dx", default="0.012", help="comma-separated spacings (m)")
    ap.add_argument("--duration", type=float, default=20.0, help="simulated time of each run (s)")
    ap.add_argument("--out", default=str(OUT))
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    spacings = [float(v) for v in args.dx.split(",")]
    bar = tqdm(total=args.duration * len(CASES) * len(spacings), desc="viscous decay",
               unit="s sim")
    runs = [run_case(dx, nu, wall, args.duration, bar) for dx in spacings for nu, wall in CASES]
    bar.close()
    lines = ["# Free decay of mode 1 with the liquid's viscosity", "",
             f"Tank B, 5 mm of mode 1, {args.duration:g} s per run, the default scheme; "
             "zeta fitted over the whole run. Viscous increment = zeta less the inviscid "
             "run's with the same walls and dx. Theory: the boundary layers (docs/tld.md (T7), no-slip "
             "only) plus the interior's 2 nu k^2 / omega_1. Rerun: "
             "`python benchmarks/liquid_viscous.py --dx " + args.dx +
             f" --duration {args.duration:g}`.", "",
             "| dx (mm) | nu (m²/s) | walls | layer / dx | simulated (s) | zeta (%) | "
             "viscous increment (%) | theory (%) | increment / theory | frequency error (%) |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    rows = []
    for r in runs:
        base = _base(runs, r)
        inc = r["zeta"] - base["zeta"]
        th = theory_damping(r["nu"], r["wall"])
        ratio = inc / th if th > 0.0 else float("nan")
        layer = math.sqrt(2.0 * r["nu"] / OMEGA1) / r["dx"]
        rows.append([r["dx"], r["nu"], r["wall"], r["t_end"], r["zeta"], inc, th, ratio,
                     r["freq_error"], r["cpu"], r["outcome"]])
        lines.append(f"| {1000 * r['dx']:g} | {r['nu']:g} | {r['wall']} | {layer:.2f} | "
                     f"{r['t_end']:g} | {100 * r['zeta']:.3f} | "
                     f"{100 * inc:.3f} | {100 * th:.3f} | "
                     f"{'' if math.isnan(ratio) else f'{ratio:.2f}'} | "
                     f"{100 * r['freq_error']:+.2f} |")
    with open(out / "liquid_viscous.csv", "w") as f:
        f.write("dx_m,nu_m2_s,wall,t_end_s,damping_ratio,viscous_increment,theory,"
                "increment_over_theory,freq_error,cpu_s,outcome\n")
        for row in rows:
            f.write(",".join(str(v) for v in row) + "\n")
    (out / "liquid_viscous.md").write_text("\n".join(lines) + "\n")
    fig, ax = plt.subplots(figsize=(7, 4.3))
    per = 2 * math.pi / OMEGA1
    for r in runs:
        k = max(int(per / 0.01), 1)
        q = np.abs(r["q"])
        env = np.array([np.max(q[max(0, i - k):i + 1]) for i in range(len(q))])
        ax.plot(r["t"], env / env[k], lw=1,
                label=f"dx {1000 * r['dx']:g} mm, nu {r['nu']:g}, {r['wall']}")
        th = theory_damping(r["nu"], r["wall"])
        if r["nu"] > 0.0:
            base = _base(runs, r)
            ax.plot(r["t"], np.exp(-(th + base["zeta"]) * OMEGA1 * (r["t"] - r["t"][k])), "k:",
                    lw=0.6)
    finish_plot(fig, ax, out / "liquid_viscous.png", "time t (s)",
                "mode-1 amplitude / amplitude after one period (-)",
                "free decay with viscosity (dotted: inviscid run's damping + theory)", 6)
    print("\n".join(lines))


if __name__ == "__main__":
    main()
