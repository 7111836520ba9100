"""Stability matrix: scheme x condition -> stable / unstable, with the error.

Schemes: the monolithic solver (``slosh_fmu.simulation.monolithic``) and the masters over
the two FMUs (``jacobi``, ``gauss-seidel``, ``aitken``, ``iqn-ils``;
``slosh_fmu.cosim.masters``). Conditions (coarse: the machine is 2 shared cores; the
resolution of each is printed in the table):

- mass ratio m_liq / m_tank = 0.1, 1, 10, 100 for tank B's liquid (184 kg/m, case C with
  the 500 N push) and tank A's (2000 kg/m), the tank mass lowered;
- communication step H = 1e-4, 1e-3, 0.01, 0.05 s (case C, 30 N, 100 kg/m);
- violent sloshing: case B's tank (L = 0.96 m, d = 0.192 m) with the lid lowered to 0.5 m,
  pushed at 1.038 omega_1 with the force that moves the frozen system by D = 0.05 m; and a
  70 % fill pushed at its omega_1 (D = 0.02 m); lid impacts: the same with the lid at 0.3 m
  and the 70 % fill pushed to D = 0.05 m;
- fill depth 5 %, 25 %, 50 %, 95 % of the tank height (case C, 30 N, 100 kg/m);
- the pendulum scene released from 80 degrees.

Every condition runs the default liquid with its automatic sound speed: only the particle
spacing is set per condition (coarse, for the run time).

The masters run with the tank-wall limit on H (``slosh_fmu.cosim.masters``, default; theory.md
eq. (77)); ``--no-wall-limit`` reproduces the matrix without it; ``--wall-pressure field``
runs every condition with the conservative wall field (``slosh_fmu.sph.wall_field``);
``--cfl 0.3`` with a longer step (theory.md eq. (39)).

A run is *unstable* when it stops (a step check fails in the liquid or the master cannot
continue) or when its momentum balance or its error against the monolithic run is off by
more than 100 % (the explicit added-mass instability can grow without tripping a check in
a short run, and a rattling light tank can keep the momentum balance). The error is
max |s - s_mono| / max |s_mono| over the common output times, s = vx (prismatic joint) or
omega (pendulum). For the monolithic solver the cell gives the liquid's largest density
error max |rho/rho0 - 1| instead.

The points run as a sweep (``slosh_fmu.studies.sweep.run_sweep``: Dask, one task per point, rows
appended to the CSV as they finish; ``--workers 0`` runs them in this process). Each cell
also gives the momentum balance max |P - J| / max |J| (P = m_tank vx + liquid_px, J the
push's impulse: an independent reference for the prismatic cases).

    python benchmarks/stability_matrix.py [--workers 2] [--out benchmarks/results] [--only GROUPS]

Writes ``stability_matrix.csv`` (one row per run) and ``stability_matrix.md`` (the table)
to ``--out``; the runs' time series go to ``--work``.
"""

from __future__ import annotations

import argparse
import math
import tempfile
import time
from pathlib import Path

import numpy as np

SCHEMES = ("monolithic", "jacobi", "gauss-seidel", "aitken", "iqn-ils")
H_DEFAULT = 0.01


def _omega1(length, depth, g=9.81):
    k = math.pi / length
    return math.sqrt(g * k * math.tanh(k * depth))


def conditions() -> list[dict]:
    """Every condition: its group, label, base scene and overrides, H, duration."""
    out = []
    for liquid, scene, dx, m_liq in (("B", "paper-c-500N-100kg", 0.048, 0.96 * 0.192 * 1000.0),
                                     ("A", "paper-c-heavy-500N-1000kg", 0.1, 2000.0)):
        for ratio in (0.1, 1.0, 10.0, 100.0):
            out.append(dict(group="mass ratio", label=f"tank {liquid}, m_liq/m = {ratio:g}",
                            scene=scene, sph={"dx": dx}, body={"mass": m_liq / ratio},
                            H=H_DEFAULT, duration=0.5))
    for h in (1e-4, 1e-3, 0.01, 0.05):
        out.append(dict(group="comm. step", label=f"H = {h:g} s", scene="paper-c-30N-100kg",
                        sph={"dx": 0.048}, H=h, duration=0.5 if h < 0.05 else 1.0))
    w_b = 1.038 * _omega1(0.96, 0.192)
    m_b = 0.96 * 0.192 * 1000.0
    out.append(dict(group="violent", label="case B, lid 0.5 m, D = 0.05 m at 1.038 w1",
                    scene="paper-c-30N-100kg", tank={"height": 0.5}, sph={"dx": 0.048},
                    body={"push_amplitude": (100.0 + m_b) * w_b**2 * 0.05, "push_omega": w_b},
                    H=H_DEFAULT, duration=3.0))
    w_70 = _omega1(0.96, 0.7)
    out.append(dict(group="violent", label="70 % fill, D = 0.02 m at w1", scene="paper-c-30N-100kg",
                    liquid={"fill_depth": 0.7}, sph={"dx": 0.048},
                    body={"push_amplitude": (100.0 + 672.0) * w_70**2 * 0.02, "push_omega": w_70},
                    H=H_DEFAULT, duration=2.0))
    for fill in (0.05, 0.25, 0.5, 0.95):
        dx = min(0.048, fill / 4.0)
        out.append(dict(group="fill", label=f"fill {fill * 100:g} %", scene="paper-c-30N-100kg",
                        liquid={"fill_depth": fill}, sph={"dx": dx}, H=H_DEFAULT, duration=0.5))
    phi0 = math.radians(80.0)
    out.append(dict(group="pitch", label="pendulum from 80 deg", scene="pendulum",
                    sph={"dx": 0.02},
                    body={"phi0": phi0, "x0": math.sin(phi0), "y0": 1.0 - math.cos(phi0),
                          "omega0": 0.0, "vx0": 0.0}, H=H_DEFAULT, duration=1.0))
    # lid impact: the violent cases with the lid lowered to 0.3 m (case B's crest reached
    # 0.39 m above the floor under the 0.5 m lid) and the 70 % fill pushed to D = 0.05 m
    case_b, fill_70 = [c for c in out if c["group"] == "violent"]
    out.append(dict(case_b, group="lid impact", label="case B, lid 0.3 m, D = 0.05 m at 1.038 w1",
                    tank={"height": 0.3}))
    out.append(dict(fill_70, group="lid impact", label="70 % fill, D = 0.05 m at w1",
                    body={"push_amplitude": (100.0 + 672.0) * w_70**2 * 0.05, "push_omega": w_70}))
    for i, c in enumerate(out):
        c["condition_id"] = i
    return out


def make_scene(point: dict):
    from slosh_fmu.scene.loader import load_scene
    scene = load_scene(point["scene"])
    sections = {k: point[k] for k in ("tank", "liquid", "sph", "body") if point.get(k)}
    return scene.replace(**sections)


def run_point(point: dict) -> dict:
    """One scheme on one condition; the time series goes to ``point['series']``."""
    scene = make_scene(point)
    series = Path(point["series"])
    t0 = time.perf_counter()
    if point["scheme"] == "monolithic":
        from slosh_fmu.simulation.monolithic import simulate_coupled
        scene = scene.replace(output={"sample_interval": point["H"]})
        r = simulate_coupled(scene, duration=point["duration"])
        table = r.table
        names = table.dtype.names
        np.savetxt(series, np.column_stack([table[n] for n in names]), delimiter=",",
                   header=",".join(names), comments="", fmt="%.10g")
        extra = {"density_error_max": float(np.nanmax(table["density_error_max"]))
                 if "density_error_max" in names and len(table) else math.nan,
                 "iterations": 1.0, "substeps": 1.0}
    else:
        from slosh_fmu.cosim.run import cosimulate
        r = cosimulate(scene, master=point["scheme"], step=point["H"],
                       duration=point["duration"], fmu_dir=point["fmu_dir"], out_csv=series,
                       wall_limit=point.get("wall_limit", True),
                       wall_span=point.get("wall_span"))
        table = r.table
        extra = {"iterations": float(np.mean(table["iterations"][1:])) if len(table) > 1 else 0.0,
                 "halvings": float(np.sum(table["halvings"])),
                 "substeps": float(np.max(table["substeps"])) if len(table) else 0.0}
    t_last = float(table["time"][-1]) if len(table) else 0.0
    return dict(success=bool(r.success), t_last=t_last, message=str(r.message)[:300],
                run_wall_s=time.perf_counter() - t0, **extra)


def _series(path):
    try:
        return np.genfromtxt(path, delimiter=",", names=True)
    except (OSError, ValueError):
        return None


def relative_error(ref, run, signal) -> float:
    if ref is None or run is None or ref.size < 2 or run.size < 2:
        return math.nan
    ra = np.round(np.atleast_1d(ref["time"]), 9)
    rb = np.round(np.atleast_1d(run["time"]), 9)
    _, ia, ib = np.intersect1d(ra, rb, return_indices=True)
    if ia.size < 2:
        return math.nan
    a, b = np.atleast_1d(ref[signal])[ia], np.atleast_1d(run[signal])[ib]
    scale = float(np.max(np.abs(a)))
    return float(np.max(np.abs(b - a))) / scale if scale > 0 else math.nan


def momentum_error(point, run) -> float:
    """max |P - J| / max |J| for a tank on the frictionless floor (joint prismatic-x):
    P = m vx + liquid_px the system's momentum along x, J = F0 (1 - cos(W t)) / W the
    push's impulse (an independent reference: nothing else acts along x)."""
    if run is None or run.size < 2:
        return math.nan
    spec = make_scene(point).body
    if spec.joint != "prismatic-x":
        return math.nan
    f0, w, m = spec.push_amplitude, spec.push_omega, spec.mass
    t = np.atleast_1d(run["time"])
    p = m * np.atleast_1d(run["vx"]) + np.atleast_1d(run["liquid_px"])
    j = f0 * (1.0 - np.cos(w * t)) / w
    return float(np.max(np.abs(p - j)) / np.max(np.abs(j))) if np.max(np.abs(j)) > 0 else math.nan


def cell(row, err, mom) -> str:
    """unstable: the run stopped, or its momentum balance or its error against the
    monolithic run is off by more than 100 % (a tank rattling against the liquid's wall
    layer can keep the momentum balance while its velocity is several times wrong)."""
    if str(row.get("success")) != "True" or row.get("status") != "ok":   # CSV: 'True'/'False'
        return f"**unstable**: stops at {float(row.get('t_last') or 0):.3g} s"
    bad = (not math.isnan(mom) and mom > 1.0) or (not math.isnan(err) and err > 1.0)
    parts = []
    if row["scheme"] == "monolithic":
        parts.append(f"density {row['density_error_max']:.2g}")
    elif not math.isnan(err):
        parts.append(f"err {err:.2g}")
    if not math.isnan(mom):
        parts.append(f"mom {mom:.1g}")
    return ("**unstable**: " if bad else "stable: ") + ", ".join(parts)


def main(argv=None) -> None:
    from slosh_fmu.cosim.masters import IMPLICIT_WALL_SPAN
    from slosh_fmu.cosim.run import ensure_fmus
    from slosh_fmu.studies.sweep import run_sweep

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=2, help="Dask workers (0: this process)")
    ap.add_argument("--out", default="benchmarks/results")
    ap.add_argument("--only", default="", help="comma-separated groups to run")
    ap.add_argument("--resume", action="store_true")
    ap.add_argument("--no-wall-limit", action="store_true",
                    help="masters without the tank-wall limit on H")
    ap.add_argument("--wall-span", type=float, default=None,
                    help="kappa of theory.md eq. (77) for every master (default: the "
                    "masters' own, 1 explicit, slosh_fmu.cosim.masters.IMPLICIT_WALL_SPAN "
                    "iterative)")
    ap.add_argument("--wall-pressure", default=None, choices=("ghost", "field"),
                    help="override every condition's [sph] wall_pressure")
    ap.add_argument("--cfl", type=float, default=None,
                    help="override every condition's [sph] cfl (theory.md eq. (39))")
    ap.add_argument("--table-only", action="store_true",
                    help="rebuild the table from the CSV and the saved series, run nothing")
    ap.add_argument("--work", default="", help="folder for the FMUs and the runs' time series "
                    "(default: a new temporary folder; give the same one with --resume)")
    args = ap.parse_args(argv)
    out = Path(args.out)
    work = Path(args.work or tempfile.mkdtemp(prefix="stability_"))
    series_dir = work / "series"
    series_dir.mkdir(parents=True, exist_ok=True)
    fmu_dir = str((work / "fmus").resolve())
    if not args.table_only:
        ensure_fmus(fmu_dir)
    conds = conditions()
    if args.only:
        keep = set(args.only.split(","))
        conds = [c for c in conds if c["group"] in keep]
    points = []
    for c in conds:
        for scheme in SCHEMES:
            if c["group"] == "comm. step" and scheme == "monolithic" and c["H"] != H_DEFAULT:
                continue       # H is the masters' parameter: one monolithic reference
            pid = c["condition_id"] * 10 + SCHEMES.index(scheme)
            p = {k: v for k, v in c.items()}
            for k in ("tank", "liquid", "sph", "body"):
                p.setdefault(k, None)
            if args.wall_pressure:
                p["sph"] = {**(p["sph"] or {}), "wall_pressure": args.wall_pressure}
            if args.cfl is not None:
                p["sph"] = {**(p["sph"] or {}), "cfl": args.cfl}
            p.update(point_id=pid, scheme=scheme, fmu_dir=fmu_dir, wall_limit=not args.no_wall_limit,
                     wall_span=args.wall_span,
                     series=str((series_dir / f"{pid:04d}.csv").resolve()))
            points.append(p)
    t0 = time.perf_counter()
    if args.table_only:
        from slosh_fmu.studies.sweep import read_rows
        rows, points = read_rows(out / "stability_matrix.csv"), []
    else:
        rows = run_sweep(run_point, points, out / "stability_matrix.csv",
                         scheduler="sync" if args.workers == 0 else None,
                         n_workers=args.workers or None, progress=False,
                         columns=["condition_id", "group", "label", "scheme", "H", "duration"],
                         resume=args.resume)
    wall = time.perf_counter() - t0
    by = {(r["condition_id"], r["scheme"]): r for r in rows}
    ref_of = {}
    for c in conditions():
        cid = c["condition_id"]
        if c["group"] == "comm. step":     # the monolithic run at the default H
            cid = next(x["condition_id"] for x in conditions()
                       if x["group"] == "comm. step" and x["H"] == H_DEFAULT)
        ref_of[c["condition_id"]] = cid
    lines = ["| group | condition | " + " | ".join(SCHEMES) + " |",
             "|---|---|" + "---|" * len(SCHEMES)]
    for c in conditions():
        if not any(k[0] == c["condition_id"] for k in by):
            continue
        signal = "omega" if c["scene"] == "pendulum" else "vx"
        ref_row = by.get((ref_of[c["condition_id"]], "monolithic"))
        ref = _series(ref_row["series"]) if ref_row and str(ref_row.get("success")) == "True" else None
        cells = []
        for scheme in SCHEMES:
            row = by.get((c["condition_id"], scheme))
            if row is None:
                cells.append("(monolithic has no H)" if scheme == "monolithic" else "—")
                continue
            run = _series(row["series"])
            err = relative_error(ref, run, signal) if scheme != "monolithic" else math.nan
            mom = momentum_error(c, run)
            subs = float(row.get("substeps") or 1) if scheme != "monolithic" else 1.0
            cells.append(cell(row, err, mom) + (f" [{subs:.0f}]" if subs > 1 else ""))
        dx = (c.get("sph") or {}).get("dx")
        lines.append(f"| {c['group']} | {c['label']} (dx {dx:g} m, {c['duration']:g} s, "
                     f"H {c['H']:g} s) | " + " | ".join(cells) + " |")
    text = ("# Stability matrix\n\n"
            + (f"{len(rows)} runs (table rebuilt from the CSV). " if args.table_only else
               f"{len(rows)} runs ({len(points)} in this call, {wall:.0f} s wall on "
               f"{args.workers or 1} worker(s)). ")
            + (f"wall_pressure = {args.wall_pressure} in every condition. " if args.wall_pressure else "")
            + (f"cfl = {args.cfl:g} in every condition. " if args.cfl is not None else "")
            + ("Masters without the tank-wall limit. " if args.no_wall_limit else
               "Masters with the tank-wall limit (H split into substeps of omega_w h <= "
               "0.25 kappa, theory.md eq. (77): kappa = "
               + (f"{args.wall_span:g} for every master" if args.wall_span is not None else
                  f"1 for the explicit masters, {IMPLICIT_WALL_SPAN:g} for the iterative ones")
               + "; the most substeps per step in brackets). ")
            + "Error: "
            "max |s - s_mono| / max |s_mono| (s = vx, pendulum omega) against the monolithic "
            "run of the same condition; mom: the momentum balance max |P - J| / max |J| "
            "(tank + liquid momentum against the push's impulse); density: the monolithic "
            "run's max |rho/rho0 - 1|. Unstable = the run stops, or mom or err > 1.\n\n"
            + "\n".join(lines) + "\n")
    (out / "stability_matrix.md").write_text(text)
    print(text)
    for r in rows:
        if str(r.get("success")) != "True":
            print(f"[{r['point_id']}] {r['label']} / {r['scheme']}: {r.get('message') or r.get('error')}")


if __name__ == "__main__":
    main()
