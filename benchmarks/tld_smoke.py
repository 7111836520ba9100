"""Smoke run of a tuned liquid damper: the C Structure FMU coupled to SloshTank.fmu.

A structure of modal mass m = 5000 kg and stiffness k = m omega_1^2 (zeta = 1 %) carries
tank B (L = 0.96 m, d = 0.192 m, width 1 m: 184 kg of water, 2.6 % of m in its first
sloshing mode), whose first mode omega_1 = sqrt(g k_1 tanh(k_1 d)), k_1 = pi / L, is
4.228 rad/s. The structure's built-in force F0 sin(omega_1 t) drives it at its own
resonance, where a tuned damper works best. Rows:

- ``none``: the structure alone; reference: the closed-form forced damped oscillator;
- ``frozen``: the liquid as a rigid mass; reference: the same oscillator with mass
  m + m_liquid (the liquid's whole inertial force acts on the structure at the same
  instant: the coupling's algebraic loop);
- ``linear``: the slosh FMU's modal liquid (fidelity linear); reference: the structure
  with the liquid's equivalent mechanical model (rigid mass m_0, modal masses m_n on
  springs m_n omega_n^2, ``slosh_fmu.theory.linear``), integrated by solve_ivp (rtol 1e-10);
- ``sph``: the SPH liquid at coarse spacings; reference: the same linear model.

Each is run under the project's fmpy masters (``slosh_fmu.cosim.masters.Master``, with the
Structure FMU in the rigid-tank FMU's place) with H = 0.01 s. The table gives the peak
|x| over the run and over its last quarter, and the largest difference from the row's
reference as a fraction of the reference's peak, over the run and over its first 5 s (the
first beats of the two coupled modes, before a small difference in frequency has turned
into one in phase); CPU and wall time.

    python benchmarks/tld_smoke.py [--out dist] [--duration 30] [--sph-duration 15]
        [--dx 0.032,0.02] [--force 10]

writes ``benchmarks/results/tld_smoke.md``, ``tld_smoke.csv`` (time series) and
``tld_smoke.png``.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from slosh_fmu.cosim.fmpy_component import FMUComponent  # noqa: E402
from slosh_fmu.cosim.masters import Master  # noqa: E402
from slosh_fmu.fmi.build import build_fmu  # noqa: E402
from slosh_fmu.theory.linear import modal_masses, natural_frequencies  # noqa: E402

RESULTS = ROOT / "benchmarks" / "results"
TANK = dict(tank_length=0.96, tank_height=1.0, fill_depth=0.192, tank_width=1.0, cm_x=0.48,
            cm_y=0.5, probe_x=0.48, rho=1000.0, gravity=9.81)
MASS = 5000.0      # kg, modal mass of the structure (tank shell included)
ZETA = 0.01
STEP = 0.01        # s, communication step
N_MODES = 10
CSV_EVERY = 5      # communication points per CSV row (0.05 s: 30 rows per period)


def build(out: Path) -> tuple[Path, Path]:
    """Structure.fmu and SloshTank.fmu in out (:func:`slosh_fmu.fmi.build.build_fmu`)."""
    return build_fmu("Structure", out), build_fmu("SloshTank", out)


def tank_modes():
    """(omega_n, m_n, m_0) of the tank's antisymmetric modes, times the tank width."""
    L, d, w = TANK["tank_length"], TANK["fill_depth"], TANK["tank_width"]
    m_liq = TANK["rho"] * L * d
    omega = natural_frequencies(L, d, TANK["gravity"], N_MODES)
    masses = modal_masses(m_liq, L, d, N_MODES) * w
    return omega, masses, m_liq * w - float(masses.sum())


def structure_parameters(force: float) -> dict:
    omega_1 = float(tank_modes()[0][0])
    return dict(mass=MASS, stiffness=MASS * omega_1**2, zeta=ZETA, push_amplitude=force,
                push_omega=omega_1)


def oscillator(t, mass, stiffness, damping, f0, omega):
    """x(t) of mass x'' + damping x' + stiffness x = f0 sin(omega t) from rest (underdamped)."""
    z = f0 / (stiffness - mass * omega**2 + 1j * damping * omega)
    wn = math.sqrt(stiffness / mass)
    zeta = damping / (2 * math.sqrt(stiffness * mass))
    wd = wn * math.sqrt(1 - zeta**2)
    a0, b0 = -z.imag, -(1j * omega * z).imag
    homogeneous = np.exp(-zeta * wn * t) * (a0 * np.cos(wd * t) + (b0 + zeta * wn * a0) / wd * np.sin(wd * t))
    return np.imag(z * np.exp(1j * omega * t)) + homogeneous


def emm_reference(t, p: dict) -> np.ndarray:
    """x(t) of the structure with the liquid's equivalent mechanical model, from rest:
    (m + m_0) x'' = F - c x' - k x + sum m_n omega_n^2 xi_n,  xi_n'' + omega_n^2 xi_n = -x''."""
    from scipy.integrate import solve_ivp
    omega, masses, m0 = tank_modes()
    m, k = p["mass"], p["stiffness"]
    c = 2 * p["zeta"] * math.sqrt(k * m)
    n = len(omega)

    def rhs(time, s):
        x, v, xi, xid = s[0], s[1], s[2:2 + n], s[2 + n:]
        f = p["push_amplitude"] * math.sin(p["push_omega"] * time)
        a = (f - c * v - k * x + masses * omega**2 @ xi) / (m + m0)
        return np.concatenate(([v, a], xid, -a - omega**2 * xi))

    sol = solve_ivp(rhs, (0.0, float(t[-1])), np.zeros(2 + 2 * n), t_eval=t, method="DOP853",
                    rtol=1e-10, atol=1e-14, max_step=0.01)
    return sol.y[0]


def run_case(paths, fidelity: str | None, master: str, duration: float, p: dict, dx: float):
    """One coupled run (``fidelity`` None: the structure alone, stepped by hand)."""
    structure_fmu, slosh_fmu = paths
    t_cpu, t_wall = time.process_time(), time.perf_counter()
    structure = FMUComponent(structure_fmu, "structure", p)
    try:
        if fidelity is None:
            n = int(round(duration / STEP))
            x = [structure.get(("x",))[0]]
            for i in range(n):
                if not structure.step(i * STEP, STEP):
                    raise RuntimeError(f"structure discarded the step at t = {i * STEP}")
                x.append(structure.get(("x",))[0])
            times, x, ok, msg = STEP * np.arange(n + 1), np.array(x), True, "completed"
            eta = np.zeros_like(x)
        else:
            params = dict(TANK, fidelity=fidelity, **({} if dx is None else {"dx": dx}))
            slosh = FMUComponent(slosh_fmu, "slosh", params)
            try:
                r = Master(slosh, structure, STEP, master=master).run(duration)
            finally:
                slosh.close()
            times, x, eta, ok, msg = (r.table["time"], r.table["x"], r.table["eta_left"],
                                      r.success, r.message)
    finally:
        structure.close()
    return dict(time=times, x=x, eta=eta, ok=ok, message=msg,
                cpu=time.process_time() - t_cpu, wall=time.perf_counter() - t_wall)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default="dist", help="folder for the FMUs (default dist)")
    ap.add_argument("--duration", type=float, default=30.0, help="s, runs without SPH")
    ap.add_argument("--sph-duration", type=float, default=15.0, help="s, the SPH runs")
    ap.add_argument("--dx", default="0.032,0.02", help="m, SPH particle spacings (comma-separated)")
    ap.add_argument("--force", type=float, default=10.0, help="N, amplitude F0")
    ap.add_argument("--no-sph", action="store_true")
    args = ap.parse_args(argv)

    paths = build(Path(args.out))
    p = structure_parameters(args.force)
    omega, masses, m0 = tank_modes()
    c = 2 * ZETA * math.sqrt(p["stiffness"] * MASS)
    m_liq = m0 + float(masses.sum())
    cases = [("none", None, "gauss-seidel", args.duration),
             ("frozen", "frozen", "gauss-seidel", args.duration),
             ("frozen", "frozen", "iqn-ils", args.duration),
             ("linear", "linear", "gauss-seidel", args.duration),
             ("linear", "linear", "iqn-ils", args.duration)]
    cases = [c + (None,) for c in cases]
    spacings = [float(v) for v in args.dx.split(",")]
    if not args.no_sph:
        cases += [("sph", "sph", m, args.sph_duration, dx) for dx in spacings
                  for m in ("gauss-seidel", "iqn-ils")]
    rows, series = [], {}
    for label, fidelity, master, duration, dx in cases:
        r = run_case(paths, fidelity, master, duration, p, dx)
        t = r["time"]
        if label == "none":
            ref = oscillator(t, MASS, p["stiffness"], c, args.force, p["push_omega"])
        elif label == "frozen":
            ref = oscillator(t, MASS + m_liq, p["stiffness"], c, args.force, p["push_omega"])
        else:
            ref = emm_reference(t, p)
        late, early = t >= 0.75 * t[-1], t <= 5.0
        master_name = "by hand" if fidelity is None else master
        label = label if dx is None else f"sph dx = {1e3 * dx:g} mm"
        scale = np.max(np.abs(ref))
        rows.append(dict(liquid=label, master=master_name, duration=float(t[-1]),
                         peak=float(np.max(np.abs(r["x"]))),
                         peak_late=float(np.max(np.abs(r["x"][late]))),
                         ref_peak=float(np.max(np.abs(ref))),
                         error=float(np.max(np.abs(r["x"] - ref)) / scale),
                         error_early=float(np.max(np.abs(r["x"] - ref)[early]) / scale),
                         eta=float(np.max(np.abs(r["eta"]))), cpu=r["cpu"], wall=r["wall"],
                         ok=r["ok"], message=r["message"]))
        series[f"{label}/{master_name}"] = (t, r["x"], ref)
        print(rows[-1], flush=True)
    write_results(rows, series, args, p)
    return 0


def write_results(rows, series, args, p) -> None:
    RESULTS.mkdir(parents=True, exist_ok=True)
    lines = ["# Tuned liquid damper: smoke run of the C Structure FMU with SloshTank.fmu", "",
             f"`python benchmarks/tld_smoke.py --duration {args.duration:g} --sph-duration "
             f"{args.sph_duration:g} --dx {args.dx} --force {args.force:g}`", "",
             f"Structure m = {MASS:g} kg, k = {p['stiffness']:.1f} N/m, zeta = {ZETA:g}; "
             f"force {args.force:g} N sin({p['push_omega']:.4f} t) (the tank's omega_1 and the "
             f"structure's omega_n); tank B, width 1 m; H = {STEP:g} s. "
             "error: max |x - x_ref| / max |x_ref| over the run (x_ref: closed form for "
             "none and frozen, the structure with the liquid's equivalent mechanical model "
             "for linear and sph).", "",
             "| liquid | master | simulated (s) | peak abs(x) (mm) | peak abs(x), last quarter (mm) "
             "| reference peak (mm) | error | error, first 5 s | peak abs(eta_left) (mm) | CPU (s) | wall (s) "
             "| completed |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['liquid']} | {r['master']} | {r['duration']:g} | {1e3 * r['peak']:.3f} | "
                     f"{1e3 * r['peak_late']:.3f} | {1e3 * r['ref_peak']:.3f} | {r['error']:.2e} | {r['error_early']:.2e} | "
                     f"{1e3 * r['eta']:.2f} | {r['cpu']:.1f} | {r['wall']:.1f} | "
                     f"{'yes' if r['ok'] else 'no: ' + r['message'][:80]} |")
    (RESULTS / "tld_smoke.md").write_text("\n".join(lines) + "\n")
    names = list(series)
    n = max(len(s[0]) for s in series.values())
    table = np.full((n, 1 + 2 * len(names)), np.nan)
    longest = max(series.values(), key=lambda s: len(s[0]))[0]
    table[:, 0] = longest
    header = ["time"]
    for j, name in enumerate(names):
        t, x, ref = series[name]
        table[:len(t), 1 + 2 * j] = x
        table[:len(t), 2 + 2 * j] = ref
        header += [f"x[{name}]", f"x_ref[{name}]"]
    np.savetxt(RESULTS / "tld_smoke.csv", table[::CSV_EVERY], delimiter=",", header=",".join(header),
               comments="", fmt="%.10g")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(9, 4.5))
    for name, (t, x, _) in series.items():
        if name.endswith("iqn-ils") or name.startswith("none"):
            ax.plot(t, 1e3 * x, lw=0.8, label=name.split("/")[0])
    ax.set_xlabel("time (s)")
    ax.set_ylabel("structure displacement x (mm)")
    ax.set_title("Structure at resonance, with and without the tuned liquid damper")
    ax.legend()
    fig.tight_layout()
    fig.savefig(RESULTS / "tld_smoke.png", dpi=120)


if __name__ == "__main__":
    sys.exit(main())
