"""Long runs: 60 s of tank B's liquid at rest and in free sloshing decay.

Inviscid SPH (the paper's preset with XSPH off, so that the energy budget can close:
Gaussian kernel, no artificial viscosity, no delta-SPH), tank B (L = 0.96 m, d = 0.192 m)
at rest, dx = 0.032 m (30 x 6 particles; coarse: the machine is 2 shared cores).

- *rest*: the hydrostatic lattice left alone;
- *decay*: the liquid started with the velocity of linear theory's first mode (theory.md §7.1),
  phi = B cosh(k y) cos(k x), k = pi / L (divergence-free, no flow through walls or floor),
  surface speed 0.05 m/s, and left to slosh freely in the resting tank.

Reported every 0.5 s: the total energy E = kinetic + potential + Tait compression energy
(U of theory.md eq. (42)) and its drift E(t) - E(0) (inviscid: physically zero), relative to the
sloshing energy of the decay run; the volume sum m/rho and its drift; the particles lost
(outside the tank or non-finite; must be 0); the largest density error.

    python benchmarks/long_runs.py [--duration 60] [--dx 0.032] [--preset inviscid|clean|default]
                                   [--out benchmarks/results]
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import numpy as np

from slosh_fmu.mechanics.frame import Kinematics
from slosh_fmu.scene.derive import sph_config
from slosh_fmu.scene.model import Liquid, SPHSettings, Tank
from slosh_fmu.simulation.prescribed import advance_to
from slosh_fmu.sph.solver import SPHSolver

L, H_TANK, D = 0.96, 1.0, 0.192
SURFACE_SPEED = 0.05       # m/s, the decay run's initial speed scale


PRESETS = {
    # the paper's inviscid settings, XSPH off so that the energy budget can close
    "inviscid": {"preset": "paper", "xsph": 0.0},
    # the field's clean-pressure settings (Wendland C2, h = 1.5 dx, AV 0.01, delta-SPH 0.1):
    # dissipative by design, the energy drift measures how much
    "clean": {"preset": "clean"},
    # the default liquid (the robust preset: renormalised delta-SPH, Wendland C2, h = 1.5 dx)
    "default": {},
}


def make_solver(dx: float, preset: str = "inviscid") -> SPHSolver:
    sph = SPHSettings.from_dict({"dx": dx, **PRESETS[preset]})
    return SPHSolver(sph_config(Tank(L, H_TANK), Liquid(D), sph))


def start_mode_1(solver: SPHSolver) -> None:
    """Velocities of phi = B cosh(k y) cos(k x): u = -B k cosh(k y) sin(k x),
    v = B k sinh(k y) cos(k x), B chosen for a largest surface speed SURFACE_SPEED."""
    k = math.pi / L
    s = solver.state
    b = SURFACE_SPEED / (k * math.cosh(k * D))
    s.vx = -b * k * np.cosh(k * s.y) * np.sin(k * s.x)
    s.vy = b * k * np.sinh(k * s.y) * np.cos(k * s.x)
    solver.reframe(Kinematics())       # accelerations with the new velocities


def lost(solver: SPHSolver, n0: int) -> int:
    s, c = solver.state, solver.cfg
    bad = ~np.isfinite(s.x) | ~np.isfinite(s.y) | (s.x < 0) | (s.x > c.length) | (s.y < 0) | (s.y > c.height)
    return int(np.sum(bad)) + (n0 - s.n)


def energy(solver: SPHSolver) -> float:
    return solver.kinetic_energy() + solver.potential_energy() + solver.compression_energy()


def run(kind: str, duration: float, dx: float, every: float = 0.5,
        preset: str = "inviscid") -> dict:
    solver = make_solver(dx, preset)
    if kind == "decay":
        start_mode_1(solver)
    n0 = solver.state.n
    e0, v0, ke0 = energy(solver), solver.volume(), solver.kinetic_energy()
    rows = []
    t0 = time.perf_counter()
    message = "completed"
    try:
        for i in range(1, int(round(duration / every)) + 1):
            advance_to(solver, i * every, lambda t: Kinematics())
            rows.append((solver.time, energy(solver) - e0, solver.kinetic_energy(),
                         solver.volume() - v0, lost(solver, n0), solver.density_error_max()))
    except Exception as exc:      # a failed check ends the run: report it
        message = f"{type(exc).__name__}: {exc}"
    wall = time.perf_counter() - t0
    a = np.array(rows) if rows else np.zeros((0, 6))
    return dict(kind=kind, dx=dx, particles=n0, t_end=float(a[-1, 0]) if len(a) else 0.0,
                message=message, steps=solver.step_count, wall_s=wall, e0=e0, ke0=ke0, v0=v0,
                series=a)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=60.0)
    ap.add_argument("--dx", type=float, default=0.032)
    ap.add_argument("--out", default="benchmarks/results")
    ap.add_argument("--preset", choices=sorted(PRESETS), default="inviscid")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    results = [run(k, args.duration, args.dx, preset=args.preset) for k in ("rest", "decay")]
    tag = "" if args.preset == "inviscid" else f"_{args.preset}"
    lines = ["| run | particles | simulated (s) | SPH steps | wall (s) | energy drift E(t_end) - E(0) (J/m) | "
             "max abs drift / initial KE of the decay | max KE (J/m) | KE at end / KE(0) | "
             "volume drift max abs / V0 | particles lost | max density error | outcome |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    ke_ref = results[1]["ke0"]
    for r in results:
        a = r["series"]
        np.savetxt(out / f"long_run_{r['kind']}{tag}.csv", a, delimiter=",", comments="",
                   header="time,energy_drift,kinetic_energy,volume_drift,particles_lost,density_error_max",
                   fmt="%.10g")
        if not len(a):
            lines.append(f"| {r['kind']} | {r['particles']} | 0 | | | | | | | | | | {r['message']} |")
            continue
        lines.append(
            f"| {r['kind']} | {r['particles']} | {r['t_end']:g} | {r['steps']} | {r['wall_s']:.0f} | "
            f"{a[-1, 1]:.3g} | {np.max(np.abs(a[:, 1])) / ke_ref:.3g} | {np.max(a[:, 2]):.3g} | "
            f"{a[-1, 2] / r['ke0'] if r['ke0'] > 0 else float('nan'):.3g} | "
            f"{np.max(np.abs(a[:, 3])) / r['v0']:.2e} | {int(np.max(a[:, 4]))} | {np.max(a[:, 5]):.3g} | "
            f"{r['message'][:120]} |")
    text = (f"# Long runs: tank B, {args.preset} SPH ({PRESETS[args.preset]}), "
            f"dx = {args.dx:g} m\n\n"
            f"Decay run: initial kinetic energy (mode 1, surface speed {SURFACE_SPEED} m/s) "
            f"{ke_ref:.4g} J/m.\n\n" + "\n".join(lines) + "\n")
    (out / f"long_runs{tag}.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
