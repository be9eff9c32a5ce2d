r"""Fourth-order steady residual of the Couette cell.

The unknowns of :mod:`.couette_kernel` are read as point values at the cell
centres, and each wall is one more point: its prescribed value (no-slip
angular velocity, fixed temperature, outlet pressure, a Johnson-Jackson
wall's solved slip) or the cells' cubic extrapolation. Face values and
derivatives of :math:`\log T`, :math:`\operatorname{logit}(\nu/\nu_{max})`,
:math:`u/r` and :math:`p` come from Lagrange stencils, four points inside
and five next to a wall; the energy source is a cell average
:math:`S + h^2 S''/24`. Every flux difference is then :math:`O(h^4)` accurate,
and the torque, solids flux and heat flux stay in conservative form (the
torque is the same on all faces of a steady state, the heat the walls take
in is :math:`h\sum_i \bar S_i`, and the inventory is the same fourth-order
quadrature, :func:`fill_weights`).

The functions have the signature and outputs of the second-order kernel
(``fluxes(data, faces, walls, r_c, r_f, par, memo)`` and ``rates``, with a memo
of its own), so the steady solver takes ``rates`` as it takes the PDE's
(``solve_steady(..., order=4)``): Newton with its coloured finite-difference
Jacobian, three cells wide, from the second-order solution (a deferred
correction with the second-order Jacobian converges at only ~0.8 per sweep:
the wall closures of the two orders differ too much). Its steady state is
all it is for; the PDE's time evolution stays second order.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..scenes.couette import JJ_FACTOR, Couette
from .couette_kernel import ingredients, memo_holds, packing_gaps, structure


def lagrange_weights(points, x0: float, derivative: int) -> np.ndarray:
    """Weights ``w`` with ``sum(w * f(points))`` = f (0) or f' (1) at ``x0``, exact for
    polynomials of degree ``len(points) - 1`` (points in units of the cell width)."""
    pts = np.asarray(points, dtype=float) - x0
    m = pts.size
    vander = np.vander(pts, m, increasing=True).T  # row k: pts**k
    rhs = np.zeros(m)
    rhs[derivative] = math.factorial(derivative)
    return np.linalg.solve(vander, rhs)


# points from the inner wall in cell widths: the wall, then cells 0..3 (mirrored at the outer wall)
_NEAR = (0.0, 0.5, 1.5, 2.5, 3.5)
EXTRAPOLATE = lagrange_weights(_NEAR[1:], 0.0, 0)  # wall value from cells 0..3
D_WALL = lagrange_weights(_NEAR, 0.0, 1)  # derivative at the wall
V_FACE1 = lagrange_weights(_NEAR, 1.0, 0)  # face 1: value and derivative
D_FACE1 = lagrange_weights(_NEAR, 1.0, 1)
D_CELL0 = lagrange_weights(_NEAR, 0.5, 1)  # cells 0 and 1: derivative
D_CELL1 = lagrange_weights(_NEAR, 1.5, 1)
D_CELL2 = lagrange_weights(_NEAR, 2.5, 1)
S2_END = lagrange_weights(_NEAR[:4], 0.5, 2)  # h^2 f'' at cell 0 from the wall and cells 0..2
V_FACE = lagrange_weights((-1.5, -0.5, 0.5, 1.5), 0.0, 0)  # interior: (-1, 9, 9, -1)/16
D_FACE = lagrange_weights((-1.5, -0.5, 0.5, 1.5), 0.0, 1)  # (1, -27, 27, -1)/24
D_CELL = lagrange_weights((-2.0, -1.0, 0.0, 1.0, 2.0), 0.0, 1)  # (1, -8, 0, 8, -1)/12


@njit(cache=True)
def face_value(e, k):
    """Value at face ``k`` (1..n-1) of the extended points ``e`` (wall, n cells, wall)."""
    n = e.size - 2
    total = 0.0
    if k == 1:
        for j in range(5):
            total += V_FACE1[j] * e[j]
    elif k == n - 1:
        for j in range(5):
            total += V_FACE1[j] * e[n + 1 - j]
    else:
        for j in range(4):
            total += V_FACE[j] * e[k - 1 + j]
    return total


@njit(cache=True)
def face_slope(e, k, h):
    """Derivative at face ``k`` (0..n) of the extended points ``e``."""
    n = e.size - 2
    total = 0.0
    if k == 0 or k == n:
        for j in range(5):
            total += D_WALL[j] * (e[j] if k == 0 else -e[n + 1 - j])
    elif k == 1 or k == n - 1:
        for j in range(5):
            total += D_FACE1[j] * (e[j] if k == 1 else -e[n + 1 - j])
    else:
        for j in range(4):
            total += D_FACE[j] * e[k - 1 + j]
    return total / h


@njit(cache=True)
def cell_slope(e, i, h):
    """Derivative at the centre of cell ``i`` of the extended points ``e``."""
    n = e.size - 2
    total = 0.0
    if i <= 2 or i >= n - 3:  # windows of the wall and cells 0..3: stencils stay 3 wide
        m = min(i, n - 1 - i)
        w = D_CELL0 if m == 0 else D_CELL1 if m == 1 else D_CELL2
        for j in range(5):
            total += w[j] * (e[j] if i <= 2 else -e[n + 1 - j])
    else:
        for j in range(5):
            total += D_CELL[j] * e[i - 1 + j]
    return total / h


@njit(cache=True)
def cell_average(s, i):
    """Cell average at cell ``i`` of the extended points ``s`` (wall, n cells, wall):
    s + h^2 s''/24."""
    n = s.size - 2
    if i == 0 or i == n - 1:
        curv = 0.0
        for j in range(4):
            curv += S2_END[j] * (s[j] if i == 0 else s[n + 1 - j])
    else:
        curv = s[i] - 2.0 * s[i + 1] + s[i + 2]
    return s[i + 1] + curv / 24.0


@njit(cache=True)
def _extrapolate(e, side):
    """Cubic extrapolation of the cells of ``e`` to wall ``side`` (0 inner, 1 outer)."""
    n = e.size - 2
    total = 0.0
    for j in range(4):
        total += EXTRAPOLATE[j] * (e[1 + j] if side == 0 else e[n - j])
    return total


@njit(cache=True)
def _from_logit(z, nu_max):
    """nu and nu_max - nu from z = logit(nu/nu_max), each to full precision."""
    q = math.exp(-abs(z))
    small, large = nu_max * q / (1.0 + q), nu_max / (1.0 + q)
    return (large, small) if z > 0.0 else (small, large)


def fill_weights(scene: Couette) -> np.ndarray:
    """Weights of the fourth-order inventory: ``w @ nu`` is the mean fraction (cell-average
    quadrature of nu r with the stencils of :func:`cell_average`)."""
    n = scene.cells
    h = scene.gap / n
    r = scene.r_inner + h * (np.arange(n) + 0.5)
    # column sums of h^2 (nu r)''/24 on the extended points, the walls extrapolated
    ext = np.zeros(n + 2)
    ext[1:n - 1] += 1.0
    ext[2:n] -= 2.0
    ext[3:n + 1] += 1.0
    ext[:4] += S2_END
    ext[-4:] += S2_END[::-1]
    cols = ext[1:-1].copy()
    cols[:4] += ext[0] * EXTRAPOLATE
    cols[-4:] += ext[-1] * EXTRAPOLATE[::-1]
    w = r * h * (1.0 + cols / 24.0)
    return w / (0.5 * (scene.r_outer**2 - scene.r_inner**2))


@njit(cache=True)
def memo_size(cells: int) -> int:
    """Length of the coefficient memo of the fourth-order residual on ``cells`` cells."""
    return 8 * (2 * cells + 2)


_CACHE: dict[tuple, tuple] = {}


def compile_fourth(scene: Couette) -> tuple:
    """``(fluxes, rates)`` of the fourth-order residual (shared by scenes of one structure;
    the stencils need the 8 cells every scene has)."""
    key = structure(scene)
    if key not in _CACHE:
        _CACHE[key] = _build(scene)
    return _CACHE[key]


def _build(scene: Couette):
    ing = ingredients(scene)
    local, nu_max, muf, outlet, wall_shear_rate = (ing.local, ing.nu_max, ing.muf, ing.outlet,
                                                    ing.wall_shear_rate)
    (slip_i, jjt_i, fix_i), (slip_o, jjt_o, fix_o) = ing.walls

    @njit
    def coefficient_tables(nu, gap, memo):
        """``local`` at the cells (rows 1..n) and faces 0..n (rows n+1..2n+1, interpolated
        and extrapolated in logit nu): (nu, gap, g0, F_p, F_mu, F_kappa, F_gamma, p_f), kept
        in ``memo`` and reused while the cells' nu and gaps are unchanged (the
        finite-difference columns of u and T)."""
        n = nu.size
        if memo.size != memo_size(n):
            memo = np.zeros(memo_size(n))
        m = memo.reshape((2 * n + 2, 8))
        if memo_holds(m, nu, gap):
            return m
        z = np.empty(n + 2)  # logit nu on the extended points
        for i in range(n):
            z[i + 1] = math.log(nu[i] / gap[i])
        z[0], z[n + 1] = _extrapolate(z, 0), _extrapolate(z, 1)
        for row in range(1, 2 * n + 2):
            if row <= n:
                a, b = nu[row - 1], gap[row - 1]
            else:
                k = row - n - 1
                a, b = _from_logit(z[0] if k == 0 else z[n + 1] if k == n else face_value(z, k),
                                   nu_max)
            c = local(a, b)
            m[row, 0], m[row, 1] = a, b
            for j in range(6):
                m[row, 2 + j] = c[j]
        m[0, 0] = 1.0
        return m

    @njit
    def fluxes(data, faces, walls, r_c, r_f, par, memo):
        h, rho, d, u_in, u_out, cen, c_m, p_out = (par[0], par[1], par[2], par[3], par[4],
                                                  par[5], par[6], par[7])
        muf_par = par[14:]
        u, T, nu = data[0], data[1], data[2]
        gap = packing_gaps(data, nu_max)
        n = u.size
        G, W, Q, J, gam, fw = faces[0], faces[1], faces[2], faces[3], faces[4], faces[5]
        # extended points (index 0 and n+1: the walls) of log T, u/r and p
        lt, om, p = np.empty(n + 2), np.empty(n + 2), np.empty(n + 2)
        for i in range(n):
            lt[i + 1] = math.log(T[i])
            om[i + 1] = u[i] / r_c[i]
        lt[0] = math.log(par[8]) if fix_i else _extrapolate(lt, 0)
        lt[n + 1] = math.log(par[11]) if fix_o else _extrapolate(lt, 1)
        tab = coefficient_tables(nu, gap, memo)
        for i in range(n):
            p[i + 1] = rho * T[i] * tab[1 + i, 3] + tab[1 + i, 7]
        for side in range(2):
            e, row = (0, n + 1) if side == 0 else (n + 1, 2 * n + 1)
            tw = math.exp(lt[e])
            p[e] = p_out if side == 1 and outlet else rho * tw * tab[row, 3] + tab[row, 7]
            walls[4 * side + 1] = tw
            walls[4 * side + 2] = tab[row, 0]
            walls[4 * side + 3] = tab[row, 1]
        # wall angular velocity: prescribed, or the Johnson-Jackson slip it takes
        for side in range(2):
            e, k, sgn = (0, 0, 1.0) if side == 0 else (n + 1, n, -1.0)
            slip = slip_i if side == 0 else slip_o
            u_wall = u_in if side == 0 else u_out
            tw = walls[4 * side + 1]
            c = tab[n + 1 + k, 2:]
            om[e] = u_wall / r_f[k]
            walls[4 * side] = 0.0
            if slip:
                k_jj = JJ_FACTOR * (par[9] if side == 0 else par[12]) * rho * tab[n + 1 + k, 0] * c[
                    0] * math.sqrt(tw) / (6.0 * nu_max)
                a0 = sgn * D_WALL[0]  # rate = r (a0 om_w + rest) / h, a0 < 0 inner, > 0 outer
                rest = 0.0
                for j in range(1, 5):
                    rest += sgn * D_WALL[j] * om[j if side == 0 else n + 1 - j]
                mu = rho * d * math.sqrt(tw) * c[2]
                s = (r_f[k] * rest / -a0 - u_wall) if side == 0 else (u_wall + r_f[k] * rest / a0)
                rate = wall_shear_rate(k_jj, s, mu, c[5], k_jj * h / abs(a0), muf_par)
                om[e] = (rate * h / r_f[k] - rest) / a0
                walls[4 * side] = abs(r_f[k] * om[e] - u_wall)
        # faces
        for k in range(n + 1):
            c = tab[n + 1 + k, 2:]
            nf = tab[n + 1 + k, 0]
            wall = k == 0 or k == n
            tf = walls[1 if k == 0 else 5] if wall else math.exp(face_value(lt, k))
            rate = r_f[k] * face_slope(om, k, h)
            mu = rho * d * math.sqrt(tf) * c[2]
            tau_f = muf(c[5], rate, muf_par) * rate
            G[k] = r_f[k] ** 2 * (mu * rate + tau_f)
            W[k] = mu * rate * rate
            fw[k] = tau_f * rate
            gam[k] = rate
            kappa = rho * d * math.sqrt(tf) * c[3]
            J[k] = 0.0
            if not wall or (k == n and outlet):
                uf = r_f[k] * (om[n + 1] if wall else face_value(om, k))
                mob = c_m * d / math.sqrt(rho * 0.5 * (p[k] + p[k + 1]))
                J[k] = -r_f[k] * nf * mob * (face_slope(p, k, h)
                                              - cen * rho * nf * uf * uf / r_f[k])
            if not wall:
                Q[k] = r_f[k] * kappa * tf * face_slope(lt, k, h)
                continue
            side = 0 if k == 0 else 1
            fix, jjt = (fix_i, jjt_i) if side == 0 else (fix_o, jjt_o)
            if fix:
                Q[k] = r_f[k] * kappa * tf * face_slope(lt, k, h)
            elif jjt:
                spec, loss = (par[9], par[10]) if side == 0 else (par[12], par[13])
                slip = slip_i if side == 0 else slip_o
                k_jj = JJ_FACTOR * spec * rho * nf * c[0] * math.sqrt(tf) / (6.0 * nu_max)
                u_slip = walls[4 * side]
                q_in = (k_jj * u_slip * u_slip if slip else 0.0) - JJ_FACTOR * loss * rho * nf * c[
                    0] * tf**1.5 / (4.0 * nu_max)
                Q[k] = (-1.0 if side == 0 else 1.0) * r_f[k] * q_in
            else:
                Q[k] = 0.0
        pressure = p[1:n + 1].copy()
        return pressure, tab, om

    @njit
    def rates(data, out, r_c, r_f, par, memo):
        h, rho, d = par[0], par[1], par[2]
        n = data.shape[1]
        faces = np.empty((6, n + 1))
        walls = np.empty(8)
        _, tab, om = fluxes(data, faces, walls, r_c, r_f, par, memo)
        T, nu = data[1], data[2]
        # r (dissipation - kinetic-collisional shear heating) on the extended points
        source = np.empty(n + 2)
        for i in range(n):
            rate = r_c[i] * cell_slope(om, i, h)
            mu = rho * d * math.sqrt(T[i]) * tab[1 + i, 4]
            source[i + 1] = r_c[i] * (rho * T[i] ** 1.5 * tab[1 + i, 6] / d - mu * rate * rate)
        for side in range(2):
            k = 0 if side == 0 else n
            tw = walls[4 * side + 1]
            source[0 if side == 0 else n + 1] = r_f[k] * (
                rho * tw**1.5 * tab[n + 1 + k, 6] / d - faces[1, k])
        for i in range(n):
            out[0, i] = (faces[0, i + 1] - faces[0, i]) / (r_c[i] ** 2 * h * rho * nu[i])
            out[1, i] = ((faces[2, i + 1] - faces[2, i]) / h - cell_average(source, i)) / (
                1.5 * rho * nu[i] * r_c[i])
            out[2, i] = -(faces[3, i + 1] - faces[3, i]) / (r_c[i] * h)

    return fluxes, rates
