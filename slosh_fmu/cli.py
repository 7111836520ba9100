"""Command line: ``python -m slosh_fmu run SCENE --out DIR`` (and ``list``).

``run`` simulates a scene (a shipped scene's name or a path to a TOML file) and writes
``timeseries.csv`` and PNG plots into ``--out``: wall elevations and the slosh force
against linear theory, free-surface snapshots.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .errors import SloshError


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
    sub.add_parser("list", help="list the shipped scenes")
    return p


def main(argv=None) -> int:
    args = _parser().parse_args(argv)
    try:
        if args.command == "list":
            from .scene import available_scenes, load_scene
            for name in available_scenes():
                print(f"{name:24s} {load_scene(name).description}")
            return 0
        if args.command == "run":
            return _run(args)
    except SloshError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 1


def _run(args) -> int:
    from .scene import load_scene
    scene = load_scene(args.scene)
    if args.dx is not None:
        scene = scene.replace(sph={"dx": args.dx})
    if args.threads:
        import numba
        numba.set_num_threads(args.threads)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    if scene.body is not None:  # a coupled scene: the paper's monolithic solver
        from .monolithic import simulate_coupled
        from .report import report_coupled
        result = simulate_coupled(scene, duration=args.duration, progress=not args.no_progress)
        files = report_coupled(scene, result, out)
    else:
        from .report import report_prescribed
        from .simulate import simulate
        result = simulate(scene, duration=args.duration, progress=not args.no_progress)
        files = report_prescribed(scene, result, out)
    print(f"{scene.name}: {result.message}; {result.particle_count} particles, {result.steps} steps, "
          f"{result.wall_time:.1f} s wall")
    for f in files:
        print(f"  wrote {f}")
    return 0 if result.success else 3
