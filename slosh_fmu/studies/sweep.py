"""Sweeps: independent points run as tasks on Dask, results written as they finish.

:func:`run_sweep` is the one entry point. It takes a picklable top-level function
``fn(point: dict) -> dict`` and a list of points (dicts of parameters), and runs every
point as its own task:

- on a ``dask.distributed`` :class:`~distributed.LocalCluster` by default (worker
  processes, one thread each, numba limited to one thread per worker so that the workers
  do not fight over the cores),
- on an existing scheduler when ``scheduler="tcp://host:port"`` is given (start one with
  ``dask scheduler`` and ``dask worker tcp://host:port --nthreads 1`` on each machine; the
  workers need ``slosh_fmu`` importable),
- in this process, one point after the other, when ``scheduler="sync"`` or
  ``n_workers=0`` (tests, debugging, machines without Dask).

A point that raises is recorded with ``status = "failed"`` and ``error = "ExcType:
message"``; it does not stop the sweep. Every finished point is appended to the CSV at
once (header written once, file flushed), so an interrupted sweep keeps what it had;
``resume=True`` skips the ``point_id``s already in the CSV. When a later point brings a
column the header lacks, the file is rewritten whole with the wider header (atomically,
through a temporary file), so no value is lost.
"""

from __future__ import annotations

import csv
import math
import numbers
import os
import time as _time
from pathlib import Path

from tqdm import tqdm

from ..errors import ParameterError

try:   # an optional dependency (the `sweep` extra): _run_dask says how to install it
    from distributed import Client, LocalCluster, as_completed
    _DISTRIBUTED_MISSING = None
except ImportError as _exc:  # pragma: no cover - depends on the installation
    _DISTRIBUTED_MISSING = _exc

#: The columns every row gets from the engine (after the point's and the result's own).
ENGINE_COLUMNS = ("status", "error", "wall_s")

#: Environment of the LocalCluster's worker processes: one numba/BLAS thread each, since
#: the sweep's parallelism is over points.
WORKER_ENV = {"NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1",
              "MKL_NUM_THREADS": "1", "MPLBACKEND": "Agg"}


def run_sweep(fn, points, out_csv, *, scheduler=None, n_workers=None, progress=True,
              columns=None, resume=False) -> list[dict]:
    """Run ``fn`` on every point; return one row per point, sorted by ``point_id``.

    ``fn(point) -> dict`` must be a picklable top-level function. ``points``: a list of
    dicts; each gets an integer ``point_id`` (its index in the list) if it has none, and
    the ids must be unique. ``out_csv``: the CSV the rows are appended to as the points
    finish. ``scheduler``: None (a LocalCluster of ``n_workers`` processes, default the
    number of cores), ``"sync"`` (in-process, serial) or a scheduler address
    ``"tcp://host:port"``. ``progress``: a tqdm bar over the finished points. ``columns``:
    the leading CSV columns in this order (the others follow as they first appear).
    ``resume``: keep the rows already in ``out_csv`` and skip their point_ids (otherwise
    the file is started afresh).

    A row is the point, updated with the result, plus ``status`` (``"ok"`` or
    ``"failed"``), ``error`` (``"ExcType: message"``; empty in the CSV, None in the rows
    returned, for a success) and ``wall_s`` (the seconds ``fn`` took on its worker). The
    rows returned all have every column of the CSV (None where a row has no value).
    """
    points = _with_ids(points)
    if n_workers is not None and (not isinstance(n_workers, numbers.Integral) or isinstance(n_workers, bool)
                                  or n_workers < 0):
        raise ParameterError(f"n_workers = {n_workers!r} must be an integer >= 0 (0 runs in-process)")
    if not (scheduler is None or scheduler == "sync" or (isinstance(scheduler, str) and "://" in scheduler)):
        raise ParameterError(f"scheduler = {scheduler!r} is unknown; give None (a local cluster), "
                             "'sync' (in-process) or a scheduler address 'tcp://host:port'")
    serial = scheduler == "sync" or (scheduler is None and n_workers == 0)
    out_csv = Path(out_csv)
    writer = _IncrementalCSV(out_csv, columns, resume=resume)
    done = {_as_int_id(r.get("point_id")) for r in writer.rows}
    todo = [p for p in points if p["point_id"] not in done]
    bar = _bar(progress, len(todo), out_csv.stem)
    try:
        if serial:
            _run_serial(fn, todo, writer, bar)
        else:
            _run_dask(fn, todo, writer, bar, scheduler, n_workers)
    finally:
        if bar is not None:
            bar.close()
    cols = writer.header or []
    rows = [{k: (None if r.get(k) == "" else r.get(k)) for k in cols} for r in writer.rows]
    return sorted(rows, key=lambda r: _sort_key(r.get("point_id")))


def run_point(fn, point: dict) -> dict:
    """One point as a row: ``fn(point)`` timed, its exception caught and recorded."""
    t0 = _time.perf_counter()
    row = dict(point)
    try:
        result = fn(dict(point))
        if not isinstance(result, dict):
            raise TypeError(f"the sweep function returned {type(result).__name__}, not a dict")
        row.update(result)
        row.update(point_id=point["point_id"], status="ok", error="")
    except Exception as exc:  # a failed point is data, not the end of the sweep
        row.update(status="failed", error=format_error(exc))
    row["wall_s"] = _time.perf_counter() - t0
    return row


def format_error(exc: BaseException) -> str:
    """``"ExcType: message"`` on one line (the message's first 500 characters)."""
    msg = " ".join(str(exc).split())
    return f"{type(exc).__name__}: {msg[:500]}"


def _sort_key(point_id):
    i = _as_int_id(point_id)
    return (i is None, i if i is not None else 0)


def _run_serial(fn, todo, writer, bar) -> None:
    for p in todo:
        writer.append(run_point(fn, p))
        if bar is not None:
            bar.update(1)


def _run_dask(fn, todo, writer, bar, scheduler, n_workers) -> None:
    if _DISTRIBUTED_MISSING is not None:  # pragma: no cover - depends on the installation
        raise ParameterError(f"scheduler: Dask sweeps need dask.distributed "
                             f"({_DISTRIBUTED_MISSING}; pip install 'slosh-fmu[sweep]'); or "
                             "use scheduler='sync'")
    if not todo:
        return
    cluster = None
    if scheduler is None:
        n = int(n_workers) if n_workers is not None else (os.cpu_count() or 1)
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                               dashboard_address=None, env=dict(WORKER_ENV), silence_logs=40)
        client = Client(cluster)
    else:
        client = Client(scheduler)
    try:
        futures = {client.submit(run_point, fn, p, pure=False, key=f"sweep-point-{p['point_id']}-{os.getpid()}-{_time.time_ns()}"): p
                   for p in todo}
        for fut in as_completed(futures):
            p = futures[fut]
            try:
                row = fut.result()
            except Exception as exc:  # the worker died (KilledWorker) or the task could not run
                row = dict(p, status="failed", error=format_error(exc), wall_s=math.nan)
            writer.append(row)
            if bar is not None:
                bar.update(1)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _with_ids(points) -> list[dict]:
    out = []
    for i, p in enumerate(points):
        if not isinstance(p, dict):
            raise ParameterError(f"points[{i}] = {p!r} is not a dict of parameters")
        q = dict(p)
        q.setdefault("point_id", i)
        q["point_id"] = _as_int_id(q["point_id"])
        if q["point_id"] is None:
            raise ParameterError(f"points[{i}]['point_id'] = {p['point_id']!r} must be an integer")
        out.append(q)
    ids = [q["point_id"] for q in out]
    if len(set(ids)) != len(ids):
        dup = sorted({i for i in ids if ids.count(i) > 1})
        raise ParameterError(f"point_id values {dup} are repeated; each point needs its own id")
    return out


def _as_int_id(v):
    if isinstance(v, bool):
        return None
    if isinstance(v, int):
        return v
    try:
        f = float(v)
    except (TypeError, ValueError):
        return None
    return int(f) if f.is_integer() else None


def _bar(enabled, total, name):
    if not enabled:
        return None
    return tqdm(total=total, desc=f"sweep {name}", unit="point")


def parse_value(text: str):
    """A CSV cell back to int, float or str ('' -> None)."""
    if text == "":
        return None
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def read_rows(path) -> list[dict]:
    """The rows of a sweep CSV, values parsed back (:func:`parse_value`)."""
    with open(path, newline="") as f:
        return [{k: parse_value(v) for k, v in r.items()} for r in csv.DictReader(f)]


def write_rows(path, rows, columns=None) -> Path:
    """Write ``rows`` (dicts) as a sweep CSV at once: ``columns`` first, then every other
    key in order of appearance, the engine's columns last (atomically, via a .tmp file)."""
    path = Path(path)
    w = _IncrementalCSV(path, columns, resume=False)
    for r in rows:
        w.rows.append(r)
        w.header = w._columns_for(r)
    if w.header is not None:
        w._rewrite()
    return path


class _IncrementalCSV:
    """A CSV that grows one row at a time: header once, each row flushed and fsynced; a
    new column rewrites the file whole with the wider header."""

    def __init__(self, path: Path, columns, *, resume: bool):
        self.path = path
        self.lead = list(columns or [])
        self.rows: list[dict] = []
        self.header: list[str] | None = None
        path.parent.mkdir(parents=True, exist_ok=True)
        if resume and path.exists() and path.stat().st_size > 0:
            with open(path, newline="") as f:
                reader = csv.DictReader(f)
                self.header = list(reader.fieldnames or [])
                self.rows = [{k: parse_value(v) for k, v in r.items()} for r in reader]
        elif path.exists():
            path.unlink()

    def _columns_for(self, row: dict) -> list[str]:
        cols = list(self.header) if self.header else list(self.lead)
        if "point_id" not in cols:
            cols.insert(0, "point_id")
        for k in row:
            if k not in cols and k not in ENGINE_COLUMNS:
                cols.append(k)
        for k in ENGINE_COLUMNS:
            if k not in cols:
                cols.append(k)
        return cols

    def append(self, row: dict) -> None:
        self.rows.append(row)
        cols = self._columns_for(row)
        if self.header is None or not self.path.exists():
            self.header = cols
            self._rewrite()
        elif cols != self.header:
            self.header = cols
            self._rewrite()
        else:
            with open(self.path, "a", newline="") as f:
                csv.DictWriter(f, fieldnames=self.header, restval="").writerow(_cells(row, self.header))
                f.flush()
                os.fsync(f.fileno())

    def _rewrite(self) -> None:
        tmp = self.path.with_name(self.path.name + ".tmp")
        with open(tmp, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=self.header, restval="")
            w.writeheader()
            for r in self.rows:
                w.writerow(_cells(r, self.header))
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, self.path)


def _cells(row: dict, header) -> dict:
    return {k: ("" if row.get(k) is None else row.get(k)) for k in header}


__all__ = ["run_sweep", "run_point", "read_rows", "write_rows", "format_error", "parse_value"]
