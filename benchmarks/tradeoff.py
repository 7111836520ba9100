"""The speed-accuracy trade study, on a local Dask cluster.

For each scene, :func:`slosh_fmu.studies.tradeoff.make_study` builds the points (the base point,
then one knob family at a time: dx, kernel, h/dx, CFL, c0, XSPH, artificial viscosity,
delta-SPH; for coupled scenes also H and the master through the FMUs, and the slosh
FMU's fidelity levels when more than 'sph' exists) and
:func:`slosh_fmu.studies.tradeoff.run_study` runs them with
:func:`slosh_fmu.studies.sweep.run_sweep`,
one numba thread per point, ``--workers`` points at a time.

Shortened so that the whole study fits some 10 minutes on 2 workers once the kernels are
compiled (what each scene runs is printed and written into the results):

- ``paper-a``: the whole 2 s, base dx = 40 mm, dx family 80 to 20 mm, adaptive step
  (the scene's fixed 2e-4 s would make the CFL knob void);
- ``paper-c-30N-1000kg``: 3 s of the 10 s (1.5 push periods), base dx = 20 mm, dx family
  40 to 14 mm;
- ``paper-b`` (early case B, linear up to ~3 s): 2.5 s, base dx = 20 mm, dx 40 to 14 mm.

The front is drawn on CPU time by default (``--cost cpu``): each point runs on one
thread, and on a shared machine its wall time counts the waits for a core.

Writes ``benchmarks/results/tradeoff/<scene>/`` (tradeoff.csv, pareto.png, tradeoff.md,
series/) and ``benchmarks/results/tradeoff.md`` (every scene's recommendation table).

    python benchmarks/tradeoff.py                       # paper-a, paper-c-30N-1000kg, paper-b
    python benchmarks/tradeoff.py --scenes paper-a --workers 2
    python benchmarks/tradeoff.py --resume --retry-failed   # keep what an earlier run finished
    python benchmarks/tradeoff.py --scheduler tcp://host:8786   # an existing Dask cluster
"""

from __future__ import annotations

import argparse
import csv
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
try:
    import slosh_fmu  # noqa: F401
except ImportError:  # pragma: no cover - run from a checkout without installing
    sys.path.insert(0, str(ROOT))

from slosh_fmu.studies.tradeoff import make_study, run_study  # noqa: E402

#: scene -> (base dx (m), duration (s), finest dx of the dx family (m)) of the README study.
PLANS = {
    "paper-a": (0.04, 2.0, 0.02),
    "paper-c-30N-1000kg": (0.02, 3.0, 0.014),
    "paper-b": (0.02, 2.5, 0.014),
}


def drop_failed(csv_path: Path) -> int:
    """Remove the failed rows of a sweep CSV (so that --resume runs them again)."""
    if not csv_path.exists():
        return 0
    with open(csv_path, newline="") as f:
        reader = csv.DictReader(f)
        header, rows = reader.fieldnames, list(reader)
    keep = [r for r in rows if r.get("status") == "ok"]
    with open(csv_path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=header)
        w.writeheader()
        w.writerows(keep)
    return len(rows) - len(keep)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scenes", default=",".join(PLANS))
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--scheduler", default=None)
    p.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "tradeoff"))
    p.add_argument("--resume", action="store_true")
    p.add_argument("--retry-failed", action="store_true", help="with --resume: run the failed points again")
    p.add_argument("--no-coupling-points", action="store_true")
    p.add_argument("--cost", default="cpu", choices=("wall", "cpu"),
                   help="front on the runs' CPU time (default: the machine is shared, wall time counts "
                        "the waits for a core) or wall time")
    args = p.parse_args(argv)
    out = Path(args.out)
    tables = []
    for name in args.scenes.split(","):
        dx, duration, finest = PLANS.get(name, (None, None, None))
        study = make_study(name, base_dx=dx, duration=duration, finest_dx=finest,
                           coupling_points=not args.no_coupling_points)
        folder = out / name
        if args.resume and args.retry_failed:
            n = drop_failed(folder / "tradeoff.csv")
            if n:
                print(f"{name}: {n} failed point(s) will run again")
        n_pts = 1 + sum(len(v) for v in study.families.values())
        print(f"{name}: {n_pts} points, base dx = {study.base['dx']:g} m, {study.duration:g} s simulated, "
              f"reference {study.reference}", flush=True)
        t0 = time.perf_counter()
        res = run_study(study, folder, scheduler=args.scheduler, n_workers=args.workers, resume=args.resume,
                        fmu_dir=ROOT / "dist", cost=args.cost)
        took = time.perf_counter() - t0
        failed = [r for r in res["rows"] if r.get("status") != "ok"]
        print(res["table"])
        for r in failed:
            print(f"  point {r['point_id']} ({r['label']}) failed: {r['error']}")
        print(f"{name}: sweep took {took:.0f} s wall on {args.workers} workers; wrote {folder}", flush=True)
        tables.append(res["table"] + f"\n{n_pts} points, {len(failed)} failed; sweep {took:.0f} s wall on "
                      f"{args.workers} workers. Every point: `{folder.relative_to(ROOT) if folder.is_relative_to(ROOT) else folder}/tradeoff.md`.\n")
    write_summary(out, {name: text for name, text in zip(args.scenes.split(","), tables)})
    return 0


def write_summary(out: Path, fresh: dict) -> Path:
    """benchmarks/results/tradeoff.md: each scene's recommendation table, this run's where
    it ran the scene, else the one in the scene's folder (from an earlier run)."""
    parts = []
    for folder in sorted(p for p in out.iterdir() if (p / "tradeoff.md").exists()):
        text = fresh.get(folder.name)
        if text is None:
            text = (folder / "tradeoff.md").read_text().split("| id |")[0].rstrip() + "\n"
        parts.append(text)
    path = out.parent / "tradeoff.md"
    path.write_text("# Trade study (benchmarks/tradeoff.py)\n\n" + "\n".join(parts))
    return path


if __name__ == "__main__":
    sys.exit(main())
