"""The tuned liquid damper's SSP system in libcosim, against the project's fmpy masters.

``dist/tld.ssd`` (written by ``build_fmu.py``: the C Structure FMU carrying SloshTank.fmu,
tank B on a 5000 kg structure forced by 2 N at its natural frequency, SPH at dx = 32 mm) is
run as it is by libcosim's fixed-step (Jacobi) algorithm for its stop time, and the same
parameters under the fmpy masters: Jacobi with the instantaneous load (libcosim's
exchange), Gauss-Seidel and iqn-ils; with the linear liquid in place of SPH, all of them
are also compared with linear theory in closed form (from rest, (T4) of docs/tld.md).

    python benchmarks/tld_libcosim.py [--out dist] [--duration 60]

writes ``benchmarks/results/tld_libcosim.md`` and ``tld_libcosim.csv`` (x(t) of every run).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from slosh_fmu.cosim import libcosim as lr  # noqa: E402
from slosh_fmu.cosim.run import cosimulate_fmus, ensure_fmu  # noqa: E402
from slosh_fmu.fmi.ssp import TLD_STEP, write_tld_ssd  # noqa: E402
from slosh_fmu.theory import tld  # noqa: E402

RESULTS = ROOT / "benchmarks" / "results"
CSV_EVERY = 5


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default="dist", help="folder of the FMUs and tld.ssd")
    ap.add_argument("--duration", type=float, default=60.0, help="s, simulated")
    args = ap.parse_args(argv)
    out = Path(args.out)
    for name in ("SloshTank", "Structure"):
        ensure_fmu(name, out)
    ssd = write_tld_ssd(out / "tld.ssd", out)
    system = tld.tank_b_damper()
    params = lr.ssd_parameters(ssd)
    linear = lr.ssd_with_parameters(ssd, out / "tld-linear.ssd", {"slosh": {"fidelity": "linear"}})
    rows, series = [], {}
    for liquid, path in (("sph", ssd), ("linear", linear)):
        p = lr.ssd_parameters(path)
        runs = [("libcosim (tld.ssd)", None)] + [(f"fmpy {m}", m) for m in ("jacobi", "gauss-seidel", "iqn-ils")]
        for name, master in runs:
            cpu, wall = time.process_time(), time.perf_counter()
            if master is None:
                table = lr.run_ssp(path, TLD_STEP, args.duration, isolated=True)
                cpu = float("nan")  # in a child process
                t, x = table["time"], table["x"]
            else:
                r = cosimulate_fmus(out / "SloshTank.fmu", p["slosh"], out / "Structure.fmu",
                                    p["structure"], duration=args.duration, master=master,
                                    step=TLD_STEP, force="instant" if master == "jacobi" else "mean",
                                    wall_limit=master != "jacobi", rigid_instance="structure")
                t, x = r.table["time"][1:], r.table["x"][1:]
                cpu = time.process_time() - cpu
            wall = time.perf_counter() - wall
            series[f"{liquid}/{name}"] = (t, x)
            rows.append(dict(liquid=liquid, run=name, t=t, x=x, cpu=cpu, wall=wall))
            print(liquid, name, f"{wall:.1f} s", flush=True)
    write(rows, series, system, params, args)
    return 0


def write(rows, series, system, params, args) -> None:
    s = params["structure"]
    ref_lc = {r["liquid"]: r for r in rows if r["run"].startswith("libcosim")}
    late = args.duration * 0.75
    lines = ["# The tuned liquid damper's SSP system in libcosim and in the fmpy masters", "",
             f"`python benchmarks/tld_libcosim.py --duration {args.duration:g}`", "",
             f"tld.ssd: Structure.fmu (m = {s['mass']:g} kg, k = {s['stiffness']:.1f} N/m, "
             f"zeta = {s['zeta']:g}, F0 = {s['push_amplitude']:g} N at {s['push_omega']:.4f} rad/s) "
             f"carrying SloshTank.fmu (tank B, dx = {params['slosh']['dx']:g} m); H = {TLD_STEP:g} s. "
             "libcosim runs the file as written (fixed-step Jacobi); the fmpy masters run its "
             "parameters (Jacobi with the instantaneous load as libcosim, the others with the "
             "step-mean load and the tank-wall limit). The same with fidelity = linear, and "
             "linear theory in closed form from rest. Differences: max abs over the run, "
             "relative to the peak of the reference.", "",
             "| liquid | run | max abs(x), last quarter (mm) | vs libcosim | vs linear theory | "
             "wall (s) | CPU (s) |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        t, x = r["t"], r["x"]
        lc = ref_lc[r["liquid"]]
        n = min(len(t), len(lc["t"]))
        vs_lc = np.max(np.abs(x[:n] - lc["x"][:n])) / np.max(np.abs(lc["x"][:n]))
        theory = tld.forced_response(system, t, s["push_amplitude"], s["push_omega"])
        vs_th = np.max(np.abs(x - theory)) / np.max(np.abs(theory))
        cpu = "—" if np.isnan(r["cpu"]) else f"{r['cpu']:.1f}"
        lines.append(f"| {r['liquid']} | {r['run']} | {1e3 * np.max(np.abs(x[t >= late])):.4f} | "
                     f"{vs_lc:.2e} | {vs_th:.2e} | {r['wall']:.1f} | {cpu} |")
    lines += ["", "libcosim runs in a child process (pythonfmu's FMU needs libpython "
              "preloaded there), so its CPU time is not measured here."]
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / "tld_libcosim.md").write_text("\n".join(lines) + "\n")
    names = list(series)
    n = min(len(v[0]) for v in series.values())
    table = np.column_stack([series[names[0]][0][:n]] + [series[k][1][:n] for k in names])
    np.savetxt(RESULTS / "tld_libcosim.csv", table[::CSV_EVERY], delimiter=",",
               header=",".join(["time"] + [f"x[{k}]" for k in names]), comments="", fmt="%.10g")


if __name__ == "__main__":
    sys.exit(main())
