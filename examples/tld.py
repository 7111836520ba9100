"""Size a tuned liquid damper for a structure and run it as a co-simulation.

A structure sways in one mode at 0.6 Hz (modal mass 8 t, damping 1 %). A rectangular tank
of water on its top floor damps it when the water's first sloshing mode is tuned to that
sway: omega_1 = sqrt(g k tanh(k d)), k = pi / L (docs/tld.md). Here:

1. size the tank: depth ratio d / L = 0.15, first sloshing mass 3 % of the structure's,
   tuned to the structure's frequency (``slosh_fmu.theory.tld.size_damper``);
2. predict its frequency response in linear theory (closed form): the two peaks of an
   undamped liquid, and Den Hartog's optimal damping for comparison;
3. write the system as an SSP file (``tld-example.ssd``: the C Structure FMU carrying
   SloshTank.fmu) for any SSP importer, and run it here under the fmpy iqn-ils master at
   the structure's resonance, with the SPH liquid and without the tank.

    python examples/tld.py [--duration 30] [--dx auto] [--out dist]

Takes about a minute on one core (SPH at 6 particle layers).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from slosh_fmu.cosim.run import ensure_fmu
from slosh_fmu.fmi.ssp import write_tld_ssd
from slosh_fmu.studies.tld import run_forced
from slosh_fmu.theory import tld

MASS = 8000.0                            # kg, modal mass of the sway mode (tank shell included)
FREQUENCY = 0.6                          # Hz, the structure's sway
STIFFNESS = MASS * (2 * math.pi * FREQUENCY) ** 2
ZETA = 0.01
FORCE = 5.0                              # N, amplitude of the harmonic force on the floor


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--duration", type=float, default=30.0, help="s, simulated")
    ap.add_argument("--dx", default="auto", help="m, SPH spacing (auto: depth / 6)")
    ap.add_argument("--out", default="dist", help="folder for the FMUs and the .ssd")
    args = ap.parse_args(argv)

    # 1. the tank
    system = tld.size_damper(MASS, STIFFNESS, ZETA, mass_ratio=0.03, depth_ratio=0.15)
    print(f"tank: L = {system.tank_length:.3f} m, d = {system.fill_depth:.3f} m, "
          f"width = {system.tank_width:.3f} m, water {system.liquid_mass:.0f} kg "
          f"(first sloshing mass {system.modal_masses[0]:.0f} kg, mu = {system.mass_ratio:.3f})")
    print(f"omega_1 = {tld.first_mode_omega(system.tank_length, system.fill_depth):.4f} rad/s, "
          f"structure with the tank's other liquid {system.structure_omega:.4f} rad/s")

    # 2. linear theory
    alone = tld.peaks(system, "none")[0]
    undamped = tld.peaks(system)
    f_opt, z_opt = tld.den_hartog(system.mass_ratio)
    best = tld.peaks(system.with_damper(f_opt * system.structure_omega, z_opt))
    print(f"structure alone: peak amplification {alone.height:.1f} at {alone.omega:.3f} rad/s")
    print("with the tank, linear theory (inviscid liquid): peaks "
          + ", ".join(f"{p.height:.1f} at {p.omega:.3f} rad/s" for p in undamped)
          + "  -- the tank splits the resonance; the liquid's damping lowers the peaks")
    print(f"Den Hartog's optimum would need zeta_d = {z_opt:.3f} at {f_opt:.3f} of the "
          f"structure's frequency: peaks {max(p.height for p in best):.1f}")

    # 3. the co-simulation at the structure's resonance
    out = Path(args.out)
    for name in ("Structure", "SloshTank"):
        ensure_fmu(name, out)
    omega = system.natural_omega
    dx = system.fill_depth / 6 if args.dx == "auto" else float(args.dx)
    print(write_tld_ssd(out / "tld-example.ssd", out, system, push_amplitude=FORCE,
                        push_omega=omega, dx=dx))
    last = args.duration / 4
    for liquid in ("none", "sph"):
        run = run_forced(system, liquid, FORCE, omega, args.duration, fmu_dir=out, dx=dx)
        t, x = run.table["time"], run.table["x"]
        late = t >= args.duration - last
        theory = tld.forced_response(system, t, FORCE, omega, "none" if liquid == "none" else "linear")
        print(f"{liquid:>5}: max |x| over the last {last:g} s {1e3 * abs(x[late]).max():.2f} mm, "
              f"linear theory from rest {1e3 * abs(theory[late]).max():.2f} mm (static "
              f"deflection {1e3 * FORCE / STIFFNESS:.3f} mm), CPU {run.cpu_s:.1f} s"
              + ("" if run.success else f"; stopped: {run.message}"))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
