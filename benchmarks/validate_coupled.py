"""The pendulum scene against its linear references, and its energy budget, over dx.

For each spacing: the SPH period (upward zero crossings of phi over two swings) against
the coupled linear modal period (:mod:`slosh_fmu.theory.pendulum`, theory.md eq. (68)) and
the frozen-liquid bounds; the energy budget of :mod:`slosh_fmu.simulation.energy` (theory.md
eqs. (42)-(44)): the change of E, the mirror
ghosts' non-conservative work W_nc, the residual E - E(0) - W_nc (time integration), all
as percentages of the swing's largest kinetic energy; wall-guard reflections.

    python benchmarks/validate_coupled.py [--dx 0.02,0.014,0.01] [--duration 4.5]
        [--wall-pressure ghost|field]

``--wall-pressure field``: the conservative wall field of :mod:`slosh_fmu.sph.wall_field` instead of
the ghosts' hydrostatic pressure (results in validate_coupled_field.md).
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import numpy as np

from slosh_fmu.scene.loader import load_scene
from slosh_fmu.simulation.energy import EnergyLedger
from slosh_fmu.simulation.monolithic import MonolithicSolver
from slosh_fmu.theory.pendulum import pendulum_modes_for


def run(dx: float, duration: float, cfl_scale: float = 1.0, wall_pressure: str = "ghost") -> dict:
    scene = load_scene("pendulum").replace(sph={"dx": dx, "cfl": 0.2 * cfl_scale,
                                                "force_factor": 0.25 * cfl_scale,
                                                "wall_pressure": wall_pressure})
    t0 = time.perf_counter()
    mono = MonolithicSolver.from_scene(scene)
    ledger = EnergyLedger(mono)
    ts, phi = [], []
    for k in range(1, int(round(duration / 0.01)) + 1):
        ledger.advance_to(0.01 * k)
        ledger.sample()
        ts.append(mono.time)
        phi.append(mono.state.q[2])
    wall = time.perf_counter() - t0
    t, phi = np.array(ts), np.array(phi)
    up = [t[i] - phi[i] * (t[i + 1] - t[i]) / (phi[i + 1] - phi[i])
          for i in range(len(t) - 1) if phi[i] < 0.0 <= phi[i + 1]]
    ref = pendulum_modes_for(scene, liquid_mass=mono.liquid.liquid_mass())
    T = ledger.table()
    swing = float(np.max(T["tank_kinetic"] + T["liquid_kinetic"]))
    pct = lambda a: 100.0 * float(np.max(np.abs(a))) / swing
    return dict(dx=dx, cfl_scale=cfl_scale, particles=mono.liquid.state.n,
                period=(up[1] - up[0]) if len(up) > 1 else math.nan, period_linear=ref.period,
                period_lo=2 * math.pi / ref.omega_frozen_translating,
                period_hi=2 * math.pi / ref.omega_frozen_rigid,
                dE=pct(T["energy_change"]), W_nc=pct(T["work_nc"]), residual=pct(T["residual"]),
                guards=int(T["guards"][-1]), wall=wall)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dx", default="0.02,0.014,0.01")
    ap.add_argument("--duration", type=float, default=4.5)
    ap.add_argument("--out", default="benchmarks/results")
    ap.add_argument("--wall-pressure", default="ghost", choices=("ghost", "field"))
    args = ap.parse_args(argv)
    lines = ["| dx (m) | particles | period SPH (s) | linear modal (s) | error | frozen bounds (s) "
             "| max abs(E - E0) | max abs(W_nc) | max abs(residual) | guards | wall (s) |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    runs = [(float(d), 1.0) for d in args.dx.split(",")] + [(float(args.dx.split(",")[0]), 0.5)]
    for dx, cs in runs:
        r = run(dx, args.duration, cs, args.wall_pressure)
        err = 100 * (r["period"] / r["period_linear"] - 1)
        label = f"{dx:g}" + (" (dt / 2)" if cs != 1.0 else "")
        lines.append(f"| {label} | {r['particles']} | {r['period']:.5f} | {r['period_linear']:.5f} "
                     f"| {err:+.3f} % | {r['period_lo']:.4f}-{r['period_hi']:.4f} | {r['dE']:.2f} % "
                     f"| {r['W_nc']:.2f} % | {r['residual']:.4f} % | {r['guards']} | {r['wall']:.0f} |")
        print(lines[-1], flush=True)
    text = (f"Pendulum scene (wall_pressure = {args.wall_pressure}), energy terms in % of the "
            "swing's largest kinetic energy\n\n"
            + "\n".join(lines) + "\n")
    Path(args.out).mkdir(parents=True, exist_ok=True)
    name = "validate_coupled.md" if args.wall_pressure == "ghost" else "validate_coupled_field.md"
    (Path(args.out) / name).write_text(text)
    print(text)


if __name__ == "__main__":
    main()
