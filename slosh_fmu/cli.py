"""Command line: ``python -m slosh_fmu run SCENE --out DIR`` (and ``list``, ``cosim``,
``compare``, ``tradeoff``).

``run`` simulates a scene (a shipped scene's name or a path to a TOML file) and writes
``timeseries.csv`` and PNG plots into ``--out``: wall elevations and the slosh force
against linear theory, free-surface snapshots.
"""

from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path

import numba

from . import plots
from .api import cosimulate, simulate
from .cosim.masters import MASTERS
from .errors import ParameterError, SloshError, check_choice, check_positive
from .liquid.registry import FIDELITIES
from .report import report_cosim, report_coupled, report_prescribed
from .scene.loader import available_scenes, load_scene
from .studies.compare import compare
from .studies.tradeoff import make_study, run_study


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m slosh_fmu", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="simulate a scene with the SPH core")
    r.add_argument("scene", help="a shipped scene name (see 'list') or a path to a .toml file")
    r.add_argument("--out", default="out", help="output folder (default: out)")
    r.add_argument("--duration", type=float, default=None, help="override the scene's duration (s)")
    r.add_argument("--dx", type=float, default=None, help="override the particle spacing (m)")
    r.add_argument("--threads", type=int, default=None, help="numba threads (default: all cores)")
    r.add_argument("--no-progress", action="store_true", help="no progress bar")
    c = sub.add_parser("cosim", help="co-simulate a coupled scene: the two FMUs under a master algorithm")
    c.add_argument("scene")
    c.add_argument("--master", default="iqn-ils", choices=MASTERS,
                   help="the master algorithm (default iqn-ils: holds light tanks too)")
    c.add_argument("--step", type=float, default=0.005, help="communication step H (s)")
    c.add_argument("--extrapolation", default="constant", choices=("constant", "linear"),
                   help="the explicit masters' exchanged load: held or extrapolated to mid-step")
    c.add_argument("--out", default="out")
    c.add_argument("--duration", type=float, default=None)
    c.add_argument("--dx", type=float, default=None)
    c.add_argument("--fmu-dir", default="dist", help="where the FMUs are (built there if missing)")
    c.add_argument("--fidelity", default="sph", choices=tuple(FIDELITIES),
                   help="the slosh FMU's liquid model (default: sph)")
    c.add_argument("--no-wall-limit", action="store_true",
                   help="couple at exactly H (no substeps for the tank-wall mode of a light tank)")
    c.add_argument("--no-progress", action="store_true")
    k = sub.add_parser("compare", help="monolithic against each master over a range of H")
    k.add_argument("scene")
    k.add_argument("--steps", default="0.02,0.01,0.005", help="comma-separated H values (s)")
    k.add_argument("--masters", default=",".join(("jacobi", "gauss-seidel", "iqn-ils")))
    k.add_argument("--out", default="out")
    k.add_argument("--duration", type=float, default=None)
    k.add_argument("--dx", type=float, default=None)
    k.add_argument("--fmu-dir", default="dist")
    k.add_argument("--no-wall-limit", action="store_true",
                   help="couple at exactly each H (an order-in-H study)")
    t = sub.add_parser("tradeoff", help="speed-accuracy trade study: one knob family at a time, on Dask")
    t.add_argument("scene")
    t.add_argument("--out", default="out/tradeoff", help="output folder: tradeoff.csv, pareto.png, tradeoff.md")
    t.add_argument("--quick", action="store_true", help="a handful of tiny points (seconds; for tests)")
    t.add_argument("--scheduler", default=None,
                   help="'sync' (in-process) or a dask scheduler address tcp://host:port (default: a local cluster)")
    t.add_argument("--workers", type=int, default=None, help="local cluster workers (default: all cores)")
    t.add_argument("--duration", type=float, default=None, help="simulated time of every point (s)")
    t.add_argument("--dx", type=float, default=None, help="the base point's particle spacing (m)")
    t.add_argument("--no-coupling-points", action="store_true", help="coupled scenes: no H/master points (no FMUs)")
    t.add_argument("--resume", action="store_true", help="skip the points already in the output CSV")
    t.add_argument("--cost", default="wall", choices=("wall", "cpu"),
                   help="the front's cost: the runs' wall time, or their CPU time (steadier on a loaded machine)")
    t.add_argument("--no-progress", action="store_true")
    sub.add_parser("list", help="list the shipped scenes")
    return p


def main(argv=None) -> int:
    args = _parser().parse_args(argv)
    try:
        if args.command == "list":
            for name in available_scenes():
                print(f"{name:24s} {load_scene(name).description}")
            return 0
        if args.command == "run":
            return _run(args)
        if args.command == "cosim":
            return _cosim(args)
        if args.command == "compare":
            return _compare(args)
        if args.command == "tradeoff":
            return _tradeoff(args)
    except SloshError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 1


def _run(args) -> int:
    scene = load_scene(args.scene)
    if args.dx is not None:
        scene = scene.replace(sph={"dx": args.dx})
    if args.threads:
        numba.set_num_threads(args.threads)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    result = simulate(scene, duration=args.duration, progress=not args.no_progress)
    if scene.body is not None:  # a coupled scene: the paper's monolithic solver
        files = report_coupled(scene, result, out)
    else:
        files = report_prescribed(scene, result, out)
    print(f"{scene.name}: {result.message}; {result.particle_count} particles, {result.steps} steps, "
          f"{result.wall_time:.1f} s wall")
    for f in files:
        print(f"  wrote {f}")
    return 0 if result.success else 3


def _coupled_scene(args):
    scene = load_scene(args.scene)
    if scene.body is None:
        raise ParameterError(f"scene {args.scene!r} has no [body] table: co-simulation needs a coupled scene")
    if args.dx is not None:
        scene = scene.replace(sph={"dx": args.dx})
    return scene


def _cosim(args) -> int:
    scene = _coupled_scene(args)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    r = cosimulate(scene, master=args.master, step=args.step, fidelity=args.fidelity,
                   duration=args.duration, fmu_dir=args.fmu_dir,
                   extrapolation=args.extrapolation, progress=not args.no_progress,
                   wall_limit=not args.no_wall_limit)
    subs = int(r.table["substeps"].max()) if len(r.table) else 1
    title = (f"{scene.name}: co-simulation, {args.master}, H = {args.step:g} s"
             + (f" in {subs} substeps" if subs > 1 else ""))
    report_cosim(scene, r, out, title)
    print(f"{scene.name}: {r.message}; {len(r.table) - 1} communication steps, {r.wall_time:.1f} s wall; "
          f"wrote {out / 'timeseries.csv'}, tank_motion.png, coupling.png")
    return 0 if r.success else 3


def _compare(args) -> int:
    scene = _coupled_scene(args)
    steps, masters = _steps(args.steps), tuple(args.masters.split(","))
    for m in masters:   # before the monolithic reference run, not after it
        check_choice("--masters", m, MASTERS)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rows, _ = compare(scene, steps=steps, masters=masters,
                      duration=args.duration, fmu_dir=args.fmu_dir, progress=True,
                      wall_limit=not args.no_wall_limit)
    keys = ["master", "step", "x", "vx", "slosh_Fx", "wall_time", "iterations", "substeps", "success"]
    with open(out / "compare.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys, extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)
    print("| master | H (s) | max abs(x - x_mono) (m) | max abs(v - v_mono) (m/s) | max abs(Fx - Fx_mono) (N/m) | wall (s) | iterations |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['master']} | {r['step']:g} | {r['x']:.3e} | {r['vx']:.3e} | {r['slosh_Fx']:.3e} | "
              f"{r['wall_time']:.1f} | {r['iterations']:.2f} |")
    plots.plot_compare(rows, out / "compare.png", title=scene.name)
    return 0


def _steps(text: str) -> tuple[float, ...]:
    """The communication steps of ``--steps`` (comma-separated numbers > 0, s)."""
    try:
        steps = tuple(float(h) for h in text.split(","))
    except ValueError:
        raise ParameterError(f"--steps = {text!r} must be comma-separated numbers (s)") from None
    for h in steps:
        check_positive("--steps", h)
    return steps


def _tradeoff(args) -> int:
    study = make_study(args.scene, quick=args.quick, base_dx=args.dx, duration=args.duration,
                       coupling_points=not args.no_coupling_points)
    res = run_study(study, args.out, scheduler=args.scheduler, n_workers=args.workers,
                    progress=not args.no_progress, resume=args.resume, cost=args.cost)
    print(res["table"])
    failed = [r for r in res["rows"] if r.get("status") != "ok"]
    for r in failed:
        print(f"  point {r['point_id']} ({r.get('label')}) failed: {r.get('error')}")
    print(f"wrote {res['csv']}, {res['png']}, {Path(args.out) / 'tradeoff.md'}")
    return 0
