"""How the SPH damper's effective frequency and damping change over a long forced run.

The system of :func:`slosh_fmu.theory.tld.tank_b_damper` forced near its lower peak
(``--omega``, default 3.88 rad/s) by ``--force`` N from rest for ``--duration`` s, SPH at
``--dx`` and, for reference, the linear liquid, both under iqn-ils. Every 10 s the floor's
amplitude and phase over the last 5 periods give the liquid's impedance at the forcing
frequency (:func:`slosh_fmu.theory.tld.motion_impedance`), and that the equivalent damper
(:func:`~slosh_fmu.theory.tld.invert_damper`: its first mode's frequency omega_d and
damping ratio zeta_d) that has it: the damper the structure feels, as time goes on. The
values are quasi-steady: while the start-up transient lasts (the first minute or so) they
mix it in; the linear liquid's rows show how far (they must tend to omega_1 and 0).

    python benchmarks/tld_drift.py [--force 10] [--omega 3.88] [--duration 240] [--dx 0.032]
        [--sph KEY=VALUE ...]

writes ``benchmarks/results/tld_drift.md`` and ``tld_drift.csv``.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from slosh_fmu.studies import tld as study  # noqa: E402
from slosh_fmu.theory import tld  # noqa: E402

RESULTS = ROOT / "benchmarks" / "results"
SYSTEM = tld.tank_b_damper()
CYCLES = 5
EVERY = 10.0      # s between estimates


def parse_sph(items) -> dict:
    out = {}
    for item in items or ():
        key, _, value = item.partition("=")
        try:
            out[key] = float(value)
        except ValueError:
            out[key] = value
    return out


def track(t, x, force, omega):
    """Rows (t, amplitude, omega_d, zeta_d, zeta_e) every EVERY s from 2 CYCLES periods on."""
    rows = []
    for te in np.arange(EVERY, t[-1] + 1e-9, EVERY):
        sel = t <= te + 1e-9
        if te < 2 * CYCLES * 2 * math.pi / omega:
            continue
        amp, phase = tld.steady_amplitude(t[sel], x[sel], omega, CYCLES)
        g = tld.motion_impedance(SYSTEM, omega, force, amp, phase)
        w_d, z_d = tld.invert_damper(SYSTEM, omega, g)
        rows.append((float(te), amp, w_d, z_d,
                     g.imag / omega / (2 * math.sqrt(SYSTEM.stiffness * SYSTEM.mass))))
    return rows


def main(argv=None) -> int:
    global RESULTS
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default="dist", help="folder for the FMUs (default dist)")
    ap.add_argument("--force", type=float, default=10.0, help="N, amplitude F0")
    ap.add_argument("--omega", type=float, default=3.88, help="rad/s, forcing frequency")
    ap.add_argument("--duration", type=float, default=240.0, help="s, simulated")
    ap.add_argument("--dx", type=float, default=0.032, help="m, SPH spacing")
    ap.add_argument("--sph", action="append", metavar="KEY=VALUE",
                    help="a slosh FMU setting for the SPH run (repeatable)")
    ap.add_argument("--results", default=str(RESULTS), help="folder of the md, csv (and png)")
    args = ap.parse_args(argv)
    RESULTS = Path(args.results)
    sph = parse_sph(args.sph)
    out = {}
    for liquid in ("linear", "sph"):
        run = study.run_forced(SYSTEM, liquid, args.force, args.omega, args.duration,
                               fmu_dir=args.out, dx=args.dx if liquid == "sph" else None,
                               sph=sph if liquid == "sph" else None)
        out[liquid] = (track(run.table["time"], run.table["x"], args.force, args.omega), run)
        print(liquid, run.message, f"CPU {run.cpu_s:.0f} s", flush=True)
    write(out, args, sph)
    return 0


def write(out, args, sph) -> None:
    RESULTS.mkdir(parents=True, exist_ok=True)
    w1 = float(SYSTEM.tank.omega[0])
    lines = ["# Tuned liquid damper: the SPH damper's frequency and damping over a long run", "",
             "`python benchmarks/tld_drift.py " + " ".join(sys.argv[1:]) + "`", "",
             f"Tank B on the {SYSTEM.mass:g} kg structure, F0 = {args.force:g} N at "
             f"{args.omega:g} rad/s from rest, iqn-ils; SPH at dx = {args.dx:g} m with the slosh "
             f"FMU's defaults{'' if not sph else ' and ' + str(sph)}. At each time: the floor's "
             f"amplitude over the last {CYCLES} periods, and the equivalent damper with the "
             "liquid's impedance at the forcing frequency (omega_d against linear theory's "
             f"omega_1 = {w1:.4f} rad/s); zeta_e: the damping ratio the liquid adds to the "
             "structure. Quasi-steady: during the start-up transient the values mix it in "
             "(the linear liquid's column shows how far).", "",
             "| t (s) | linear: A | linear: omega_d / omega_1 - 1 | linear: zeta_d | SPH: A | "
             "SPH: omega_d / omega_1 - 1 | SPH: zeta_d | SPH: zeta_e |",
             "|---|---|---|---|---|---|---|---|"]
    lin = {r[0]: r for r in out["linear"][0]}
    table = []
    for r in out["sph"][0]:
        q = lin.get(r[0], (r[0],) + (math.nan,) * 4)
        k = SYSTEM.stiffness / args.force
        lines.append(f"| {r[0]:g} | {k * q[1]:.2f} | {100 * (q[2] / w1 - 1):+.2f} % | {q[3]:.4f} | "
                     f"{k * r[1]:.2f} | {100 * (r[2] / w1 - 1):+.2f} % | {r[3]:.4f} | {r[4]:.4f} |")
        table.append([r[0], k * q[1], q[2], q[3], k * r[1], r[2], r[3], r[4]])
    runs = out["sph"][1], out["linear"][1]
    lines += ["", f"CPU: SPH {runs[0].cpu_s:.0f} s, linear {runs[1].cpu_s:.0f} s "
              f"({runs[0].message}; {runs[1].message})."]
    (RESULTS / "tld_drift.md").write_text("\n".join(lines) + "\n")
    np.savetxt(RESULTS / "tld_drift.csv", np.array(table), delimiter=",", comments="",
               header="time,A_linear,omega_d_linear,zeta_d_linear,A_sph,omega_d_sph,zeta_d_sph,zeta_e_sph",
               fmt="%.10g")


if __name__ == "__main__":
    sys.exit(main())
