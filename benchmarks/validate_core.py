"""Full-size validation of the SPH core against linear potential flow.

Paper case A (scene ``paper-a``, 2 s) at dx = 50, 25 (the paper's resolution) and
12.5 mm, with dt = 2e-4 s scaled with dx (same acoustic CFL number), and paper case B
(scene ``paper-b``, 15 s, dx = 12 mm, adaptive dt) twice: with the paper preset (the
scene as shipped) and with the ``clean`` preset (Wendland C2, h = 1.5 dx, delta-SPH 0.1,
artificial viscosity 0.01, no XSPH), because the inviscid paper settings do not last the
15 s near resonance. Each run is set beside the linear
modal solution (theory.md eqs. (53)-(55), :func:`slosh_fmu.theory.references.sway_reference`)
computed with the
SPH liquid's own mass.

Reported per run: the wall elevation error at t = 1 s and 2 s (absolute and relative to
the linear amplitude max|eta_lin|), correlation and rms error over the run, the slosh
force compared as in ``tests/test_paper_cases.py`` (means over the lowest acoustic period,
which linear incompressible theory lacks, and the raw correlation), wall time and the
wall time per simulated second. Case B: the first 5 s (phase and amplitude) and how far
the run departs over 5-15 s; linear theory is known to over-predict near resonance
(theory.md §9, case B), so an amplitude ratio below 1 there is expected.

Writes ``benchmarks/results/validate_core.md`` (the tables), ``validate_core.csv`` (every
number, long format), ``case_b_eta_left.png`` and ``case_b_timeseries.csv`` (case B 15 s).

    python benchmarks/validate_core.py            # everything (about 20 min on 2 cores)
    python benchmarks/validate_core.py --quick    # case A at 50 and 25 mm, case B 5 s
    python benchmarks/validate_core.py --no-fine  # everything but case A at 12.5 mm
    python benchmarks/validate_core.py --only A --dx 0.0125 --threads 1   # one point
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
import time
from pathlib import Path

import numba
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:  # run from a checkout without `pip install -e .`
    sys.path.insert(0, str(ROOT))

from slosh_fmu.scene.loader import load_scene  # noqa: E402
from slosh_fmu.simulation.prescribed import simulate  # noqa: E402
from slosh_fmu.sph import pair_loop as forces  # noqa: E402
from slosh_fmu.theory.references import sway_reference  # noqa: E402

RESULTS = ROOT / "benchmarks" / "results"
PAPER_DX_A = 0.025  # m, the paper's spacing (80 x 40 particles)
PAPER_DT_A = 2e-4  # s, the paper's fixed step at that spacing
CASE_A_DX = (0.05, 0.025, 0.0125)
CASE_B_DX = 0.012  # m, the scene's spacing: the 0.192 m depth is 16 spacings
CASE_B_SPLIT = 5.0  # s, end of the "before nonlinearity dominates" window


# ------------------------------------------------------------------------- metrics
def at(t: np.ndarray, when: float) -> int:
    return int(np.argmin(np.abs(t - when)))


def corr(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.corrcoef(a, b)[0, 1])


def rms(a: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(a))))


def acoustic_period(scene, c0: float) -> float:
    """Period of the liquid's lowest acoustic mode, f = c0 sqrt(1/(2L)^2 + 1/(4d)^2)
    (as in tests/test_paper_cases.py)."""
    L, d = scene.tank.length, scene.liquid.fill_depth
    return 1.0 / (c0 * math.hypot(1.0 / (2.0 * L), 1.0 / (4.0 * d)))


def running_mean(signal: np.ndarray, n: int) -> np.ndarray:
    return np.convolve(signal, np.ones(n) / n, mode="same")


def run(name: str, dx: float, duration: float | None = None, label: str | None = None, **sph):
    scene = load_scene(name).replace(sph={"dx": dx, **sph})
    t0, c0 = time.perf_counter(), time.process_time()
    r = simulate(scene, duration=duration)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    if not r.success:
        print(f"  !! {name} dx={dx}: {r.message}", flush=True)
    ref = sway_reference(scene, r.extra["motion"], r.table["time"], r.liquid_mass)
    sim_t = float(r.table["time"][-1])
    threads = numba.get_num_threads()
    threshold = getattr(forces, "PARALLEL_MIN_PARTICLES", 0)
    info = dict(case=label or name, dx=dx, dt=sph.get("dt", scene.sph.dt), particles=r.particle_count,
                preset=scene.sph.preset, kernel=scene.sph.kernel, h_over_dx=scene.sph.h_over_dx,
                xsph=scene.sph.xsph, artificial_viscosity=scene.sph.artificial_viscosity,
                delta_sph=scene.sph.delta_sph, duration=scene.duration if duration is None else duration,
                threads=threads, threaded_loops=threads > 1 and r.particle_count >= threshold,
                steps=r.steps, sim_time=sim_t, wall_s=wall, cpu_s=cpu,
                wall_per_sim_s=wall / sim_t if sim_t > 0 else float("nan"),
                us_per_particle_step=1e6 * wall / max(r.steps * r.particle_count, 1),
                success=r.success, message=r.message, c0=r.extra["config"].c0)
    return scene, r, ref, info


def warm_up() -> None:
    """Compile (or load from numba's cache) every kernel the runs use, so that no run's
    wall time includes compilation."""
    simulate(load_scene("paper-a").replace(sph={"dx": 0.1, "dt": 8e-4}), duration=0.01)
    simulate(load_scene("paper-b").replace(sph={"dx": 0.048, "preset": "clean"}), duration=0.01)


def case_a_metrics(scene, r, ref, info) -> dict:
    T = r.table
    t = T["time"]
    m = dict(info)
    for wall in ("left", "right"):
        e_sph, e_lin = T[f"eta_{wall}"], getattr(ref, f"eta_{wall}")
        amp = float(np.max(np.abs(e_lin)))
        m[f"eta_{wall}_amp_lin"] = amp
        for when in (1.0, 2.0):
            i = at(t, when)
            err = float(e_sph[i] - e_lin[i])
            m[f"eta_{wall}_t{when:g}_sph"] = float(e_sph[i])
            m[f"eta_{wall}_t{when:g}_lin"] = float(e_lin[i])
            m[f"eta_{wall}_err_t{when:g}"] = err
            m[f"eta_{wall}_relerr_t{when:g}"] = abs(err) / amp
        m[f"eta_{wall}_corr"] = corr(e_sph, e_lin)
        m[f"eta_{wall}_rms_err"] = rms(e_sph - e_lin)
        m[f"eta_{wall}_rms_relerr"] = rms(e_sph - e_lin) / amp
    dt_out = scene.output.sample_interval
    period = acoustic_period(scene, info["c0"])
    n = max(int(round(period / dt_out)), 1)
    fs, fl = running_mean(T["slosh_Fx"], n), running_mean(ref.force_x, n)
    inner = slice(n, -n)
    famp = float(np.max(np.abs(ref.force_x)))
    m["fx_amp_lin"] = famp
    m["fx_acoustic_period"] = period
    m["fx_mean_corr"] = corr(fs[inner], fl[inner])
    m["fx_mean_maxerr_rel"] = float(np.max(np.abs(fs[inner] - fl[inner]))) / famp
    m["fx_mean_rms_rel"] = rms(fs[inner] - fl[inner]) / famp
    m["fx_raw_corr"] = corr(T["slosh_Fx"], ref.force_x)
    m["fx_raw_rms_rel"] = rms(T["slosh_Fx"] - ref.force_x) / famp
    return m


def window_metrics(sph: np.ndarray, lin: np.ndarray, sel: np.ndarray, prefix: str) -> dict:
    sel = sel & np.isfinite(sph)  # eta is NaN where no liquid lies under the probe
    a, b = sph[sel], lin[sel]
    amp_lin = float(np.max(np.abs(b)))
    return {f"{prefix}_amp_sph": float(np.max(np.abs(a))), f"{prefix}_amp_lin": amp_lin,
            f"{prefix}_amp_ratio": float(np.max(np.abs(a))) / amp_lin,
            f"{prefix}_crest_ratio": float(np.max(a)) / float(np.max(b)),
            f"{prefix}_trough_ratio": float(np.min(a)) / float(np.min(b)),
            f"{prefix}_height_ratio": float(np.ptp(a)) / float(np.ptp(b)),
            f"{prefix}_corr": corr(a, b), f"{prefix}_maxerr": float(np.max(np.abs(a - b))),
            f"{prefix}_maxerr_rel": float(np.max(np.abs(a - b))) / amp_lin,
            f"{prefix}_rms_rel": rms(a - b) / amp_lin}


#: case-B windows (s): the first 5 s, the first 4 s (before the paper preset's
#: breakdown, see the plot), and how the rest departs
B_WINDOWS = {"0-4": (0.0, 4.0), "0-5": (0.0, 5.0), "5-15": (5.0, 15.0), "5-10": (5.0, 10.0),
             "10-15": (10.0, 15.0)}


def case_b_metrics(scene, r, ref, info) -> dict:
    T = r.table
    t = T["time"]
    m = dict(info)
    # the slosh force includes the tank-frame inertia of the whole liquid, -m_liq s'':
    # compare also its sloshing part F + m_liq s'' (what the waves add)
    inertia = r.liquid_mass * ref.accel
    seen = set()
    for label, (a, b) in B_WINDOWS.items():
        span = (a, round(min(b, float(t[-1])), 1))
        if t[-1] < a + 0.5 or span in seen:  # not far enough into this window, or a repeat
            continue
        seen.add(span)
        sel = (t >= a - 1e-9) & (t <= b + 1e-9)
        m[f"win_{label}_end"] = float(min(b, t[-1]))
        m.update(window_metrics(T["eta_left"], ref.eta_left, sel, f"eta_left_{label}"))
        m.update(window_metrics(T["slosh_Fx"], ref.force_x, sel, f"fx_{label}"))
        m.update(window_metrics(T["slosh_Fx"] + inertia, ref.force_x + inertia, sel, f"fxwave_{label}"))
    return m


# ------------------------------------------------------------------------- output
def fmt(v, spec=".3g") -> str:
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, (int, np.integer)):
        return str(v)
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "–"
    return format(v, spec)


def table(header: list[str], rows: list[list[str]]) -> str:
    out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(out)


def render(a_runs: list[dict], b_runs: list[dict], argv: list[str]) -> str:
    parts = ["# Core validation against linear potential flow",
             "",
             f"`python benchmarks/validate_core.py {' '.join(argv)}`".replace(" `", "`"),
             ""]
    if a_runs:
        parts += ["## Paper case A (2 m tank, depth 1 m, s0 = 2 mm, Ω = 0.8 Ω0, 2 s; paper preset)",
                  "",
                  "Wall elevation at the left wall (x = 0) against linear theory; amplitude = "
                  "max|η_lin| over the run. Force: slosh_Fx, means over the lowest acoustic "
                  "period (as tests/test_paper_cases.py), and raw.",
                  ""]
        hdr = ["dx (mm)", "particles", "dt (s)", "η amp (mm)", "err 1 s (mm)", "err 1 s / amp",
               "err 2 s (mm)", "err 2 s / amp", "corr η", "rms err (mm)", "rms / amp",
               "F mean corr", "F mean max err / amp", "F raw corr", "F raw rms / amp",
               "wall (s)", "CPU (s)", "threads", "wall / sim s"]
        rows = []
        for m in a_runs:
            rows.append([fmt(1e3 * m["dx"]), fmt(m["particles"]), fmt(m["dt"]),
                         fmt(1e3 * m["eta_left_amp_lin"], ".3f"),
                         fmt(1e3 * m["eta_left_err_t1"], "+.3f"), fmt(m["eta_left_relerr_t1"], ".2%"),
                         fmt(1e3 * m["eta_left_err_t2"], "+.3f"), fmt(m["eta_left_relerr_t2"], ".2%"),
                         fmt(m["eta_left_corr"], ".5f"), fmt(1e3 * m["eta_left_rms_err"], ".3f"),
                         fmt(m["eta_left_rms_relerr"], ".2%"), fmt(m["fx_mean_corr"], ".5f"),
                         fmt(m["fx_mean_maxerr_rel"], ".2%"), fmt(m["fx_raw_corr"], ".4f"),
                         fmt(m["fx_raw_rms_rel"], ".2%"), fmt(m["wall_s"], ".1f"),
                         fmt(m.get("cpu_s"), ".1f"), fmt(m.get("threads")),
                         fmt(m["wall_per_sim_s"], ".1f")])
        parts += [table(hdr, rows), ""]
        parts += ["Right wall (x = L):", ""]
        hdr = ["dx (mm)", "err 1 s (mm)", "err 1 s / amp", "err 2 s (mm)", "err 2 s / amp",
               "corr η", "rms / amp"]
        rows = [[fmt(1e3 * m["dx"]), fmt(1e3 * m["eta_right_err_t1"], "+.3f"),
                 fmt(m["eta_right_relerr_t1"], ".2%"), fmt(1e3 * m["eta_right_err_t2"], "+.3f"),
                 fmt(m["eta_right_relerr_t2"], ".2%"), fmt(m["eta_right_corr"], ".5f"),
                 fmt(m["eta_right_rms_relerr"], ".2%")] for m in a_runs]
        parts += [table(hdr, rows), ""]
        if len(a_runs) > 1:
            parts += ["Convergence as dx halves (ratio = coarse / fine error; observed order "
                      "p = log2 ratio):", ""]
            hdr = ["dx (mm) → (mm)", "rms η ratio", "p (rms η)", "abs err 2 s ratio",
                   "F mean rms ratio", "p (F mean rms)"]
            rows = []
            for c, f in zip(a_runs[:-1], a_runs[1:]):
                r_eta = c["eta_left_rms_err"] / f["eta_left_rms_err"]
                r_e2 = abs(c["eta_left_err_t2"]) / max(abs(f["eta_left_err_t2"]), 1e-30)
                r_f = c["fx_mean_rms_rel"] / f["fx_mean_rms_rel"]
                rows.append([f"{1e3 * c['dx']:g} → {1e3 * f['dx']:g}", fmt(r_eta, ".2f"),
                             fmt(math.log2(r_eta), "+.2f"), fmt(r_e2, ".2f"), fmt(r_f, ".2f"),
                             fmt(math.log2(r_f), "+.2f")])
            parts += [table(hdr, rows), ""]
    for m in b_runs:
        settings = (f"preset `{m.get('preset', 'paper')}`: {m.get('kernel', 'gaussian')} kernel, "
                    f"h = {fmt(m.get('h_over_dx', 1.3))} dx, XSPH {fmt(m.get('xsph', 0.3))}, "
                    f"AV α = {fmt(m.get('artificial_viscosity', 0.0))}, "
                    f"δ-SPH {fmt(m.get('delta_sph', 0.0))}")
        stop = ("ran to the end" if m.get("success", True) else
                f"**stopped at t = {m['sim_time']:.2f} s: {m.get('message', 'diverged')}**")
        parts += [f"## Paper case B (0.96 m tank, depth 0.192 m, D = 5 mm, ω = 4.387 rad/s "
                  f"= 1.038 ω1), {settings}",
                  "",
                  f"dx = {1e3 * m['dx']:g} mm, {m['particles']} particles, adaptive dt "
                  f"({m['steps']} steps, mean dt = {m['sim_time'] / max(m['steps'], 1):.3g} s); "
                  f"{m['sim_time']:.2f} s of {fmt(m.get('duration', 15.0))} s simulated, {stop}; "
                  f"{m['wall_s']:.1f} s wall (CPU {fmt(m.get('cpu_s'), '.1f')} s, "
                  f"{fmt(m.get('threads'))} thread(s); {m['wall_per_sim_s']:.1f} s wall per simulated s).",
                  "",
                  "amp = max|·| over the window; crest / trough ratio = max / min of SPH over "
                  "those of linear theory; height ratio = (max − min) SPH / linear. F wave = "
                  "slosh_Fx + m_liq s'' (the force less the rigid inertia of the whole liquid: "
                  "what the waves add).",
                  ""]
        hdr = ["signal", "window (s)", "amp SPH", "amp linear", "amp ratio", "crest ratio",
               "trough ratio", "height ratio", "corr", "max err", "max err / amp lin",
               "rms err / amp lin"]
        rows = []
        for sig, scale in (("eta_left", 1e3), ("fx", 1.0), ("fxwave", 1.0)):
            label = {"eta_left": "η left (mm)", "fx": "slosh_Fx (N/m)", "fxwave": "F wave (N/m)"}[sig]
            for win, (a, b) in B_WINDOWS.items():
                k = f"{sig}_{win}"
                if f"{k}_corr" not in m:
                    continue
                end_t = m.get(f"win_{win}_end", b)
                span = f"{a:g}–{end_t:.3g}" if end_t < b - 1e-6 else f"{a:g}–{b:g}"
                rows.append([label, span, fmt(scale * m[f"{k}_amp_sph"], ".3g"),
                             fmt(scale * m[f"{k}_amp_lin"], ".3g"), fmt(m[f"{k}_amp_ratio"], ".3f"),
                             fmt(m.get(f"{k}_crest_ratio"), ".3f"), fmt(m.get(f"{k}_trough_ratio"), ".3f"),
                             fmt(m.get(f"{k}_height_ratio"), ".3f"),
                             fmt(m[f"{k}_corr"], ".3f"), fmt(scale * m[f"{k}_maxerr"], ".3g"),
                             fmt(m[f"{k}_maxerr_rel"], ".1%"), fmt(m[f"{k}_rms_rel"], ".1%")])
        parts += [table(hdr, rows), ""]
    return "\n".join(parts)


def write_csv(path: Path, runs: list[dict]) -> None:
    with open(path, "w", newline="") as f:
        wr = csv.writer(f)
        wr.writerow(["case", "dx", "quantity", "value"])
        for m in runs:
            for k, v in m.items():
                if k in ("case", "dx"):
                    continue
                wr.writerow([m["case"], m["dx"], k, v])


def read_csv(path: Path) -> dict:
    """Runs written by :func:`write_csv`, keyed by (case, dx)."""
    runs: dict = {}
    if not path.exists():
        return runs
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            key = (row["case"], float(row["dx"]))
            m = runs.setdefault(key, {"case": row["case"], "dx": float(row["dx"])})
            v = row["value"]
            if v in ("True", "False"):
                m[row["quantity"]] = v == "True"
            else:
                try:
                    f_v = float(v)
                    m[row["quantity"]] = int(f_v) if row["quantity"] in ("particles", "steps", "threads") else f_v
                except ValueError:
                    m[row["quantity"]] = v
    return runs


def save_case_b(b_tables: list, out: Path) -> None:
    """Plot eta_left and slosh_Fx of the case-B runs against linear theory; CSV beside it."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 1, figsize=(11, 6.5), sharex=True)
    t_long, ref_long = None, None
    cols, names = [], []
    for label, scene, r, ref in b_tables:
        T = r.table
        stop = "" if r.success else f", stopped at {T['time'][-1]:.2f} s"
        name = f"SPH {label} (dx = {1e3 * scene.sph.dx:g} mm{stop})"
        axes[0].plot(T["time"], 1e3 * T["eta_left"], lw=0.9, label=name)
        axes[1].plot(T["time"], T["slosh_Fx"], lw=0.9, label=name)
        if t_long is None or T["time"][-1] > t_long[-1]:
            t_long, ref_long = T["time"], ref
        cols.append(r.table)
        names.append(label)
    axes[0].plot(t_long, 1e3 * ref_long.eta_left, "k--", lw=1.0, label="linear potential flow")
    axes[1].plot(t_long, ref_long.force_x, "k--", lw=1.0, label="linear potential flow")
    axes[0].set_ylabel("η at left wall (mm)")
    axes[1].set_ylabel("slosh_Fx (N/m)")
    axes[1].set_xlabel("time (s)")
    axes[0].set_title("Paper case B: D = 5 mm, ω = 4.387 rad/s (ω1 = 4.228 rad/s)")
    for ax in axes:
        ax.axvline(CASE_B_SPLIT, color="0.6", lw=0.8)
        ax.legend(loc="upper left", fontsize=8)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "case_b_eta_left.png", dpi=110)
    plt.close(fig)
    data = [t_long, ref_long.eta_left, ref_long.force_x]
    header = ["time", "eta_left_linear", "slosh_Fx_linear"]
    for label, T in zip(names, cols):
        for col in ("eta_left", "slosh_Fx"):
            v = np.full(t_long.shape, np.nan)
            v[:len(T)] = T[col]
            data.append(v)
            header.append(f"{col}_sph_{label}")
    np.savetxt(out / "case_b_timeseries.csv", np.column_stack(data), delimiter=",", fmt="%.6g",
               header=",".join(header), comments="")


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true",
                    help="only the cheap points: case A at 50 and 25 mm, case B over 5 s")
    ap.add_argument("--no-fine", action="store_true", help="skip case A at 12.5 mm (the costliest run)")
    ap.add_argument("--only", choices=("A", "B"), help="run only case A or only case B")
    ap.add_argument("--dx", type=float, action="append",
                    help="case A spacings to run (m; repeatable), default 0.05 0.025 0.0125")
    ap.add_argument("--threads", type=int, default=None,
                    help="numba threads (1 = the serial pair loops; default all cores)")
    ap.add_argument("--reuse", action="store_true",
                    help="keep the points already in the results CSV, run only the missing ones")
    ap.add_argument("--out", type=Path, default=RESULTS, help="results folder")
    args = ap.parse_args(argv)
    if args.threads:
        numba.set_num_threads(args.threads)
    args.out.mkdir(parents=True, exist_ok=True)
    a_dx = CASE_A_DX[:2] if (args.quick or args.no_fine) else CASE_A_DX
    if args.dx:
        a_dx = tuple(sorted(args.dx, reverse=True))
    b_duration = CASE_B_SPLIT if args.quick else None
    suffix = "_quick" if args.quick else ("_" + args.only if args.only else "")
    md_path = args.out / f"validate_core{suffix}.md"
    csv_path = args.out / f"validate_core{suffix}.csv"

    a_runs: list[dict] = []
    b_runs: list[dict] = []
    b_tables: list = []
    old = read_csv(csv_path) if args.reuse else {}

    def flush():
        md = render(a_runs, b_runs, argv)
        md_path.write_text(md + "\n")
        write_csv(csv_path, a_runs + b_runs)
        return md

    # cheapest first; the 12.5 mm case A (about 14 min on 2 cores) last
    b_presets = ("paper",) if args.quick else ("paper", "clean")
    plan = ([("A", dx) for dx in a_dx[:2]] + [("B-" + p, CASE_B_DX) for p in b_presets]
            + [("A", dx) for dx in a_dx[2:]])
    if args.only:
        plan = [item for item in plan if item[0][0] == args.only]
    todo = [(c, dx) for c, dx in plan
            if ("paper-a" if c == "A" else "paper-b/" + c[2:], dx) not in old]
    if todo:
        print("compiling / loading the kernels ...", flush=True)
        warm_up()
    for case, dx in plan:
        key = ("paper-a" if case == "A" else "paper-b/" + case[2:], dx)
        if key in old:
            print(f"case {case}, dx = {dx} m: kept from {csv_path.name}", flush=True)
            if case == "A":
                a_runs.append(old[key])
                a_runs.sort(key=lambda m: -m["dx"])
            else:
                b_runs.append(old[key])
            continue
        if case == "A":
            dt = PAPER_DT_A * dx / PAPER_DX_A
            print(f"case A, dx = {dx} m, dt = {dt:g} s ...", flush=True)
            scene, r, ref, info = run("paper-a", dx, dt=dt)
            a_runs.append(case_a_metrics(scene, r, ref, info))
            a_runs.sort(key=lambda m: -m["dx"])
        else:
            preset = case[2:]
            print(f"case B ({preset} preset), dx = {dx} m, {b_duration or 15} s ...", flush=True)
            sph = {} if preset == "paper" else {"preset": preset}
            scene, r, ref, info = run("paper-b", dx, duration=b_duration, label=key[0], **sph)
            b_runs.append(case_b_metrics(scene, r, ref, info))
            b_tables.append((preset, scene, r, ref))
            if not args.quick:
                save_case_b(b_tables, args.out)
        print(f"  done in {info['wall_s']:.1f} s ({info['steps']} steps, "
              f"{info['us_per_particle_step']:.2f} us per particle-step overall)", flush=True)
        flush()
    print()
    print(flush())
    print(f"\nwritten: {md_path}, {csv_path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
