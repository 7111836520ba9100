"""Why the inviscid SPH liquid gains energy at rest, and what damps and detunes its sloshing.

Tank B (L = 0.96 m, H = 1 m, d = 0.192 m), the liquid's hydrostatic lattice at rest, and
free decay of mode 1 (5 mm, started from linear theory's velocity field). The parts:

- ``sweep``: kinetic energy at rest over 12 s at dx = 32 and 24 mm against the kernel,
  h/dx, the wall treatment (ghost pressure vs the field), XSPH, c0, dt and the density
  diffusion: its e-folding rate (least squares on ln KE from 1 s up to 1 J/m);
- ``integrator``: the growth rate against the time step (fixed dt = C h / c0) at 32 mm,
  with the two walls, beside the kick-drift-kick step's own growth on an acoustic
  oscillation (``liquid_common.kdk_growth``: ~ omega^4 dt^3 / 4), the same liquid
  advanced with the density as a position-like variable (two pair passes a step:
  rho_{n+1} = rho_n + dt drho(x_{n+1}, v_{n+1/2}), then the forces at rho_{n+1}: the
  leapfrog is then symplectic in (rho, v)), and the check at 12 mm;
- ``buckling``: at 12 mm, where the energy appears (first particle row above the floor,
  side walls, surface, interior) and when, with the first row's displacement spectrum;
- ``decay``: damping ratio and frequency of mode 1 over 20 s at 24 mm against the same
  knobs and the schemes, and against dx;
- ``start``: the default liquid at rest, 30 s at 24 mm, from other starting arrangements
  and with other steps: the hydrostatic lattice (the default), the lattice with half the
  step, with the ``delta-plus`` shifting, a jittered lattice relaxed under a velocity
  damping (rate 5/s for 8 s, then released at rest), a triangular lattice: whether the
  rest state's energy is the square lattice's rearrangement;
- ``settling``: 60 s of free decay at 24 and 12 mm: the damping and frequency per 10 s
  window against the liquid's mean height, the volume sum m/rho and the interior's kernel
  sum over the evolved density; the height's change against the diffusion's coefficient,
  c0 and the standard diffusion (whose linearised hydrostatic difference settles a still
  liquid, theory.md eq. (85));
- ``frequency``: mode 1's frequency in free decay against dx (24, 12, 6 mm, the first 10 s)
  and against the kernel and h at 24 mm.

Writes benchmarks/results/liquid_mechanism.md, liquid_mechanism_*.csv and
liquid_mechanism_*.png.

    python benchmarks/liquid_mechanism.py [--parts sweep,integrator,buckling,decay,start,settling,frequency]
                                          [--quick] [--out benchmarks/results]
"""

from __future__ import annotations

import argparse
import csv
import math
import time
from pathlib import Path

import numba as nb
import numpy as np
from liquid_common import (
    OMEGA1,
    SQRT_GD,
    D,
    compressible_omega1,
    finish_plot,
    fit_decay,
    growth_rate,
    kdk_growth,
    make_solver,
    modal_amplitude,
    rms_speed,
    run_series,
    save_rms_plot,
    start_mode,
    windowed_decay,
)
from tqdm import tqdm

from slosh_fmu.mechanics.frame import Kinematics
from slosh_fmu.sph.eos import density
from slosh_fmu.sph.ghosts import wall_guard
from slosh_fmu.sph.kernels import w as kernel_w
from slosh_fmu.sph.pair_loop import evaluate
from slosh_fmu.sph.solver import ParticleState, SPHSolver

PAPER_INVISCID = {"preset": "paper", "xsph": 0.0}

SWEEP = [
    ("paper, XSPH off (Gaussian h = 1.3 dx, ghost walls)", {}),
    ("wall field", {"wall_pressure": "field"}),
    ("XSPH 0.3", {"xsph": 0.3}),
    ("h = 1.5 dx", {"h_over_dx": 1.5}),
    ("h = 2.0 dx", {"h_over_dx": 2.0}),
    ("Wendland C2, h = 1.5 dx", {"kernel": "wendland-c2", "h_over_dx": 1.5}),
    ("Wendland C2, h = 2.0 dx", {"kernel": "wendland-c2", "h_over_dx": 2.0}),
    ("cubic spline, h = 1.3 dx", {"kernel": "cubic-spline"}),
    ("c0 x 2 (20 sqrt(g d))", {"sound_speed": 20.0 * SQRT_GD}),
    ("CFL 0.1 (dt / 2)", {"cfl": 0.1}),
    ("CFL 0.05 (dt / 4)", {"cfl": 0.05}),
    ("delta-SPH 0.1 (standard)", {"delta_sph": 0.1}),
    ("riemann scheme", {"scheme": "riemann"}),
]

DECAY = [
    ("clean (Wendland C2 1.5, AV 0.01, delta 0.1, ghost)", {"preset": "clean"}),
    ("clean, AV 0", {"preset": "clean", "artificial_viscosity": 0.0}),
    ("clean, delta 0", {"preset": "clean", "delta_sph": 0.0}),
    ("clean, wall field", {"preset": "clean", "wall_pressure": "field"}),
    ("clean, c0 x 2", {"preset": "clean", "sound_speed": 20.0 * SQRT_GD}),
    ("delta-sph 0.1, AV 0", {"preset": "clean", "scheme": "delta-sph", "artificial_viscosity": 0.0}),
    ("delta-sph, AV 0, wall field", {"preset": "clean", "scheme": "delta-sph",
                                     "artificial_viscosity": 0.0, "wall_pressure": "field"}),
    ("delta-sph, AV 0, h = 2.0 dx", {"preset": "clean", "scheme": "delta-sph",
                                     "artificial_viscosity": 0.0, "h_over_dx": 2.0}),
    ("delta-sph, AV 0, Gaussian h = 1.3 dx", {"preset": "clean", "scheme": "delta-sph",
                                              "artificial_viscosity": 0.0, "kernel": "gaussian",
                                              "h_over_dx": 1.3}),
    ("delta-sph, AV 0, Gaussian h = 1.15 dx", {"preset": "clean", "scheme": "delta-sph",
                                               "artificial_viscosity": 0.0, "kernel": "gaussian",
                                               "h_over_dx": 1.15}),
    ("delta-sph, AV 0, c0 x 2", {"preset": "clean", "scheme": "delta-sph",
                                 "artificial_viscosity": 0.0, "sound_speed": 20.0 * SQRT_GD}),
    ("delta-plus, AV 0", {"preset": "clean", "scheme": "delta-plus", "artificial_viscosity": 0.0}),
    ("riemann (Wendland C2 1.5, no AV, no delta)", {"preset": "clean", "scheme": "riemann",
                                                    "artificial_viscosity": 0.0, "delta_sph": 0.0}),
]


def _write_csv(path: Path, header, rows) -> None:
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows(rows)


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


# ------------------------------------------------------------------------------- sweep
def part_sweep(out: Path, quick: bool) -> list[str]:
    duration = 6.0 if quick else 12.0
    dxs = (0.032,) if quick else (0.032, 0.024)
    rows, lines, series = [], [], {}
    bar = tqdm(total=duration * len(SWEEP) * len(dxs), desc="rest sweep", unit="s sim")
    for dx in dxs:
        for label, sph in SWEEP:
            s = make_solver(dx, {**PAPER_INVISCID, **sph})
            t, ke, msg, cpu = run_series(s, duration, 0.1, lambda s: s.kinetic_energy(), bar)
            sig = growth_rate(t, ke)
            series[(dx, label)] = (t, ke)
            rows.append([dx, label, s.cfg.kernel, s.cfg.h / dx, s.cfg.c0, s.cfg.cfl, sig,
                         float(np.max(ke)), float(t[-1]), msg[:60]])
            lines.append(f"| {dx * 1000:g} | {label} | {sig:.3g} | "
                         f"{(1.0 / sig if sig > 0 else float('inf')):.3g} | {np.max(ke):.3g} | "
                         f"{math.sqrt(2 * np.max(ke) / s.liquid_mass()) / SQRT_GD:.2e} | "
                         f"{t[-1]:g} | {msg[:70]} |")
    bar.close()
    _write_csv(out / "liquid_mechanism_sweep.csv",
               ["dx_m", "case", "kernel", "h_over_dx", "c0_m_s", "cfl", "growth_rate_1_s",
                "max_ke_J_m", "t_end_s", "outcome"], rows)
    plt = _plt()
    fig, axes = plt.subplots(1, len(dxs), figsize=(6.5 * len(dxs), 4.5), squeeze=False)
    for ax, dx in zip(axes[0], dxs):
        for label, _ in SWEEP:
            t, ke = series[(dx, label)]
            ax.semilogy(t, np.maximum(ke, 1e-12), label=label, lw=1)
        ax.set_xlabel("time t (s)")
        ax.set_ylabel("kinetic energy at rest (J/m)")
        ax.set_title(f"tank B at rest, dx = {dx * 1000:g} mm")
        ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(out / "liquid_mechanism_sweep.png", dpi=120)
    plt.close(fig)
    return ["## Kinetic energy at rest: the sweep",
            "",
            f"Each run starts from the hydrostatic lattice and runs {duration:g} s; base settings "
            "`paper` with XSPH off (Gaussian kernel, h = 1.3 dx, ghost walls, automatic c0 = "
            "13.7 m/s, CFL 0.2), one knob changed per row. Growth rate: least squares on ln KE "
            "from 1 s up to the first sample above 1 J/m; rms: the largest mass-weighted rms "
            "speed over sqrt(g d) = 1.37 m/s. Plot: `liquid_mechanism_sweep.png`; data: "
            "`liquid_mechanism_sweep.csv`.",
            "",
            "| dx (mm) | case | KE growth rate (1/s) | e-folding time (s) | max KE (J/m) | "
            "max rms / sqrt(g d) | simulated (s) | outcome |",
            "|---|---|---|---|---|---|---|---|", *lines, ""]


# -------------------------------------------------------------------------- integrator
def symplectic_density_run(dx: float, sph: dict, duration: float, every: float = 0.1):
    """The resting liquid with the density stepped as a position: per step
    v_{n+1/2} = v_n + dt/2 a_n, x_{n+1} = x_n + dt v_{n+1/2} (wall guard),
    rho_{n+1} = rho_n + dt drho(x_{n+1}, v_{n+1/2}), a_{n+1} = a(x_{n+1}, rho_{n+1}),
    v_{n+1} = v_{n+1/2} + dt/2 a_{n+1}: two pair passes a step (the solver's one pass
    evaluates both rates with predicted rho* and v*). Returns (t, KE)."""
    s = make_solver(dx, sph)
    c, st = s.cfg, s.state
    pp = s._pair_tuple(0.0)
    table = s._wall_table
    dt = c.cfl * c.h / c.c0
    g = -c.gravity

    def rates(x, y, vx, vy, rho):
        out, _ = evaluate(x, y, vx, vy, rho, st.m, c.length, c.height, c.noslip, pp, False, table)
        return out

    x, y, vx, vy, rho = st.x.copy(), st.y.copy(), st.vx.copy(), st.vy.copy(), st.rho.copy()
    r = rates(x, y, vx, vy, rho)
    ax, ay = r[:, 0], r[:, 1] + g
    n_steps = int(round(duration / dt))
    stride = max(int(round(every / dt)), 1)
    ts, kes = [0.0], [s.kinetic_energy()]
    for n in range(n_steps):
        vhx = vx + 0.5 * dt * ax
        vhy = vy + 0.5 * dt * ay
        x = x + dt * vhx
        y = y + dt * vhy
        wall_guard(x, y, vhx, vhy, st.m, c.length, c.height, c.cm_x, c.cm_y, 1e-6 * c.dx)
        rho = rho + dt * rates(x, y, vhx, vhy, rho)[:, 2]
        r = rates(x, y, vhx, vhy, rho)
        ax, ay = r[:, 0], r[:, 1] + g
        vx = vhx + 0.5 * dt * ax
        vy = vhy + 0.5 * dt * ay
        if (n + 1) % stride == 0:
            ts.append((n + 1) * dt)
            kes.append(0.5 * float(np.sum(st.m * (vx * vx + vy * vy))))
    return np.array(ts), np.array(kes), dt


def part_integrator(out: Path, quick: bool) -> list[str]:
    duration = 6.0 if quick else 12.0
    courants = (0.1, 0.2) if quick else (0.05, 0.07, 0.1, 0.14, 0.2, 0.28)
    rows, lines = [], []
    pts = {}
    bar = tqdm(total=duration * len(courants) * 2, desc="growth vs dt", unit="s sim")
    for wall in ("ghost", "field"):
        for cn in courants:
            s0 = make_solver(0.032, {**PAPER_INVISCID, "wall_pressure": wall})
            dt = cn * s0.cfg.h / s0.cfg.c0
            s = make_solver(0.032, {**PAPER_INVISCID, "wall_pressure": wall, "dt": dt})
            t, ke, msg, cpu = run_series(s, duration, 0.1, lambda s: s.kinetic_energy(), bar)
            sig = growth_rate(t, ke)
            pts.setdefault(wall, []).append((cn, dt, sig))
            rows.append([0.032, wall, "kick-drift-kick", cn, dt, sig, msg[:60]])
            lines.append(f"| 32 | {wall} | kick-drift-kick (the solver) | {cn:g} | {dt:.3g} | "
                         f"{sig:.3g} | {msg[:60]} |")
    bar.close()
    symp = {}
    for wall in ("ghost", "field"):
        t, ke, dt = symplectic_density_run(0.032, {**PAPER_INVISCID, "wall_pressure": wall},
                                           duration)
        sig = growth_rate(t, ke)
        symp[wall] = (t, ke, sig, dt)
        rows.append([0.032, wall, "density as a position (two passes)", 0.2, dt, sig, "completed"])
        lines.append(f"| 32 | {wall} | density as a position (two passes a step) | 0.2 | {dt:.3g} | "
                     f"{sig:.3g} | max KE {np.max(ke):.3g} J/m |")
    # the check at 12 mm: before the lattice buckles (~4 s at rest) the growth is the step's
    check = []
    if not quick:
        for cn in (0.2, 0.1):
            s0 = make_solver(0.012, PAPER_INVISCID)
            dt = cn * s0.cfg.h / s0.cfg.c0
            s = make_solver(0.012, {**PAPER_INVISCID, "dt": dt})
            t, ke, msg, cpu = run_series(s, 3.5, 0.05, lambda s: s.kinetic_energy())
            sig = growth_rate(t, ke, t_min=0.5)
            check.append((cn, dt, sig))
            rows.append([0.012, "ghost", "kick-drift-kick", cn, dt, sig, msg[:60]])
            lines.append(f"| 12 | ghost | kick-drift-kick (the solver), 0.5-3.5 s | {cn:g} | "
                         f"{dt:.3g} | {sig:.3g} | {msg[:60]} |")
    _write_csv(out / "liquid_mechanism_integrator.csv",
               ["dx_m", "wall", "stepping", "courant", "dt_s", "ke_growth_rate_1_s", "outcome"], rows)
    # the oscillator model: sigma_KE(dt) = 2 ln|G(omega dt)| / dt for the omega that fits
    # the solver's growth at C = 0.2 (ghost walls)
    ref = [p for p in pts["ghost"] if abs(p[0] - 0.2) < 1e-9][0]
    from scipy.optimize import brentq
    w_eff = brentq(lambda w: 2 * kdk_growth(w * ref[1]) / ref[1] - ref[2], 1.0, 5.0 / ref[1]) \
        if ref[2] > 0 else float("nan")
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    for wall, mk in (("ghost", "o"), ("field", "s")):
        a = np.array(pts[wall])
        ax.loglog(a[:, 1] * 1e3, np.maximum(a[:, 2], 1e-4), mk, label=f"solver, {wall} walls")
    dts = np.geomspace(min(p[1] for p in pts["ghost"]) * 0.8, max(p[1] for p in pts["ghost"]) * 1.2, 50)
    if np.isfinite(w_eff):
        ax.loglog(dts * 1e3, [2 * kdk_growth(w_eff * d) / d for d in dts], "k-",
                  label=f"KDK step on an oscillation, omega = {w_eff:.0f} rad/s")
    for wall, mk in (("ghost", "v"), ("field", "^")):
        sg = symp[wall][2]
        ax.loglog([symp[wall][3] * 1e3], [max(sg, 1e-4)], mk,
                  label=f"density as a position, {wall} walls (rate {sg:.2g}/s)")
    ax.set_xlabel("time step dt (ms)")
    ax.set_ylabel("growth rate of the kinetic energy at rest (1/s)")
    ax.set_title("tank B at rest, dx = 32 mm (paper preset, XSPH off)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "liquid_mechanism_integrator.png", dpi=120)
    plt.close(fig)
    a = np.array(pts["ghost"])
    ok = a[:, 2] > 0
    slope = float(np.polyfit(np.log(a[ok, 1]), np.log(a[ok, 2]), 1)[0]) if np.sum(ok) > 2 else float("nan")
    c0 = make_solver(0.032, PAPER_INVISCID).cfg.c0
    text = ["## The time step drives the growth",
            "",
            "Fixed dt = C h / c0 at dx = 32 mm (C = 0.2 is the solver's default CFL). "
            f"Slope of ln(rate) against ln(dt), ghost walls: {slope:.2f} (the step's own growth "
            "on an oscillation of frequency omega is ~ omega^4 dt^3 / 4 in amplitude, slope 3). "
            f"The solver's rate at C = 0.2 is the step's for omega = {w_eff:.0f} rad/s; the "
            f"vertical acoustic modes of the layer are (2n + 1) pi c0 / (2 d) = "
            f"{math.pi * c0 / (2 * D):.0f}, {3 * math.pi * c0 / (2 * D):.0f}, "
            f"{5 * math.pi * c0 / (2 * D):.0f} rad/s. With the density advanced as a position "
            f"(two pair passes a step, C = 0.2) the rate is {symp['ghost'][2]:.3g}/s (ghost walls) "
            f"and {symp['field'][2]:.3g}/s (field), against {ref[2]:.3g}/s for the solver's step. "
            "Plot: `liquid_mechanism_integrator.png`; data: `liquid_mechanism_integrator.csv`.",
            "",
            "| dx (mm) | walls | stepping | C | dt (s) | KE growth rate (1/s) | outcome |",
            "|---|---|---|---|---|---|---|", *lines, ""]
    if check:
        text += [f"At 12 mm (0.5-3.5 s, before the lattice buckles): rate {check[0][2]:.3g}/s at "
                 f"C = 0.2, {check[1][2]:.3g}/s at C = 0.1 (ratio {check[0][2] / check[1][2]:.1f}; "
                 "the step's model gives 8).", ""]
    return text


# ----------------------------------------------------------------------------- buckling
BUCKLING = [
    ("clean", {"preset": "clean"}),
    ("delta-sph 0.1, AV 0", {"preset": "clean", "scheme": "delta-sph", "artificial_viscosity": 0.0}),
    ("clean, wall field", {"preset": "clean", "wall_pressure": "field"}),
]


def _regions(solver):
    c, s = solver.cfg, solver.state
    rs = c.support_radius
    side = (s.x < rs) | (s.x > c.length - rs)
    floor_row = (s.y < c.dx_y) & ~side
    floor = (s.y < rs) & ~side & ~floor_row
    surface = (s.y > c.fill_depth - rs) & ~side
    interior = ~(side | floor_row | floor | surface)
    return {"first row above the floor": floor_row, "floor (rows 2 to r_s)": floor,
            "side walls": side, "surface": surface, "interior": interior}


def part_buckling(out: Path, quick: bool) -> list[str]:
    dx = 0.024 if quick else 0.012
    duration = 6.0 if quick else 8.0
    cases = BUCKLING[:1] if quick else BUCKLING
    lines, rows, series = [], [], {}
    bar = tqdm(total=duration * len(cases), desc="buckling", unit="s sim")
    names = None
    for label, sph in cases:
        s = make_solver(dx, sph)
        s.resort_interval = 0   # particles keep their index: displacements from the lattice
        x0, y0 = s.state.x.copy(), s.state.y.copy()
        snaps = []

        def sample(sv):
            st = sv.state
            ke = 0.5 * st.m * (st.vx ** 2 + st.vy ** 2)
            snaps.append((st.x - x0, st.y - y0))
            return [float(np.sum(ke[m])) for m in _regions(sv).values()]

        t, ke_r, msg, cpu = run_series(s, duration, 0.05, sample, bar)
        names = list(_regions(s).keys())
        tot = ke_r.sum(axis=1)
        # the onset: where ln KE rises fastest after 1.5 s (0.25 s centred differences)
        lk = np.log(np.maximum(tot, 1e-300))
        rate = np.full(len(t), -np.inf)
        rate[5:-5] = (lk[10:] - lk[:-10]) / (t[10:] - t[:-10])
        rate[t < 1.5] = -np.inf
        i_on = int(np.argmax(rate))
        onset = float(t[i_on])
        share = ke_r[i_on] / max(tot[i_on], 1e-300)
        lead = names[int(np.argmax(share))]
        # the first row's horizontal displacement at the onset: its strongest wavelength
        row = y0 < s.cfg.dx_y
        order = np.argsort(x0[row])
        ux = snaps[i_on][0][row][order]
        spec = np.abs(np.fft.rfft(ux - ux.mean())) ** 2
        kpk = int(np.argmax(spec[1:]) + 1)
        wl = len(ux) / kpk
        M = s.liquid_mass()
        rms_max = math.sqrt(2 * np.max(tot) / M) / SQRT_GD
        rows.append([dx, label, onset, float(rate[i_on]), lead, float(share.max()), rms_max, wl, msg[:60]])
        lines.append(f"| {label} | {onset:.2f} | {rate[i_on]:.1f} | {lead} ({100 * share.max():.0f} %) | "
                     f"{rms_max:.2e} | {math.sqrt(2 * tot[-1] / M) / SQRT_GD:.2e} | "
                     f"{wl:.1f} dx | {msg[:50]} |")
        series[label] = (t, ke_r)
    bar.close()
    _write_csv(out / "liquid_mechanism_buckling.csv",
               ["dx_m", "case", "onset_s", "ke_rate_at_onset_1_s", "leading_region", "leading_share",
                "max_rms_over_sqrt_gd", "first_row_wavelength_dx", "outcome"], rows)
    plt = _plt()
    fig, axes = plt.subplots(1, len(cases), figsize=(6.0 * len(cases), 4.3), squeeze=False)
    for ax, (label, _) in zip(axes[0], cases):
        t, ke_r = series[label]
        for k, name in enumerate(names):
            ax.semilogy(t, np.maximum(ke_r[:, k], 1e-14), label=name)
        ax.set_xlabel("time t (s)")
        ax.set_ylabel("kinetic energy at rest (J/m)")
        ax.set_title(f"{label}, dx = {dx * 1000:g} mm")
        ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "liquid_mechanism_buckling.png", dpi=120)
    plt.close(fig)
    return ["## The lattice buckles above the floor",
            "",
            f"Tank B at rest at dx = {dx * 1000:g} mm for {duration:g} s (particles not re-sorted, so "
            "that each keeps its index). Onset: where ln KE rises fastest after 1.5 s (0.5 s "
            "differences), with that rate; the region holding most of the energy then (first row: "
            "the particles of the lowest lattice row; floor: the rows above it within r_s of the "
            "floor; side walls: within r_s of a side wall; surface: within r_s of the still "
            "surface); the first row's horizontal displacement at the onset, its strongest "
            "Fourier wavelength; rms: mass-weighted rms speed over sqrt(g d). Plot: "
            "`liquid_mechanism_buckling.png` (energy by region).",
            "",
            "| case | onset (s) | KE rate there (1/s) | region at the onset (share of KE) | "
            "max rms / sqrt(g d) | rms / sqrt(g d) at the end | first-row wavelength | outcome |",
            "|---|---|---|---|---|---|---|---|", *lines, ""]


# -------------------------------------------------------------------------------- decay
def decay_run(dx, sph, duration, amplitude=0.005, bar=None, relaxed=False):
    """Free decay of mode 1 from the hydrostatic lattice or, ``relaxed``, from the damped,
    relaxed arrangement of :func:`damped_relaxation`."""
    s = make_solver(dx, sph)
    if relaxed:
        s = damped_relaxation(s, 8.0, 5.0, 0.05)
    start_mode(s, amplitude)
    t, q, msg, cpu = run_series(s, duration, 0.01, modal_amplitude, bar)
    (a, zeta, w, p), w_zc = fit_decay(t, q)
    return dict(zeta=zeta, w=w, w_zc=w_zc, msg=msg, cpu=cpu, n=s.state.n, c0=s.cfg.c0, t=t, q=q)


def part_decay(out: Path, quick: bool) -> list[str]:
    duration = 10.0 if quick else 20.0
    cases = DECAY[:3] if quick else DECAY
    rows, lines = [], []
    bar = tqdm(total=duration * len(cases), desc="decay 24 mm", unit="s sim")
    w_c = compressible_omega1(make_solver(0.024, {"preset": "clean"}).cfg.c0)
    for label, sph in cases:
        r = decay_run(0.024, sph, duration, bar=bar)
        rows.append([0.024, label, r["zeta"], r["w"] / OMEGA1 - 1, r["w_zc"] / OMEGA1 - 1, r["msg"][:60]])
        lines.append(f"| 24 | {label} | {100 * r['zeta']:.3f} | {100 * (r['w'] / OMEGA1 - 1):+.2f} | "
                     f"{100 * (r['w_zc'] / OMEGA1 - 1):+.2f} | {r['msg'][:40]} |")
    bar.close()
    dx_rows = []
    if not quick:
        sph = {"preset": "clean", "scheme": "delta-sph", "artificial_viscosity": 0.0}
        for dx in (0.032, 0.016, 0.012):
            r = decay_run(dx, sph, duration)
            dx_rows.append((dx, r))
            rows.append([dx, "delta-sph 0.1, AV 0", r["zeta"], r["w"] / OMEGA1 - 1,
                         r["w_zc"] / OMEGA1 - 1, r["msg"][:60]])
            lines.append(f"| {dx * 1000:g} | delta-sph 0.1, AV 0 | {100 * r['zeta']:.3f} | "
                         f"{100 * (r['w'] / OMEGA1 - 1):+.2f} | {100 * (r['w_zc'] / OMEGA1 - 1):+.2f} | "
                         f"{r['msg'][:40]} |")
    _write_csv(out / "liquid_mechanism_decay.csv",
               ["dx_m", "case", "damping_ratio", "freq_error_fit", "freq_error_zero_crossings",
                "outcome"], rows)
    return ["## Free decay of mode 1: what damps it, what detunes it",
            "",
            f"5 mm of mode 1 started from linear theory's velocity field, {duration:g} s, the modal "
            "amplitude (projection of the velocities on the mode shape) fitted by "
            "A exp(-zeta omega t) sin(omega t + p); frequency error against linear theory "
            f"omega_1 = {OMEGA1:.4f} rad/s (the compressible liquid's at c0 = 13.7 m/s: "
            f"{100 * (w_c / OMEGA1 - 1):+.2f} %), from the fit and from the zero crossings.",
            "",
            "| dx (mm) | case | damping ratio (%) | frequency error, fit (%) | "
            "frequency error, zero crossings (%) | outcome |",
            "|---|---|---|---|---|---|", *lines, ""]


# -------------------------------------------------------------------------------- start
def triangular_lattice(solver: SPHSolver) -> ParticleState:
    """Tank B's liquid on a triangular lattice of the same area per particle dx^2: rows
    dy = a sqrt(3) / 2 apart, a = dx (2 / sqrt 3)^(1/2) (fitted to the tank), the odd rows
    shifted by a / 2 and one particle shorter (the side walls, mirrors, cannot continue a
    triangular lattice), hydrostatic density (theory.md eq. (9)), m = rho L d / N."""
    c = solver.cfg
    a0 = c.dx * math.sqrt(2.0 / math.sqrt(3.0))
    nx = int(round(c.length / a0))
    a = c.length / nx
    ny = int(round(c.fill_depth / (a0 * math.sqrt(3.0) / 2.0)))
    b = c.fill_depth / ny
    xs, ys = [], []
    for j in range(ny):
        row = (np.arange(nx) + 0.5) * a if j % 2 == 0 else (np.arange(nx - 1) + 1.0) * a
        xs.append(row)
        ys.append(np.full(row.size, (j + 0.5) * b))
    x, y = np.concatenate(xs), np.concatenate(ys)
    rho = np.array([density(pi, c.rho0, c.c0) for pi in c.rho0 * c.gravity * (c.fill_depth - y)])
    z = np.zeros_like(x)
    return ParticleState(x, y, z, z.copy(), rho, rho * c.length * c.fill_depth / x.size)


def damped_relaxation(solver: SPHSolver, duration: float, rate: float, jitter: float,
                      seed: int = 1) -> SPHSolver:
    """The lattice jittered by up to ``jitter`` dx (uniform, both directions), advanced for
    ``duration`` with every velocity damped by exp(-rate dt) after each step, then
    released at rest: a new solver from the relaxed positions and densities."""
    c = solver.cfg
    st = solver.state.copy()
    rng = np.random.default_rng(seed)
    st.x += jitter * c.dx * rng.uniform(-1.0, 1.0, st.n)
    st.y += jitter * c.dx * rng.uniform(-1.0, 1.0, st.n)
    s = SPHSolver(c, st)
    kin = Kinematics()
    while s.time < duration:
        dt = s.stable_dt()
        s.step(dt, kin)
        f = math.exp(-rate * dt)
        s.state.vx *= f
        s.state.vy *= f
    st = s.state.copy()
    st.vx[:] = 0.0
    st.vy[:] = 0.0
    return SPHSolver(c, st)


START = [
    ("hydrostatic lattice (the default)", {}, None),
    ("lattice, CFL 0.1 (dt / 2)", {"cfl": 0.1}, None),
    ("lattice, delta-plus shifting", {"scheme": "delta-plus"}, None),
    ("jittered 5 % dx, damped 8 s at 5/s", {}, "relaxed"),
    ("triangular lattice", {}, "triangular"),
]


def part_start(out: Path, quick: bool) -> list[str]:
    dx = 0.032 if quick else 0.024
    duration = 6.0 if quick else 30.0
    cases = START[:2] if quick else START
    lines, rows, series = [], [], {}
    bar = tqdm(total=duration * len(cases), desc="start", unit="s sim")
    for label, sph, start in cases:
        s = make_solver(dx, sph)
        if start == "relaxed":
            s = damped_relaxation(s, 8.0, 5.0, 0.05)
        elif start == "triangular":
            s = SPHSolver(s.cfg, triangular_lattice(s))
        t, r, msg, cpu = run_series(s, duration, 0.1, lambda sv: rms_speed(sv) / SQRT_GD, bar)
        quiet = r <= 1e-3
        first_loud = float(t[np.argmin(quiet)]) if not quiet.all() else float("nan")
        late = t >= duration - 5.0
        series[label] = (t, r)
        rows.append([dx, label, s.state.n, float(r.max()), float(t[np.argmax(r)]), first_loud,
                     float(np.mean(r[late])), msg[:60]])
        lines.append(f"| {label} | {s.state.n} | {r.max():.2e} | {t[np.argmax(r)]:.1f} | "
                     f"{first_loud:.1f} | {np.mean(r[late]):.2e} | {msg[:50]} |")
    bar.close()
    _write_csv(out / "liquid_mechanism_start.csv",
               ["dx_m", "case", "particles", "max_rms_over_sqrt_gd", "t_max_s",
                "first_above_1e-3_s", "mean_rms_last_5s", "outcome"], rows)
    save_rms_plot(out / "liquid_mechanism_start.png", series,
                  f"Tank B at rest, default liquid, dx = {dx * 1000:g} mm")
    return ["## The starting arrangement",
            "",
            f"The default liquid at rest, dx = {dx * 1000:g} mm, {duration:g} s, samples every "
            "0.1 s: the mass-weighted rms speed over sqrt(g d), its largest value and when, the "
            "first sample above 1e-3 (0.1 %), its mean over the last 5 s. Relaxed: the lattice "
            "jittered by up to 5 % of dx, advanced 8 s with the velocities damped at 5/s, then "
            "released at rest. Triangular: rows a sqrt(3)/2 apart, odd rows shifted by a/2. "
            "Plot: `liquid_mechanism_start.png`.",
            "",
            "| start | particles | max rms / sqrt(g d) | at t (s) | first above 1e-3 (s) | "
            "mean rms, last 5 s | outcome |",
            "|---|---|---|---|---|---|---|", *lines, ""]


# ----------------------------------------------------------------------------- settling
@nb.njit
def _kernel_sums(xi, yi, x, y, m, kind, h):
    """sum_b m_b W(|r_a - r_b|, h) at each point (xi, yi)[a] over the particles (x, y, m)."""
    out = np.zeros(xi.shape[0])
    for a in range(xi.shape[0]):
        for b in range(x.shape[0]):
            out[a] += m[b] * kernel_w(kind, math.hypot(xi[a] - x[b], yi[a] - y[b]), h)
    return out


def kernel_sum_ratio(solver: SPHSolver) -> float:
    """Mean over the interior particles (beyond r_s of the walls, the floor and the highest
    particle) of the kernel sum sum_j m_j W_ij over the evolved density rho_i, over the
    same ratio on the initial lattice (1 while the arrangement's geometry and the
    continuity equation's densities agree; above 1 when the particles sit closer than
    their densities say)."""
    c, st = solver.cfg, solver.state
    rs = c.support_radius
    inner = np.where((st.x > rs) & (st.x < c.length - rs) & (st.y > rs)
                     & (st.y < st.y.max() - rs))[0]
    sums = _kernel_sums(st.x[inner], st.y[inner], st.x, st.y, st.m, c.kernel_id, c.h)
    return float(np.mean(sums / st.rho[inner]))


SETTLING_VARIANTS = [
    ("the default (delta-sph, delta 0.1)", {}),
    ("delta 0.05", {"delta_sph": 0.05}),
    ("delta 0.2", {"delta_sph": 0.2}),
    ("c0 x 2", {"sound_speed": 20.0 * SQRT_GD}),
    ("c0 x 4", {"sound_speed": 40.0 * SQRT_GD}),
    ("clean (standard diffusion, AV 0.01)", {"preset": "clean"}),
    ("clean, delta 0 (no diffusion)", {"preset": "clean", "delta_sph": 0.0}),
]


def part_settling(out: Path, quick: bool) -> list[str]:
    dxs = (0.024,) if quick else (0.024, 0.012)
    duration = 10.0 if quick else 60.0
    every = 0.05
    ratio_every = round(duration / 3 / every) * every     # the kernel sums' sample times
    lines, wlines, rows, series = [], [], [], {}
    bar = tqdm(total=duration * len(dxs), desc="settling", unit="s sim")
    for dx in dxs:
        s = make_solver(dx, {})
        start_mode(s, 0.005)
        base = kernel_sum_ratio(s)
        y0 = float(np.mean(s.state.y))
        ratios = {0.0: 1.0}

        def sample(sv):
            k = round(sv.time / ratio_every)
            if k > 0 and abs(sv.time - k * ratio_every) < 1e-6:
                ratios[round(sv.time, 6)] = kernel_sum_ratio(sv) / base
            return modal_amplitude(sv), float(np.mean(sv.state.y)), sv.volume()

        t, r, msg, cpu = run_series(s, duration, every, sample, bar)
        q, ym, vol = r[:, 0], r[:, 1], r[:, 2]
        series[dx] = (t, (ym - y0) * 1000.0)
        for a, b, zeta, w in windowed_decay(t, q, duration / 6):
            sel = (t >= a) & (t <= b)
            wlines.append(f"| {dx * 1000:g} | {a:g}-{b:g} | {100 * zeta:.3f} | "
                          f"{100 * (w / OMEGA1 - 1):+.2f} | {1000 * (np.mean(ym[sel]) - y0):+.2f} |")
            rows.append([dx, a, b, zeta, w / OMEGA1 - 1, float(np.mean(ym[sel]) - y0)])
        for tk, ratio in sorted(ratios.items()):
            i = int(np.argmin(np.abs(t - tk)))
            lines.append(f"| {dx * 1000:g} | {tk:g} | {1000 * (ym[i] - y0):+.2f} | "
                         f"{vol[i] / vol[0] - 1:+.1e} | {ratio:.4f} |")
    bar.close()
    _write_csv(out / "liquid_mechanism_settling.csv",
               ["dx_m", "t_start_s", "t_end_s", "damping_ratio", "freq_error_fit",
                "mean_height_change_m"], rows)
    # what sets the rate: the density diffusion's coefficient and the sound speed
    vdur = 5.0 if quick else 20.0
    vlines = []
    for label, sph in SETTLING_VARIANTS:
        s = make_solver(0.024, sph)
        start_mode(s, 0.005)
        y0 = float(np.mean(s.state.y))
        t, ym, msg, cpu = run_series(s, vdur, 0.5, lambda sv: float(np.mean(sv.state.y)))
        vlines.append(f"| {label} | {s.cfg.c0:.1f} | {t[-1]:g} | {1000 * (ym[-1] - y0):+.2f} | "
                      f"{msg[:50]} |")
    fig, ax = _plt().subplots(figsize=(7.0, 4.2))
    for dx, (t, dy) in series.items():
        ax.plot(t, dy, label=f"dx = {dx * 1000:g} mm", lw=1)
    finish_plot(fig, ax, out / "liquid_mechanism_settling.png", "time t (s)",
                "mean particle height change (mm)",
                "Free decay of mode 1, tank B, default liquid: the liquid settles", 8)
    return ["## Settling in a still tank",
            "",
            f"The default liquid, 5 mm of mode 1, {duration:g} s, samples every {every:g} s. Per "
            f"window of {duration / 6:g} s: the damping ratio and frequency error of the fit "
            "A exp(-zeta omega t) sin(omega t + p), and the mean particle height's change from "
            "t = 0 (the liquid's centre of mass). At a few times: that change, the drift of the "
            "volume sum m/rho, and the interior particles' kernel sum sum_j m_j W_ij over their "
            "evolved density rho_i, relative to the initial lattice's (above 1: the particles "
            "sit closer than the continuity equation's densities say). Plot: "
            "`liquid_mechanism_settling.png`.",
            "",
            "| dx (mm) | window (s) | damping ratio (%) | frequency error (%) | mean height change (mm) |",
            "|---|---|---|---|---|", *wlines, "",
            "| dx (mm) | t (s) | mean height change (mm) | volume sum m/rho drift | kernel sum / density, relative |",
            "|---|---|---|---|---|", *lines, "",
            f"What sets the rate: the same start at 24 mm, {vdur:g} s, one setting changed; the mean "
            "particle height's change at the end.", "",
            "| case | c0 (m/s) | simulated (s) | mean height change (mm) | outcome |",
            "|---|---|---|---|---|", *vlines, ""]


# ---------------------------------------------------------------------------- frequency
FREQUENCY_DX = (0.024, 0.012, 0.006)
FREQUENCY_KERNELS = [
    ("Wendland C2, h = 1.5 dx (the default)", {}),
    ("Wendland C2, h = 1.7 dx", {"h_over_dx": 1.7}),
    ("Wendland C2, h = 2.0 dx", {"h_over_dx": 2.0}),
    ("cubic spline, h = 1.5 dx", {"kernel": "cubic-spline", "h_over_dx": 1.5}),
    ("Gaussian, h = 1.3 dx", {"kernel": "gaussian", "h_over_dx": 1.3}),
    ("Gaussian, h = 1.5 dx", {"kernel": "gaussian", "h_over_dx": 1.5}),
]


#: (label, initial amplitude of mode 1, relaxed start): what the frequency error does not
#: depend on
FREQUENCY_STARTS = [
    ("the hydrostatic lattice, 5 mm (the default)", 0.005, False),
    ("the hydrostatic lattice, 2.5 mm", 0.0025, False),
    ("jittered 5 % dx and damped 8 s at 5/s, 5 mm", 0.005, True),
]


def part_frequency(out: Path, quick: bool) -> list[str]:
    """Mode 1's frequency in free decay against dx (the default liquid, the first 10 s),
    against the kernel and h at 24 mm (20 s), and against the amplitude and the starting
    arrangement at 24 mm (20 s)."""
    dxs = FREQUENCY_DX[:2] if quick else FREQUENCY_DX
    cases = FREQUENCY_KERNELS[:2] if quick else FREQUENCY_KERNELS
    starts = FREQUENCY_STARTS[:1] if quick else FREQUENCY_STARTS
    rows, dlines, klines, slines = [], [], [], []
    w_c = compressible_omega1(make_solver(0.024, {}).cfg.c0)
    for dx in dxs:
        r = decay_run(dx, {}, 10.0)
        err = r["w"] / OMEGA1 - 1
        rows.append([dx, "default", 10.0, r["zeta"], err, r["w_zc"] / OMEGA1 - 1, r["cpu"]])
        dlines.append(f"| {dx * 1000:g} | {r['n']} | {100 * r['zeta']:.3f} | {100 * err:+.2f} | "
                      f"{100 * (r['w_zc'] / OMEGA1 - 1):+.2f} | {r['cpu']:.0f} |")
    for label, sph in cases:
        r = decay_run(0.024, sph, 20.0)
        err = r["w"] / OMEGA1 - 1
        rows.append([0.024, label, 20.0, r["zeta"], err, r["w_zc"] / OMEGA1 - 1, r["cpu"]])
        klines.append(f"| {label} | {100 * r['zeta']:.3f} | {100 * err:+.2f} | "
                      f"{100 * (r['w_zc'] / OMEGA1 - 1):+.2f} | {r['cpu']:.1f} | {r['msg'][:40]} |")
    for label, amplitude, relaxed in starts:
        r = decay_run(0.024, {}, 20.0, amplitude, relaxed=relaxed)
        err = r["w"] / OMEGA1 - 1
        rows.append([0.024, label, 20.0, r["zeta"], err, r["w_zc"] / OMEGA1 - 1, r["cpu"]])
        slines.append(f"| {label} | {100 * r['zeta']:.3f} | {100 * err:+.2f} | "
                      f"{100 * (r['w_zc'] / OMEGA1 - 1):+.2f} | {r['msg'][:40]} |")
    _write_csv(out / "liquid_mechanism_frequency.csv",
               ["dx_m", "case", "duration_s", "damping_ratio", "freq_error_fit",
                "freq_error_zero_crossings", "cpu_s"], rows)
    return ["## Mode 1's frequency: resolution and kernel",
            "",
            "Free decay of 5 mm of mode 1 (as in the decay part), the frequency error of the fit "
            f"against linear theory (the compressible liquid's at c0 = 13.7 m/s: "
            f"{100 * (w_c / OMEGA1 - 1):+.2f} %). Against dx: the default liquid, the first 10 s.",
            "",
            "| dx (mm) | particles | damping ratio (%) | frequency error, fit (%) | "
            "frequency error, zero crossings (%) | CPU (s) |",
            "|---|---|---|---|---|---|", *dlines, "",
            "Against the kernel and its smoothing length: 24 mm, 20 s, the default scheme.", "",
            "| kernel | damping ratio (%) | frequency error, fit (%) | "
            "frequency error, zero crossings (%) | CPU (s) | outcome |",
            "|---|---|---|---|---|---|", *klines, "",
            "Against the amplitude and the starting arrangement: 24 mm, 20 s, the default "
            "liquid.", "",
            "| start | damping ratio (%) | frequency error, fit (%) | "
            "frequency error, zero crossings (%) | outcome |",
            "|---|---|---|---|---|", *slines, ""]


PARTS = {"sweep": part_sweep, "integrator": part_integrator, "buckling": part_buckling,
         "decay": part_decay, "start": part_start, "settling": part_settling,
         "frequency": part_frequency}


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--parts", default=",".join(PARTS), help="comma-separated: " + ", ".join(PARTS))
    ap.add_argument("--quick", action="store_true", help="short runs, coarse only (a smoke test)")
    ap.add_argument("--out", default=str(Path(__file__).resolve().parent / "results"))
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    parts = [p.strip() for p in args.parts.split(",") if p.strip()]
    for p in parts:
        if p not in PARTS:
            raise SystemExit(f"--parts: {p!r} is unknown; valid parts are {', '.join(PARTS)}")
    t0 = time.perf_counter()
    sections = {}
    for p in parts:
        sections[p] = PARTS[p](out, args.quick)
        # each part's section on its own, so that parts can be rerun separately
        (out / f"liquid_mechanism_{p}.md").write_text("\n".join(sections[p]) + "\n")
    merged = ["# The inviscid liquid's mechanism (tank B)", "",
              f"`python benchmarks/liquid_mechanism.py{' --quick' if args.quick else ''}`: "
              "one thread, the shared 2-core machine.", ""]
    for p in PARTS:
        f = out / f"liquid_mechanism_{p}.md"
        if f.exists():
            merged += f.read_text().splitlines() + [""]
    (out / "liquid_mechanism.md").write_text("\n".join(merged) + "\n")
    print("\n".join(merged))
    print(f"wall time {time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
