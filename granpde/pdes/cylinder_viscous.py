r"""Compiled finite-volume kernel of the viscous families (``newtonian``, ``mu_i``) in an
(r, z) cell: one unknown per cell, :math:`u_\theta`.

The pressure is hydrostatic, :math:`p = p_{top} + \rho_s\phi g(H - z)` with the scene's
constant fraction :math:`\phi` (:func:`granpde.core.hydrostatic_pressure`). The face
viscosity is the constant :math:`\eta` of a Newtonian model, or the regularised
:math:`\mu(I)p/\sqrt{\dot\gamma^2 + \dot\gamma_{reg}^2}`
(:func:`granpde.core.mu_i_viscosity`) at the face's pressure and shear-rate magnitude
:math:`\dot\gamma = (\dot\gamma_n^2 + \dot\gamma_t^2)^{1/2}`. Momentum in torque-flux
form (:mod:`.cylinder_common`), :math:`\rho_s\phi\,\partial_t u = \Delta_r G/(r^2h_r) +
\Delta_z F/h_z`. Walls: no slip, frictionless, or the axis.

The steady solver gets the exact sparse Jacobian (:func:`jacobian`) from each face's
stencil (:func:`face_stencil`). For mu(I) it is the primal-dual Newton matrix of Chan,
Golub and Mulet's total-variation method: the face stress is :math:`\mu(I)p\lambda_n`
with the dual variable :math:`\lambda = \dot{\boldsymbol\gamma}/
(\dot\gamma^2 + \dot\gamma_{reg}^2)^{1/2}`, linearised in :math:`(u, \lambda)` and
:math:`\lambda` eliminated face by face. The plain Newton matrix has, along
:math:`\dot{\boldsymbol\gamma}`, the slope :math:`\mu p\dot\gamma_{reg}^2/
(\dot\gamma^2 + \dot\gamma_{reg}^2)^{3/2}`, nearly zero wherever the material flows, so
its steps overshoot by orders of magnitude; the primal-dual one replaces
:math:`\dot{\boldsymbol\gamma}/(\dot\gamma^2 + \dot\gamma_{reg}^2)^{1/2}` in that
rank-one term by :math:`\lambda`, which is updated by the linearised dual equation along
each step and kept in :math:`|\lambda| \le 1`. Both matrices coincide at a steady state,
so Newton still converges quadratically; the rates, and so the solution, are unchanged.
The dual variable lives in the kernel's work array (:func:`work`), and can be carried
from a coarser grid (:func:`dual_work`).
"""

from __future__ import annotations

import numpy as np
from numba import njit
from scipy.interpolate import RegularGridInterpolator

from .. import core
from ..closures.runtime import compiled_on_use
from .cylinder_common import (
    MODEL,
    NO_SLIP,
    across_r_face,
    across_z_face,
    cell_rates,
    momentum_rates,
    slip_argument,
    unpack,
    wall_row,
)
from .spec import JACOBIAN, RATES

#: rows of the r-face and z-face arrays the kernel fills
ROWS = ("torque", "shear_rate", "viscosity")
#: most cells in a face's stencil: two for its own rate, four for its transverse rate
STENCIL = 6
#: state of the dual variable in the work array: none yet, at the stored u, given
NO_DUAL, DUAL_AT_U, DUAL_GIVEN = 0.0, 1.0, 2.0


@njit(cache=True)
def viscosity(model, fns, eta, pressure, rate, d, rho, reg):
    """The face viscosity and its derivative in the rate: ``(eta, 0)`` of a Newtonian
    model, else the regularised mu(I) pair."""
    if int(model[2 + core.MU_I]) == core.ABSENT:
        return eta, 0.0
    return core.mu_i_viscosity(model, fns, pressure, rate, d, rho, reg)


@njit(cache=True)
def fluxes(data, fr, fz, a, b, c, fns):
    """Fill the r-face rows :data:`ROWS` ``fr`` (3, N_r + 1, N_z) (torque G = r^2 tau) and
    the z-face rows ``fz`` (3, N_r, N_z + 1) (stress F = tau)."""
    nr, nz, hr, hz, r_c, r_f = unpack(a, b)
    rho, d, g, p_top, frac, eta, reg, height = b[4], b[5], b[6], b[7], b[9], b[10], b[11], b[12]
    z_c, z_f = a[2 * nr + 1:2 * nr + 1 + nz], a[2 * nr + 1 + nz:]
    model = b[MODEL:]
    u = data[0].reshape((nr, nz))
    rate_r = np.zeros((nr, nz))
    rate_z = np.zeros((nr, nz))
    newtonian = int(model[2 + core.MU_I]) == core.ABSENT
    if not newtonian:
        cell_rates(u, r_c, hr, hz, rate_r, rate_z)
    for i in range(nr + 1):
        for j in range(nz):
            if 0 < i < nr:
                rate = r_f[i] * (u[i, j] / r_c[i] - u[i - 1, j] / r_c[i - 1]) / hr
            else:
                side = 0 if i == 0 else 1
                row = wall_row(c, side, j, nr, nz)
                s = slip_argument(side, u, r_c, r_f, 0, j, row[0])
                rate = 2.0 * s / hr if int(row[1]) == NO_SLIP else 0.0
            across = across_r_face(rate_z, i, j)
            p = core.hydrostatic_pressure(p_top, rho, frac, g, height - z_c[j])
            mu = viscosity(model, fns, eta, p, np.sqrt(rate * rate + across * across), d, rho,
                           reg)[0]
            fr[0, i, j] = r_f[i] ** 2 * mu * rate
            fr[1, i, j], fr[2, i, j] = rate, mu
    for i in range(nr):
        for j in range(nz + 1):
            if 0 < j < nz:
                rate = (u[i, j] - u[i, j - 1]) / hz
            else:
                side = 2 if j == 0 else 3
                row = wall_row(c, side, i, nr, nz)
                s = slip_argument(side, u, r_c, r_f, i, 0, row[0])
                rate = 2.0 * s / hz if int(row[1]) == NO_SLIP else 0.0
            across = across_z_face(rate_r, i, j)
            p = core.hydrostatic_pressure(p_top, rho, frac, g, height - z_f[j])
            mu = viscosity(model, fns, eta, p, np.sqrt(rate * rate + across * across), d, rho,
                           reg)[0]
            fz[0, i, j] = mu * rate
            fz[1, i, j], fz[2, i, j] = rate, mu


@njit(cache=True)
def _rates(data, out, a, b, c, fns):
    nr, nz, hr, hz, r_c, _ = unpack(a, b)
    fr = np.empty((len(ROWS), nr + 1, nz))
    fz = np.empty((len(ROWS), nr, nz + 1))
    fluxes(data, fr, fz, a, b, c, fns)
    inertia = np.full((nr, nz), b[4] * b[9])
    momentum_rates(fr[0], fz[0], r_c, hr, hz, inertia, out[0].reshape((nr, nz)))


@compiled_on_use(RATES)
def rates(data, out, a, b, c, w, fns):
    """The viscous (r, z) cell's right-hand side (a :data:`~granpde.pdes.spec.RATES`
    function; NaN rates where a closure fails)."""
    try:
        _rates(data, out, a, b, c, fns)
    except Exception:
        out[:] = np.nan


# the exact Jacobian -----------------------------------------------------------------------
def work(shape: tuple[int, int]) -> np.ndarray:
    """A fresh work array of an (N_r, N_z) cell: the dual state, the u of the last Jacobian,
    then (lambda_n, lambda_t) of each r-face and of each z-face."""
    nr, nz = shape
    return np.zeros(1 + nr * nz + 2 * ((nr + 1) * nz + nr * (nz + 1)))


@njit(cache=True, inline='always')
def _wall(c, wall, side, k, m, nr, nz):
    """The wall at position ``k`` (0 or ``m``) along an axis, at ``side`` along the other:
    ``(cell next to it, inward direction +-1, wall speed)``; cell -1 where it carries no
    stress (not no-slip)."""
    row = wall_row(c, wall, side, nr, nz)
    if int(row[1]) != NO_SLIP:
        return -1, 0.0, 0.0
    cell, sign = (0, 1.0) if k == 0 else (m - 1, -1.0)
    return cell, sign, row[0]


@njit(cache=True, inline='always')
def face_stencil(axis, i, j, nr, nz, ihr, ihz, inv_r, r_c, r_f, c, cells, own, across):
    """The face (i, j) of ``axis`` (0: r-faces, 1: z-faces) as linear functions of u: its
    rate is ``sum own[k] u[cells[k]] + constant``, its transverse rate ``sum across[k]
    u[cells[k]]`` (the kernel's :func:`fluxes`; ``ihr``, ``ihz``, ``inv_r``: 1 / h_r,
    1 / h_z, 1 / r_c). Returns ``(count, constant)``; count 0: a frictionless wall or the
    axis, which carries no stress."""
    n, constant = 0, 0.0
    if axis == 0:
        if 0 < i < nr:
            cells[0], own[0], across[0] = (i - 1) * nz + j, -r_f[i] * inv_r[i - 1] * ihr, 0.0
            cells[1], own[1], across[1] = i * nz + j, r_f[i] * inv_r[i] * ihr, 0.0
            n, lo, hi, weight = 2, i - 1, i, 0.5
        else:
            cell, sign, speed = _wall(c, 0 if i == 0 else 1, j, i, nr, nr, nz)
            if cell < 0:
                return 0, 0.0
            cells[0], across[0] = cell * nz + j, 0.0
            own[0] = sign * 2.0 * r_f[i] * inv_r[cell] * ihr
            n, lo, hi, weight, constant = 1, cell, cell, 1.0, -sign * 2.0 * speed * ihr
        down, up = max(j - 1, 0), min(j + 1, nz - 1)
        scale = weight * ihz * (0.5 if up - down == 2 else 1.0)
        for side in range(lo, hi + 1):  # the cells' central z-rates, averaged
            cells[n], own[n], across[n] = side * nz + up, 0.0, scale
            cells[n + 1], own[n + 1], across[n + 1] = side * nz + down, 0.0, -scale
            n += 2
        return n, constant
    if 0 < j < nz:
        cells[0], own[0], across[0] = i * nz + j - 1, -ihz, 0.0
        cells[1], own[1], across[1] = i * nz + j, ihz, 0.0
        n, lo, hi, weight = 2, j - 1, j, 0.5
    else:
        cell, sign, speed = _wall(c, 2 if j == 0 else 3, i, j, nz, nr, nz)
        if cell < 0:
            return 0, 0.0
        cells[0], own[0], across[0] = i * nz + cell, sign * 2.0 * ihz, 0.0
        n, lo, hi, weight, constant = 1, cell, cell, 1.0, -sign * 2.0 * speed * ihz
    down, up = max(i - 1, 0), min(i + 1, nr - 1)
    scale = weight * r_c[i] * ihr * (0.5 if up - down == 2 else 1.0)
    for side in range(lo, hi + 1):  # the cells' central r d(u/r)/dr, averaged
        cells[n], own[n], across[n] = up * nz + side, 0.0, scale * inv_r[up]
        cells[n + 1], own[n + 1], across[n + 1] = down * nz + side, 0.0, -scale * inv_r[down]
        n += 2
    return n, constant


@njit(cache=True, inline='always')
def _apply(u, n, constant, cells, own, across):
    """The face's (rate, transverse rate) at ``u`` (flat)."""
    rate, trans = constant, 0.0
    for k in range(n):
        rate += own[k] * u[cells[k]]
        trans += across[k] * u[cells[k]]
    return rate, trans


@njit(cache=True)
def _faces(nr, nz):
    """(axis, i, j, flat face index within its axis) of every face, r-faces first."""
    out = np.empty((2 * nr * nz + nr + nz, 4), dtype=np.int64)
    k = 0
    for axis in range(2):
        ni, nj = (nr + 1, nz) if axis == 0 else (nr, nz + 1)
        for i in range(ni):
            for j in range(nj):
                out[k, 0], out[k, 1], out[k, 2], out[k, 3] = axis, i, j, i * nj + j
                k += 1
    return out


@njit(cache=True)
def _dual_step(u, w, a, b, c):
    """The dual variable at ``u`` (flat) in the work array: from the linearised dual
    equation along the move from the stored u (Newton's update of the mixed system), or
    g / (g^2 + reg^2)^(1/2) at u if there is none; then |lambda| <= 1 and u stored."""
    nr, nz, hr, hz, r_c, r_f = unpack(a, b)
    ihr, ihz, inv_r = 1.0 / hr, 1.0 / hz, 1.0 / r_c
    reg, cells = b[11], u.size
    state = w[0]
    old = w[1:1 + cells]
    lam = w[1 + cells:]
    idx = np.empty(STENCIL, dtype=np.int64)
    own, across = np.empty(STENCIL), np.empty(STENCIL)
    base_z = 2 * (nr + 1) * nz
    for face in _faces(nr, nz):
        axis, i, j, f = face[0], face[1], face[2], face[3]
        at = 2 * f + (0 if axis == 0 else base_z)
        n, constant = face_stencil(axis, i, j, nr, nz, ihr, ihz, inv_r, r_c, r_f, c, idx, own,
                                   across)
        if n == 0:
            lam[at], lam[at + 1] = 0.0, 0.0
            continue
        if state == DUAL_GIVEN:
            continue
        gn, gt = _apply(u, n, constant, idx, own, across)
        if state == NO_DUAL:
            big = np.sqrt(gn * gn + gt * gt + reg * reg)
            lam[at], lam[at + 1] = gn / big, gt / big
            continue
        on, ot = _apply(old, n, constant, idx, own, across)
        big = np.sqrt(on * on + ot * ot + reg * reg)
        move = (on * (gn - on) + ot * (gt - ot)) / big
        ln, lt = (gn - lam[at] * move) / big, (gt - lam[at + 1] * move) / big
        size = max(1.0, np.sqrt(ln * ln + lt * lt))
        lam[at], lam[at + 1] = ln / size, lt / size
    if state == DUAL_GIVEN:  # projected once
        for k in range(0, lam.size, 2):
            size = max(1.0, np.sqrt(lam[k] ** 2 + lam[k + 1] ** 2))
            lam[k], lam[k + 1] = lam[k] / size, lam[k + 1] / size
    old[:] = u
    w[0] = DUAL_AT_U


@njit(cache=True)
def _slots(cptr, cidx, nr, nz):
    """Position in ``values`` of each row's column at offset (di, dj) (index 3 (di + 1) +
    dj + 1), -1 where the pattern has none."""
    out = np.full((nr * nz, 9), -1, dtype=np.int64)
    for row in range(nr * nz):
        i, j = row // nz, row % nz
        for k in range(cptr[row], cptr[row + 1]):
            col = cidx[k]
            out[row, 3 * (col // nz - i + 1) + col % nz - j + 1] = k
    return out


@njit(cache=True, inline='always')
def _add(values, slots, row, di, dj, v):
    """``v`` added at the row's column at offset (di, dj) (see :func:`_slots`); dropped
    where the pattern has no such column (the 5-point pattern's corners, which a
    Newtonian face, carrying no transverse rate, only ever adds zeros to)."""
    slot = slots[row, 3 * (di + 1) + dj + 1]
    if slot >= 0:
        values[slot] += v


@njit(cache=True)
def _jacobian(data, values, cptr, cidx, a, b, c, w, fns):
    nr, nz, hr, hz, r_c, r_f = unpack(a, b)
    ihr, ihz, inv_r = 1.0 / hr, 1.0 / hz, 1.0 / r_c
    rho, d, g, p_top, frac, eta, reg, height = b[4], b[5], b[6], b[7], b[9], b[10], b[11], b[12]
    z_c, z_f = a[2 * nr + 1:2 * nr + 1 + nz], a[2 * nr + 1 + nz:]
    model = b[MODEL:]
    u = data[0]
    dual = int(model[2 + core.MU_I]) != core.ABSENT and w.size > 0
    if dual:
        _dual_step(u, w, a, b, c)
    lam = w[1 + u.size:]
    base_z = 2 * (nr + 1) * nz
    values[:] = 0.0
    slots = _slots(cptr, cidx, nr, nz)
    idx = np.empty(STENCIL, dtype=np.int64)
    own, across = np.empty(STENCIL), np.empty(STENCIL)
    inertia = rho * frac
    for axis in range(2):
        ni, nj = (nr + 1, nz) if axis == 0 else (nr, nz + 1)
        for i in range(ni):
            for j in range(nj):
                n, constant = face_stencil(axis, i, j, nr, nz, ihr, ihz, inv_r, r_c, r_f, c,
                                           idx, own, across)
                if n == 0:
                    continue
                gn, gt = _apply(u, n, constant, idx, own, across)
                mag = np.sqrt(gn * gn + gt * gt)
                depth = height - (z_c[j] if axis == 0 else z_f[j])
                p = core.hydrostatic_pressure(p_top, rho, frac, g, depth)
                mu, slope = viscosity(model, fns, eta, p, mag, d, rho, reg)
                # d(eta gn) = eta d gn + gn (d eta / d mag) (g . dg) / mag; primal-dual: the
                # gn / (mag^2 + reg^2)^(1/2) inside that rank-one term is lambda_n
                rank = 0.0
                if mag > 0.0:
                    rank = gn * slope / mag
                    if dual:
                        at = 2 * (i * nj + j) + (0 if axis == 0 else base_z)
                        rank = lam[at] * np.sqrt(mag * mag + reg * reg) * slope / mag
                weight = r_f[i] ** 2 if axis == 0 else 1.0
                # the face is the lower one of cell (i, j) and the upper one of the cell
                # before it along the axis
                lower = i * nz + j
                if axis == 0:
                    upper, ui, uj = lower - nz, i - 1, j
                    inside, before = i < nr, i > 0
                    f_lo = 1.0 / (r_c[min(i, nr - 1)] ** 2 * hr * inertia)
                    f_up = 1.0 / (r_c[max(i - 1, 0)] ** 2 * hr * inertia)
                else:
                    upper, ui, uj = lower - 1, i, j - 1
                    inside, before = j < nz, j > 0
                    f_lo = f_up = 1.0 / (hz * inertia)
                for k in range(n):
                    df = weight * (mu * own[k] + rank * (gn * own[k] + gt * across[k]))
                    ci = idx[k] // nz
                    cj = idx[k] - ci * nz
                    if inside:
                        _add(values, slots, lower, ci - i, cj - j, -df * f_lo)
                    if before:
                        _add(values, slots, upper, ci - ui, cj - uj, df * f_up)


@compiled_on_use(JACOBIAN)
def jacobian(data, values, cptr, cidx, a, b, c, w, fns):
    """The exact Jacobian of :func:`rates` (Newtonian), or its primal-dual Newton matrix
    (mu(I), the dual variable in ``w``; :func:`work`), per pair of cells of the full
    3 x 3 pattern (a :data:`~granpde.pdes.spec.JACOBIAN` function; NaN where a closure
    fails). The mu(I) cell's steady spec uses it; the Newtonian one is linear and takes
    the cheaper coloured differences on the 5-point pattern."""
    try:
        _jacobian(data, values, cptr, cidx, a, b, c, w, fns)
    except Exception:
        values[:] = np.nan


@njit(cache=True)
def normalised_rates(data, a, b, c, out_r, out_z):
    """g / (g^2 + reg^2)^(1/2) (the converged dual variable) of ``data``: (2, N_r + 1, N_z)
    on r-faces and (2, N_r, N_z + 1) on z-faces, zero where a face carries no stress."""
    nr, nz, hr, hz, r_c, r_f = unpack(a, b)
    ihr, ihz, inv_r = 1.0 / hr, 1.0 / hz, 1.0 / r_c
    reg = b[11]
    idx = np.empty(STENCIL, dtype=np.int64)
    own, across = np.empty(STENCIL), np.empty(STENCIL)
    for face in _faces(nr, nz):
        axis, i, j = face[0], face[1], face[2]
        out = out_r if axis == 0 else out_z
        n, constant = face_stencil(axis, i, j, nr, nz, ihr, ihz, inv_r, r_c, r_f, c, idx, own,
                                   across)
        gn, gt = _apply(data[0], n, constant, idx, own, across)
        big = np.sqrt(gn * gn + gt * gt + reg * reg)
        out[0, i, j], out[1, i, j] = (gn / big, gt / big) if big > 0.0 else (0.0, 0.0)


def _face_points(a: np.ndarray, shape: tuple[int, int]):
    """(r, z) coordinates of the r-faces and of the z-faces."""
    nr, nz = shape
    r_c, r_f = a[:nr], a[nr:2 * nr + 1]
    z_c, z_f = a[2 * nr + 1:2 * nr + 1 + nz], a[2 * nr + 1 + nz:]
    return (r_f, z_c), (r_c, z_f)


def dual_work(coarse: tuple, data: np.ndarray, fine: tuple) -> np.ndarray:
    """A work array for the cell ``fine`` = ``(a, b, c, shape)`` holding the dual variable
    of the steady state ``data`` (fields, cells) of the same cell ``coarse`` on a coarser
    grid, interpolated bilinearly on the faces (a grid-sequencing start: the dual variable
    of the interpolated u is far from the converged one wherever the material barely
    moves, the rates there being below the interpolation error)."""
    a, b, c, shape = coarse
    nr, nz = shape
    lam_r, lam_z = np.zeros((2, nr + 1, nz)), np.zeros((2, nr, nz + 1))
    normalised_rates(np.ascontiguousarray(data, dtype=float).reshape(1, -1), a, b, c, lam_r,
                     lam_z)
    out = work(fine[3])
    nf, zf = fine[3]
    parts = []
    for source, target, lam in zip(_face_points(a, shape), _face_points(fine[0], fine[3]),
                                   (lam_r, lam_z), strict=True):
        points = np.stack([x.ravel() for x in np.meshgrid(*target, indexing="ij")], axis=-1)
        rows = [RegularGridInterpolator(source, part, bounds_error=False, fill_value=None)(
            points) for part in lam]
        parts.append(np.stack(rows, axis=1).ravel())  # (lambda_n, lambda_t) per face
    out[0] = DUAL_GIVEN
    out[1 + nf * zf:] = np.concatenate(parts)
    return out
