"""Size a tuned liquid damper for a structure, run it as a co-simulation, plot the result.

A structure sways in one mode at 0.6 Hz (modal mass 8 t, damping 1 %). A rectangular tank
of water on its top floor damps it when the water's first sloshing mode is tuned to that
sway: omega_1 = sqrt(g k tanh(k d)), k = pi / L ((T5) of docs/tld.md). The script:

1. sizes the tank: depth ratio d / L = 0.15, first sloshing mass 3 % of the structure's,
   tuned to the structure's frequency (``slosh_fmu.theory.tld.size_damper``);
2. predicts its frequency response in linear theory (closed form, (T2)): the two peaks of
   an inviscid liquid, with water's boundary-layer damping, and Den Hartog's optimum;
3. builds the FMUs (the C Structure FMU and SloshTank.fmu) and writes the system as an SSP
   file (``<out>/tld-example.ssd``) for any SSP importer;
4. forces the structure by F0 sin(W t) from rest at its own resonance W = sqrt(k / m),
   once without the tank and once with it, under the fmpy iqn-ils master (``--libcosim``:
   also the .ssd itself in libcosim, whose fixed-step exchange is a Jacobi one);
5. plots the frequency response and the floor's displacement against linear theory
   (``<out>/tld-example.png``) and prints the peak reduction.

    python build_fmu.py --out dist      # optional: the script builds what is missing
    python examples/tld.py [--duration 30] [--liquid sph] [--dx auto] [--out dist] [--libcosim]

Takes about a minute of CPU on one core (SPH at 6 particle layers).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

from slosh_fmu.cosim.run import ensure_fmu
from slosh_fmu.fmi.ssp import TLD_STEP, write_tld_ssd
from slosh_fmu.studies.tld import run_forced
from slosh_fmu.theory import tld

MASS = 8000.0                            # kg, modal mass of the sway mode (tank shell included)
FREQUENCY = 0.6                          # Hz, the structure's sway
STIFFNESS = MASS * (2 * math.pi * FREQUENCY) ** 2
ZETA = 0.01
FORCE = 5.0                              # N, amplitude of the harmonic force on the floor
MASS_RATIO = 0.03
DEPTH_RATIO = 0.15


def size() -> tld.TLDSystem:
    """The tank tuned to the structure (step 1)."""
    return tld.size_damper(MASS, STIFFNESS, ZETA, mass_ratio=MASS_RATIO, depth_ratio=DEPTH_RATIO)


def late_peak(t, x, duration) -> float:
    """max |x| over the last quarter of the run."""
    return float(np.max(np.abs(x[t >= 0.75 * duration - 1e-9])))


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--duration", type=float, default=30.0, help="s, simulated")
    ap.add_argument("--liquid", default="sph", choices=("sph", "linear", "frozen"),
                    help="the slosh FMU's liquid model (default sph)")
    ap.add_argument("--dx", default="auto", help="m, SPH spacing (auto: depth / 6)")
    ap.add_argument("--out", default="dist", help="folder for the FMUs, the .ssd and the figure")
    ap.add_argument("--libcosim", action="store_true", help="also run the .ssd in libcosim")
    args = ap.parse_args(argv)
    if not (math.isfinite(args.duration) and args.duration > 0):
        raise SystemExit(f"--duration {args.duration!r}: must be a number of seconds > 0")

    # 1. the tank
    system = size()
    print(f"tank: L = {system.tank_length:.3f} m, d = {system.fill_depth:.3f} m, "
          f"width = {system.tank_width:.3f} m, water {system.liquid_mass:.0f} kg "
          f"(first sloshing mass {system.modal_masses[0]:.0f} kg, mu = {system.mass_ratio:.3f})")
    print(f"omega_1 = {tld.first_mode_omega(system.tank_length, system.fill_depth):.4f} rad/s, "
          f"structure with the tank's other liquid {system.structure_omega:.4f} rad/s")

    # 2. linear theory
    alone = tld.peaks(system, "none")[0]
    undamped = tld.peaks(system)
    zeta_bl = tld.boundary_layer_damping(system.tank_length, system.fill_depth)
    water = system.with_damper(zeta=zeta_bl)
    f_opt, z_opt = tld.den_hartog(system.mass_ratio)
    best = system.with_damper(f_opt * system.structure_omega, z_opt)
    print(f"structure alone: peak amplification {alone.height:.1f} at {alone.omega:.3f} rad/s")
    print("with the tank, linear theory (inviscid liquid): peaks "
          + ", ".join(f"{p.height:.1f} at {p.omega:.3f} rad/s" for p in undamped)
          + "; with water's boundary layers (zeta_d = "
          + f"{zeta_bl:.5f}): " + ", ".join(f"{p.height:.1f}" for p in tld.peaks(water)))
    print(f"Den Hartog's optimum would need zeta_d = {z_opt:.3f} at {f_opt:.3f} of the "
          f"structure's frequency: peaks {max(p.height for p in tld.peaks(best)):.1f}")

    # 3. the FMUs and the SSP file
    out = Path(args.out)
    for name in ("Structure", "SloshTank"):
        ensure_fmu(name, out)
    omega = system.natural_omega                      # the bare structure's resonance
    dx = system.fill_depth / 6 if args.dx == "auto" else float(args.dx)
    dx = dx if args.liquid == "sph" else None
    ssd = write_tld_ssd(out / "tld-example.ssd", out, system, fidelity=args.liquid,
                        push_amplitude=FORCE, push_omega=omega, dx=dx, stop=args.duration)
    print(f"SSP system: {ssd}")

    # 4. the co-simulations, without and with the tank
    runs, peak, theory = {}, {}, {}
    for liquid in ("none", args.liquid):
        run = run_forced(system, liquid, FORCE, omega, args.duration, fmu_dir=out, dx=dx)
        if not run.success:
            raise SystemExit(f"the {liquid} run stopped: {run.message}")
        t = run.table["time"]
        runs[liquid] = run
        peak[liquid] = late_peak(t, run.table["x"], args.duration)
        model = "none" if liquid == "none" else ("frozen" if liquid == "frozen" else "linear")
        theory[liquid] = late_peak(t, tld.forced_response(system, t, FORCE, omega, model), args.duration)
        print(f"{liquid:>6}: max |x| over the last {args.duration / 4:g} s {1e3 * peak[liquid]:.3f} mm, "
              f"linear theory from rest {1e3 * theory[liquid]:.3f} mm, CPU {run.cpu_s:.1f} s")
    lib = None
    if args.libcosim:
        from slosh_fmu.cosim import libcosim
        lib = libcosim.run_ssp(ssd, step=TLD_STEP, duration=args.duration, isolated=True)
        print(f"libcosim: max |x| over the last {args.duration / 4:g} s "
              f"{1e3 * late_peak(lib['time'], lib['x'], args.duration):.3f} mm")
    reduction = peak["none"] / peak[args.liquid]
    reduction_theory = theory["none"] / theory[args.liquid]
    print(f"the damper lowers the structure's response at W = {omega:.4f} rad/s "
          f"{reduction:.1f} times (linear theory with an inviscid liquid: {reduction_theory:.1f})")

    # 5. the figure
    figure = plot(system, water, omega, runs, args, out / "tld-example.png", lib)
    print(f"figure: {figure}")
    return dict(system=system, omega=omega, dx=dx, runs=runs, peak=peak, theory=theory,
                reduction=reduction, reduction_theory=reduction_theory, ssd=ssd, figure=figure)


def plot(system, water, omega, runs, args, path: Path, lib=None) -> Path:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax, bx) = plt.subplots(2, 1, figsize=(8, 8))
    W = np.linspace(0.8 * omega, 1.2 * omega, 1500)
    ax.plot(W, tld.amplification(system, W, "none"), color="0.4", ls="--", label="structure alone")
    ax.plot(W, tld.amplification(system, W, "frozen"), color="tab:green", ls=":", label="liquid frozen")
    ax.plot(W, tld.amplification(system, W), color="tab:blue", label="tuned tank, inviscid liquid")
    ax.plot(W, tld.amplification(water, W), color="tab:purple", lw=0.8,
            label="tuned tank, water's boundary layers")
    ax.axvline(omega, color="tab:red", lw=0.8, label=f"forcing of the runs below, W = {omega:.3f} rad/s")
    ax.set_xlabel("forcing frequency W (rad/s)")
    ax.set_ylabel("amplification k |x| / F0 (-)")
    ax.set_title("Linear theory: the structure's frequency response")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    colors = {"none": "0.3", "sph": "tab:red", "linear": "tab:blue", "frozen": "tab:green"}
    for liquid, run in runs.items():
        t, x = run.table["time"], run.table["x"]
        label = "structure alone (FMU)" if liquid == "none" else f"with the tank, {liquid} liquid (FMUs)"
        bx.plot(t, 1e3 * x, color=colors[liquid], lw=0.9, label=label)
        model = "none" if liquid == "none" else ("frozen" if liquid == "frozen" else "linear")
        bx.plot(t, 1e3 * tld.forced_response(system, t, FORCE, omega, model), color=colors[liquid],
                lw=0.6, ls="--", label="linear theory" + ("" if liquid == "none" else ", inviscid liquid"))
    if lib is not None:
        bx.plot(lib["time"], 1e3 * lib["x"], color="tab:orange", lw=0.6, label="with the tank, libcosim (.ssd)")
    bx.set_xlabel("time t (s)")
    bx.set_ylabel("floor displacement x (mm)")
    bx.set_title(f"F0 = {FORCE:g} N at W from rest")
    bx.grid(alpha=0.3)
    bx.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


if __name__ == "__main__":
    main()
