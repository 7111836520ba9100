"""Mirror ghosts and the wall guard (docs/theory.md §3)."""

import numpy as np
import pytest

from slosh_fmu.sph.eos import density, pressure
from slosh_fmu.sph.ghosts import count_ghosts, ghost_velocity_gradient, make_ghosts, wall_guard
from slosh_fmu.sph.pair_loop import viscous_slot_velocities

L, H, RS = 1.0, 0.5, 0.06
RHO0, C0, G = 1000.0, 20.0, 9.81


def ghosts_of(x, y, vx, vy, gxb=0.0, gyb=-G):
    x, y, vx, vy = (np.array(a, dtype=float) for a in (x, y, vx, vy))
    rho = np.full(x.size, 1001.0)
    p = np.array([pressure(r, RHO0, C0) for r in rho])
    m = np.full(x.size, 0.5)
    n = count_ghosts(x, y, L, H, RS, True)
    return make_ghosts(x, y, vx, vy, rho, p, m, L, H, RS, True, gxb, gyb, RHO0, C0, n), p


def viscous_velocities(vx, vy, gvx, gvy, code, noslip):
    """The viscous operator's velocities of one fluid particle (slot 0) and its ghosts
    (slots 1...), by :func:`viscous_slot_velocities`."""
    vxs = np.concatenate([[vx], gvx])
    vys = np.concatenate([[vy], gvy])
    order = np.arange(vxs.size)
    return viscous_slot_velocities(vxs, vys, order, 1, code, noslip)


@pytest.mark.parametrize("noslip", [False, True])
def test_side_wall_mirror_and_velocities(noslip):
    (gx, gy, gvx, gvy, gp, grho, gm, par, code), p = ghosts_of([0.02], [0.3], [0.3], [0.7])
    assert gx.size == 1 and gx[0] == -0.02 and gy[0] == 0.3 and code[0] == 1
    assert gvx[0] == -0.3 and gvy[0] == 0.7  # the mirror: normal reversed, tangential kept
    vxv, vyv = viscous_velocities(0.3, 0.7, gvx, gvy, code, noslip)
    assert (vxv[0], vyv[0]) == (0.3, 0.7)  # the fluid particle as it is
    assert vxv[1] == -0.3  # normal component reversed
    assert vyv[1] == (-0.7 if noslip else 0.7)  # tangential kept (free-slip) or reversed
    assert gp[0] == p[0]  # side wall: g'.n = 0, no hydrostatic correction
    assert gm[0] == 0.5


@pytest.mark.parametrize("noslip", [False, True])
def test_corner_ghost_and_hydrostatic_floor_pressure(noslip):
    (gx, gy, gvx, gvy, gp, grho, gm, par, code), p = ghosts_of([0.01], [0.02], [0.3], [0.7])
    assert sorted(code.tolist()) == [1, 2, 3]
    k = int(np.nonzero(code == 3)[0][0])
    assert (gx[k], gy[k]) == (-0.01, -0.02)
    vxv, vyv = viscous_velocities(0.3, 0.7, gvx, gvy, code, noslip)
    assert (gvx[k], gvy[k]) == (vxv[k + 1], vyv[k + 1]) == (-0.3, -0.7)  # corner: -v either way
    f = int(np.nonzero(code == 2)[0][0])
    assert (gvx[f], gvy[f]) == (0.3, -0.7)  # floor mirror: normal reversed
    assert (vxv[f + 1], vyv[f + 1]) == ((-0.3 if noslip else 0.3), -0.7)
    # hydrostatic mirror: p_g = p_a + 2 rho_a g delta (floor, g' = -g e_y)
    assert gp[f] == pytest.approx(p[0] + 2 * 1001.0 * G * 0.02, rel=1e-14)
    assert grho[f] == pytest.approx(density(gp[f], RHO0, C0), rel=1e-14)


def test_lid_ghosts_only_near_the_lid():
    (gx, *_), _ = ghosts_of([0.5], [H - 0.01], [0.0], [0.0])
    assert gx.size == 1
    (gx, *_), _ = ghosts_of([0.5], [0.3], [0.0], [0.0])
    assert gx.size == 0


def test_ghost_velocity_gradient_transformations():
    # free-slip across a side wall: the mirror field v'(x, y) = (-vx(-x, y), vy(-x, y)).
    # For v = (a x + b y, c x + d y): G = [[a, c], [b, d]] (G_ab = d v_b / d x_a).
    a, b, c, d = 0.3, -0.2, 0.5, 0.7
    gxx, gxy, gyx, gyy = np.array([a]), np.array([c]), np.array([b]), np.array([d])
    out = np.empty((1, 4))
    ghost_velocity_gradient(np.array([0]), np.array([1]), False, gxx, gxy, gyx, gyy, out)
    # v'x = -(a(-x) + b y) = a x - b y; v'y = c(-x) + d y
    assert out[0].tolist() == [a, -c, -b, d]
    ghost_velocity_gradient(np.array([0]), np.array([2]), True, gxx, gxy, gyx, gyy, out)
    # no-slip across the floor: v' = -v(x, -y) = (-a x + b y, -c x + d y)
    assert out[0].tolist() == [-a, -c, b, d]


def test_wall_guard_reflects_and_accounts_for_the_impulse():
    x = np.array([-0.01, 0.5, 1.02, 0.3])
    y = np.array([0.2, -0.003, 0.2, 0.49])
    vx = np.array([-1.0, 0.0, 2.0, 0.0])
    vy = np.array([0.0, -0.5, 0.0, 0.1])
    m = np.array([1.0, 2.0, 3.0, 4.0])
    count, jx, jy, jm = wall_guard(x, y, vx, vy, m, L, H, 0.5, 0.25, 1e-9)
    assert count == 3
    assert np.all((x > 0) & (x < L) & (y > 0) & (y < H))
    assert x[0] == pytest.approx(0.01) and vx[0] == 1.0
    assert vy[1] == 0.5 and vx[2] == -2.0
    # impulse on the liquid: sum m dv
    assert jx == pytest.approx(1.0 * 2.0 + 3.0 * (-4.0))
    assert jy == pytest.approx(2.0 * 1.0)
