"""The SPH pair loops: continuity, momentum, XSPH, density diffusion (theory.md §1).

All loops run over particle data gathered in cell order (see :mod:`neighbours`).
:func:`evaluate` visits each pair once (the symmetric loops below: half the pairs,
Newton's third law; threaded by coloured column blocks). The tests hold a gather loop
(every fluid particle sums over all its neighbours, each pair computed twice) as an
independent oracle: both give the same rates to round-off.

Per fluid particle a, with neighbours b (fluid or ghost), grad = grad_a W_ab:

- continuity, theory.md eq. (6): drho_a = sum m_b (v_a - v_b) . grad;
- momentum, theory.md eq. (7): f_a = - sum m_b (p_a/rho_a^2 + p_b/rho_b^2 + Pi_ab) grad
  + sum m_b (mu eps_a/rho_a^2 + mu eps_b/rho_b^2) . grad, with pressures clamped at 0 in
  fluid-ghost pairs (theory.md §3);
- Monaghan's artificial viscosity (optional): Pi_ab = -alpha c0 h (v_ab.r_ab) /
  ((r_ab^2 + 0.01 h^2) rho_bar) when v_ab.r_ab < 0;
- delta-SPH density diffusion (optional, Molteni & Colagrossi 2009 with the hydrostatic
  part of the density difference removed, as in Fourtakas et al. 2019):
  drho_a += delta h c0 sum 2 (m_b/rho_b) (rho_a - rho_b - drho_H) (r_ab . grad) / r_ab^2,
  drho_H = rho0 (g' . r_ab) / c0^2 (the linearised hydrostatic density difference);
- XSPH, theory.md eq. (11): the drift correction sum (m_b/rho_b) (v_b - v_a) W_ab (times the factor
  varsigma applied by the solver);
- the part of f_a due to ghosts alone, m_a * (...), summed into the wall force (the
  independent check of the d'Alembert slosh force, theory.md §4).
- strain rate, theory.md eq. (8) (first pass, only when mu > 0): the velocity gradient
  G_ab = sum (m_b/rho_b) (v_b - v_a)_b d_a W, from which eps = G + G^T - I tr G (2D
  traceless part, theory.md §1).

The schemes of :mod:`slosh_fmu.sph.schemes` add (each only when switched on, the rest of the
sums unchanged):

- the hydrostatic part of the density difference from the apparent gravity
  b = g' - a_e of the tank frame (theory.md §2) at the pair's midpoint: drho_H = rho0 (b . r_ab)
  / c0^2; a ghost enters the density diffusion with its diffusion density (its parent's
  density continued hydrostatically through the wall, see :func:`scheme_slots`);
- ``delta-sph``: drho_H replaced by (<grad rho>_a + <grad rho>_b) . r_ab / 2 with the
  renormalised density gradients of :mod:`slosh_fmu.sph.renormal` (Antuono et al. 2010);
- ``riemann`` (Zhang, Hu & Adams 2017): the pressure term 2 P* / (rho_a rho_b) with
  P* = (p_a + p_b)/2 + beta rho0 c0 du / 2, du = -v_ab . r_ab / r_ab (approach speed),
  beta = min(eta max(du, 0) / c0, 1); continuity += rho_a V_b (dp_ab - rho0 b . r_ab)
  / (rho0 c0) r_ab F (the dissipative part of U*, F = dW/dr / r);
- the laplacian viscous term (Morris et al. 1997): f_a += m_b 2 mu r_ab^2 F v_ab /
  (rho_a rho_b (r_ab^2 + 0.01 h^2));
- with particle shifting, two more rate columns: Sun et al. (2017)'s shifting sum with
  the free-surface treatment (:func:`slosh_fmu.sph.renormal.renorm_finish`).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba as nb
import numpy as np

from .eos import GAMMA
from .eos import density as tait_density
from .eos import pressure as tait_pressure
from .ghosts import count_ghosts, ghost_velocity_gradient, make_ghosts
from .hydrostatic import apparent_gravity, hydrostatic_weights, pair_frame, tait_continued
from .kernels import w_and_f
from .neighbours import build_cells
from .renormal import (
    NACC,
    _shift_weight,
    ghost_gradients,
    renorm_finish,
    renorm_sym,
    renorm_sym_serial,
)
from .serial import serial_copy
from .wall_field import add_wall_field


class PairParams(NamedTuple):
    """Scalars the pair loops need (SI units). Pass ``tuple(params)`` to the numba
    functions: numba's dispatcher keys named tuples by field types only, so two copies of
    the package in one process (the checkout and an FMU's bundle) would share, and thrash,
    one compiled specialisation; a plain tuple does not have that problem.

    kernel: kernel id; h: smoothing length; rs: support radius; c0, rho0: equation of
    state; mu: dynamic viscosity (Pa s); alpha: artificial viscosity coefficient; delta:
    density-diffusion coefficient; gxb, gyb: gravity in body components; grid: the cell
    grid's xmin, ymin, cell, ncx, ncy. The scheme (:mod:`slosh_fmu.sph.schemes`):
    diffusion (DIFFUSION_*), riemann (1: on), eta (the Riemann limiter), viscous
    (VISCOUS_*), shift_w0 (W(dx) of the shifting weight; 0: no shifting); the frame's
    transport acceleration for the apparent gravity b = g' - a_e: acx, acy (A^T a_C),
    omega, alpha_f (rad/s, rad/s^2) about C = (cmx, cmy) in tank coordinates.
    """

    kernel: int
    h: float
    rs: float
    c0: float
    rho0: float
    mu: float
    alpha: float
    delta: float
    gxb: float
    gyb: float
    xmin: float
    ymin: float
    cell: float
    ncx: int
    ncy: int
    diffusion: int = 0
    riemann: int = 0
    eta: float = 3.0
    viscous: int = 0
    shift_w0: float = 0.0
    acx: float = 0.0
    acy: float = 0.0
    omega: float = 0.0
    alpha_f: float = 0.0
    cmx: float = 0.0
    cmy: float = 0.0


@nb.njit(cache=True, inline="always")
def _core(pp):
    """The first 15 pair parameters (those of theory.md §1's terms) as a tuple."""
    return (pp[0], pp[1], pp[2], pp[3], pp[4], pp[5], pp[6], pp[7], pp[8], pp[9], pp[10], pp[11],
            pp[12], pp[13], pp[14])


# Each pair loop is compiled twice: threaded (prange over particles) and serial. Below
# PARALLEL_MIN_PARTICLES the threads' start-up and join cost more than they save, so small
# problems take the serial one. Measured on the idle 2-core machine (speed_core.py
# --crossover, benchmarks/results/realtime_threads_crossover.md): two threads already
# pay at 500 particles (evaluate 1.14x with Wendland C2, 1.38x with the Gaussian; whole
# step 1.15-1.43x), and more at 1000-4000 (1.2-1.6x). A machine whose other core is busy
# stalls the threaded loops (~16 ms a call): run with one thread there (--threads 1,
# NUMBA_NUM_THREADS=1; the sweep workers do).
PARALLEL_MIN_PARTICLES = 500


@nb.njit(cache=True)
def tait_pressures(rho, rho0, c0, out):
    """Tait's pressure (docs/theory.md eq. (9)) for every particle."""
    for i in range(rho.shape[0]):
        out[i] = tait_pressure(rho[i], rho0, c0)


@nb.njit(cache=True)
def slots_in_cell_order(x, y, vx, vy, rho, m, length, height, pp):
    """Fluid particles and their mirror ghosts (theory.md §3, with the free-slip mirror
    velocity; :func:`viscous_slot_velocities` makes the no-slip one) in one cell-ordered
    slot array: Tait pressures (eq. 12), the ghosts (the lid's only near the lid), one cell
    sort, and every slot's position, velocity, density, pressure and mass gathered in cell
    order.
    Returns (n_ghost, order, start, xs, ys, vxs, vys, rhos, ps, ms, ghost, gparent, gcode):
    slot k holds particle order[k] (ghost order[k] - n when order[k] >= n)."""
    kernel, h, rs, c0, rho0, mu, alpha, delta, gxb, gyb, xmin, ymin, cell, ncx, ncy = _core(pp)
    n = x.shape[0]
    p = np.empty(n)
    tait_pressures(rho, rho0, c0, p)
    ng = count_ghosts(x, y, length, height, rs, True)
    gx, gy, gvx, gvy, gp, grho, gm, gparent, gcode = make_ghosts(
        x, y, vx, vy, rho, p, m, length, height, rs, True, gxb, gyb, rho0, c0, ng)
    nt = n + ng
    ax_ = np.empty(nt)
    ay_ = np.empty(nt)
    ax_[:n] = x
    ax_[n:] = gx
    ay_[:n] = y
    ay_[n:] = gy
    order, start = build_cells(ax_, ay_, xmin, ymin, cell, ncx, ncy)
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
    return ng, order, start, xs, ys, vxs, vys, rhos, ps, ms, ghost, gparent, gcode


@nb.njit(cache=True)
def viscous_slot_velocities(vxs, vys, order, n, gcode, noslip):
    """The slots' velocities for the viscous operator from the free-slip ones of
    :func:`slots_in_cell_order`: with ``noslip`` each wall ghost's tangential component
    reversed too (side walls: vy, floor and lid: vx; corner images keep (-vx, -vy)), so
    that the mirror velocity vanishes at the wall (theory.md §3); otherwise the same arrays."""
    if not noslip:
        return vxs, vys
    vxv = vxs.copy()
    vyv = vys.copy()
    for k in range(order.shape[0]):
        o = order[k]
        if o >= n:
            code = gcode[o - n]
            if code == 1:
                vyv[k] = -vys[k]
            elif code == 2:
                vxv[k] = -vxs[k]
    return vxv, vyv


@nb.njit(cache=True)
def slot_gradients(order, n, grad_s, gparent, gcode, noslip):
    """Every slot's velocity gradient (nt, 4) for the viscous term (eqs. 6-7): the fluid
    slots' own from the strain-rate pass ``grad_s``, each ghost's from its parent's by
    :func:`ghost_velocity_gradient`."""
    nt = order.shape[0]
    ng = nt - n
    grad = np.empty((n, 4))
    for k in range(nt):
        o = order[k]
        if o < n:
            grad[o, :] = grad_s[k, :]
    ggrad = np.empty((ng, 4))
    ghost_velocity_gradient(gparent, gcode, noslip, grad[:, 0], grad[:, 1], grad[:, 2],
                            grad[:, 3], ggrad)
    out = np.empty((nt, 4))
    for k in range(nt):
        o = order[k]
        if o < n:
            out[k, :] = grad[o, :]
        else:
            out[k, :] = ggrad[o - n, :]
    return out




@nb.njit(cache=True)
def _ghost_params(pp, wall_table):
    """The pair parameters for the ghosts: as given (theory.md §3's hydrostatic mirror), or
    with gravity zero (the plain mirror) when the wall field (:mod:`slosh_fmu.sph.wall_field`)
    takes the hydrostatic correction's place."""
    gxb = pp[8]
    gyb = pp[9]
    if wall_table is not None:
        gxb = 0.0 * gxb
        gyb = 0.0 * gyb
    return (pp[0], pp[1], pp[2], pp[3], pp[4], pp[5], pp[6], pp[7], gxb, gyb, pp[10], pp[11],
            pp[12], pp[13], pp[14])


@nb.njit(cache=True)
def scheme_slots(x, y, rho, order, n, xs, ys, rhos, ghost, gparent, pp, field):
    """The scheme's slot arrays (rhod, pd): every slot's diffusion density and, for the
    ``riemann`` scheme, its pressure for the dissipative flux.

    A fluid slot's are its own density and pressure. A ghost (image of particle k, tank
    point r_g) is compared through its parent continued hydrostatically with the apparent
    gravity b = g' - a_e at the midpoint of r_g and r_k: the pressure
    p_k + rho_k b.(r_g - r_k) and its density by the inverse of theory.md eq. (9) (theory.md §3's
    hydrostatic ghost with b in place of g'), so that a liquid in hydrostatic equilibrium
    has no diffusive flux through the walls, the wall field's plain mirrors included
    (``field``: unused, kept for the call's form). With the renormalised diffusion or the
    shifting (the schemes that compare densities through eq. (85)) the density is the
    exact profile's, eq. (86)."""
    c0 = pp[3]
    rho0 = pp[4]
    b0x, b0y, om, al, cmx, cmy, rot = pair_frame(pp)
    b_tait = rho0 * c0 * c0 / GAMMA
    nt = xs.shape[0]
    riemann = pp[16] != 0
    exact = (pp[7] > 0.0 and pp[15] == 1) or pp[19] > 0.0
    rhod = np.empty(nt)
    pd = np.empty(nt if riemann else 1)
    for k in range(nt):
        o = order[k]
        if o < n:
            rhod[k] = rhos[k]
            if riemann:
                r = rhos[k] / rho0
                r2 = r * r
                pd[k] = b_tait * (r2 * r2 * r2 * r - 1.0)
            continue
        par = gparent[o - n]
        dx = xs[k] - x[par]
        dy = ys[k] - y[par]
        if rot:
            bx, by = apparent_gravity(b0x, b0y, om, al, cmx, cmy, 0.5 * (xs[k] + x[par]),
                                      0.5 * (ys[k] + y[par]))
        else:
            bx = b0x
            by = b0y
        rk = rho[par]
        bdr = bx * dx + by * dy
        if exact:
            rhod[k] = tait_continued(rk, bdr, rho0, c0)
        if riemann or not exact:
            r = rk / rho0
            r2 = r * r
            pk = b_tait * (r2 * r2 * r2 * r - 1.0) + rk * bdr
            if not exact:
                rhod[k] = tait_density(max(pk, -0.99 * b_tait), rho0, c0)
            if riemann:
                pd[k] = pk
    return rhod, pd


@nb.njit(cache=True)
def _renorm_pass(xs, ys, rhod, hw, vol, ghost, start, pp, bounds, parallel):
    """:mod:`slosh_fmu.sph.renormal`'s sums (nt, NACC) at this state: the symmetric pass."""
    acc = np.zeros((xs.shape[0], NACC))
    inv_w0 = 1.0 / pp[19] if pp[19] > 0.0 else 0.0
    if parallel:
        renorm_sym(xs, ys, rhod, hw, vol, ghost, start, pp[0], pp[1], pp[2], pp[13], pp[14],
                   inv_w0, bounds, acc)
    else:
        renorm_sym_serial(xs, ys, rhod, hw, vol, ghost, start, pp[0], pp[1], pp[2], pp[13],
                          pp[14], inv_w0, bounds, acc)
    return acc


@nb.njit(cache=True)
def scheme_gradients(x, y, rho, order, n, xs, ys, rhos, vol, ghost, gparent, gcode, start, pp,
                     field, bounds, parallel, grad_prev=None):
    """The scheme's per-slot arrays for the pair pass: (rhod, pd) of :func:`scheme_slots`,
    the hydrostatic weights hw (nt, 2) of eq. (85)
    (:func:`slosh_fmu.sph.hydrostatic.hydrostatic_weights`) and the gradients grd (nt, 2)
    of the density's departure from the hydrostatic profile of the renormalised diffusion
    (both (1, 2) placeholders without it): the fluid slots' from ``grad_prev``
    ((n, 2), input order: the gradient of the step before, which the interaction pass
    itself renews), or, without it, from :mod:`slosh_fmu.sph.renormal`'s pass at this state;
    the ghosts' from their parents."""
    rhod, pd = scheme_slots(x, y, rho, order, n, xs, ys, rhos, ghost, gparent, pp, field)
    nt = xs.shape[0]
    renorm = pp[7] > 0.0 and pp[15] == 1
    if not (renorm or pp[19] > 0.0):
        return rhod, pd, np.zeros((1, 2)), np.zeros((1, 2))
    hw = hydrostatic_weights(rhod, xs, ys, pp)
    if not renorm:
        return rhod, pd, np.zeros((1, 2)), hw
    grd = np.zeros((nt, 2))
    if grad_prev is None:
        acc = _renorm_pass(xs, ys, rhod, hw, vol, ghost, start, pp, bounds, parallel)
        renorm_finish(acc, ghost, False, grd, np.zeros((1, 2)))
    else:
        for k in range(nt):
            o = order[k]
            if o < n:
                grd[k, 0] = grad_prev[o, 0]
                grd[k, 1] = grad_prev[o, 1]
    ghost_gradients(order, n, grd, gparent, gcode, grd)
    return rhod, pd, grd, hw


@nb.njit(cache=True)
def _scatter_scheme(acc, ghost, order, n, shift_on, out):
    """Columns 7-10 of the rates (input order): the density gradient and the shifting sum
    made from :mod:`slosh_fmu.sph.renormal`'s sums ``acc`` (slot order)."""
    nt = acc.shape[0]
    grd = np.zeros((nt, 2))
    shift = np.zeros((nt, 2))
    renorm_finish(acc, ghost, shift_on, grd, shift)
    for k in range(nt):
        o = order[k]
        if o < n:
            out[o, 7] = grd[k, 0]
            out[o, 8] = grd[k, 1]
            out[o, 9] = shift[k, 0]
            out[o, 10] = shift[k, 1]


# ------------------------------------------------------------------ symmetric pair loops
# Each pair once (Newton's third law): a cell's particles meet those later in their own
# cell and in the half stencil E, NW, N, NE (in the cell-major slot order the own cell
# with E, and NW..NE, are two contiguous slot ranges). Every term of the gather loops is
# antisymmetric or symmetric in (a, b) with grad_b W_ba = -grad_a W_ab, so the pair's
# contribution to b follows from a's with the masses swapped:
#   momentum  f_a = -m_b T_ab g,  f_b = +m_a T_ab g  (T_ab = pressure + AV + viscous)
#   continuity   drho_a += m_b (v_ab . g),  drho_b += m_a (v_ab . g)
#   delta-SPH    drho_a += V_b D_ab,  drho_b -= V_a D_ab  (D_ab odd in r_ab: drho_H too)
#   XSPH         xs_a -= W V_b v_ab,  xs_b += W V_a v_ab
#   vel. grad.   G_a += V_b F (v_b - v_a) (x) r_ab,  G_b += V_a F (v_b - v_a) (x) r_ab
# with g = grad_a W_ab = r_ab F. Ghost-ghost pairs are skipped; a fluid-ghost pair adds to
# the fluid side only. The threaded version colours column blocks (each at least two cell
# columns wide): a block writes into its own columns and the next one, so the even blocks
# run together, then the odd ones, with no races and no per-thread copies.


@nb.njit(cache=True, inline="always")
def _stencil_ranges(c0, cx, cy, ncx, ncy, start):
    """End of the own cell + E range, and the slot range of the row above (NW, N, NE)."""
    e_end = start[c0 + 2] if cx + 1 < ncx else start[c0 + 1]
    if cy + 1 < ncy:
        row = (cy + 1) * ncx
        b0 = start[row + max(cx - 1, 0)]
        b1 = start[row + min(cx + 1, ncx - 1) + 1]
    else:
        b0 = 0
        b1 = 0
    return e_end, b0, b1


@nb.njit(cache=True)
def _gradient_block(xa, xb, xs, ys, vxs, vys, vol, ghost, start, kernel, h, rs2, ncx, ncy, out):
    """Symmetric velocity-gradient pass (eq. 7) over the cells of columns [xa, xb)."""
    for cy in range(ncy):
        for cx in range(xa, xb):
            c0 = cy * ncx + cx
            if start[c0] == start[c0 + 1]:
                continue
            e_end, b0, b1 = _stencil_ranges(c0, cx, cy, ncx, ncy, start)
            for i in range(start[c0], start[c0 + 1]):
                gi = ghost[i]
                xi = xs[i]
                yi = ys[i]
                vxi = vxs[i]
                vyi = vys[i]
                voli = vol[i]
                gxx = 0.0
                gxy = 0.0
                gyx = 0.0
                gyy = 0.0
                for part in range(2):
                    if part == 0:
                        j0 = i + 1
                        j1 = e_end
                    else:
                        j0 = b0
                        j1 = b1
                    for j in range(j0, j1):
                        gj = ghost[j]
                        if gi and gj:
                            continue
                        rx = xi - xs[j]
                        ry = yi - ys[j]
                        r2 = rx * rx + ry * ry
                        if r2 >= rs2 or r2 < 1e-24:
                            continue
                        wv, f = w_and_f(kernel, math.sqrt(r2), h)
                        dvx = vxs[j] - vxi
                        dvy = vys[j] - vyi
                        pxx = f * rx * dvx
                        pxy = f * rx * dvy
                        pyx = f * ry * dvx
                        pyy = f * ry * dvy
                        if not gi:
                            vj = vol[j]
                            gxx += vj * pxx
                            gxy += vj * pxy
                            gyx += vj * pyx
                            gyy += vj * pyy
                        if not gj:
                            out[j, 0] += voli * pxx
                            out[j, 1] += voli * pxy
                            out[j, 2] += voli * pyx
                            out[j, 3] += voli * pyy
                out[i, 0] += gxx
                out[i, 1] += gxy
                out[i, 2] += gyx
                out[i, 3] += gyy


@nb.njit(cache=True)
def _interaction_block(xa, xb, xs, ys, vxs, vys, rhos, pr, prc, vol, ms, ghost, emu, start,
                       pp, out):
    """Symmetric interaction pass over the cells of columns [xa, xb): adds the rates
    (fx, fy, drho, xsph_x, xsph_y, wall_fx / m, wall_fy / m) of every pair to both
    sides. ``pr``/``prc``: p/rho^2 and its copy clamped at 0 (fluid-ghost pairs);
    ``vol`` = m/rho; ``emu`` (n, 3): mu eps/rho^2 per slot (read only when mu > 0)."""
    kernel, h, rs, c0, rho0, mu, alpha, delta, gxb, gyb, xmin, ymin, cell, ncx, ncy = _core(pp)
    rs2 = rs * rs
    viscous = mu > 0.0
    use_av = alpha > 0.0
    use_delta = delta > 0.0
    dcoef = 2.0 * delta * h * c0
    hydro = rho0 / (c0 * c0)
    hgx = hydro * gxb
    hgy = hydro * gyb
    av_c = alpha * c0 * h
    eps_h2 = 0.01 * h * h
    # Unsigned slot indices: numba then drops the negative-index wraparound of every
    # array access in the pair body (with the two passes, 20-30 % of the loop's time).
    nbr = np.empty(xs.shape[0], np.uint64)
    wbuf = np.empty(xs.shape[0])
    fbuf = np.empty(xs.shape[0])
    for cy in range(ncy):
        for cx in range(xa, xb):
            cc = cy * ncx + cx
            if start[cc] == start[cc + 1]:
                continue
            e_end, b0, b1 = _stencil_ranges(cc, cx, cy, ncx, ncy, start)
            for ii in range(start[cc], start[cc + 1]):
                i = np.uint64(ii)
                gi = ghost[i]
                xi = xs[i]
                yi = ys[i]
                vxi = vxs[i]
                vyi = vys[i]
                rhoi = rhos[i]
                pri = pr[i]
                prci = prc[i]
                voli = vol[i]
                mi = ms[i]
                exxi = 0.0
                exyi = 0.0
                eyyi = 0.0
                if viscous:
                    exxi = emu[i, 0]
                    exyi = emu[i, 1]
                    eyyi = emu[i, 2]
                fx = 0.0
                fy = 0.0
                drho = 0.0
                xsx = 0.0
                xsy = 0.0
                wfx = 0.0
                wfy = 0.0
                # pass 1: the neighbours within the support, with their kernel values
                # (the Gaussian's exp call then sits in a short loop: the long pair body
                # below keeps its values in registers instead of spilling them around it)
                nc = 0
                for part in range(2):
                    if part == 0:
                        j0 = ii + 1
                        j1 = e_end
                    else:
                        j0 = b0
                        j1 = b1
                    for jj in range(j0, j1):
                        j = np.uint64(jj)
                        if gi and ghost[j]:
                            continue
                        rx = xi - xs[j]
                        ry = yi - ys[j]
                        r2 = rx * rx + ry * ry
                        if r2 >= rs2 or r2 < 1e-24:
                            continue
                        wv, f = w_and_f(kernel, math.sqrt(r2), h)
                        k = np.uint64(nc)
                        nbr[k] = j
                        wbuf[k] = wv
                        fbuf[k] = f
                        nc += 1
                # pass 2: each pair's terms, in the same order (the same sums)
                for kk in range(nc):
                    k = np.uint64(kk)
                    j = nbr[k]
                    wv = wbuf[k]
                    f = fbuf[k]
                    gj = ghost[j]
                    rx = xi - xs[j]
                    ry = yi - ys[j]
                    r2 = rx * rx + ry * ry
                    gx = rx * f
                    gy = ry * f
                    dvx = vxi - vxs[j]
                    dvy = vyi - vys[j]
                    mix = gi or gj
                    if mix:
                        pt = prci + prc[j]
                    else:
                        pt = pri + pr[j]
                    vr = dvx * rx + dvy * ry
                    if use_av and vr < 0.0:
                        pt -= av_c * vr / ((r2 + eps_h2) * 0.5 * (rhoi + rhos[j]))
                    # the pair's force per unit m_b on a (and per unit m_a on b, negated)
                    px = -pt * gx
                    py = -pt * gy
                    if viscous:
                        txx = exxi + emu[j, 0]
                        txy = exyi + emu[j, 1]
                        tyy = eyyi + emu[j, 2]
                        px += txx * gx + txy * gy
                        py += txy * gx + tyy * gy
                    dr = dvx * gx + dvy * gy
                    dd = 0.0
                    if use_delta:
                        dd = dcoef * (rhoi - rhos[j] - (hgx * rx + hgy * ry)) * f
                    if not gi:
                        mj = ms[j]
                        vj = vol[j]
                        fx += mj * px
                        fy += mj * py
                        drho += mj * dr + vj * dd
                        wj = wv * vj
                        xsx -= wj * dvx
                        xsy -= wj * dvy
                        if gj:
                            wfx += mj * px
                            wfy += mj * py
                    if not gj:
                        out[j, 0] -= mi * px
                        out[j, 1] -= mi * py
                        out[j, 2] += mi * dr - voli * dd
                        wi = wv * voli
                        out[j, 3] += wi * dvx
                        out[j, 4] += wi * dvy
                        if gi:
                            out[j, 5] -= mi * px
                            out[j, 6] -= mi * py
                out[i, 0] += fx
                out[i, 1] += fy
                out[i, 2] += drho
                out[i, 3] += xsx
                out[i, 4] += xsy
                out[i, 5] += wfx
                out[i, 6] += wfy


@nb.njit(cache=True)
def _interaction_block_dsph(xa, xb, xs, ys, vxs, vys, rhos, pr, prc, vol, ms, ghost, emu,
                            start, pp, grd, rhod, hw, out):
    """:func:`_interaction_block` with the ``delta-sph`` scheme's renormalised density
    diffusion (slot density gradients ``grd``, the step before's) and the sums of
    :mod:`slosh_fmu.sph.renormal` for the next step's gradient (``out`` columns 7-11): the
    default scheme's path, without the other schemes' terms (see
    :func:`_interaction_block_ext`)."""
    kernel, h, rs, c0, rho0, mu, alpha, delta, gxb, gyb, xmin, ymin, cell, ncx, ncy = _core(pp)
    rs2 = rs * rs
    viscous = mu > 0.0
    use_av = alpha > 0.0
    dcoef = 2.0 * delta * h * c0
    av_c = alpha * c0 * h
    eps_h2 = 0.01 * h * h
    # Unsigned slot indices: numba then drops the negative-index wraparound of every
    # array access in the pair body (with the two passes, 20-30 % of the loop's time).
    nbr = np.empty(xs.shape[0], np.uint64)
    wbuf = np.empty(xs.shape[0])
    fbuf = np.empty(xs.shape[0])
    for cy in range(ncy):
        for cx in range(xa, xb):
            cc = cy * ncx + cx
            if start[cc] == start[cc + 1]:
                continue
            e_end, b0, b1 = _stencil_ranges(cc, cx, cy, ncx, ncy, start)
            for ii in range(start[cc], start[cc + 1]):
                i = np.uint64(ii)
                gi = ghost[i]
                xi = xs[i]
                yi = ys[i]
                vxi = vxs[i]
                vyi = vys[i]
                rhoi = rhos[i]
                pri = pr[i]
                prci = prc[i]
                voli = vol[i]
                mi = ms[i]
                exxi = 0.0
                exyi = 0.0
                eyyi = 0.0
                if viscous:
                    exxi = emu[i, 0]
                    exyi = emu[i, 1]
                    eyyi = emu[i, 2]
                fx = 0.0
                fy = 0.0
                drho = 0.0
                xsx = 0.0
                xsy = 0.0
                wfx = 0.0
                wfy = 0.0
                rdi = rhod[i]
                hwxi = hw[i, 0]
                hwyi = hw[i, 1]
                a0 = 0.0
                a1 = 0.0
                a2 = 0.0
                a3 = 0.0
                a4 = 0.0
                # pass 1: the neighbours within the support, with their kernel values
                # (the Gaussian's exp call then sits in a short loop: the long pair body
                # below keeps its values in registers instead of spilling them around it)
                nc = 0
                for part in range(2):
                    if part == 0:
                        j0 = ii + 1
                        j1 = e_end
                    else:
                        j0 = b0
                        j1 = b1
                    for jj in range(j0, j1):
                        j = np.uint64(jj)
                        if gi and ghost[j]:
                            continue
                        rx = xi - xs[j]
                        ry = yi - ys[j]
                        r2 = rx * rx + ry * ry
                        if r2 >= rs2 or r2 < 1e-24:
                            continue
                        wv, f = w_and_f(kernel, math.sqrt(r2), h)
                        k = np.uint64(nc)
                        nbr[k] = j
                        wbuf[k] = wv
                        fbuf[k] = f
                        nc += 1
                # pass 2: each pair's terms, in the same order (the same sums)
                for kk in range(nc):
                    k = np.uint64(kk)
                    j = nbr[k]
                    wv = wbuf[k]
                    f = fbuf[k]
                    gj = ghost[j]
                    rx = xi - xs[j]
                    ry = yi - ys[j]
                    r2 = rx * rx + ry * ry
                    gx = rx * f
                    gy = ry * f
                    dvx = vxi - vxs[j]
                    dvy = vyi - vys[j]
                    mix = gi or gj
                    if mix:
                        pt = prci + prc[j]
                    else:
                        pt = pri + pr[j]
                    vr = dvx * rx + dvy * ry
                    if use_av and vr < 0.0:
                        pt -= av_c * vr / ((r2 + eps_h2) * 0.5 * (rhoi + rhos[j]))
                    # the pair's force per unit m_b on a (and per unit m_a on b, negated)
                    px = -pt * gx
                    py = -pt * gy
                    if viscous:
                        txx = exxi + emu[j, 0]
                        txy = exyi + emu[j, 1]
                        tyy = eyyi + emu[j, 2]
                        px += txx * gx + txy * gy
                        py += txy * gx + tyy * gy
                    dr = dvx * gx + dvy * gy
                    # the pair's hydrostatic density difference (85); the gradients are
                    # those of the density's departure from it
                    hab = (hwxi + hw[j, 0]) * rx + (hwyi + hw[j, 1]) * ry
                    hdr = hab + 0.5 * ((grd[i, 0] + grd[j, 0]) * rx + (grd[i, 1] + grd[j, 1]) * ry)
                    dd = dcoef * (rdi - rhod[j] - hdr) * f
                    bxx = -f * rx * rx
                    bxy = -f * rx * ry
                    byy = -f * ry * ry
                    drd = rhod[j] - rdi + hab
                    if not gi:
                        mj = ms[j]
                        vj = vol[j]
                        fx += mj * px
                        fy += mj * py
                        drho += mj * dr + vj * dd
                        a0 += vj * bxx
                        a1 += vj * bxy
                        a2 += vj * byy
                        a3 += vj * drd * gx
                        a4 += vj * drd * gy
                        wj = wv * vj
                        xsx -= wj * dvx
                        xsy -= wj * dvy
                        if gj:
                            wfx += mj * px
                            wfy += mj * py
                    if not gj:
                        out[j, 0] -= mi * px
                        out[j, 1] -= mi * py
                        out[j, 2] += mi * dr - voli * dd
                        out[j, 7] += voli * bxx
                        out[j, 8] += voli * bxy
                        out[j, 9] += voli * byy
                        out[j, 10] += voli * drd * gx
                        out[j, 11] += voli * drd * gy
                        wi = wv * voli
                        out[j, 3] += wi * dvx
                        out[j, 4] += wi * dvy
                        if gi:
                            out[j, 5] -= mi * px
                            out[j, 6] -= mi * py
                out[i, 0] += fx
                out[i, 1] += fy
                out[i, 2] += drho
                out[i, 3] += xsx
                out[i, 4] += xsy
                out[i, 5] += wfx
                out[i, 6] += wfy
                out[i, 7] += a0
                out[i, 8] += a1
                out[i, 9] += a2
                out[i, 10] += a3
                out[i, 11] += a4


@nb.njit(cache=True)
def _interaction_block_ext(xa, xb, xs, ys, vxs, vys, rhos, pr, prc, vol, ms, ghost, emu,
                           start, pp, xt, out):
    """:func:`_interaction_block` with the schemes' terms (:mod:`slosh_fmu.sph.schemes`):
    the same sums when they are off (a separate function, so that theory.md §1's path keeps
    its compiled code). ``xt``: the scheme's slot arrays (rhod, pd, p, p clamped, grd)
    of :func:`scheme_gradients` (read only by the terms switched on); ``emu`` is read
    only with the strain-rate viscous term. With the renormalised diffusion or shifting,
    ``out`` has 16 columns: 7-15 the sums of :mod:`slosh_fmu.sph.renormal` (B, G, S, K) at
    this state, from which :func:`evaluate` makes the next step's density gradient."""
    kernel, h, rs, c0, rho0, mu, alpha, delta, gxb, gyb, xmin, ymin, cell, ncx, ncy = _core(pp)
    renorm = pp[15] == 1
    use_riemann = pp[16] != 0
    eta_c = pp[17] / c0
    b0x, b0y, om, al, cmx, cmy, rot = pair_frame(pp)
    rhod, pd, psl, psc, grd, hw = xt
    rs2 = rs * rs
    viscous = mu > 0.0 and pp[18] == 0
    laplacian = mu > 0.0 and pp[18] == 1
    mu2 = 2.0 * mu
    use_av = alpha > 0.0
    use_delta = delta > 0.0
    dcoef = 2.0 * delta * h * c0
    hydro = rho0 / (c0 * c0)
    hgx = hydro * b0x
    hgy = hydro * b0y
    rc = rho0 * c0
    inv_rc = 1.0 / rc
    shift_on = pp[19] > 0.0
    inv_w0 = 1.0 / pp[19] if shift_on else 0.0
    acc_on = (use_delta and renorm) or shift_on
    av_c = alpha * c0 * h
    eps_h2 = 0.01 * h * h
    # Unsigned slot indices: numba then drops the negative-index wraparound of every
    # array access in the pair body (with the two passes, 20-30 % of the loop's time).
    nbr = np.empty(xs.shape[0], np.uint64)
    wbuf = np.empty(xs.shape[0])
    fbuf = np.empty(xs.shape[0])
    rbuf = np.empty(xs.shape[0])
    for cy in range(ncy):
        for cx in range(xa, xb):
            cc = cy * ncx + cx
            if start[cc] == start[cc + 1]:
                continue
            e_end, b0, b1 = _stencil_ranges(cc, cx, cy, ncx, ncy, start)
            for ii in range(start[cc], start[cc + 1]):
                i = np.uint64(ii)
                gi = ghost[i]
                xi = xs[i]
                yi = ys[i]
                vxi = vxs[i]
                vyi = vys[i]
                rhoi = rhos[i]
                pri = pr[i]
                prci = prc[i]
                voli = vol[i]
                mi = ms[i]
                exxi = 0.0
                exyi = 0.0
                eyyi = 0.0
                if viscous:
                    exxi = emu[i, 0]
                    exyi = emu[i, 1]
                    eyyi = emu[i, 2]
                fx = 0.0
                fy = 0.0
                drho = 0.0
                xsx = 0.0
                xsy = 0.0
                wfx = 0.0
                wfy = 0.0
                rdi = rhod[i]
                a0 = 0.0
                a1 = 0.0
                a2 = 0.0
                a3 = 0.0
                a4 = 0.0
                a5 = 0.0
                a6 = 0.0
                a7 = 0.0
                a8 = 0.0
                # pass 1: the neighbours within the support, with their kernel values
                # (the Gaussian's exp call then sits in a short loop: the long pair body
                # below keeps its values in registers instead of spilling them around it)
                nc = 0
                for part in range(2):
                    if part == 0:
                        j0 = ii + 1
                        j1 = e_end
                    else:
                        j0 = b0
                        j1 = b1
                    for jj in range(j0, j1):
                        j = np.uint64(jj)
                        if gi and ghost[j]:
                            continue
                        rx = xi - xs[j]
                        ry = yi - ys[j]
                        r2 = rx * rx + ry * ry
                        if r2 >= rs2 or r2 < 1e-24:
                            continue
                        rr_ = math.sqrt(r2)
                        wv, f = w_and_f(kernel, rr_, h)
                        k = np.uint64(nc)
                        nbr[k] = j
                        wbuf[k] = wv
                        fbuf[k] = f
                        rbuf[k] = rr_
                        nc += 1
                # pass 2: each pair's terms, in the same order (the same sums)
                for kk in range(nc):
                    k = np.uint64(kk)
                    j = nbr[k]
                    wv = wbuf[k]
                    f = fbuf[k]
                    gj = ghost[j]
                    rx = xi - xs[j]
                    ry = yi - ys[j]
                    r2 = rx * rx + ry * ry
                    gx = rx * f
                    gy = ry * f
                    dvx = vxi - vxs[j]
                    dvy = vyi - vys[j]
                    mix = gi or gj
                    vr = dvx * rx + dvy * ry
                    if use_riemann:
                        rr = rhoi * rhos[j]
                        if mix:
                            pt = (psc[i] + psc[j]) / rr
                        else:
                            pt = (psl[i] + psl[j]) / rr
                        if vr < 0.0:
                            du = -vr / rbuf[k]
                            pt += rc * min(eta_c * du, 1.0) * du / rr
                    elif mix:
                        pt = prci + prc[j]
                    else:
                        pt = pri + pr[j]
                    if use_av and vr < 0.0:
                        pt -= av_c * vr / ((r2 + eps_h2) * 0.5 * (rhoi + rhos[j]))
                    # the pair's force per unit m_b on a (and per unit m_a on b, negated)
                    px = -pt * gx
                    py = -pt * gy
                    if viscous:
                        txx = exxi + emu[j, 0]
                        txy = exyi + emu[j, 1]
                        tyy = eyyi + emu[j, 2]
                        px += txx * gx + txy * gy
                        py += txy * gx + tyy * gy
                    if laplacian:
                        kv = mu2 * r2 * f / ((r2 + eps_h2) * rhoi * rhos[j])
                        px += kv * dvx
                        py += kv * dvy
                    dr = dvx * gx + dvy * gy
                    dd = 0.0
                    ddr = 0.0
                    hab = 0.0
                    if acc_on:
                        # the pair's hydrostatic density difference (85)
                        hab = (hw[i, 0] + hw[j, 0]) * rx + (hw[i, 1] + hw[j, 1]) * ry
                    if use_delta or use_riemann:
                        if rot:
                            bx, by = apparent_gravity(b0x, b0y, om, al, cmx, cmy,
                                                      0.5 * (xi + xs[j]), 0.5 * (yi + ys[j]))
                            hdr = hydro * (bx * rx + by * ry)
                        else:
                            hdr = hgx * rx + hgy * ry
                        if use_delta:
                            if renorm:
                                hdr_d = hab + 0.5 * ((grd[i, 0] + grd[j, 0]) * rx
                                                     + (grd[i, 1] + grd[j, 1]) * ry)
                            else:
                                hdr_d = hdr
                            dd = dcoef * (rhod[i] - rhod[j] - hdr_d) * f
                        if use_riemann:
                            # (p_a - p_b - rho0 b . r_ab) / (rho0 c0) dW/dr, dW/dr = r F
                            ddr = (pd[i] - pd[j] - hdr * c0 * c0) * inv_rc * f * rbuf[k]
                    if not gi:
                        mj = ms[j]
                        vj = vol[j]
                        fx += mj * px
                        fy += mj * py
                        drho += mj * dr + vj * dd
                        if use_riemann:
                            drho += vj * rhoi * ddr
                        wj = wv * vj
                        xsx -= wj * dvx
                        xsy -= wj * dvy
                        if gj:
                            wfx += mj * px
                            wfy += mj * py
                    if not gj:
                        out[j, 0] -= mi * px
                        out[j, 1] -= mi * py
                        out[j, 2] += mi * dr - voli * dd
                        if use_riemann:
                            out[j, 2] -= voli * rhos[j] * ddr
                        wi = wv * voli
                        out[j, 3] += wi * dvx
                        out[j, 4] += wi * dvy
                        if gi:
                            out[j, 5] -= mi * px
                            out[j, 6] -= mi * py
                    if acc_on:
                        # slosh_fmu.sph.renormal's sums, both sides (ghost-ghost pairs skipped)
                        bxx = -f * rx * rx
                        bxy = -f * rx * ry
                        byy = -f * ry * ry
                        drd = rhod[j] - rdi + hab
                        if not gi:
                            vj = vol[j]
                            a0 += vj * bxx
                            a1 += vj * bxy
                            a2 += vj * byy
                            a3 += vj * drd * gx
                            a4 += vj * drd * gy
                        if not gj:
                            out[j, 7] += voli * bxx
                            out[j, 8] += voli * bxy
                            out[j, 9] += voli * byy
                            out[j, 10] += voli * drd * gx
                            out[j, 11] += voli * drd * gy
                        if shift_on:
                            sw = _shift_weight(wv, inv_w0)
                            if not gi:
                                vj = vol[j]
                                a5 += vj * sw * gx
                                a6 += vj * sw * gy
                                a7 += vj * gx
                                a8 += vj * gy
                            if not gj:
                                out[j, 12] -= voli * sw * gx
                                out[j, 13] -= voli * sw * gy
                                out[j, 14] -= voli * gx
                                out[j, 15] -= voli * gy
                out[i, 0] += fx
                out[i, 1] += fy
                out[i, 2] += drho
                out[i, 3] += xsx
                out[i, 4] += xsy
                out[i, 5] += wfx
                out[i, 6] += wfy
                if acc_on:
                    out[i, 7] += a0
                    out[i, 8] += a1
                    out[i, 9] += a2
                    out[i, 10] += a3
                    out[i, 11] += a4
                    out[i, 12] += a5
                    out[i, 13] += a6
                    out[i, 14] += a7
                    out[i, 15] += a8


@nb.njit(cache=True)
def column_blocks(start, ncx, ncy, nblocks):
    """Boundaries (nblocks + 1) of column blocks of about equal particle counts, each at
    least two columns wide (the colouring's condition); fewer blocks if the grid is
    narrow. ``nblocks`` is rounded up to an even number."""
    nb_ = nblocks + (nblocks % 2)
    nb_ = max(min(nb_, (ncx // 2) // 2 * 2), 2)
    counts = np.zeros(ncx, np.int64)
    for cy in range(ncy):
        for cx in range(ncx):
            c = cy * ncx + cx
            counts[cx] += start[c + 1] - start[c]
    total = 0
    for cx in range(ncx):
        total += counts[cx]
    bounds = np.empty(nb_ + 1, np.int64)
    bounds[0] = 0
    k = 1
    acc = 0
    for cx in range(ncx):
        acc += counts[cx]
        if k < nb_ and acc * nb_ >= k * total and cx + 1 - bounds[k - 1] >= 2 \
                and ncx - (cx + 1) >= 2 * (nb_ - k):
            bounds[k] = cx + 1
            k += 1
    while k < nb_:  # not enough particles to place a boundary: even split of the rest
        bounds[k] = min(bounds[k - 1] + 2, ncx - 2 * (nb_ - k))
        k += 1
    bounds[nb_] = ncx
    return bounds


def _gradient_sym(xs, ys, vxs, vys, vol, ghost, start, pp, bounds, out):
    kernel, h, rs, c0, rho0, mu, alpha, delta, gxb, gyb, xmin, ymin, cell, ncx, ncy = _core(pp)
    nblk = bounds.shape[0] - 1
    for colour in range(2):
        for b in nb.prange(nblk // 2):
            k = 2 * b + colour
            _gradient_block(bounds[k], bounds[k + 1], xs, ys, vxs, vys, vol, ghost, start,
                            kernel, h, rs * rs, ncx, ncy, out)


def _interactions_sym(xs, ys, vxs, vys, rhos, pr, prc, vol, ms, ghost, emu, start, pp,
                      bounds, out):
    nblk = bounds.shape[0] - 1
    for colour in range(2):
        for b in nb.prange(nblk // 2):
            k = 2 * b + colour
            _interaction_block(bounds[k], bounds[k + 1], xs, ys, vxs, vys, rhos, pr, prc, vol,
                               ms, ghost, emu, start, pp, out)


def _interactions_sym_dsph(xs, ys, vxs, vys, rhos, pr, prc, vol, ms, ghost, emu, start, pp,
                           bounds, grd, rhod, hw, out):
    nblk = bounds.shape[0] - 1
    for colour in range(2):
        for b in nb.prange(nblk // 2):
            k = 2 * b + colour
            _interaction_block_dsph(bounds[k], bounds[k + 1], xs, ys, vxs, vys, rhos, pr, prc,
                                    vol, ms, ghost, emu, start, pp, grd, rhod, hw, out)


def _interactions_sym_ext(xs, ys, vxs, vys, rhos, pr, prc, vol, ms, ghost, emu, start, pp,
                          bounds, xt, out):
    nblk = bounds.shape[0] - 1
    for colour in range(2):
        for b in nb.prange(nblk // 2):
            k = 2 * b + colour
            _interaction_block_ext(bounds[k], bounds[k + 1], xs, ys, vxs, vys, rhos, pr, prc,
                                   vol, ms, ghost, emu, start, pp, xt, out)


#: column blocks of the threaded symmetric loops (half of them run at once)
SYM_BLOCKS = 8
gradient_sym = nb.njit(cache=True, parallel=True)(_gradient_sym)
gradient_sym_serial = nb.njit(cache=True)(serial_copy(_gradient_sym))
interactions_sym = nb.njit(cache=True, parallel=True)(_interactions_sym)
interactions_sym_serial = nb.njit(cache=True)(serial_copy(_interactions_sym))
interactions_sym_dsph = nb.njit(cache=True, parallel=True)(_interactions_sym_dsph)
interactions_sym_dsph_serial = nb.njit(cache=True)(serial_copy(_interactions_sym_dsph))
interactions_sym_ext = nb.njit(cache=True, parallel=True)(_interactions_sym_ext)
interactions_sym_ext_serial = nb.njit(cache=True)(serial_copy(_interactions_sym_ext))


@nb.njit(cache=True)
def evaluate(x, y, vx, vy, rho, m, length, height, noslip, pp, parallel, wall_table=None,
             grad_prev=None):
    """The liquid's right-hand side at one state (theory.md §1, §4): every rate of every fluid
    particle, in input order, as an (n, 7) array (fx, fy, drho, xsph_x, xsph_y, wall_fx,
    wall_fy; see :func:`interactions`), and the number of ghosts made. With the
    renormalised density diffusion or particle shifting the rates have 11 columns: 7, 8
    the renormalised density gradient <grad rho>^L at this state (the next step's
    ``grad_prev``: the diffusion then uses the gradient of the step before, computed in
    this step's interaction pass instead of a pass of its own; without ``grad_prev`` it
    runs :mod:`slosh_fmu.sph.renormal`'s pass first), 9, 10 the shifting sum with the free-
    surface treatment (zero without shifting).

    Steps: Tait pressures (eq. 12); mirror ghosts (theory.md §3; the lid's only near the lid);
    one cell sort of fluid and ghosts; data gathered in cell order with p/rho^2 and m/rho
    once per slot; the scheme's slot arrays and renormalisation pass
    (:func:`scheme_gradients`); the symmetric strain-rate pass if mu > 0 (eq. 7); the
    symmetric interaction pass (eqs. 5, 6, 11; threaded by coloured column blocks if
    ``parallel``); rates scattered back. The tests' gather loop is its oracle.
    With a ``wall_table`` (:func:`slosh_fmu.sph.wall_field.field_table`) the ghosts are plain
    mirrors and the wall field (F1) of :mod:`slosh_fmu.sph.wall_field` is added instead.
    """
    kernel, h, rs, c0, rho0, mu, alpha, delta, gxb, gyb, xmin, ymin, cell, ncx, ncy = _core(pp)
    n = x.shape[0]
    # the ghosts' velocities: the free-slip mirror (impermeable walls) in the continuity,
    # artificial-viscosity and Riemann terms; the no-slip mirror in the viscous operator
    ng, order, start, xs, ys, vxs, vys, rhos, ps, ms, ghost, gparent, gcode = slots_in_cell_order(
        x, y, vx, vy, rho, m, length, height, _ghost_params(pp, wall_table))
    vxv, vyv = viscous_slot_velocities(vxs, vys, order, n, gcode, noslip and mu > 0.0)
    if mu > 0.0 and pp[18] == 1:   # the laplacian viscosity acts in the interaction pass
        vxs = vxv
        vys = vyv
    nt = n + ng
    pr = np.empty(nt)
    prc = np.empty(nt)
    vol = np.empty(nt)
    for k in range(nt):
        inv2 = 1.0 / (rhos[k] * rhos[k])
        pr[k] = ps[k] * inv2
        # fluid-ghost pairs: no suction at the walls (clamped at 0), except with the wall
        # field, which keeps the mirror pairs conservative (slosh_fmu.sph.wall_field)
        prc[k] = (max(ps[k], 0.0) if wall_table is None else ps[k]) * inv2
        vol[k] = ms[k] / rhos[k]
    if parallel:
        bounds = column_blocks(start, ncx, ncy, SYM_BLOCKS)
    else:
        bounds = np.array([0, ncx, ncx], np.int64)  # one block (the second is empty)
    use_riemann = pp[16] != 0
    shift_on = pp[19] > 0.0
    b0x, b0y, om, al, cmx, cmy, rot = pair_frame(pp)
    ext = (use_riemann or shift_on or (mu > 0.0 and pp[18] == 1)
           or (delta > 0.0 and (pp[15] == 1 or wall_table is not None or pp[20] != 0.0
                                or pp[21] != 0.0 or rot)))
    need_acc = (delta > 0.0 and pp[15] == 1) or shift_on
    if ext:
        rhod, pd, grd, hw = scheme_gradients(x, y, rho, order, n, xs, ys, rhos, vol, ghost, gparent,
                                         gcode, start, pp, wall_table is not None, bounds,
                                         parallel, grad_prev)
    else:
        rhod = rhos
        pd = ps
        grd = np.zeros((1, 2))
        hw = grd
    if use_riemann:
        psc = np.empty(nt)
        for k in range(nt):
            psc[k] = max(ps[k], 0.0) if wall_table is None else ps[k]
    else:
        psc = ps
    emu = np.zeros((nt if (mu > 0.0 and pp[18] == 0) else 1, 3))
    if mu > 0.0 and pp[18] == 0:
        grad_s = np.zeros((nt, 4))
        if parallel:
            gradient_sym(xs, ys, vxv, vyv, vol, ghost, start, pp, bounds, grad_s)
        else:
            gradient_sym_serial(xs, ys, vxv, vyv, vol, ghost, start, pp, bounds, grad_s)
        gslot = slot_gradients(order, n, grad_s, gparent, gcode, noslip)
        for k in range(nt):
            gk = gslot[k]
            f = mu / (rhos[k] * rhos[k])
            emu[k, 0] = f * (gk[0] - gk[3])
            emu[k, 1] = f * (gk[1] + gk[2])
            emu[k, 2] = f * (gk[3] - gk[0])
    out_s = np.zeros((nt, 16 if need_acc else 7))
    # the schemes' pair terms, or theory.md §1's alone (with the standard density diffusion in
    # an unaccelerated frame with the ghosts' hydrostatic pressure: the same sums)
    # the default scheme's path: the renormalised diffusion alone (ghosts' pressure, no
    # shifting, no Riemann terms, no laplacian viscosity)
    dsph = (delta > 0.0 and pp[15] == 1 and wall_table is None and not use_riemann
            and not shift_on and not (mu > 0.0 and pp[18] == 1))
    if dsph:
        if parallel:
            interactions_sym_dsph(xs, ys, vxs, vys, rhos, pr, prc, vol, ms, ghost, emu, start, pp,
                                  bounds, grd, rhod, hw, out_s)
        else:
            interactions_sym_dsph_serial(xs, ys, vxs, vys, rhos, pr, prc, vol, ms, ghost, emu,
                                         start, pp, bounds, grd, rhod, hw, out_s)
    elif ext:
        xt = (rhod, pd, ps, psc, grd, hw)
        if parallel:
            interactions_sym_ext(xs, ys, vxs, vys, rhos, pr, prc, vol, ms, ghost, emu, start, pp,
                                 bounds, xt, out_s)
        else:
            interactions_sym_ext_serial(xs, ys, vxs, vys, rhos, pr, prc, vol, ms, ghost, emu,
                                        start, pp, bounds, xt, out_s)
    elif parallel:
        interactions_sym(xs, ys, vxs, vys, rhos, pr, prc, vol, ms, ghost, emu, start, pp,
                         bounds, out_s)
    else:
        interactions_sym_serial(xs, ys, vxs, vys, rhos, pr, prc, vol, ms, ghost, emu, start,
                                pp, bounds, out_s)
    out = np.empty((n, 11 if need_acc else 7))
    for k in range(nt):
        o = order[k]
        if o < n:
            for c in range(5):
                out[o, c] = out_s[k, c]
            out[o, 5] = ms[k] * out_s[k, 5]
            out[o, 6] = ms[k] * out_s[k, 6]
    if need_acc:
        _scatter_scheme(out_s[:, 7:16], ghost, order, n, shift_on, out)
    if wall_table is not None:
        add_wall_field(x, y, m, length, height, gxb, gyb, h, rs, wall_table, out)
    return out, ng
