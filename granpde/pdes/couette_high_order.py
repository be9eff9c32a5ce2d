r"""High-order (fourth- and sixth-order) steady residuals of the Couette cell.

The unknowns of :mod:`.couette_kernel` are read as point values at the cell
centres, and each wall is one more point: its prescribed value (no-slip
angular velocity, fixed temperature, outlet pressure, a Johnson-Jackson
wall's solved slip) or the extrapolation of the m cells next to it (m =
:data:`WALL_CELLS`: p for the fourth order, p + 1 for the sixth). For an even
``order`` p with ``s = p/2``:

- face values and derivatives of :math:`\log T`,
  :math:`\operatorname{logit}(\nu/\nu_{max})`, :math:`u/r` and :math:`p` come
  from Lagrange stencils: the p nearest cells inside, and the wall with cells
  ``0..m-1`` for the s faces next to a wall;
- the energy source :math:`r(\Gamma - \mu\dot\gamma^2)` is averaged over each
  cell with s Gauss-Legendre points, where the fields are interpolated from
  the cell and its s neighbours on each side (the wall window next to a wall).

Every flux difference and cell average is then :math:`O(h^p)` accurate inside
and at least :math:`O(h^{p-1})` in the s cells next to a wall, which keeps the
solution's error :math:`O(h^p)`. A cell's residual depends on s cells on each
side (m - 1 next to a wall: :attr:`SteadySpec.reach`), so the coloured
Jacobian takes ``3 (p + 1)`` residual evaluations. The torque, solids flux
and heat flux stay in conservative form (the torque is the same on all faces
of a steady state, the heat the walls take in is :math:`h\sum_i \bar S_i`),
and the inventory is the matching quadrature, :func:`fill_weights`.

The functions have the signature and outputs of the second-order kernel
(``fluxes(data, faces, walls, r_c, r_f, par, memo)`` and ``rates``, with a memo
of their own), so the steady solver takes ``rates`` as it takes the PDE's
(``solve_steady(..., order=p)``): Newton with its coloured finite-difference
Jacobian, from the second-order solution (a deferred correction with the
second-order Jacobian converges at only ~0.8 per sweep: the wall closures of
the orders differ too much). Its steady state is all it is for; the PDE's
time evolution stays second order.
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import NamedTuple

import numpy as np
from numba import njit

from .. import core
from ..closures.runtime import compiled_on_use
from ..scenes.couette import Couette
from .couette_kernel import (
    MODEL,
    cells_hold,
    fill_rows,
    geometry,
    memo_size,
    memo_table,
    packing_gaps,
)
from .spec import RATES

#: orders of the high-order residuals
HIGH_ORDERS = (4, 6)
#: cells of the wall windows: p for order 4 (degree 4 with the wall), p + 1 for order 6
#: (degree 7: its wall closure, not its interior, set the error on the bench cells)
WALL_CELLS = {4: 4, 6: 7}


def lagrange_weights(points, x0: float, derivative: int) -> np.ndarray:
    """Weights ``w`` with ``sum(w * f(points))`` = f (0) or f' (1) at ``x0``, exact for
    polynomials of degree ``len(points) - 1`` (points in units of the cell width)."""
    pts = np.asarray(points, dtype=float) - x0
    m = pts.size
    vander = np.vander(pts, m, increasing=True).T  # row k: pts**k
    rhs = np.zeros(m)
    rhs[derivative] = math.factorial(derivative)
    return np.linalg.solve(vander, rhs)


class Stencils(NamedTuple):
    """The weights of one order p = 2 s (positions in cell widths from the inner wall:
    the wall at 0, cell j at j + 1/2; the outer wall mirrors them)."""

    order: int
    near: np.ndarray  # the wall window: the wall and cells 0..m-1 (m = WALL_CELLS[order])
    extrapolate: np.ndarray  # (m,): wall value from cells 0..m-1
    v_near: np.ndarray  # (s, m+1): value at faces 0..s-1 from the wall window (row 0 unused)
    d_near: np.ndarray  # (s, m+1): derivative there
    v_face: np.ndarray  # (p,): value at an inner face k from cells k-s..k+s-1
    d_face: np.ndarray  # (p,)
    gauss: np.ndarray  # (s,): Gauss points, from the cell centre
    gauss_weights: np.ndarray  # (s,): summing to 1
    gv: np.ndarray  # (s, p+1): values at the Gauss points of a cell from cells i-s..i+s
    gd: np.ndarray  # (s, p+1): derivatives there
    gv_near: np.ndarray  # (s, s, m+1): cells 0..s-1 from the wall window
    gd_near: np.ndarray  # (s, s, m+1)

    @property
    def reach(self) -> int:
        """The farthest cell a residual next to a wall depends on."""
        return self.near.size - 2


@lru_cache
def stencils(order: int) -> Stencils:
    """The :class:`Stencils` of ``order`` (one of :data:`HIGH_ORDERS`)."""
    if order not in HIGH_ORDERS:
        msg = f"order must be one of {HIGH_ORDERS}, got {order!r}"
        raise ValueError(msg)
    s = order // 2
    near = np.concatenate([[0.0], np.arange(WALL_CELLS[order]) + 0.5])
    inner = np.arange(-s, s) + 0.5
    cell = np.arange(-s, s + 1, dtype=float)
    x, w = np.polynomial.legendre.leggauss(s)
    gauss, weights = 0.5 * x, 0.5 * w

    def table(points, positions, derivative):
        return np.array([lagrange_weights(points, x0, derivative) for x0 in positions])

    out = Stencils(
        order, near, lagrange_weights(near[1:], 0.0, 0),
        table(near, range(s), 0), table(near, range(s), 1),
        lagrange_weights(inner, 0.0, 0), lagrange_weights(inner, 0.0, 1),
        gauss, weights, table(cell, gauss, 0), table(cell, gauss, 1),
        np.array([table(near, i + 0.5 + gauss, 0) for i in range(s)]),
        np.array([table(near, i + 0.5 + gauss, 1) for i in range(s)]))
    for a in out[1:]:
        a.setflags(write=False)
    return out


def min_cells(order: int) -> int:
    """The fewest cells the stencils of ``order`` fit in (two wall windows)."""
    return 2 * order


@njit(cache=True)
def face_values(e, v_near, v_face, out):
    """Values at the inner faces 1..n-1 (into ``out[1:n]``) of the extended points ``e``
    (wall, n cells, wall)."""
    n = e.size - 2
    s = v_near.shape[0]
    for k in range(s, n - s + 1):
        out[k] = 0.0
    for j in range(v_face.size):  # inner faces: k-s..k+s-1, contiguous in k
        w = v_face[j]
        for k in range(s, n - s + 1):
            out[k] += w * e[k - s + 1 + j]
    for k in range(1, s):  # next to the walls: the wall windows
        a, b = 0.0, 0.0
        for j in range(v_near.shape[1]):
            a += v_near[k, j] * e[j]
            b += v_near[k, j] * e[n + 1 - j]
        out[k], out[n - k] = a, b


@njit(cache=True)
def face_slopes(e, h, d_near, d_face, out):
    """Derivatives at the faces 0..n (into ``out``) of the extended points ``e``."""
    n = e.size - 2
    s = d_near.shape[0]
    for k in range(s, n - s + 1):
        out[k] = 0.0
    for j in range(d_face.size):
        w = d_face[j] / h
        for k in range(s, n - s + 1):
            out[k] += w * e[k - s + 1 + j]
    for k in range(s):
        a, b = 0.0, 0.0
        for j in range(d_near.shape[1]):
            a += d_near[k, j] * e[j]
            b += d_near[k, j] * e[n + 1 - j]
        out[k], out[n - k] = a / h, -b / h


@njit(cache=True)
def gauss_values(e, w_near, w, odd, out):
    """Values (``odd`` False) or derivatives times h (``odd`` True) of the extended points
    ``e`` at the Gauss points of the cells (into ``out``, shape (n, s))."""
    n = e.size - 2
    s = w.shape[0]
    for g in range(s):
        for i in range(s, n - s):
            out[i, g] = 0.0
        for j in range(w.shape[1]):  # inner cells: i-s..i+s, contiguous in i
            c = w[g, j]
            for i in range(s, n - s):
                out[i, g] += c * e[i - s + 1 + j]
    sign = -1.0 if odd else 1.0
    for i in range(s):
        for g in range(s):
            a, b = 0.0, 0.0
            for j in range(w_near.shape[2]):
                a += w_near[i, g, j] * e[j]
                b += w_near[i, g, j] * e[n + 1 - j]
            out[i, g] = a
            out[n - 1 - i, s - 1 - g] = sign * b


@njit(cache=True)
def extrapolate(e, side, weights):
    """The cells of ``e`` extrapolated to wall ``side`` (0 inner, 1 outer)."""
    n = e.size - 2
    total = 0.0
    for j in range(weights.size):
        total += weights[j] * (e[1 + j] if side == 0 else e[n - j])
    return total


def gauss_radii(scene: Couette, order: int) -> np.ndarray:
    """Radii of the Gauss points, (cells, s)."""
    st = stencils(order)
    h = scene.gap / scene.cells
    centres = scene.r_inner + h * (np.arange(scene.cells) + 0.5)
    return centres[:, None] + h * st.gauss[None, :]


def fill_weights(scene: Couette, order: int = 4) -> np.ndarray:
    """Weights of the inventory at ``order``: ``w @ nu`` is the mean fraction (the Gauss
    quadrature of nu r over each cell, nu interpolated as the source is, the walls
    extrapolated)."""
    st = stencils(order)
    n, s = scene.cells, order // 2
    h = scene.gap / n
    coef = h * st.gauss_weights[None, :] * gauss_radii(scene, order)  # (n, s)
    ext = np.zeros(n + 2)  # weights on the extended points
    for j in range(order + 1):  # inner cells s..n-1-s: window cells i-s..i+s
        ext[1 + j: n - 2 * s + 1 + j] += coef[s:n - s] @ st.gv[:, j]
    m = st.near.size
    for i in range(s):
        ext[:m] += coef[i] @ st.gv_near[i]
        ext[n + 2 - m:][::-1] += coef[n - 1 - i][::-1] @ st.gv_near[i]
    cols = ext[1:-1].copy()
    cols[:m - 1] += ext[0] * st.extrapolate
    cols[n + 1 - m:] += ext[-1] * st.extrapolate[::-1]
    return cols / (0.5 * (scene.r_outer**2 - scene.r_inner**2))


def _stencil_blob(st: Stencils) -> np.ndarray:
    """The tables of ``st`` as one vector (read back by :func:`unpack_stencils`)."""
    parts = (st.extrapolate, st.v_near, st.d_near, st.v_face, st.d_face, st.gauss,
             st.gauss_weights, st.gv, st.gd, st.gv_near, st.gd_near)
    return np.concatenate([[st.order, st.extrapolate.size], *(a.ravel() for a in parts)])


@njit(cache=True)
def unpack_stencils(blob):
    """Views of the tables of :func:`_stencil_blob`."""
    s, m = int(blob[0]) // 2, int(blob[1])
    at = 2
    ex = blob[at:at + m]
    at += m
    v_near = blob[at:at + s * (m + 1)].reshape((s, m + 1))
    at += s * (m + 1)
    d_near = blob[at:at + s * (m + 1)].reshape((s, m + 1))
    at += s * (m + 1)
    v_face = blob[at:at + 2 * s]
    at += 2 * s
    d_face = blob[at:at + 2 * s]
    at += 2 * s
    gx = blob[at:at + s]
    at += s
    gw = blob[at:at + s]
    at += s
    gv = blob[at:at + s * (2 * s + 1)].reshape((s, 2 * s + 1))
    at += s * (2 * s + 1)
    gd = blob[at:at + s * (2 * s + 1)].reshape((s, 2 * s + 1))
    at += s * (2 * s + 1)
    gv_near = blob[at:at + s * s * (m + 1)].reshape((s, s, m + 1))
    at += s * s * (m + 1)
    gd_near = blob[at:at + s * s * (m + 1)].reshape((s, s, m + 1))
    return s, ex, v_near, d_near, v_face, d_face, gx, gw, gv, gd, gv_near, gd_near


def _memo_rows(cells: int, order: int) -> int:
    return 2 * cells + 1 + cells * (order // 2)


def arguments(scene: Couette, order: int, par: np.ndarray) -> tuple:
    """The array arguments ``(r_c, b, par, memo)`` of :func:`rates` and :func:`fluxes` for
    ``scene`` at ``order``: ``b`` holds the face radii and the stencil tables."""
    st = stencils(order)
    if scene.cells < min_cells(order):
        msg = f"order={order} needs cells >= {min_cells(order)}, got {scene.cells}"
        raise ValueError(msg)
    r_c, r_f, _ = geometry(scene)
    memo = np.zeros(memo_size(scene.cells, par.size, _memo_rows(scene.cells, order)))
    return r_c, np.concatenate([r_f, _stencil_blob(st)]), par, memo


@njit(cache=True)
def coefficient_tables(nu, gap, par, memo, st, fns):
    """:func:`granpde.core.local` at the cells (rows 0..n-1), faces 0..n (rows n..2n) and
    Gauss points (rows 2n+1 + s i + g), interpolated and extrapolated in logit nu: (nu,
    gap, g0, F_p, F_mu, F_kappa, F_gamma, p_f), each row kept in ``memo`` while its nu and
    gap are unchanged (:func:`.couette_kernel.fill_rows`)."""
    s, ex, v_near, _, v_face, _, _, _, gv, _, gv_near, _ = st
    n = nu.size
    model = par[MODEL:]
    nu_max = model[1]
    rows = 2 * n + 1 + s * n
    tab, valid = memo_table(memo, par, rows)
    if cells_hold(tab, valid, nu, gap):
        return tab
    z = np.empty(n + 2)  # logit nu on the extended points
    for i in range(n):
        z[i + 1] = core.logit(nu[i], gap[i])
    z[0], z[n + 1] = extrapolate(z, 0, ex), extrapolate(z, 1, ex)
    zf = np.empty(n + 1)
    face_values(z, v_near, v_face, zf)
    zf[0], zf[n] = z[0], z[n + 1]
    zg = np.empty((n, s))
    gauss_values(z, gv_near, gv, False, zg)
    nus, gaps = np.empty(rows), np.empty(rows)
    nus[:n], gaps[:n] = nu, gap
    for k in range(n + 1):
        nus[n + k], gaps[n + k] = core.logistic(zf[k], nu_max)
    for i in range(n):
        for g in range(s):
            nus[2 * n + 1 + s * i + g], gaps[2 * n + 1 + s * i + g] = core.logistic(zg[i, g],
                                                                                  nu_max)
    fill_rows(tab, valid, nus, gaps, model, fns)
    return tab


@njit(cache=True)
def fluxes(data, faces, walls, r_c, b, par, memo, fns):
    """Face rows, wall values (as the second-order kernel's) and the cell pressure of the
    residual whose stencils are in ``b`` (with the face radii); also returns the
    coefficient table and the extended points of u/r and log T."""
    h, rho, d, cen, c_m = par[0], par[1], par[2], par[5], par[6]
    model = par[MODEL:]
    nu_max = model[1]
    u, T, nu = data[0], data[1], data[2]
    n = u.size
    r_f = b[:n + 1]
    st = unpack_stencils(b[n + 1:])
    _, ex, v_near, d_near, v_face, d_face, _, _, _, _, _, _ = st
    d_wall = d_near[0]
    gap = packing_gaps(data, nu_max)
    G, W, Q, J, gam, fw = faces[0], faces[1], faces[2], faces[3], faces[4], faces[5]
    # extended points (index 0 and n+1: the walls) of log T, u/r and p
    lt, om, p = np.empty(n + 2), np.empty(n + 2), np.empty(n + 2)
    for i in range(n):
        lt[i + 1] = math.log(T[i])
        om[i + 1] = u[i] / r_c[i]
    lt[0] = math.log(par[8]) if par[16] else extrapolate(lt, 0, ex)
    lt[n + 1] = math.log(par[11]) if par[19] else extrapolate(lt, 1, ex)
    tab = coefficient_tables(nu, gap, par, memo, st, fns)
    for i in range(n):
        p[i + 1] = rho * T[i] * tab[i, 3] + tab[i, 7]
    for side in range(2):
        e, row = (0, n) if side == 0 else (n + 1, 2 * n)
        tw = math.exp(lt[e])
        p[e] = par[7] if side == 1 and par[20] else rho * tw * tab[row, 3] + tab[row, 7]
        walls[4 * side + 1] = tw
        walls[4 * side + 2] = tab[row, 0]
        walls[4 * side + 3] = tab[row, 1]
    # wall angular velocity: prescribed, or the Johnson-Jackson slip it takes
    for side in range(2):
        e, k, sgn = (0, 0, 1.0) if side == 0 else (n + 1, n, -1.0)
        u_wall = par[3 + side]
        tw = walls[4 * side + 1]
        row = n + k
        om[e] = u_wall / r_f[k]
        walls[4 * side] = 0.0
        if par[14 + 3 * side]:
            k_jj = core.jj_slip_coefficient(par[9 + 3 * side], rho, tab[row, 0], tab[row, 2],
                                            math.sqrt(tw), nu_max)
            a0 = sgn * d_wall[0]  # rate = r (a0 om_w + rest) / h, a0 < 0 inner, > 0 outer
            rest = 0.0
            for j in range(1, d_wall.size):
                rest += sgn * d_wall[j] * om[j if side == 0 else n + 1 - j]
            mu = rho * d * math.sqrt(tw) * tab[row, 4]
            s_w = (r_f[k] * rest / -a0 - u_wall) if side == 0 else (
                u_wall + r_f[k] * rest / a0)
            rate = core.shear_rate_at_stress(k_jj * s_w, mu, tab[row, 7], k_jj * h / abs(a0),
                                             model, fns)
            om[e] = (rate * h / r_f[k] - rest) / a0
            walls[4 * side] = abs(r_f[k] * om[e] - u_wall)
    # face values and derivatives
    ltf, omf = np.empty(n + 1), np.empty(n + 1)
    face_values(lt, v_near, v_face, ltf)
    face_values(om, v_near, v_face, omf)
    omf[0], omf[n] = om[0], om[n + 1]
    dlt, dom, dp = np.empty(n + 1), np.empty(n + 1), np.empty(n + 1)
    face_slopes(lt, h, d_near, d_face, dlt)
    face_slopes(om, h, d_near, d_face, dom)
    face_slopes(p, h, d_near, d_face, dp)
    for k in range(n + 1):
        row = n + k
        nf = tab[row, 0]
        wall = k == 0 or k == n
        tf = walls[1 if k == 0 else 5] if wall else math.exp(ltf[k])
        rate = r_f[k] * dom[k]
        sq = math.sqrt(tf)
        mu = rho * d * sq * tab[row, 4]
        tau_f = core.frictional_viscosity(model, fns, tab[row, 7], rate)[0] * rate
        G[k] = r_f[k] ** 2 * (mu * rate + tau_f)
        W[k] = mu * rate * rate
        fw[k] = tau_f * rate
        gam[k] = rate
        kappa = rho * d * sq * tab[row, 5]
        J[k] = 0.0
        if not wall or (k == n and par[20]):
            uf = r_f[k] * omf[k]
            mob = c_m * d / math.sqrt(rho * 0.5 * (p[k] + p[k + 1]))
            J[k] = -r_f[k] * nf * mob * (dp[k] - cen * rho * nf * uf * uf / r_f[k])
        if not wall:
            Q[k] = r_f[k] * kappa * tf * dlt[k]
            continue
        side = 0 if k == 0 else 1
        if par[16 + 3 * side]:  # fixed temperature
            Q[k] = r_f[k] * kappa * tf * dlt[k]
        elif par[15 + 3 * side]:  # Johnson-Jackson energy condition
            q_in = core.jj_heat_flux(par[9 + 3 * side], par[10 + 3 * side], rho, nf,
                                     tab[row, 2], tf, nu_max, walls[4 * side])
            Q[k] = (-1.0 if side == 0 else 1.0) * r_f[k] * q_in
        else:
            Q[k] = 0.0
    pressure = p[1:n + 1].copy()
    return pressure, tab, om, lt


@njit(cache=True)
def _rates(data, out, r_c, b, par, memo, fns):
    h, rho, d = par[0], par[1], par[2]
    n = data.shape[1]
    st = unpack_stencils(b[n + 1:])
    s, _, _, _, _, _, gx, gw, gv, gd, gv_near, gd_near = st
    faces = np.empty((6, n + 1))
    walls = np.empty(8)
    _, tab, om, lt = fluxes(data, faces, walls, r_c, b, par, memo, fns)
    nu = data[2]
    ltg, domg = np.empty((n, s)), np.empty((n, s))
    gauss_values(lt, gv_near, gv, False, ltg)
    gauss_values(om, gd_near, gd, True, domg)
    for i in range(n):
        # Gauss average of r (dissipation - kinetic-collisional shear heating)
        source = 0.0
        for g in range(s):
            row = 2 * n + 1 + s * i + g
            r_g = r_c[i] + gx[g] * h
            t_g = math.exp(ltg[i, g])
            sq = math.sqrt(t_g)
            rate = r_g * domg[i, g] / h
            mu = rho * d * sq * tab[row, 4]
            source += gw[g] * r_g * (rho * t_g * sq * tab[row, 6] / d - mu * rate * rate)
        out[0, i] = (faces[0, i + 1] - faces[0, i]) / (r_c[i] ** 2 * h * rho * nu[i])
        out[1, i] = ((faces[2, i + 1] - faces[2, i]) / h - source) / (
            1.5 * rho * nu[i] * r_c[i])
        out[2, i] = -(faces[3, i + 1] - faces[3, i]) / (r_c[i] * h)


@compiled_on_use(RATES)
def rates(data, out, r_c, b, par, memo, fns):
    """The steady residual of the order in ``b`` (a :data:`~granpde.pdes.spec.RATES`
    function; NaN where a closure fails)."""
    try:
        _rates(data, out, r_c, b, par, memo, fns)
    except Exception:
        out[:] = np.nan
