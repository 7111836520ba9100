"""Where the explicit monolithic scheme stops being stable: the extremes to report.

Paper case C at 500 N with the tank mass lowered step by step (100, 30, 10, 3 kg/m), for
tank B's liquid (184 kg/m) and tank A's (2000 kg/m), each run for a few seconds at a coarse
resolution, each twice: with the step limit of the tank-wall mode off
(``tank_step_factor = 0``, the scheme of the paper) and on (the default,
omega_w dt <= 0.25; :mod:`slosh_fmu.simulation.tank_wall`, theory.md eq. (41)). Prints a
Markdown table: stable or the time and check that failed, omega_w dt of the liquid's own
step, the SPH steps and the wall time, and the liquid's rigid (impulsive) mass m0
(theory.md eq. (56)) beside the tank mass.

``--step-convergence``: the stability matrix's lightest tank B cell (m_liq/m = 100, 48 mm,
0.5 s) against itself at smaller tank-wall step factors (0.25, 0.125, 0.0625): how far the
monolithic reference of that cell moves with its own step, max |v - v_finest| / max |v_finest|,
the measure the matrix applies to the masters.

    python benchmarks/extremes_monolithic.py [--duration 2] [--out benchmarks/results]
    python benchmarks/extremes_monolithic.py --step-convergence
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from slosh_fmu.scene.loader import load_scene
from slosh_fmu.simulation.monolithic import MonolithicSolver, simulate_coupled
from slosh_fmu.simulation.tank_wall import TANK_STEP_FACTOR
from slosh_fmu.theory import linear

CASES = {
    "tank B (184 kg/m)": ("paper-c-500N-100kg", {"dx": 0.032}),
    "tank A (2000 kg/m)": ("paper-c-heavy-500N-1000kg", {"dx": 0.1}),
}
MASSES = (100.0, 30.0, 10.0, 3.0)


def step_convergence(out: Path) -> str:
    """The lightest tank B cell of the stability matrix at three tank-wall step factors."""
    scene = load_scene("paper-c-500N-100kg").replace(sph={"dx": 0.048},
                                                     body={"mass": 184.32 / 100.0})
    factors = (0.25, 0.125, 0.0625)
    runs = {}
    for f in factors:
        r = simulate_coupled(scene, duration=0.5, solver=MonolithicSolver.from_scene(scene, tank_step_factor=f))
        runs[f] = r
        print(f"factor {f:g}: {r.message}, {r.steps} steps", flush=True)
    ref = runs[factors[-1]].table["vx"]
    rows = ["| tank-wall step factor | SPH steps | max abs v (m/s) | max abs(v - v_finest) / max abs v_finest | outcome |",
            "|---|---|---|---|---|"]
    for f in factors:
        v = runs[f].table["vx"]
        n = min(len(v), len(ref))
        err = np.max(np.abs(v[:n] - ref[:n])) / np.max(np.abs(ref[:n]))
        rows.append(f"| {f:g} | {runs[f].steps} | {np.max(np.abs(v)):.3f} | {err:.3f} | "
                    f"{'completed' if runs[f].success else runs[f].message[:60]} |")
    text = ("# The lightest tank B cell of the stability matrix against its own step\n\n"
            "`python benchmarks/extremes_monolithic.py --step-convergence`: tank B's liquid "
            "(184 kg/m, dx = 48 mm) in a 1.84 kg/m tank (m_liq/m = 100), pushed by 500 N, 0.5 s, "
            "the monolithic solver at three tank-wall step factors (omega_w dt <= factor; the "
            "default 0.25); the tank's velocity against the finest run's.\n\n"
            + "\n".join(rows) + "\n")
    (out / "extremes_monolithic_steps.md").write_text(text)
    return text


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=3.0)
    ap.add_argument("--out", default="benchmarks/results")
    ap.add_argument("--step-convergence", action="store_true",
                    help="only the lightest tank B cell against its own step")
    args = ap.parse_args(argv)
    if args.step_convergence:
        Path(args.out).mkdir(parents=True, exist_ok=True)
        print(step_convergence(Path(args.out)))
        return
    rows = ["| liquid | m0 (kg/m) | tank mass (kg/m) | m0 / m | omega_w dt (liquid's step) | tank-wall step limit | outcome | SPH steps | wall (s) |",
            "|---|---|---|---|---|---|---|---|---|"]
    for label, (name, sph) in CASES.items():
        base = load_scene(name).replace(sph=sph)
        L, d = base.tank.length, base.liquid.fill_depth
        m0 = linear.rigid_mass(base.liquid.rho * L * d, L, d)
        for mass in MASSES:
            scene = base.replace(body={"mass": mass})
            for factor in (0.0, TANK_STEP_FACTOR):
                solver = MonolithicSolver.from_scene(scene, tank_step_factor=factor)
                w_dt = solver.tank_wall_omega * solver.liquid.stable_dt()
                r = simulate_coupled(scene, duration=args.duration, solver=solver)
                outcome = f"stable to {args.duration:g} s" if r.success else r.message
                limit = "off" if factor == 0.0 else f"omega_w dt <= {factor:g}"
                rows.append(f"| {label} | {m0:.0f} | {mass:g} | {m0 / mass:.2f} | {w_dt:.2f} | {limit} "
                            f"| {outcome} | {r.steps} | {r.wall_time:.1f} |")
                print(rows[-1], flush=True)
    text = "# Explicit monolithic coupling at the extremes (500 N push)\n\n" + "\n".join(rows) + "\n"
    Path(args.out).mkdir(parents=True, exist_ok=True)
    (Path(args.out) / "extremes_monolithic.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
