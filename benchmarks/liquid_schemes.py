"""The liquid's schemes side by side on what a default must do (docs/liquid.md).

Candidates (``[sph]`` settings, nothing else per scene; dx is the run's):

- ``paper``: the paper's settings (Gaussian, h = 1.3 dx, XSPH 0.3, inviscid);
- ``clean``: today's clean preset (Wendland C2, h = 1.5 dx, AV 0.01, standard delta 0.1);
- ``delta-sph``: Wendland C2, h = 1.5 dx, renormalised density diffusion 0.1, no AV;
- ``delta-sph-field``: the same with the conservative wall field;
- ``delta-plus``: ``delta-sph`` with Sun et al. (2017)'s shifting;
- ``riemann``: Wendland C2, h = 1.5 dx, Zhang-Hu-Adams Riemann terms, limiter 3;
- ``delta-sph-gaussian``: the renormalised diffusion with the Gaussian at h = 1.15 dx;
- ``robust``: the ``delta-sph`` preset (slosh_fmu.scene.PRESETS);
- ``robust-av``: ``robust`` with Monaghan's artificial viscosity 0.01;
- ``riemann-delta``: ``riemann`` with the (standard, hydrostatic) density diffusion 0.1;
- ``robust-cfl0.3``, ``robust-cfl0.4``: ``robust`` with a longer step (CFL 0.3, 0.4 against
  0.2; theory.md eq. (39));
- ``robust-c0x2``: ``robust`` at twice the still tank's automatic sound speed (20 sqrt(g d)).

Parts:

- ``rest``: tank B at rest, 60 s, dx = 12 mm: the largest mass-weighted rms speed over
  sqrt(g d) at every 0.1 s sample, particles lost, the volume sum m/rho's drift;
- ``decay``: 60 s of free decay of mode 1 (5 mm, linear theory's velocity field) at
  12 mm: frequency (fit and zero crossings) against linear theory, damping ratio;
- ``violent`` (and ``violent_height``, with c0 = 10 sqrt(2 g H) in place of the automatic
  rule): paper-b (15 s), paper-c-500N-100kg (10 s, monolithic), a shallow tank
  (d = 0.06 m, H = 0.5 m) swayed at its omega_1 with D = 0.02 m (bores; 10 s, 6 mm), a
  70 % fill (d = 0.35 m, H = 0.5 m) swayed at its omega_1 with D = 0.03 m (lid impacts;
  10 s, 12 mm): whether the run reaches its end, the largest density error and Mach number;
- ``cost``: CPU time per particle-step (one thread) of one whole step on the same moving
  state, the schemes interleaved, medians, ratio to ``clean``.

Writes benchmarks/results/liquid_schemes.md, liquid_schemes_*.csv, liquid_schemes_*.png.

    python benchmarks/liquid_schemes.py [--parts rest,decay,violent,cost]
        [--schemes clean,delta-sph,...] [--duration 60] [--dx 0.012] [--quick]
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import math
import time
import warnings
from pathlib import Path

import numpy as np
from liquid_common import (
    OMEGA1,
    SQRT_GD,
    compressible_omega1,
    fit_decay,
    lost_particles,
    make_solver,
    modal_amplitude,
    rms_speed,
    run_series,
    save_rms_plot,
    start_mode,
    windowed_decay,
)
from tqdm import tqdm

from slosh_fmu.errors import SoundSpeedWarning
from slosh_fmu.mechanics.frame import Kinematics
from slosh_fmu.scene import SPHSettings, load_scene
from slosh_fmu.theory.linear import natural_frequencies

CANDIDATES = {
    "paper": {"preset": "paper"},
    "clean": {"preset": "clean"},
    "delta-sph": {"preset": "clean", "scheme": "delta-sph", "artificial_viscosity": 0.0},
    "delta-sph-field": {"preset": "clean", "scheme": "delta-sph", "artificial_viscosity": 0.0,
                         "wall_pressure": "field"},
    "delta-plus": {"preset": "clean", "scheme": "delta-plus", "artificial_viscosity": 0.0},
    "riemann": {"preset": "clean", "scheme": "riemann", "artificial_viscosity": 0.0,
                "delta_sph": 0.0},
    "delta-sph-gaussian": {"preset": "clean", "scheme": "delta-sph", "artificial_viscosity": 0.0,
                            "kernel": "gaussian", "h_over_dx": 1.15},
    "robust": {"preset": "robust"},
    "robust-av": {"preset": "robust", "artificial_viscosity": 0.01},
    "riemann-delta": {"preset": "clean", "scheme": "riemann", "artificial_viscosity": 0.0},
    "robust-cfl0.3": {"preset": "robust", "cfl": 0.3},
    "robust-cfl0.4": {"preset": "robust", "cfl": 0.4},
    "robust-c0x2": {"preset": "robust", "sound_speed": 20.0 * SQRT_GD},
}


def _write_csv(path, header, rows):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows(rows)


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def part_rest(out, names, dx, duration):
    rows, lines, curves = [], [], {}
    bar = tqdm(total=duration * len(names), desc="rest", unit="s sim")
    for name in names:
        s = make_solver(dx, CANDIDATES[name])
        n0 = s.state.n
        v0 = s.volume()
        t, r, msg, cpu = run_series(
            s, duration, 0.1,
            lambda s: (rms_speed(s) / SQRT_GD, s.volume() / v0 - 1.0, lost_particles(s, n0),
                       s.density_error_max()), bar)
        curves[name] = (t, r[:, 0])
        rows.append([name, dx, float(t[-1]), float(np.max(r[:, 0])), float(np.max(np.abs(r[:, 1]))),
                     int(np.max(r[:, 2])), float(np.max(r[:, 3])), cpu, msg[:80]])
        ok = np.max(r[:, 0]) <= 1e-3 and np.max(r[:, 2]) == 0 and np.max(np.abs(r[:, 1])) <= 1e-3 \
            and t[-1] >= duration - 1e-6
        lines.append(f"| {name} | {t[-1]:g} | {np.max(r[:, 0]):.2e} | {t[int(np.argmax(r[:, 0]))]:.1f} | "
                     f"{np.max(np.abs(r[:, 1])):.1e} | {int(np.max(r[:, 2]))} | {np.max(r[:, 3]):.4f} | "
                     f"{'yes' if ok else 'no'} | {msg[:50]} |")
    bar.close()
    _write_csv(out / f"liquid_schemes_rest{TAG}.csv",
               ["scheme", "dx_m", "t_end_s", "max_rms_over_sqrt_gd", "max_volume_drift",
                "particles_lost", "max_density_error", "cpu_s", "outcome"], rows)
    save_rms_plot(out / f"liquid_schemes_rest{TAG}.png", curves,
                  f"tank B at rest, dx = {dx * 1000:g} mm")
    return ["## At rest", "",
            f"Tank B at rest, {duration:g} s, dx = {dx * 1000:g} mm, samples every 0.1 s. Criterion: "
            "rms speed at most 0.1 % of sqrt(g d) = 1.37 mm/s at every sample, no particle lost, "
            f"volume (sum m/rho) within 1e-3. Plot: `liquid_schemes_rest{TAG}.png`.", "",
            "| scheme | simulated (s) | max rms / sqrt(g d) | at t (s) | max volume drift | "
            "particles lost | max density error | meets the criterion | outcome |",
            "|---|---|---|---|---|---|---|---|---|", *lines, ""]


def part_decay(out, names, dx, duration):
    rows, lines, curves = [], [], {}
    bar = tqdm(total=duration * len(names), desc="decay", unit="s sim")
    for name in names:
        s = make_solver(dx, CANDIDATES[name])
        start_mode(s, 0.005)
        t, q, msg, cpu = run_series(s, duration, 0.01, modal_amplitude, bar)
        (a, zeta, w, p), w_zc = fit_decay(t, q)
        w_c = compressible_omega1(s.cfg.c0)
        curves[name] = (t, q)
        ok = abs(w / OMEGA1 - 1) <= 5e-3 and zeta <= 2e-3 and t[-1] >= duration - 1e-6
        rows.append([name, dx, float(t[-1]), zeta, w / OMEGA1 - 1, w_zc / OMEGA1 - 1,
                     w_c / OMEGA1 - 1, cpu, msg[:80]])
        lines.append(f"| {name} | {t[-1]:g} | {100 * (w / OMEGA1 - 1):+.2f} | "
                     f"{100 * (w_zc / OMEGA1 - 1):+.2f} | {100 * zeta:.3f} | "
                     f"{'yes' if ok else 'no'} | {msg[:50]} |")
    bar.close()
    windows, wlines = [], []
    for name, (t, q) in curves.items():
        for a, b, zeta, w in windowed_decay(t, q, 10.0):
            windows.append([name, dx, a, b, zeta, w / OMEGA1 - 1])
            wlines.append(f"| {name} | {a:g}-{b:g} | {100 * zeta:.3f} | {100 * (w / OMEGA1 - 1):+.2f} |")
    _write_csv(out / f"liquid_schemes_decay_windows{TAG}.csv",
               ["scheme", "dx_m", "t_start_s", "t_end_s", "damping_ratio", "freq_error_fit"], windows)
    _write_csv(out / f"liquid_schemes_decay{TAG}.csv",
               ["scheme", "dx_m", "t_end_s", "damping_ratio", "freq_error_fit",
                "freq_error_zero_crossings", "compressible_theory_freq_error", "cpu_s", "outcome"], rows)
    np.savetxt(out / f"liquid_schemes_decay_series{TAG}.csv",
               np.column_stack([curves[names[0]][0]] + [np.interp(curves[names[0]][0], *curves[n])
                                                         for n in names]),
               delimiter=",", header="time_s," + ",".join(f"modal_amplitude_m_s[{n}]" for n in names),
               comments="", fmt="%.6g")
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7, 4.3))
    for name, (t, q) in curves.items():
        # the envelope: running max of |q| over one period
        per = 2 * math.pi / OMEGA1
        k = max(int(per / 0.01), 1)
        env = np.array([np.max(np.abs(q[max(0, i - k):i + 1])) for i in range(len(q))])
        ax.plot(t, env / 0.005 / OMEGA1, label=name, lw=1)
    ax.plot(t, np.exp(-0.002 * OMEGA1 * t), "k--", lw=0.8, label="damping ratio 0.2 %")
    ax.plot(t, np.exp(-0.0008 * OMEGA1 * t), "k:", lw=0.8, label="water's boundary layers, 0.08 %")
    ax.set_xlabel("time t (s)")
    ax.set_ylabel("mode-1 amplitude / initial (-)")
    ax.set_title(f"free decay of mode 1, tank B, dx = {dx * 1000:g} mm, 5 mm")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / f"liquid_schemes_decay{TAG}.png", dpi=120)
    plt.close(fig)
    c0 = make_solver(dx, CANDIDATES[names[0]]).cfg.c0
    return ["## Free decay of mode 1", "",
            f"5 mm of mode 1, {duration:g} s, dx = {dx * 1000:g} mm; the modal amplitude fitted by "
            "A exp(-zeta omega t) sin(omega t + p) over the whole run. Linear theory: omega_1 = "
            f"{OMEGA1:.4f} rad/s (a liquid of sound speed c0 = {c0:.1f} m/s: "
            f"{100 * (compressible_omega1(c0) / OMEGA1 - 1):+.2f} %). Criterion: frequency within "
            f"0.5 %, damping ratio at most 0.2 %. Plot: `liquid_schemes_decay{TAG}.png` (envelopes).", "",
            "| scheme | simulated (s) | frequency error, fit (%) | frequency error, zero crossings (%) | "
            "damping ratio (%) | meets the criterion | outcome |",
            "|---|---|---|---|---|---|---|", *lines, "",
            "The same fit over 10 s windows (each window's own amplitude and phase): how the "
            "damping and the frequency change as the run goes "
            f"(`liquid_schemes_decay_windows{TAG}.csv`).", "",
            "| scheme | window (s) | damping ratio (%) | frequency error (%) |",
            "|---|---|---|---|", *wlines, ""]


def _violent_scenes():
    """(label, scene, runner, dx) of the violent runs; the scene's [sph] is replaced."""
    from slosh_fmu.simulation.monolithic import simulate_coupled
    from slosh_fmu.simulation.prescribed import simulate
    out = []
    b = load_scene("paper-b")
    out.append(("paper-b, 15 s", b, simulate, 0.012))
    c30 = load_scene("paper-c-30N-1000kg")
    out.append(("paper-c-30N-1000kg, 10 s", c30, simulate_coupled, 0.012))
    c = load_scene("paper-c-500N-100kg")
    out.append(("paper-c-500N-100kg, 10 s", c, simulate_coupled, 0.012))
    shallow = b.replace(tank={"height": 0.5}, liquid={"fill_depth": 0.06},
                        motion={"kind": "sway-sine", "amplitude": 0.02,
                                "omega": float(natural_frequencies(0.96, 0.06, 9.81, 1)[0])})
    shallow = dataclasses.replace(shallow, name="shallow", duration=10.0)
    out.append(("shallow d = 0.06 m, H = 0.5 m, swayed at omega_1, D = 0.02 m, 10 s", shallow,
                simulate, 0.006))
    lid = b.replace(tank={"height": 0.5}, liquid={"fill_depth": 0.35},
                    motion={"kind": "sway-sine", "amplitude": 0.03,
                            "omega": float(natural_frequencies(0.96, 0.35, 9.81, 1)[0])})
    lid = dataclasses.replace(lid, name="lid", duration=10.0)
    out.append(("70 % fill (H = 0.5 m) swayed at omega_1, D = 0.03 m (lid), 10 s", lid, simulate,
                0.012))
    return out


def part_violent(out, names, quick, c0_rule="auto", coarse=1.0, only=None):
    rows, lines = [], []
    scenes = _violent_scenes()
    for label, scene, runner, dx in scenes:
        if only and not any(o in label for o in only):
            continue
        dx *= 2 if quick else coarse
        # c0: the automatic rule, or 10 sqrt(2 g H) (the speed of a fall over the tank's height)
        extra = {} if c0_rule == "auto" else {
            "sound_speed": 10.0 * math.sqrt(2.0 * scene.liquid.gravity * scene.tank.height)}
        for name in names:
            sph = SPHSettings.from_dict({"dx": dx, **CANDIDATES[name], **extra})
            sc = dataclasses.replace(scene, sph=sph)
            dur = min(sc.duration, 3.0) if quick else sc.duration
            cpu0 = time.process_time()
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always", SoundSpeedWarning)
                r = runner(sc, duration=dur, progress=True)
            watch = "warned" if any(issubclass(w.category, SoundSpeedWarning) for w in caught) \
                else "quiet"
            cpu = time.process_time() - cpu0
            cfg = r.extra.get("config")
            c0 = cfg.c0 if cfg is not None else float("nan")
            solver = r.extra.get("solver")
            solver = getattr(solver, "liquid", solver)
            mach = solver.max_speed_seen / c0 if solver is not None else float("nan")
            t_end = float(r.table["time"][-1])
            dens = float(np.max(r.table["density_error_max"]))
            ok = r.success and t_end >= dur - 1e-6
            rows.append([label, name, dx, dur, t_end, ok, dens, mach, watch, c0, cpu,
                         r.message[:100]])
            lines.append(f"| {label} | {dx * 1000:g} | {name} | {t_end:.2f} / {dur:g} | "
                         f"{'yes' if ok else '**no**'} | {dens:.3f} | {mach:.3f} | {watch} | "
                         f"{c0:.1f} | {cpu:.0f} | {r.message[:70]} |")
    tag = "" if c0_rule == "auto" else f"_{c0_rule}"
    if coarse != 1.0:
        tag += "_coarse"
    tag += TAG
    _write_csv(out / f"liquid_schemes_violent{tag}.csv",
               ["scene", "scheme", "dx_m", "duration_s", "t_end_s", "survived", "max_density_error",
                "max_mach", "mach_watch", "c0_m_s", "cpu_s", "outcome"], rows)
    rule = ("automatic c0, theory.md eqs. (10), (78): 10 max(|v_C|, sqrt(g d), sqrt(a L), "
            "sqrt(2 g H) when the tank moves)" if c0_rule == "auto" else
            "c0 = 10 sqrt(2 g H), H the tank's height")
    return [f"## Violent scenes ({'automatic c0' if c0_rule == 'auto' else 'c0 = 10 sqrt(2 g H)'}"
            f"{', dx x %g' % coarse if coarse != 1.0 else ''})", "",
            f"The scene's own `[sph]` is replaced by the candidate's settings ({rule}). Survived: "
            "the run reaches its end without a failed health check (density error 20 %, particles "
            "outside, time-step collapse). Max Mach: the largest relative speed over c0; Mach "
            "watch: whether it warned (Mach 0.15 or half the density limit).", "",
            "| scene | dx (mm) | scheme | simulated (s) | survived | max density error | max Mach | "
            "Mach watch | c0 (m/s) | CPU (s) | outcome |",
            "|---|---|---|---|---|---|---|---|---|---|---|", *lines, ""]


def part_cost(out, names, dx, repeats):
    solvers = {}
    for name in names:
        s = make_solver(dx, CANDIDATES[name])
        start_mode(s, 0.005)
        for _ in range(20):   # warm-up (compilation, caches)
            s.step(s.stable_dt(), Kinematics())
        solvers[name] = s
    times = {n: [] for n in names}
    steps = 50
    for _ in tqdm(range(repeats), desc="cost"):
        for name, s in solvers.items():
            dt = 1e-4
            t0 = time.process_time()
            for _ in range(steps):
                s.step(dt, Kinematics())
            times[name].append((time.process_time() - t0) / steps / s.state.n * 1e6)
    ref = float(np.median(times["clean"])) if "clean" in times else float("nan")
    rows, lines = [], []
    for name in names:
        med = float(np.median(times[name]))
        rows.append([name, dx, solvers[name].state.n, med, float(np.min(times[name])), med / ref])
        lines.append(f"| {name} | {med:.3f} | {np.min(times[name]):.3f} | {med / ref:.2f} |")
    _write_csv(out / "liquid_schemes_cost.csv",
               ["scheme", "dx_m", "particles", "median_us_per_particle_step", "min_us", "ratio_to_clean"],
               rows)
    return ["## Cost", "",
            f"One whole step (`SPHSolver.step`, dt = 1e-4 s) on tank B's moving liquid at dx = "
            f"{dx * 1000:g} mm ({solvers[names[0]].state.n} particles), one thread, CPU time "
            f"(`time.process_time`), {repeats} repeats of {steps} steps with the schemes interleaved "
            "in one process; median (best) and the median's ratio to `clean`. Target: at most "
            "1.25 x `clean`.", "",
            "| scheme | µs per particle-step, median | best | ratio to clean |",
            "|---|---|---|---|", *lines, ""]


PARTS = ("rest", "decay", "violent", "violent_height", "cost")
#: appended to the names of the files a run writes (--tag)
TAG = ""


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--parts", default=",".join(PARTS))
    ap.add_argument("--schemes", default=",".join(n for n in CANDIDATES if n != "paper"))
    ap.add_argument("--violent-schemes", default="clean,delta-sph,riemann,robust")
    ap.add_argument("--duration", type=float, default=60.0)
    ap.add_argument("--dx", type=float, default=0.012)
    ap.add_argument("--repeats", type=int, default=9)
    ap.add_argument("--quick", action="store_true", help="6 s at 24 mm (a smoke test)")
    ap.add_argument("--coarse", type=float, default=1.0,
                    help="violent scenes: dx times this factor, full durations (ranking runs)")
    ap.add_argument("--only", default="", help="violent scenes whose label contains one of "
                    "these comma-separated words")
    ap.add_argument("--tag", default="", help="appended to the names of the files written "
                    "(e.g. _24mm)")
    ap.add_argument("--out", default=str(Path(__file__).resolve().parent / "results"))
    args = ap.parse_args(argv)
    global TAG
    TAG = args.tag
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    names = [n.strip() for n in args.schemes.split(",") if n.strip()]
    vnames = [n.strip() for n in args.violent_schemes.split(",") if n.strip()]
    for n in names + vnames:
        if n not in CANDIDATES:
            raise SystemExit(f"--schemes: {n!r} is unknown; valid names are {', '.join(CANDIDATES)}")
    dx, duration = (0.024, 6.0) if args.quick else (args.dx, args.duration)
    for p in [p.strip() for p in args.parts.split(",") if p.strip()]:
        if p == "rest":
            text = part_rest(out, names, dx, duration)
        elif p == "decay":
            text = part_decay(out, names, dx, duration)
        elif p in ("violent", "violent_height"):
            only = [o for o in args.only.split(",") if o]
            text = part_violent(out, vnames, args.quick, "auto" if p == "violent" else "height",
                                args.coarse, only)
            if args.coarse != 1.0:
                p += "_coarse"
        elif p == "cost":
            text = part_cost(out, [n for n in names if n != "paper"] if "clean" in names else
                             ["clean"] + names, dx, 3 if args.quick else args.repeats)
        else:
            raise SystemExit(f"--parts: {p!r} is unknown; valid parts are {', '.join(PARTS)}")
        (out / f"liquid_schemes_{p}{TAG}.md").write_text("\n".join(text) + "\n")
    merged = ["# The liquid's schemes compared (tank B and violent scenes)", "",
              "`python benchmarks/liquid_schemes.py`: one thread, the shared 2-core machine. "
              "The candidates' settings are listed in the script's text; `robust` is the preset "
              "chosen from these tables (docs/liquid.md).", ""]
    for p in ("rest_24mm", "decay_24mm", "rest", "decay", "violent_coarse", "violent",
              "violent_height", "cost"):
        f = out / f"liquid_schemes_{p}.md"
        if f.exists():
            merged += f.read_text().splitlines() + [""]
    (out / "liquid_schemes.md").write_text("\n".join(merged) + "\n")
    print("\n".join(merged))


if __name__ == "__main__":
    main()
