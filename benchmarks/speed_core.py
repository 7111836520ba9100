"""Speed of the SPH core: microseconds per particle per time step, and where it goes.

Case B geometry (tank 0.96 m x 1.0 m, depth 0.192 m) under the case-B sway
(:class:`slosh_fmu.motion.SwaySine`, D = 5 mm, omega = 4.387 rad/s), the paper preset
(XSPH 0.3, inviscid, no AV, no delta-SPH, free-slip), at dx = 10 mm and 5 mm, for the
Wendland C2 kernel (support 2h) and the paper's Gaussian (support 3h), both at h = 1.3 dx.

Each configuration is timed, after a warm-up, as the median over repeats of N calls of
``SPHSolver.step`` (each repeat restarts from the same state after the warm-up, so every
batch does the same work) (the whole step: kick, drift, wall guard, ``forces.evaluate``, frame
terms, second kick), and of N calls of ``forces.evaluate`` alone on the same state. The
thread modes are interleaved within each repeat, so their ratios are measured under the
same machine load:

- ``serial``: one thread, the serial pair loops (``numba.set_num_threads(1)``);
- ``prange x1``: the threaded (prange) pair loops run on one thread;
- ``prange xN``: the threaded pair loops on all N cores.

Then a profile of ``evaluate`` by its pieces, calling the numba functions of
``boundaries``, ``neighbours`` and ``forces`` directly on the same data (the gather and
scatter loops, inline in ``evaluate``, are copied here), the neighbour statistics
(candidates scanned, neighbours within the support), the rest of the step by its pieces,
the driver's per-step checks, and the wall time of the whole of paper case A at its
paper settings.

    python benchmarks/speed_core.py            # everything (about 8 min on 2 cores)
    python benchmarks/speed_core.py --quick    # dx = 10 mm only, fewer repeats, no case A

Writes ``benchmarks/results/speed_core.md``. Timings on a shared 2-core machine are noisy:
the table gives medians and, for single-thread runs, CPU time / wall time (below 1 the
process was waiting for a core).
"""

from __future__ import annotations

import argparse
import inspect
import math
import os
import platform
import statistics
import sys
import time
from pathlib import Path

import numba as nb
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:  # run from a checkout without `pip install -e .`
    sys.path.insert(0, str(ROOT))

from slosh_fmu import boundaries, forces, neighbours  # noqa: E402
from slosh_fmu.frame import frame_terms, relative_acceleration  # noqa: E402
from slosh_fmu.motion import SwaySine  # noqa: E402
from slosh_fmu.scene import load_scene, sph_config  # noqa: E402
from slosh_fmu.simulate import simulate  # noqa: E402
from slosh_fmu.solver import SPHSolver  # noqa: E402

RESULTS = ROOT / "benchmarks" / "results"
KERNELS = ("wendland-c2", "gaussian")
H_OVER_DX = 1.3
TARGET_US = 0.5  # issue 2: first target, one thread, Wendland C2 at h = 1.3 dx
SCALE = ("PySPH 1.0b2: 1.13 us (1 thread, its sloshing example); DualSPHysics 5.4 CPU: "
         "0.7-0.8 us (1 thread), 0.42 us (2 threads); target 0.5 us (1 thread, Wendland C2, "
         "h = 1.3 dx)")
ALL_THREADS = nb.config.NUMBA_NUM_THREADS
#: which clock the one-thread breakdowns use: 1 = process CPU time (robust on a shared
#: machine: time spent waiting for a core is not counted), 0 = wall time
CLOCK = 1


# --------------------------------------------------------------------- set-up
def case_b_solver(dx: float, kernel: str) -> tuple[SPHSolver, SwaySine]:
    scene = load_scene("paper-b").replace(sph={"dx": dx, "kernel": kernel, "h_over_dx": H_OVER_DX})
    motion = SwaySine(amplitude=scene.motion["amplitude"], omega=scene.motion["omega"])
    cfg = sph_config(scene.tank, scene.liquid, scene.sph, max_accel=motion.max_accel)
    return SPHSolver(cfg, kinematics=motion.kinematics(0.0)), motion


def set_mode(solver: SPHSolver, mode: str) -> None:
    """Threads and the solver's choice of pair loops for a thread mode."""
    threaded = mode != "serial"
    nb.set_num_threads(ALL_THREADS if mode == "prange xN" else 1)
    if hasattr(solver, "parallel"):
        solver.parallel = threaded
    elif not threaded:  # an older core without a serial path: only prange exists
        pass


def evaluate_args(solver: SPHSolver) -> tuple:
    """The arguments of ``forces.evaluate`` exactly as the solver passes them."""
    s, c = solver.state, solver.cfg
    args = [s.x, s.y, s.vx, s.vy, s.rho, s.m, c.length, c.height, c.noslip,
            solver.pair_params(solver.kin.phi)]
    params = inspect.signature(forces.evaluate.py_func).parameters
    if "parallel" in params:
        args.append(bool(getattr(solver, "parallel", True)))
    return tuple(args)


def timed(fn, n: int) -> tuple[float, float]:
    """(wall, cpu) seconds per call over n calls."""
    w0, c0 = time.perf_counter(), time.process_time()
    for _ in range(n):
        fn()
    return (time.perf_counter() - w0) / n, (time.process_time() - c0) / n


def stepper(solver: SPHSolver, motion: SwaySine, dt: float):
    def one():
        t_next = solver.time + dt
        solver.step(dt, motion.kinematics(t_next))
        solver.time = t_next
    return one


# --------------------------------------------------------------------- copies of evaluate's inline loops
@nb.njit(cache=True)
def concat(x, gx):
    out = np.empty(x.shape[0] + gx.shape[0])
    out[:x.shape[0]] = x
    out[x.shape[0]:] = gx
    return out


@nb.njit(cache=True)
def gather(order, n, ax_, ay_, vx, vy, rho, p, m, gvx, gvy, grho, gp, gm):
    """The gather of ``forces.evaluate``: fluid and ghost data in cell order."""
    nt = order.shape[0]
    xs = np.empty(nt)
    ys = np.empty(nt)
    vxs = np.empty(nt)
    vys = np.empty(nt)
    rhos = np.empty(nt)
    ps = np.empty(nt)
    ms = np.empty(nt)
    ghost = np.empty(nt, np.bool_)
    for k in range(nt):
        o = order[k]
        xs[k] = ax_[o]
        ys[k] = ay_[o]
        if o < n:
            vxs[k] = vx[o]
            vys[k] = vy[o]
            rhos[k] = rho[o]
            ps[k] = p[o]
            ms[k] = m[o]
            ghost[k] = False
        else:
            g = o - n
            vxs[k] = gvx[g]
            vys[k] = gvy[g]
            rhos[k] = grho[g]
            ps[k] = gp[g]
            ms[k] = gm[g]
            ghost[k] = True
    return xs, ys, vxs, vys, rhos, ps, ms, ghost


@nb.njit(cache=True)
def scatter(order, n, out_s):
    out = np.empty((n, 7))
    for k in range(order.shape[0]):
        o = order[k]
        if o < n:
            out[o, :] = out_s[k, :]
    return out


@nb.njit(cache=True)
def neighbour_stats(xs, ys, ghost, start, xmin, ymin, cell, ncx, ncy, rs):
    """Per fluid slot: candidates scanned in the 3 x 3 cells, neighbours within rs
    (fluid and ghost), and the same within rs for a grid of cells rs/2 scanned 5 x 5."""
    inv = 1.0 / cell
    rs2 = rs * rs
    cand = 0
    hits = 0
    nfluid = 0
    for i in range(xs.shape[0]):
        if ghost[i]:
            continue
        nfluid += 1
        cx, cy = neighbours.cell_of(xs[i], ys[i], xmin, ymin, inv, ncx, ncy)
        for ny in range(max(cy - 1, 0), min(cy + 2, ncy)):
            for nx in range(max(cx - 1, 0), min(cx + 2, ncx)):
                c = ny * ncx + nx
                for j in range(start[c], start[c + 1]):
                    cand += 1
                    rx = xs[i] - xs[j]
                    ry = ys[i] - ys[j]
                    r2 = rx * rx + ry * ry
                    if r2 < rs2 and r2 >= 1e-24:
                        hits += 1
    return nfluid, cand, hits


@nb.njit(cache=True)
def scan_only(xs, ys, ghost, start, xmin, ymin, cell, ncx, ncy, rs, out):
    """The pair loops' candidate scan and distance test alone (no kernel, no physics):
    what the cell list costs before any interaction is computed."""
    inv = 1.0 / cell
    rs2 = rs * rs
    for i in range(xs.shape[0]):
        if ghost[i]:
            continue
        acc = 0.0
        cx, cy = neighbours.cell_of(xs[i], ys[i], xmin, ymin, inv, ncx, ncy)
        for ny in range(max(cy - 1, 0), min(cy + 2, ncy)):
            for nx in range(max(cx - 1, 0), min(cx + 2, ncx)):
                c = ny * ncx + nx
                for j in range(start[c], start[c + 1]):
                    rx = xs[i] - xs[j]
                    ry = ys[i] - ys[j]
                    r2 = rx * rx + ry * ry
                    if r2 >= rs2 or r2 < 1e-24:
                        continue
                    acc += r2
        out[i] = acc


# --------------------------------------------------------------------- experiments (not the core)
# Candidate rewrites of the paper-preset pair loop (inviscid, no AV, no delta-SPH), timed on
# the same sorted data as forces.interactions and checked against it, to put numbers on the
# suggestions. They are measurements, not code the solver uses.
_GAUSS_C = 1.0 / (math.pi * (1.0 - 10.0 * math.exp(-9.0)))
_E9 = math.exp(-9.0)
_WEND_C = 7.0 / (4.0 * math.pi)


@nb.njit(cache=True, inline="always")
def _w_dw_over_r(kind, r, h):
    """W and (dW/dr)/r from one evaluation (one exp for the Gaussian)."""
    q = r / h
    if kind == 0:
        e = math.exp(-q * q)
        c = _GAUSS_C / (h * h)
        return c * (e - _E9), -2.0 * c * e / (h * h)
    t = 1.0 - 0.5 * q
    t3 = t * t * t
    c = _WEND_C / (h * h)
    return c * t3 * t * (2.0 * q + 1.0), -5.0 * c * t3 / (h * h)


@nb.njit(cache=True)
def per_particle_terms(ps, rhos, ms, ghost):
    """p/rho^2 (clamped copy for fluid-ghost pairs) and m/rho, once per particle."""
    n = ps.shape[0]
    pr = np.empty(n)
    prc = np.empty(n)
    vol = np.empty(n)
    for k in range(n):
        inv = 1.0 / (rhos[k] * rhos[k])
        pr[k] = ps[k] * inv
        prc[k] = max(ps[k], 0.0) * inv
        vol[k] = ms[k] / rhos[k]
    return pr, prc, vol


@nb.njit(cache=True)
def lean_gather(xs, ys, vxs, vys, rhos, ps, ms, ghost, start, pp, out):
    """forces.interactions for the paper preset, with one fused kernel evaluation per pair
    and p/rho^2, m/rho precomputed per particle (no divisions in the pair)."""
    pr, prc, vol = per_particle_terms(ps, rhos, ms, ghost)
    inv = 1.0 / pp.cell
    rs2 = pp.rs * pp.rs
    h = pp.h
    kind = pp.kernel
    for i in range(xs.shape[0]):
        if ghost[i]:
            continue
        xi = xs[i]
        yi = ys[i]
        vxi = vxs[i]
        vyi = vys[i]
        pri = pr[i]
        prci = prc[i]
        fx = 0.0
        fy = 0.0
        drho = 0.0
        xsx = 0.0
        xsy = 0.0
        wfx = 0.0
        wfy = 0.0
        cx, cy = neighbours.cell_of(xi, yi, pp.xmin, pp.ymin, inv, pp.ncx, pp.ncy)
        for ny in range(max(cy - 1, 0), min(cy + 2, pp.ncy)):
            for nx in range(max(cx - 1, 0), min(cx + 2, pp.ncx)):
                c = ny * pp.ncx + nx
                for j in range(start[c], start[c + 1]):
                    rx = xi - xs[j]
                    ry = yi - ys[j]
                    r2 = rx * rx + ry * ry
                    if r2 >= rs2 or r2 < 1e-24:
                        continue
                    wv, dw = _w_dw_over_r(kind, math.sqrt(r2), h)
                    mj = ms[j]
                    dvx = vxi - vxs[j]
                    dvy = vyi - vys[j]
                    if ghost[j]:
                        pt = -mj * (prci + prc[j]) * dw
                        wfx += pt * rx
                        wfy += pt * ry
                    else:
                        pt = -mj * (pri + pr[j]) * dw
                    fx += pt * rx
                    fy += pt * ry
                    drho += mj * dw * (dvx * rx + dvy * ry)
                    wij = wv * vol[j]
                    xsx -= wij * dvx
                    xsy -= wij * dvy
        out[i, 0] = fx
        out[i, 1] = fy
        out[i, 2] = drho
        out[i, 3] = xsx
        out[i, 4] = xsy
        out[i, 5] = ms[i] * wfx
        out[i, 6] = ms[i] * wfy


@nb.njit(cache=True)
def lean_symmetric(xs, ys, vxs, vys, rhos, ps, ms, ghost, start, pp, out):
    """As :func:`lean_gather`, but each pair once (half stencil, Newton's third law):
    the pair's terms are added to both particles; ghost-ghost pairs are skipped. Serial."""
    pr, prc, vol = per_particle_terms(ps, rhos, ms, ghost)
    inv = 1.0 / pp.cell
    rs2 = pp.rs * pp.rs
    h = pp.h
    kind = pp.kernel
    ncx = pp.ncx
    ncy = pp.ncy
    out[:, :] = 0.0
    for cy in range(ncy):
        for cx in range(ncx):
            c0 = cy * ncx + cx
            if start[c0] == start[c0 + 1]:
                continue
            for s in range(5):  # own cell (j > i), E, NW, N, NE
                if s == 0:
                    ox, oy = 0, 0
                elif s == 1:
                    ox, oy = 1, 0
                elif s == 2:
                    ox, oy = -1, 1
                elif s == 3:
                    ox, oy = 0, 1
                else:
                    ox, oy = 1, 1
                nx = cx + ox
                ny = cy + oy
                if nx < 0 or nx >= ncx or ny >= ncy:
                    continue
                c1 = ny * ncx + nx
                for i in range(start[c0], start[c0 + 1]):
                    gi = ghost[i]
                    xi = xs[i]
                    yi = ys[i]
                    j0 = i + 1 if s == 0 else start[c1]
                    for j in range(j0, start[c1 + 1]):
                        gj = ghost[j]
                        if gi and gj:
                            continue
                        rx = xi - xs[j]
                        ry = yi - ys[j]
                        r2 = rx * rx + ry * ry
                        if r2 >= rs2 or r2 < 1e-24:
                            continue
                        wv, dw = _w_dw_over_r(kind, math.sqrt(r2), h)
                        dvx = vxs[i] - vxs[j]
                        dvy = vys[i] - vys[j]
                        ptab = (prc[i] + prc[j]) if (gi or gj) else (pr[i] + pr[j])
                        fpx = ptab * dw * rx  # force per unit m_i m_j on i is -fp
                        fpy = ptab * dw * ry
                        dv_r = dw * (dvx * rx + dvy * ry)
                        if not gi:
                            mj = ms[j]
                            out[i, 0] -= mj * fpx
                            out[i, 1] -= mj * fpy
                            out[i, 2] += mj * dv_r
                            wij = wv * vol[j]
                            out[i, 3] -= wij * dvx
                            out[i, 4] -= wij * dvy
                            if gj:
                                out[i, 5] -= mj * fpx
                                out[i, 6] -= mj * fpy
                        if not gj:
                            mi = ms[i]
                            out[j, 0] += mi * fpx
                            out[j, 1] += mi * fpy
                            out[j, 2] += mi * dv_r
                            wji = wv * vol[i]
                            out[j, 3] += wji * dvx
                            out[j, 4] += wji * dvy
                            if gi:
                                out[j, 5] += mi * fpx
                                out[j, 6] += mi * fpy
    for k in range(xs.shape[0]):
        if not ghost[k]:
            out[k, 5] *= ms[k]
            out[k, 6] *= ms[k]


@nb.njit(cache=True)
def scan_only_fine(xs, ys, ghost, start, xmin, ymin, cell, ncx, ncy, rs, out):
    """:func:`scan_only` on a grid of cells of side rs/2 scanned 5 x 5."""
    inv = 1.0 / cell
    rs2 = rs * rs
    for i in range(xs.shape[0]):
        if ghost[i]:
            continue
        acc = 0.0
        cx, cy = neighbours.cell_of(xs[i], ys[i], xmin, ymin, inv, ncx, ncy)
        for ny in range(max(cy - 2, 0), min(cy + 3, ncy)):
            for nx in range(max(cx - 2, 0), min(cx + 3, ncx)):
                c = ny * ncx + nx
                for j in range(start[c], start[c + 1]):
                    rx = xs[i] - xs[j]
                    ry = ys[i] - ys[j]
                    r2 = rx * rx + ry * ry
                    if r2 >= rs2 or r2 < 1e-24:
                        continue
                    acc += r2
        out[i] = acc


def experiments(solver: SPHSolver, repeats: int, n: int) -> dict:
    """Time the candidate pair loops against the serial forces.interactions on the same
    sorted data (one thread), and check they give the same rates."""
    nb.set_num_threads(1)
    s, c = solver.state, solver.cfg
    pp = solver.pair_params(solver.kin.phi)
    if pp.mu > 0.0 or pp.alpha > 0.0 or pp.delta > 0.0 or pp.kernel not in (0, 1):
        return {}
    nf = s.n
    p = np.empty(nf)
    forces.tait_pressures(s.rho, pp.rho0, pp.c0, p)
    ng = boundaries.count_ghosts(s.x, s.y, c.length, c.height, pp.rs, True)
    g = boundaries.make_ghosts(s.x, s.y, s.vx, s.vy, s.rho, p, s.m, c.length, c.height, pp.rs, True,
                               c.noslip, pp.gxb, pp.gyb, pp.rho0, pp.c0, ng)
    ax_, ay_ = concat(s.x, g[0]), concat(s.y, g[1])
    order, start = neighbours.build_cells(ax_, ay_, pp.xmin, pp.ymin, pp.cell, pp.ncx, pp.ncy)
    data = gather(order, nf, ax_, ay_, s.vx, s.vy, s.rho, p, s.m, g[2], g[3], g[5], g[4], g[6])
    nt = order.shape[0]
    eps = np.zeros((nt, 3))
    inter = getattr(forces, "interactions_serial", forces.interactions)
    outs = {k: np.zeros((nt, 7)) for k in ("core", "lean", "sym")}
    fine = neighbours.grid_for_tank(c.length, c.height, 0.5 * pp.rs)
    o_f, st_f = neighbours.build_cells(ax_, ay_, fine.xmin, fine.ymin, fine.cell, fine.ncx, fine.ncy)
    data_f = gather(o_f, nf, ax_, ay_, s.vx, s.vy, s.rho, p, s.m, g[2], g[3], g[5], g[4], g[6])
    scan_buf = np.zeros(nt)
    xs, ys, ghost = data[0], data[1], data[7]
    fns = {
        "core": lambda: inter(*data, eps, start, pp, outs["core"]),
        "lean": lambda: lean_gather(*data, start, pp, outs["lean"]),
        "sym": lambda: lean_symmetric(*data, start, pp, outs["sym"]),
        "scan": lambda: scan_only(xs, ys, ghost, start, pp.xmin, pp.ymin, pp.cell, pp.ncx, pp.ncy, pp.rs, scan_buf),
        "scan_fine": lambda: scan_only_fine(data_f[0], data_f[1], data_f[7], st_f, fine.xmin, fine.ymin,
                                            fine.cell, fine.ncx, fine.ncy, pp.rs, scan_buf),
    }
    for fn in fns.values():
        fn()
    fluid = ~ghost
    ref = outs["core"][fluid]
    scale = np.maximum(np.max(np.abs(ref), axis=0), 1e-300)
    cols = [0, 1, 2, 5, 6]  # accelerations, density rate, wall force (XSPH is ~0 at rest)
    err = {k: float(np.max(np.abs(outs[k][fluid][:, cols] - ref[:, cols]) / scale[cols]))
           for k in ("lean", "sym")}
    samples = {k: [] for k in fns}
    for _ in range(repeats):
        for k, fn in fns.items():
            samples[k].append(timed(fn, n)[CLOCK])
    med = {k: statistics.median(v) for k, v in samples.items()}
    med["_err"] = err
    return med


def evaluate_pieces(solver: SPHSolver, threaded: bool, repeats: int, n: int) -> dict:
    """Median wall time (s) of each piece of ``forces.evaluate`` on the solver's state,
    and the neighbour statistics."""
    s, c = solver.state, solver.cfg
    pp = solver.pair_params(solver.kin.phi)
    x, y, vx, vy, rho, m = s.x, s.y, s.vx, s.vy, s.rho, s.m
    nf = x.shape[0]
    lid = True
    p = np.empty(nf)
    inter = forces.interactions if threaded else getattr(forces, "interactions_serial", forces.interactions)
    state = {}

    def pressures():
        forces.tait_pressures(rho, pp.rho0, pp.c0, p)

    def ghosts():
        ng = boundaries.count_ghosts(x, y, c.length, c.height, pp.rs, lid)
        state["g"] = boundaries.make_ghosts(x, y, vx, vy, rho, p, m, c.length, c.height, pp.rs, lid,
                                            c.noslip, pp.gxb, pp.gyb, pp.rho0, pp.c0, ng)

    def cells():
        g = state["g"]
        ax_ = concat(x, g[0])
        ay_ = concat(y, g[1])
        state["xy"] = (ax_, ay_)
        state["cells"] = neighbours.build_cells(ax_, ay_, pp.xmin, pp.ymin, pp.cell, pp.ncx, pp.ncy)

    def gath():
        g = state["g"]
        ax_, ay_ = state["xy"]
        order, _ = state["cells"]
        state["sorted"] = gather(order, nf, ax_, ay_, vx, vy, rho, p, m, g[2], g[3], g[5], g[4], g[6])

    def alloc():
        nt = state["sorted"][0].shape[0]
        state["eps"] = np.zeros((nt, 3))
        state["out_s"] = np.zeros((nt, 7))

    def pair_loop():
        xs, ys, vxs, vys, rhos, ps, ms, ghost = state["sorted"]
        _, start = state["cells"]
        inter(xs, ys, vxs, vys, rhos, ps, ms, ghost, state["eps"], start, pp, state["out_s"])

    def scan():
        xs, ys, _, _, _, _, _, ghost = state["sorted"]
        _, start = state["cells"]
        scan_only(xs, ys, ghost, start, pp.xmin, pp.ymin, pp.cell, pp.ncx, pp.ncy, pp.rs, state["scan"])

    def scat():
        order, _ = state["cells"]
        scatter(order, nf, state["out_s"])

    pieces = [("Tait pressures", pressures), ("ghosts (count + make)", ghosts),
              ("cell sort (concat + build_cells)", cells), ("gather into cell order", gath),
              ("allocate eps, out (zeros)", alloc), ("pair loop (interactions)", pair_loop),
              ("scatter back", scat)]
    for _, fn in pieces:  # warm-up, and builds the state in order
        fn()
    state["scan"] = np.zeros(state["sorted"][0].shape[0])
    scan()
    samples = {name: [] for name, _ in pieces}
    samples["(scan + distance test only)"] = []
    for _ in range(repeats):
        for name, fn in pieces:
            samples[name].append(timed(fn, n)[CLOCK])
        samples["(scan + distance test only)"].append(timed(scan, n)[CLOCK])
    med = {k: statistics.median(v) for k, v in samples.items()}
    xs, ys, _, _, _, _, _, ghost = state["sorted"]
    _, start = state["cells"]
    nfl, cand, hits = neighbour_stats(xs, ys, ghost, start, pp.xmin, pp.ymin, pp.cell, pp.ncx, pp.ncy, pp.rs)
    med["_n_total"] = xs.shape[0]
    med["_n_fluid"] = nfl
    med["_candidates"] = cand / nfl
    med["_neighbours"] = hits / nfl
    return med


def rest_pieces(solver: SPHSolver, motion: SwaySine, dt: float, repeats: int, n: int) -> dict:
    """Median wall time (s) of the step's work outside ``evaluate``, piece by piece,
    reproduced with the solver's own functions on its state."""
    s, c, r = solver.state, solver.cfg, solver.rates
    ax, ay = solver.ax, solver.ay
    t = solver.time
    h = 0.5 * dt
    xc, yc = s.x.copy(), s.y.copy()

    def kicks():  # the half kicks and drift of kick_drift and complete (numpy)
        vxh = s.vx + h * ax
        vyh = s.vy + h * ay
        rhoh = s.rho + h * r[:, 2]
        _x = xc + dt * (vxh + c.xsph * r[:, 3])
        _y = yc + dt * (vyh + c.xsph * r[:, 4])
        vxp = vxh + h * ax
        vyp = vyh + h * ay
        rhop = rhoh + h * r[:, 2]
        _vx = vxh + h * ax
        _vy = vyh + h * ay
        _rho = rhoh + h * r[:, 2]
        return _x, _y, vxp, vyp, rhop, _vx, _vy, _rho

    xg, yg, vxg, vyg = s.x.copy(), s.y.copy(), s.vx.copy(), s.vy.copy()

    def guard():
        boundaries.wall_guard(xg, yg, vxg, vyg, s.m, c.length, c.height, c.cm_x, c.cm_y, 1e-6 * c.dx)

    kin = motion.kinematics(t + dt)
    axo, ayo = np.empty_like(ax), np.empty_like(ay)

    def frame():  # _frame: frame_terms + relative_acceleration (incl. the array temporaries)
        gx, gy, acx, acy, om, al = frame_terms(kin, c.gravity)
        relative_acceleration(s.x - c.cm_x, s.y - c.cm_y, s.vx, s.vy, r[:, 0], r[:, 1],
                              gx, gy, acx, acy, om, al, axo, ayo)

    def python():  # kinematics, pair_params, StepInfo, wall_load: the Python-level glue
        motion.kinematics(t + dt)
        solver.pair_params(kin.phi)
        solver.wall_load()

    one = [np.array([0.5 * c.length]), np.array([0.5 * c.fill_depth]), np.zeros(1), np.zeros(1),
           np.array([c.rho0]), s.m[:1].copy()]
    args1 = list(evaluate_args(solver))
    args1[:6] = one

    def dispatch():  # evaluate on one particle: the call's fixed cost (unboxing, allocations)
        forces.evaluate(*args1)

    pieces = [("kicks + drift (numpy)", kicks), ("wall guard", guard),
              ("frame terms (relative_acceleration)", frame),
              ("Python glue (kinematics, pair_params, wall_load)", python),
              ("(evaluate's fixed cost: a 1-particle call; inside evaluate)", dispatch),
              ("driver: check_health", solver.check_health), ("driver: stable_dt", solver.stable_dt)]
    for _, fn in pieces:
        fn()
    samples = {name: [] for name, _ in pieces}
    for _ in range(repeats):
        for name, fn in pieces:
            samples[name].append(timed(fn, n)[CLOCK])
    return {k: statistics.median(v) for k, v in samples.items()}


# --------------------------------------------------------------------- measurements
def measure(dx: float, kernel: str, modes, repeats: int, target_s: float) -> dict:
    solver, motion = case_b_solver(dx, kernel)
    dt = solver.stable_dt()
    step = stepper(solver, motion, dt)
    for mode in modes:  # warm-up: compile / load each path, let the flow start
        set_mode(solver, mode)
        for _ in range(3):
            step()
    set_mode(solver, modes[0])
    snap = solver.snapshot()
    probe, _ = timed(step, 3)
    n = max(3, int(math.ceil(target_s / probe)))
    res = {m: {"step": [], "step_cpu": [], "eval": [], "eval_cpu": []} for m in modes}
    for _ in range(repeats):
        for mode in modes:
            # every batch steps the same stretch from the same state: the timings see the
            # same work, and the run never reaches the inviscid preset's instability (the
            # Wendland kernel at h = 1.3 dx blows up after about 1.5 s of case B)
            solver.restore(snap)
            set_mode(solver, mode)
            w, cpu = timed(step, n)
            res[mode]["step"].append(w)
            res[mode]["step_cpu"].append(cpu)
            args = evaluate_args(solver)
            w, cpu = timed(lambda: forces.evaluate(*args), n)
            res[mode]["eval"].append(w)
            res[mode]["eval_cpu"].append(cpu)
    solver.check_health()
    out = {"dx": dx, "kernel": kernel, "n": solver.state.n, "dt": dt, "steps_per_repeat": n,
           "t_end": solver.time,
           "repeats": repeats, "solver": solver, "motion": motion}
    for mode in modes:
        d = {k: statistics.median(v) for k, v in res[mode].items()}
        d["step_spread"] = (min(res[mode]["step"]), max(res[mode]["step"]))
        out[mode] = d
    return out


def case_a_whole() -> dict:
    """The whole of paper case A at its paper settings (scene as shipped), default threads."""
    nb.set_num_threads(ALL_THREADS)
    scene = load_scene("paper-a")
    simulate(scene, duration=0.01)  # load the compiled kernels
    t0 = time.perf_counter()
    c0 = time.process_time()
    r = simulate(scene)
    wall = time.perf_counter() - t0
    cpu = time.process_time() - c0
    return {"wall": wall, "cpu": cpu, "steps": r.steps, "n": r.particle_count,
            "sim": float(r.table["time"][-1]), "success": r.success, "message": r.message}


# --------------------------------------------------------------------- report
def us(sec_per_step: float, n: int) -> str:
    return f"{1e6 * sec_per_step / n:.3f}"


def md_table(header, rows) -> list[str]:
    out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    return out + ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]


def report(runs, profiles, rests, exps, case_a, argv, modes, started, load0, load1) -> str:
    L = ["# SPH core speed (case B geometry, paper preset, h = 1.3 dx)", "",
         f"`python benchmarks/speed_core.py {' '.join(argv)}`".replace(" `", "`"), "",
         f"Machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
         f"numba {nb.__version__} (threading layer {nb.threading_layer()}), numpy {np.__version__}; "
         f"load average {load0[0]:.2f} at start, {load1[0]:.2f} at end; {started}.", "",
         f"For scale (issue 2): {SCALE}.", "",
         "µs per particle-step = wall time of one step / fluid particles (ghosts not counted), "
         "median over repeats; `evaluate` = `forces.evaluate` alone on the same state; "
         "rest = step − evaluate (from CPU time for one-thread modes, wall time for all cores). "
         "CPU/wall is the process's CPU time over wall time (one-thread runs: < 1 means it "
         "waited for a core, so the CPU column is the better estimate of the code's speed; "
         "with N threads it can reach N).", ""]
    hdr = ["dx (mm)", "kernel", "particles", "N steps", "mode", "step (ms, wall)", "µs / particle-step (wall)",
           "µs / particle-step (CPU)", "evaluate µs/p (wall)", "evaluate µs/p (CPU)", "rest µs/p",
           "evaluate share", "CPU/wall", "step spread (min–max ms)"]
    rows = []
    for run in runs:
        n = run["n"]
        for mode in modes:
            d = run[mode]
            one = mode != "prange xN"
            st, ev = (d["step_cpu"], d["eval_cpu"]) if one else (d["step"], d["eval"])
            rows.append([f"{1e3 * run['dx']:g}", run["kernel"], n, run["steps_per_repeat"], mode,
                         f"{1e3 * d['step']:.2f}",
                         us(d["step"], n), us(d["step_cpu"], n) if one else "–", us(d["eval"], n),
                         us(d["eval_cpu"], n) if one else "–", us(st - ev, n), f"{ev / st:.0%}",
                         f"{d['step_cpu'] / d['step']:.2f}",
                         f"{1e3 * d['step_spread'][0]:.2f}–{1e3 * d['step_spread'][1]:.2f}"])
    L += md_table(hdr, rows) + [""]
    if len(modes) > 1:
        L += ["Speed-up of all cores over one thread (same run, interleaved):", ""]
        hdr = ["dx (mm)", "kernel", "serial / prange x1", "serial / prange xN", "prange x1 / prange xN"]
        rows = []
        for run in runs:
            s = run["serial"]["step"]
            p1 = run.get("prange x1", {}).get("step", float("nan"))
            pn = run.get("prange xN", {}).get("step", float("nan"))
            rows.append([f"{1e3 * run['dx']:g}", run["kernel"], f"{s / p1:.2f}", f"{s / pn:.2f}", f"{p1 / pn:.2f}"])
        L += md_table(hdr, rows) + [""]
    L += ["## Inside `evaluate` (one thread, serial pair loop; pieces called directly; CPU time)", "",
          "Neighbours = fluid + ghost particles within the support per fluid particle; "
          "candidates = particles scanned in the 3 × 3 cells of side k h.", ""]
    names = [k for k in profiles[0][1] if not k.startswith("_")]
    for (run, prof) in profiles:
        n = prof["_n_fluid"]
        total = sum(v for k, v in prof.items() if not k.startswith("_") and not k.startswith("("))
        ev = run["serial"]["eval_cpu"]
        L += [f"**dx = {1e3 * run['dx']:g} mm, {run['kernel']}**: {n} fluid + "
              f"{prof['_n_total'] - n} ghost particles, {prof['_neighbours']:.1f} neighbours and "
              f"{prof['_candidates']:.1f} candidates per particle (hit rate "
              f"{prof['_neighbours'] / prof['_candidates']:.0%}); pieces sum to "
              f"{1e3 * total:.3f} ms vs `evaluate` {1e3 * ev:.3f} ms; pair loop "
              f"{1e9 * prof['pair loop (interactions)'] / (n * prof['_neighbours']):.1f} ns per "
              f"neighbour interaction.", ""]
        rows = [[k, f"{1e3 * prof[k]:.3f}", f"{1e6 * prof[k] / n:.3f}",
                 f"{prof[k] / total:.1%}" if not k.startswith("(") else "(inside pair loop)"]
                for k in names]
        L += md_table(["piece", "ms", "µs / particle", "share of pieces"], rows) + [""]
    L += ["## The rest of the step (one thread, CPU time), and the driver's per-step checks", ""]
    for (run, rest) in rests:
        n = run["n"]
        d = run["serial"]
        other = d["step_cpu"] - d["eval_cpu"]
        L += [f"**dx = {1e3 * run['dx']:g} mm, {run['kernel']}**: step {1e3 * d['step_cpu']:.3f} ms, "
              f"evaluate {1e3 * d['eval_cpu']:.3f} ms, rest {1e3 * other:.3f} ms "
              f"({other / d['step_cpu']:.1%} of the step; CPU time). The driver's checks are "
              f"not part of `SPHSolver.step`: `simulate` adds them to every step.", ""]
        rows = [[k, f"{1e3 * v:.4f}", f"{1e6 * v / n:.3f}", f"{v / d['step_cpu']:.1%}"] for k, v in rest.items()]
        L += md_table(["piece", "ms", "µs / particle", "share of step"], rows) + [""]
    if exps:
        L += ["## Experiments: candidate pair loops on the same data (one thread, CPU time)", "",
              "Not used by the solver; written in this script to put numbers on the suggestions. "
              "`core` = `forces.interactions` (serial build); `lean` = same gather loop with one "
              "fused W / dW evaluation per pair (one exp for the Gaussian) and p/ρ², m/ρ "
              "precomputed per particle; `symmetric` = lean, each pair once (half stencil, "
              "Newton's third law, ghost–ghost pairs skipped; serial); `scan` = the 3 × 3 "
              "candidate scan and distance test alone; `scan, cells rs/2` = the same scan over "
              "5 × 5 cells of side rs/2. Max diff = max over fluid particles and over the "
              "acceleration, density-rate and wall-force columns of |Δrate| / max|rate| of "
              "that column.", ""]
        for run, e in exps:
            if not e:
                continue
            n = run["n"]
            core = e["core"]
            L += [f"**dx = {1e3 * run['dx']:g} mm, {run['kernel']}**", ""]
            rows = [["core", f"{1e3 * core:.3f}", f"{1e6 * core / n:.3f}", "1.00", "–"],
                    ["lean", f"{1e3 * e['lean']:.3f}", f"{1e6 * e['lean'] / n:.3f}",
                     f"{core / e['lean']:.2f}", f"{e['_err']['lean']:.1e}"],
                    ["symmetric", f"{1e3 * e['sym']:.3f}", f"{1e6 * e['sym'] / n:.3f}",
                     f"{core / e['sym']:.2f}", f"{e['_err']['sym']:.1e}"],
                    ["scan", f"{1e3 * e['scan']:.3f}", f"{1e6 * e['scan'] / n:.3f}",
                     f"{core / e['scan']:.2f}", "–"],
                    ["scan, cells rs/2", f"{1e3 * e['scan_fine']:.3f}", f"{1e6 * e['scan_fine'] / n:.3f}",
                     f"{core / e['scan_fine']:.2f}", "–"]]
            L += md_table(["pair loop", "ms", "µs / particle", "speed-up vs core", "max diff"], rows) + [""]
    if case_a is not None:
        a = case_a
        L += ["## Whole paper case A (scene `paper-a` as shipped: dx = 25 mm, dt = 2e-4 s, "
              "Gaussian, 2 s; default threads)", "",
              *md_table(["particles", "steps", "wall (s)", "CPU (s)", "wall / simulated s",
                         "simulated s / wall s", "µs / particle-step", "completed"],
                        [[a["n"], a["steps"], f"{a['wall']:.1f}", f"{a['cpu']:.1f}",
                          f"{a['wall'] / a['sim']:.1f}", f"{a['sim'] / a['wall']:.4f}",
                          f"{1e6 * a['wall'] / (a['steps'] * a['n']):.3f}",
                          "yes" if a["success"] else a["message"]]]), ""]
    return "\n".join(L)


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="dx = 10 mm only, 3 repeats, no case A")
    ap.add_argument("--repeats", type=int, default=None, help="repeats per configuration (default 7, quick 3)")
    ap.add_argument("--target", type=float, default=0.4, help="seconds per timed batch (default 0.4)")
    ap.add_argument("--no-case-a", action="store_true", help="skip the whole-case-A run")
    ap.add_argument("--no-experiments", action="store_true", help="skip the candidate pair loops")
    ap.add_argument("--out", type=Path, default=RESULTS)
    args = ap.parse_args(argv)
    repeats = args.repeats or (3 if args.quick else 7)
    dxs = (0.01,) if args.quick else (0.01, 0.005)
    modes = ("serial", "prange x1", "prange xN") if ALL_THREADS > 1 else ("serial",)
    started = time.strftime("%Y-%m-%d %H:%M")
    load0 = os.getloadavg()
    runs, profiles, rests, exps = [], [], [], []
    for dx in dxs:
        for kernel in KERNELS:
            print(f"dx = {dx}, {kernel} ...", flush=True)
            run = measure(dx, kernel, modes, repeats, args.target)
            runs.append(run)
            for mode in modes:
                d = run[mode]
                print(f"  {mode:10s} step {1e6 * d['step'] / run['n']:.3f} us/p, evaluate "
                      f"{1e6 * d['eval'] / run['n']:.3f} us/p", flush=True)
            solver = run["solver"]
            set_mode(solver, "serial")
            n_prof = max(3, run["steps_per_repeat"])
            profiles.append((run, evaluate_pieces(solver, False, repeats, n_prof)))
            rests.append((run, rest_pieces(solver, run["motion"], run["dt"], repeats, n_prof)))
            if not args.no_experiments:
                exps.append((run, experiments(solver, repeats, n_prof)))
    case_a = None
    if not (args.quick or args.no_case_a):
        print("whole case A ...", flush=True)
        case_a = case_a_whole()
    text = report(runs, profiles, rests, exps, case_a, argv, modes, started, load0, os.getloadavg())
    args.out.mkdir(parents=True, exist_ok=True)
    name = "speed_core_quick.md" if args.quick else "speed_core.md"
    (args.out / name).write_text(text + "\n")
    print()
    print(text)
    print(f"\nwritten: {args.out / name}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
