"""Frequency response of a tuned liquid damper: the C Structure FMU carrying SloshTank.fmu.

The system of :func:`slosh_fmu.theory.tld.tank_b_damper`: tank B (L = 0.96 m, d = 0.192 m,
1 m wide: 184 kg of water, first sloshing mass m_1 = 132 kg at omega_1 = 4.228 rad/s) on a
5000 kg structure of stiffness m omega_1^2 and damping ratio 1 %. The structure's built-in
force F0 sin(W t) drives it from rest; each point runs the coupled system under the iqn-ils
master for a fixed time and measures the floor's steady amplitude over the last 5 forcing
periods (:func:`slosh_fmu.studies.tld.sweep_point`), as k |x| / F0. Liquids: ``sph``
(the slosh FMU's SPH at ``--dx``), ``linear`` (its modal liquid), ``frozen`` (its rigid
liquid) and ``none`` (the structure alone), at a small and a large F0. The points run as
a Dask sweep (:func:`slosh_fmu.studies.sweep.run_sweep`, one thread per worker).

Reference: linear theory of the structure with the liquid's mechanical model in closed
form (:mod:`slosh_fmu.theory.tld`, docs/tld.md), with the liquid undamped and with the
equivalent damper fitted to each SPH curve (its first mode's frequency and damping ratio:
:func:`~slosh_fmu.theory.tld.fit_damper`).

    python benchmarks/tld_sweep.py [--workers 2] [--dx 0.032] [--forces 2,100]
        [--liquids sph,linear,frozen,none] [--preset NAME] [--sph KEY=VALUE ...] [--resume]
        [--report-only]

writes ``benchmarks/results/tld_sweep.csv`` (one row per point), ``tld_sweep.md``,
``tld_sweep.png`` and ``tld_sweep_series.png`` (the SPH runs' highest responses over time);
the runs' time series go to ``out/tld_sweep_series/`` (CSV).
``--sph`` passes slosh FMU settings to the SPH runs (``--sph artificial_viscosity=0.02``);
the report lists the SPH settings the figures used.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from fmpy import read_model_description  # noqa: E402

from slosh_fmu.cosim.run import ensure_fmu  # noqa: E402
from slosh_fmu.fmi.tld import SLOSH_PARAMETERS, preset_parameters  # noqa: E402
from slosh_fmu.studies import tld as study  # noqa: E402
from slosh_fmu.studies.sweep import read_rows, run_sweep  # noqa: E402
from slosh_fmu.theory import tld  # noqa: E402

RESULTS = ROOT / "benchmarks" / "results"
SERIES = ROOT / "out" / "tld_sweep_series"
SYSTEM = tld.tank_b_damper()
#: Forcing frequencies (rad/s): around the two peaks of the tuned damper (3.89 and 4.57
#: rad/s in linear theory), the frozen liquid's (4.15) and the structure's (4.23) resonance.
OMEGAS = (3.50, 3.70, 3.80, 3.85, 3.88, 3.91, 3.95, 4.05, 4.15, 4.228, 4.35, 4.45, 4.52,
          4.56, 4.59, 4.63, 4.75, 5.00)
#: Simulated seconds by (liquid, large amplitude?): long enough for the start-up transient
#: to decay below ~1 % near the peaks (linear liquid: modes damped ~0.5 %; SPH at small
#: amplitude ~1 %, at large amplitude more).
DURATIONS = {("sph", False): 120.0, ("sph", True): 80.0, ("linear", False): 300.0,
             ("linear", True): 300.0, ("frozen", False): 150.0, ("frozen", True): 150.0,
             ("none", False): 400.0, ("none", True): 400.0}
#: More forcing frequencies for the SPH liquid at the large amplitude, where its peaks bend
#: towards higher frequencies (a hardening liquid) and drop steeply past their tops.
OMEGAS_LARGE_SPH = (3.98, 4.00, 4.02, 4.67, 4.70)
CYCLES = 5
#: N: from this amplitude on a point runs with the large-amplitude durations and extra
#: frequencies.
LARGE_FORCE = 50.0
#: The SPH settings the report lists (the slosh FMU's parameters that are not geometry).
GEOMETRY = {"tank_length", "tank_height", "fill_depth", "tank_width", "cm_x", "cm_y",
            "probe_x", "rho", "gravity", "fidelity", "n_modes", "max_accel", "max_retries",
            "num_threads", "auto_wall_fraction", "viscosity"}


def parse_sph(items) -> dict:
    out = {}
    for item in items or ():
        key, _, value = item.partition("=")
        if key not in SLOSH_PARAMETERS:
            raise SystemExit(f"--sph {item!r}: {key!r} is not a slosh FMU parameter")
        try:
            out[key] = float(value)
        except ValueError:
            out[key] = value
    return out


def make_points(args, sph: dict) -> list[dict]:
    forces = [float(f) for f in args.forces.split(",")]
    points = []
    for liquid in args.liquids.split(","):
        for force in forces:
            big = force >= LARGE_FORCE
            extra = OMEGAS_LARGE_SPH if big and liquid == "sph" and args.extra else ()
            for omega in sorted(set(args.omegas) | set(extra)):
                points.append(dict(study.system_point(SYSTEM), liquid=liquid, force=force,
                                   omega=omega, duration=DURATIONS[liquid, big] * args.duration_scale,
                                   cycles=CYCLES, dx=args.dx if liquid == "sph" else "",
                                   sph=json.dumps(sph) if liquid == "sph" and sph else "",
                                   fmu_dir=str(Path(args.out).resolve()),
                                   series_dir=str(SERIES), series_every=5))
    # the dearest first, so that the workers finish together
    cost = {"sph": 10.0, "linear": 1.0, "frozen": 0.5, "none": 0.01}
    points.sort(key=lambda p: -cost[p["liquid"]] * p["duration"] * (1 + p["force"] / 50))
    for i, p in enumerate(points):
        p["point_id"] = i
    return points


def key(p) -> tuple:
    return (p["liquid"], float(p["force"]), round(float(p["omega"]), 6))


def drop_done(points, csv: Path) -> list[dict]:
    """The points whose (liquid, F0, W) the CSV has no successful row for, numbered on
    from its largest point_id (so that a resumed sweep may add frequencies)."""
    if not csv.is_file():
        return points
    rows = read_rows(csv)
    done = {key(r) for r in rows if r.get("status") == "ok"}
    first = 1 + max((int(r["point_id"]) for r in rows), default=-1)
    todo = [p for p in points if key(p) not in done]
    for i, p in enumerate(todo):
        p["point_id"] = first + i
    return todo


# --------------------------------------------------------------------------------------
# report
# --------------------------------------------------------------------------------------
def series(rows, liquid, force):
    sel = sorted((r for r in rows if r["liquid"] == liquid and float(r["force"]) == force
                  and r.get("status") == "ok" and r.get("amplification") is not None
                  and math.isfinite(float(r["amplification"]))), key=lambda r: float(r["omega"]))
    return (np.array([float(r["omega"]) for r in sel]), np.array([float(r["amplification"]) for r in sel]),
            sel)


def raw_peaks(omegas, amps, split):
    """The largest measured amplification below and above ``split`` (rad/s)."""
    out = []
    for mask in (omegas < split, omegas > split):
        if mask.any():
            i = int(np.argmax(np.where(mask, amps, -np.inf)))
            out.append(tld.Peak(float(omegas[i]), float(amps[i])))
    return out


def two_peaks(system):
    ps = tld.peaks(system, omega_range=(3.3, 5.2))
    return sorted(ps, key=lambda p: -p.height)[:2] if len(ps) > 2 else ps


def sph_settings(fmu: Path, sph: dict, dx) -> str:
    md = read_model_description(str(fmu))
    values = {v.name: v.start for v in md.modelVariables if v.causality == "parameter"
              and v.name not in GEOMETRY}
    values.update({k: str(v) for k, v in sph.items()})
    if dx:
        values["dx"] = str(dx)
    return ", ".join(f"{k} = {v}" for k, v in values.items())


def theory_as_measured(point):
    """Linear theory's from-rest response (T4) measured as the run was (same duration and
    cycles): the estimator's transient bias, separate from the FMUs' error."""
    liquid = "linear" if point["liquid"] == "sph" else point["liquid"]
    duration, omega = float(point["duration"]), float(point["omega"])
    h = study.STEPS[point["liquid"]]
    t = h * np.arange(int(round(duration / h)) + 1)
    x = tld.forced_response(SYSTEM, t, float(point["force"]), omega, liquid)
    amp, _ = tld.steady_amplitude(t, x, omega, int(point["cycles"]))
    return SYSTEM.stiffness * amp / float(point["force"])


def add_crests(rows) -> None:
    """eta_crest and eta_trough of the points run before the sweep recorded them, from
    their time series (the last CYCLES periods), where kept."""
    for r in rows:
        if r.get("eta_crest") not in (None, "") or r["liquid"] in ("none",):
            continue
        r["eta_crest"] = r["eta_trough"] = math.nan
        path = Path(str(r.get("series_dir") or ""), f"point_{int(r['point_id']):03d}.csv")
        if r.get("status") == "ok" and path.is_file():
            data = np.genfromtxt(path, delimiter=",", names=True)
            t = data["time"]
            last = t >= t[-1] - CYCLES * 2 * math.pi / float(r["omega"]) - 1e-9
            r["eta_crest"] = float(np.max(data["eta_left"][last]))
            r["eta_trough"] = float(np.min(data["eta_left"][last]))


def add_impedance(rows) -> None:
    """The liquid's action on the floor per point, from the floor's steady motion alone
    (:func:`slosh_fmu.theory.tld.motion_impedance`): zeta_e = C_e / (2 sqrt(k m)), the
    damping ratio the liquid adds to the structure, and the added mass m_e = -K_e / W^2."""
    for r in rows:
        r["zeta_e"] = r["added_mass"] = r["omega_d"] = r["zeta_d"] = math.nan
        if r["liquid"] == "none" or r.get("status") != "ok" or r.get("phase") is None:
            continue
        if not (math.isfinite(float(r["x_amp"])) and float(r["x_amp"]) > 0):
            continue
        omega = float(r["omega"])
        g = tld.motion_impedance(SYSTEM, omega, float(r["force"]), float(r["x_amp"]),
                                 float(r["phase"]))
        r["zeta_e"] = g.imag / omega / (2.0 * math.sqrt(SYSTEM.stiffness * SYSTEM.mass))
        r["added_mass"] = -g.real / omega**2
        r["omega_d"], r["zeta_d"] = tld.invert_damper(SYSTEM, omega, g)


def write_report(rows, args, sph: dict) -> None:
    add_impedance(rows)
    add_crests(rows)
    forces = sorted({float(r["force"]) for r in rows})
    w1 = float(SYSTEM.tank.omega[0])
    theory = {"linear": two_peaks(SYSTEM), "frozen": tld.peaks(SYSTEM, "frozen"),
              "none": tld.peaks(SYSTEM, "none")}
    none_peak = theory["none"][0].height
    fits, table1, table2 = {}, [], []
    for liquid in ("none", "frozen", "linear", "sph"):
        for force in forces:
            om, amp, sel = series(rows, liquid, force)
            if not sel:
                continue
            all_rows = [r for r in rows if r["liquid"] == liquid and float(r["force"]) == force]
            cpu = [float(r["cpu_s"]) for r in sel]
            sim = [float(r["simulated_s"]) for r in sel]
            fit = pk = None
            if liquid in ("linear", "sph") and len(om) >= 3:
                fit = tld.fit_damper(SYSTEM, om, amp)
                fits[liquid, force] = fit
                pk = two_peaks(SYSTEM.with_damper(fit.omega, fit.zeta))
            ref = theory["linear" if liquid == "sph" else liquid]
            raw = raw_peaks(om, amp, w1) if liquid in ("linear", "sph") else [
                tld.Peak(float(om[np.argmax(amp)]), float(np.max(amp)))]
            peak_max = max(p.height for p in (pk or raw))
            high = [r for r in sel if float(r["amplification"]) >= 0.5 * float(np.max(amp))]
            trans = max(abs(float(r["x_amp"]) / float(r["x_amp_before"]) - 1.0) for r in high)
            at_peaks = {round(float(r["omega"]), 6): r["zeta_e"] for r in sel}
            band = [at_peaks[round(p.omega, 6)] for p in sorted(raw, key=lambda p: p.omega)]
            band = band if all(math.isfinite(z) for z in band) else None
            table1.append(dict(liquid=liquid, force=force, n=f"{len(sel)}/{len(all_rows)}",
                               raw=raw, fit=fit, fit_peaks=pk, ref=ref, peak=peak_max,
                               reduction=none_peak / peak_max, zeta_eq=1.0 / (2.0 * peak_max),
                               cpu=statistics.median(cpu), cpu_rate=sum(cpu) / sum(sim),
                               transient=trans, zeta_e=band,
                               eta=max((float(r["eta_crest"]) for r in sel
                                        if r.get("eta_crest") is not None), default=math.nan)))
            if liquid in ("none", "frozen", "linear"):
                for r in sel:
                    closed = float(tld.amplification(SYSTEM, float(r["omega"]), liquid))
                    table2.append(dict(liquid=liquid, force=force, omega=float(r["omega"]),
                                       measured=float(r["amplification"]), closed=closed,
                                       as_measured=theory_as_measured(r)))
    md = _markdown(rows, args, sph, forces, table1, table2, theory, none_peak)
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / "tld_sweep.md").write_text(md)
    _plot(rows, forces, fits)
    _plot_series(rows, forces)


def _fmt_peaks(peaks):
    return " / ".join(f"{p.omega:.3f}: {p.height:.1f}" for p in sorted(peaks, key=lambda p: p.omega))


def _markdown(rows, args, sph, forces, table1, table2, theory, none_peak) -> str:
    fmu = Path(args.out) / "SloshTank.fmu"
    lines = ["# Tuned liquid damper: frequency response of the C Structure FMU with SloshTank.fmu", "",
             "Rerun: `python benchmarks/tld_sweep.py --workers 2` (every point); to redo the "
             "SPH points alone, delete their rows from tld_sweep.csv and run `python "
             "benchmarks/tld_sweep.py --liquids sph --resume`. This report: `python "
             "benchmarks/tld_sweep.py " + " ".join(args.argv) + "`.", "",
             f"Structure m = {SYSTEM.mass:g} kg, k = {SYSTEM.stiffness:.1f} N/m (alone: "
             f"{SYSTEM.natural_omega:.4f} rad/s), zeta = {SYSTEM.zeta:g}; tank B "
             f"({SYSTEM.tank_length:g} m x {SYSTEM.fill_depth:g} m, width {SYSTEM.tank_width:g} m): "
             f"m_liq = {SYSTEM.liquid_mass:.1f} kg, m_1 = {SYSTEM.modal_masses[0]:.1f} kg, "
             f"omega_1 = {SYSTEM.tank.omega[0]:.4f} rad/s, mass ratio mu = {SYSTEM.mass_ratio:.4f}, "
             f"tuning omega_1 / omega_s = {SYSTEM.tuning:.4f}. Force F0 sin(W t) from rest; "
             f"iqn-ils, H = {study.STEPS['sph']:g} s (sph), {study.STEPS['linear']:g} s "
             f"(linear, frozen, none); amplitude over the last {CYCLES} periods; amplification "
             "A = k |x| / F0.", "",
             f"SPH (dx = {args.dx:g} m): {sph_settings(fmu, sph, args.dx)}.", "",
             "Linear theory (closed form, liquid undamped): peaks (W rad/s: A) "
             f"{_fmt_peaks(theory['linear'])}; frozen liquid {_fmt_peaks(theory['frozen'])}; "
             f"structure alone {_fmt_peaks(theory['none'])}.", "",
             "## Peaks and the equivalent damper", "",
             "Measured peaks: the largest measured A below and above omega_1 (on the grid of "
             "forcing frequencies). Fitted: the peaks of linear theory with the equivalent "
             "damper (its first mode's frequency omega_d and damping ratio zeta_d fitted to "
             "the measured points, least squares on log A). Reduction: the structure alone's "
             f"peak ({none_peak:.1f}) over the system's highest (fitted where there is a fit). "
             "zeta_eq = 1 / (2 A_max): the damping ratio a bare structure would need for the "
             "same peak. zeta_e: the damping ratio the liquid adds to the structure (the "
             "forcing's work per cycle minus the structure's own damping's, from the floor's "
             "measured amplitude and phase), at the measured peaks (0 for an inviscid "
             "liquid). Transient (over the points with A at "
             "least half the largest): the largest change of the amplitude between the last "
             f"{CYCLES} periods and the {CYCLES} before (what is left of the start). CPU: "
             "median per point, and per simulated second.", "",
             "| liquid | F0 (N) | points | measured peaks (W: A) | fitted peaks (W: A) | "
             "omega_d (rad/s) | detuning | zeta_d | fit misfit | reduction | zeta_eq | zeta_e | "
             "highest crest at the wall (mm) | transient | CPU per point (s) | CPU per simulated s |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in table1:
        fit = r["fit"]
        lines.append(f"| {r['liquid']} | {r['force']:g} | {r['n']} | {_fmt_peaks(r['raw'])} | "
                     f"{_fmt_peaks(r['fit_peaks']) if r['fit_peaks'] else '—'} | "
                     f"{fit.omega:.4f} | {100 * fit.detuning:+.2f} % | {fit.zeta:.4f} | "
                     f"{100 * fit.misfit:.1f} % | " if fit else
                     f"| {r['liquid']} | {r['force']:g} | {r['n']} | {_fmt_peaks(r['raw'])} | — | — | — | — | — | ")
        ze = "—" if r["zeta_e"] is None else " / ".join(f"{z:.4f}" for z in r["zeta_e"])
        lines[-1] += (f"{r['reduction']:.2f} | {r['zeta_eq']:.4f} | {ze} | {1e3 * r['eta']:.1f} | "
                      f"{100 * r['transient']:.2f} % | {r['cpu']:.1f} | {r['cpu_rate']:.3f} |")
    lines += ["", "## SPH against linear theory", "",
              "Peak frequencies and heights of the SPH damper (fitted curve) against linear "
              "theory with the liquid undamped, and against linear theory with the damping "
              "ratio the fit found (the SPH's own damping, at linear theory's frequency).", "",
              "| F0 (N) | peak | SPH W (rad/s) | theory W | error | SPH A | theory A | error | "
              "theory A with zeta_d | error |", "|---|---|---|---|---|---|---|---|---|---|"]
    for r in table1:
        if r["liquid"] != "sph" or not r["fit_peaks"]:
            continue
        damped = two_peaks(SYSTEM.with_damper(zeta=r["fit"].zeta))
        for name, p, q, dq in zip(("lower", "upper"), sorted(r["fit_peaks"], key=lambda p: p.omega),
                                  sorted(theory["linear"], key=lambda p: p.omega),
                                  sorted(damped, key=lambda p: p.omega)):
            lines.append(f"| {r['force']:g} | {name} | {p.omega:.4f} | {q.omega:.4f} | "
                         f"{100 * (p.omega / q.omega - 1):+.2f} % | {p.height:.2f} | {q.height:.2f} | "
                         f"{100 * (p.height / q.height - 1):+.1f} % | {dq.height:.2f} | "
                         f"{100 * (p.height / dq.height - 1):+.1f} % |")
    if table2:
        worst = {}
        for r in table2:
            key = (r["liquid"], r["force"])
            err = abs(r["measured"] / r["closed"] - 1) if r["closed"] > 1.0 else 0.0
            bias = abs(r["as_measured"] / r["closed"] - 1) if r["closed"] > 1.0 else 0.0
            fmu_err = abs(r["measured"] / r["as_measured"] - 1) if r["as_measured"] > 1.0 else 0.0
            w = worst.setdefault(key, [0.0, 0.0, 0.0])
            w[0], w[1], w[2] = max(w[0], err), max(w[1], bias), max(w[2], fmu_err)
        lines += ["", "## The FMUs against the closed form", "",
                  "Largest relative difference over the points (where A > 1) between the "
                  "measured A and the closed-form steady state; the part that is the "
                  "estimator's (linear theory's own from-rest response measured the same way, "
                  "(T4)); the part that is the FMUs' (measured against that).", "",
                  "| liquid | F0 (N) | measured vs steady state | estimator (transient) | FMUs |",
                  "|---|---|---|---|---|"]
        for (liquid, force), (e, b, f) in worst.items():
            lines.append(f"| {liquid} | {force:g} | {e:.2e} | {b:.2e} | {f:.2e} |")
    lines += ["", "## The equivalent damper point by point", "",
              "At each point near a peak (A at least half the largest of its curve), the "
              "equivalent damper whose impedance at W is the one the floor's motion shows "
              "(`invert_damper`): the damper the structure feels at that frequency and "
              "amplitude; crest: the surface's highest elevation at the left wall (mm).", "",
              "| liquid | F0 (N) | W (rad/s) | A | omega_d / omega_1 - 1 | zeta_d | zeta_e | crest (mm) |",
              "|---|---|---|---|---|---|---|---|"]
    w1 = float(SYSTEM.tank.omega[0])
    for liquid in ("linear", "sph"):
        for force in forces:
            om, amp, sel = series(rows, liquid, force)
            for r in sel:
                if float(r["amplification"]) < 0.5 * float(np.max(amp)) or not math.isfinite(r["omega_d"]):
                    continue
                crest = r.get("eta_crest")
                crest = f"{1e3 * float(crest):.0f}" if crest is not None and math.isfinite(float(crest)) else "—"
                lines.append(f"| {liquid} | {force:g} | {float(r['omega']):.3f} | {float(r['amplification']):.2f} | "
                             f"{100 * (r['omega_d'] / w1 - 1):+.2f} % | {r['zeta_d']:.4f} | "
                             f"{r['zeta_e']:.4f} | {crest} |")
    lines += ["", "## Points", "", "A = k |x| / F0 at each forcing frequency; sph crest / "
              "trough: the surface's highest and lowest elevation at the left wall over the "
              "last periods (mm from the still level; the probe reads about -dx/2 at rest), "
              "by amplitude.", ""]
    cols = [(l, f) for l in ("none", "frozen", "linear", "sph") for f in forces
            if any(r["liquid"] == l and float(r["force"]) == f for r in rows)]
    lines.append("| W (rad/s) | " + " | ".join(f"{l} {f:g} N" for l, f in cols)
                 + " | sph crest / trough (mm) " * any(l == "sph" for l, _ in cols) + "|")
    lines.append("|---|" + "---|" * (len(cols) + any(l == "sph" for l, _ in cols)))
    by = {(r["liquid"], float(r["force"]), round(float(r["omega"]), 6)): r for r in rows}
    for w in sorted({round(float(r["omega"]), 6) for r in rows}):
        cells = []
        for l, f in cols:
            r = by.get((l, f, round(w, 6)))
            ok = r is not None and r.get("status") == "ok" and r.get("amplification") not in (None, "")
            cells.append(f"{float(r['amplification']):.2f}" if ok and math.isfinite(float(r["amplification"]))
                         else ("failed" if r is not None and r.get("status") != "ok" else "—"))
        if any(l == "sph" for l, _ in cols):
            etas = []
            for f in forces:
                r = by.get(("sph", f, round(w, 6)))
                if r is not None and r.get("eta_crest") is not None and math.isfinite(float(r["eta_crest"])):
                    etas.append(f"{1e3 * float(r['eta_crest']):.0f} / {1e3 * float(r['eta_trough']):.0f}")
            cells.append(", ".join(etas))
        lines.append(f"| {w:.3f} | " + " | ".join(cells) + " |")
    failed = [r for r in rows if r.get("status") != "ok" or not int(r.get("completed") or 0)]
    if failed:
        lines += ["", "Points that did not complete:", ""]
        lines += [f"- {r['liquid']} {float(r['force']):g} N at {float(r['omega']):g} rad/s: "
                  f"{r.get('error') or r.get('message')}" for r in failed]
    return "\n".join(lines) + "\n"


def _plot(rows, forces, fits) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    W = np.linspace(3.3, 5.2, 2000)
    fig, axes = plt.subplots(3, len(forces), figsize=(6.5 * len(forces), 11), sharex=True,
                             squeeze=False)
    d = SYSTEM.fill_depth
    for j, force in enumerate(forces):
        ax, bx, cx = axes[0, j], axes[1, j], axes[2, j]
        norm = 2.0 * math.sqrt(SYSTEM.stiffness * SYSTEM.mass)
        cx.axhline(0.0, color="tab:blue", lw=1, label="linear theory, undamped (0)")
        for liquid, marker, color in (("linear", "o", "tab:blue"), ("frozen", "s", "tab:green"),
                                      ("sph", "^", "tab:red")):
            _, _, sel = series(rows, liquid, force)
            top = max((float(r["amplification"]) for r in sel), default=0.0)
            pts = [(float(r["omega"]), r["zeta_e"]) for r in sel if math.isfinite(r["zeta_e"])
                   and float(r["amplification"]) >= 0.2 * top]
            if pts:
                cx.plot(*zip(*pts), marker, color=color, ms=5,
                        mfc="none" if liquid != "sph" else color, label=f"{liquid} (FMUs)")
        if ("sph", force) in fits:
            f = fits["sph", force]
            g = tld.damper_impedance(SYSTEM.with_damper(f.omega, f.zeta), W)
            cx.plot(W, g.imag / W / norm, color="tab:red", ls="--", lw=1,
                    label="equivalent damper (fitted)")
        cx.set_ylim(-0.005, 0.1)
        cx.set_xlabel("forcing frequency W (rad/s)")
        cx.set_ylabel("damping ratio added by the liquid (-)\n(points with A >= 1/5 of the largest)")
        cx.grid(alpha=0.3)
        cx.legend(fontsize=7)
        ax.plot(W, tld.amplification(SYSTEM, W, "none"), color="0.5", ls="--", lw=1,
                label="structure alone (theory)")
        ax.plot(W, tld.amplification(SYSTEM, W, "frozen"), color="tab:green", ls=":", lw=1.2,
                label="frozen liquid (theory)")
        ax.plot(W, tld.amplification(SYSTEM, W), color="tab:blue", lw=1,
                label="linear liquid, undamped (theory)")
        bx.plot(W, 1e3 * force / SYSTEM.stiffness * tld.slosh_amplitude(SYSTEM, W), color="tab:blue",
                lw=1, label="linear theory, undamped")
        if ("sph", force) in fits:
            f = fits["sph", force]
            eq = SYSTEM.with_damper(f.omega, f.zeta)
            ax.plot(W, tld.amplification(eq, W), color="tab:red", ls="--", lw=1,
                    label=f"equivalent damper fitted to SPH (zeta_d = {f.zeta:.3f})")
            bx.plot(W, 1e3 * force / SYSTEM.stiffness * tld.slosh_amplitude(eq, W), color="tab:red",
                    ls="--", lw=1, label="equivalent damper (fitted)")
        for liquid, marker, color in (("none", "x", "0.3"), ("frozen", "s", "tab:green"),
                                      ("linear", "o", "tab:blue"), ("sph", "^", "tab:red")):
            om, amp, sel = series(rows, liquid, force)
            if len(om):
                ax.plot(om, amp, marker, color=color, ms=5, mfc="none" if liquid != "sph" else color,
                        label=f"{liquid} (FMUs)")
            if liquid == "sph" and sel:
                bx.plot(om, [1e3 * float(r["eta_amp"]) for r in sel], "^", color=color, ms=5,
                        label="SPH, amplitude at W")
                bx.plot(om, [1e3 * float(r["eta_crest"]) for r in sel], "v", color=color, ms=5,
                        mfc="none", label="SPH, highest crest")
        ax.set_ylim(0, 60)
        ax.set_ylabel("amplification k |x| / F0 (-)")
        ax.set_title(f"F0 = {force:g} N")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
        bx.axhline(1e3 * d, color="0.5", lw=0.8, ls=":")
        bx.text(W[0], 1e3 * d, " still depth d", fontsize=7, va="bottom")
        bx.set_ylim(0, max(2.0 * 1e3 * d, 1.0) if force > 10 else None)
        bx.set_ylabel("surface elevation at the left wall (mm)")
        bx.grid(alpha=0.3)
        bx.legend(fontsize=7)
    fig.suptitle("Tuned liquid damper: tank B on a 5000 kg structure, forced response")
    fig.tight_layout()
    fig.savefig(RESULTS / "tld_sweep.png", dpi=120)


def _plot_series(rows, forces) -> None:
    """The last 4 periods of the SPH runs at each amplitude's highest measured point: the
    floor's motion and the surface at the left wall over the still depth, beside linear
    theory's steady state (the liquid undamped, and with the equivalent damper of that
    amplitude's fit), from the time series kept in the runs' series folder."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    picks = []
    for force in forces:
        om, amp, sel = series(rows, "sph", force)
        if sel:
            r = sel[int(np.argmax(amp))]
            path = Path(str(r.get("series_dir") or ""), f"point_{int(r['point_id']):03d}.csv")
            if path.is_file():
                picks.append((force, r, path))
    if not picks:
        return
    fig, axes = plt.subplots(2, len(picks), figsize=(5.5 * len(picks), 6), squeeze=False)
    for j, (force, r, path) in enumerate(picks):
        data = np.genfromtxt(path, delimiter=",", names=True)
        omega = float(r["omega"])
        period = 2 * math.pi / omega
        t = data["time"]
        last = t >= t[-1] - 4 * period
        tt = t[last] - t[last][0]
        axes[0, j].plot(tt, 1e3 * data["x"][last], color="tab:red", lw=1, label="SPH (FMUs)")
        axes[1, j].plot(tt, data["eta_left"][last] / SYSTEM.fill_depth, color="tab:red", lw=1,
                        label="SPH (FMUs)")
        x_lin = force * tld.receptance(SYSTEM, omega) * np.exp(1j * omega * t[last])
        axes[0, j].plot(tt, 1e3 * np.imag(x_lin), color="tab:blue", lw=0.8, ls="--",
                        label="linear theory, undamped (steady)")
        axes[0, j].set_title(f"F0 = {force:g} N, W = {omega:g} rad/s")
        axes[0, j].set_ylabel("floor displacement x (mm)")
        axes[1, j].set_ylabel("surface at the left wall / still depth (-)")
        axes[1, j].set_xlabel("time over the last 4 periods (s)")
        for ax in axes[:, j]:
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7)
    fig.suptitle("SPH damper at its highest measured response")
    fig.tight_layout()
    fig.savefig(RESULTS / "tld_sweep_series.png", dpi=110)


def main(argv=None) -> int:
    global RESULTS
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default="dist", help="folder for the FMUs (default dist)")
    ap.add_argument("--workers", type=int, default=2, help="Dask workers (0: in-process)")
    ap.add_argument("--dx", type=float, default=0.032, help="m, SPH particle spacing")
    ap.add_argument("--forces", default="2,10,100",
                    help=f"N, the amplitudes F0 (from {LARGE_FORCE:g} N with the large-amplitude "
                         "durations)")
    ap.add_argument("--liquids", default="sph,linear,frozen,none")
    ap.add_argument("--preset", default=None,
                    help="an SPH preset for the SPH runs (slosh_fmu.scene.presets; default: "
                         "the slosh FMU's own defaults); --sph overrides its keys")
    ap.add_argument("--sph", action="append", metavar="KEY=VALUE",
                    help="a slosh FMU setting for the SPH runs (repeatable)")
    ap.add_argument("--duration-scale", type=float, default=1.0,
                    help="multiply the simulated durations (a quick look: 0.2)")
    ap.add_argument("--omegas", default=",".join(f"{w:g}" for w in OMEGAS),
                    help="rad/s, the forcing frequencies (comma-separated)")
    ap.add_argument("--results", default=str(RESULTS), help="folder of the csv, md and png")
    ap.add_argument("--no-extra", dest="extra", action="store_false",
                    help="no extra frequencies near the SPH's large-amplitude peak")
    ap.add_argument("--resume", action="store_true",
                    help="keep the CSV's points and run only those it lacks")
    ap.add_argument("--report-only", action="store_true", help="rewrite .md and .png from the CSV")
    args = ap.parse_args(argv)
    args.argv = list(argv if argv is not None else sys.argv[1:])
    sph = {**(preset_parameters(args.preset) if args.preset else {}), **parse_sph(args.sph)}
    args.omegas = [float(w) for w in args.omegas.split(",")]
    RESULTS = Path(args.results)
    csv = RESULTS / "tld_sweep.csv"
    for name in ("SloshTank", "Structure"):
        ensure_fmu(name, args.out)
    if not args.report_only:
        points = make_points(args, sph)
        if args.resume:
            points = drop_done(points, csv)
        run_sweep(study.sweep_point, points, csv, n_workers=args.workers,
                  scheduler="sync" if args.workers == 0 else None, resume=args.resume,
                  columns=("point_id", "liquid", "force", "omega", "amplification", "x_amp",
                           "eta_amp", "eta_max", "completed", "cpu_s", "simulated_s"))
    write_report(read_rows(csv), args, sph)
    print(RESULTS / "tld_sweep.md")
    return 0


if __name__ == "__main__":
    sys.exit(main())
