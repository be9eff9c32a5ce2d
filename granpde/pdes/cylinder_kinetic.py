r"""Compiled finite-volume kernel of the kinetic families in an (r, z) cell.

Unknowns per cell: :math:`u_\theta`, :math:`T`, :math:`\nu` (and, when the steady solver
supplies it, the packing gap :math:`\nu_{max}-\nu` to full precision). Face fluxes:

* momentum: :math:`G = r^2\tau_{r\theta}` on r-faces and :math:`F = \tau_{z\theta}` on
  z-faces, :math:`\tau = (\mu_{kc} + \mu_f(p_f, \dot\gamma))\dot\gamma_n` with the face's
  own rate :math:`\dot\gamma_n` (:math:`r\partial_r(u/r)` or :math:`\partial_z u`) and the
  magnitude :math:`\dot\gamma = (\dot\gamma_n^2 + \dot\gamma_t^2)^{1/2}`, the transverse
  rate :math:`\dot\gamma_t` from the cell-centred rates beside the face
  (:func:`~.cylinder_common.cell_rates`);
* heat: :math:`r\kappa\partial_r T` and :math:`\kappa\partial_z T`;
* solids, vertical only: :math:`J = -\nu M(\partial_z p + \rho_s\nu g)`,
  :math:`M = c_M d/\sqrt{\rho_s p}`, zero through the floor, a pressure outlet at the lid
  (``p_top``). Its steady state is the column balance :math:`\partial_z p = -\rho_s\nu g`
  with :math:`p(H) = p_{top}`: there is no radial solids flux (a purely azimuthal flow
  cannot satisfy the radial and the vertical balance together; the secondary flow that
  would is left out).

Rates: :math:`\rho_s\nu\partial_t u = \Delta_r G/(r^2 h_r) + \Delta_z F/h_z`,
:math:`\tfrac32\rho_s\nu\partial_t T = \Delta_r(r\kappa\partial_r T)/(r h_r)
+ \Delta_z(\kappa\partial_z T)/h_z + H - \rho_s T^{3/2}F_\gamma/d`, the heating :math:`H`
the r-faces' :math:`\mu_{kc}\dot\gamma_r^2` averaged with weights r (as in the radial
cell) plus the z-faces' :math:`\mu_{kc}\dot\gamma_z^2` averaged (the frictional work
joins them only with the model's ``frictional_heating`` switch, as in the radial cell),
and :math:`\partial_t\nu = -\Delta_z J/h_z`. On a z-uniform state with
frictionless floor and lid the u and T rates are the radial kernel's
(:mod:`.couette_kernel`) exactly; the nu rates are not (there the solids flow radially).

Walls take their conditions from the boundary-face table (no slip, Johnson-Jackson slip,
frictionless, the axis; adiabatic, fixed or Johnson-Jackson temperature); wall
coefficients use the extrapolations of log T and logit nu of the radial kernel.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .. import core
from ..closures.runtime import compiled_on_use
from .couette_kernel import cells_hold, fill_rows, memo_table, packing_gaps
from .cylinder_common import (
    AXIS,
    FIXED,
    FRICTIONLESS,
    JJ_HEAT,
    JOHNSON_JACKSON,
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
from .spec import RATES

#: rows of the r-face and z-face arrays the kernel fills
R_ROWS = ("torque", "heating", "heat_flux", "shear_rate", "friction_work")
Z_ROWS = ("stress", "heating", "heat_flux", "shear_rate", "friction_work", "solids_flux")
#: rows of the wall array: one column per boundary face (inner, outer, bottom, top)
WALL_ROWS = ("slip_speed", "temperature", "nu", "gap")
#: columns of a coefficient-memo row (nu, gap and the six of core.local)
ROW = 8


def table_rows(nr: int, nz: int) -> int:
    """Rows of the coefficient table: cells, r-faces, z-faces."""
    return nr * nz + (nr + 1) * nz + nr * (nz + 1)


@njit(cache=True)
def _face_values(v, q, i, j, nr, nz, along_r, nu_max):
    """nu and gap at r-face (i, j) (``along_r``) or z-face (i, j): the mean of the cells
    beside it, extrapolated from the two cells next to a wall."""
    if along_r:
        if i == 0:
            return core.logit_extrapolate(v[0, j], q[0, j], v[1, j], q[1, j], nu_max)
        if i == nr:
            return core.logit_extrapolate(v[nr - 1, j], q[nr - 1, j], v[nr - 2, j],
                                          q[nr - 2, j], nu_max)
        return 0.5 * (v[i - 1, j] + v[i, j]), 0.5 * (q[i - 1, j] + q[i, j])
    if j == 0:
        return core.logit_extrapolate(v[i, 0], q[i, 0], v[i, 1], q[i, 1], nu_max)
    if j == nz:
        return core.logit_extrapolate(v[i, nz - 1], q[i, nz - 1], v[i, nz - 2],
                                      q[i, nz - 2], nu_max)
    return 0.5 * (v[i, j - 1] + v[i, j]), 0.5 * (q[i, j - 1] + q[i, j])


@njit(cache=True)
def coefficient_table(nu, gap, nr, nz, par, memo, fns):
    """:func:`granpde.core.local` at the cells, the r-faces and the z-faces (wall faces:
    nu and gap extrapolated from the two cells next to the wall); rows of a memo that
    hold their nu and gap already are kept (a finite-difference column of nu recomputes
    the cells it moves and the faces they touch)."""
    model = par[MODEL:]
    nu_max = model[1]
    n = nr * nz
    rows = n + (nr + 1) * nz + nr * (nz + 1)
    tab, valid = memo_table(memo, par, rows)
    if cells_hold(tab, valid, nu, gap):
        return tab
    v, q = nu.reshape((nr, nz)), gap.reshape((nr, nz))
    nus, gaps = np.empty(rows), np.empty(rows)
    nus[:n], gaps[:n] = nu, gap
    for i in range(nr + 1):
        for j in range(nz):
            nus[n + i * nz + j], gaps[n + i * nz + j] = _face_values(v, q, i, j, nr, nz, True,
                                                                     nu_max)
    base = n + (nr + 1) * nz
    for i in range(nr):
        for j in range(nz + 1):
            k = base + i * (nz + 1) + j
            nus[k], gaps[k] = _face_values(v, q, i, j, nr, nz, False, nu_max)
    fill_rows(tab, valid, nus, gaps, model, fns)
    return tab


@njit(cache=True)
def wall_face(row, s, across, t0, t1, coef, nw, h, rho, d, nu_max, model, fns):
    """A wall face: ``(shear rate, stress, heating, friction work, heat into the material,
    slip speed, wall temperature)``; ``s`` the slip argument, ``across`` the transverse
    rate, ``t0, t1`` the temperatures of the two cells next to the wall, ``coef`` the
    wall coefficients (g0, F_p, F_mu, F_kappa, F_gamma, p_f)."""
    code, tcode = int(row[1]), int(row[4])
    spec, loss, tval = row[2], row[3], row[5]
    if code == AXIS:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, t0
    tw = tval if tcode == FIXED else core.log_extrapolate(t0, t1)
    mu = rho * d * math.sqrt(tw) * coef[2]
    k_jj = core.jj_slip_coefficient(spec, rho, nw, coef[0], math.sqrt(tw), nu_max)
    if code == NO_SLIP:
        rate = 2.0 * s / h
        slip = 0.0
    elif code == JOHNSON_JACKSON:
        rate = core.shear_rate_at_stress_across(k_jj * s, mu, coef[5], 0.5 * k_jj * h, across,
                                                model, fns)
        slip = abs(s - 0.5 * h * rate)
    else:
        rate, slip = 0.0, abs(s)
    mf = core.frictional_viscosity(model, fns, coef[5], math.sqrt(rate * rate
                                                                   + across * across))[0]
    heat = 0.0
    if tcode == FIXED:
        heat = rho * d * math.sqrt(tw) * coef[3] * 2.0 * (tw - t0) / h
    elif tcode == JJ_HEAT and code != FRICTIONLESS:
        heat = core.jj_heat_flux(spec, loss, rho, nw, coef[0], tw, nu_max, slip)
    return rate, (mu + mf) * rate, mu * rate * rate, mf * rate * rate, heat, slip, tw


@njit(cache=True)
def store_wall(walls, k, res, coef_row):
    """Column ``k`` of the wall array: slip speed, temperature, nu and packing gap."""
    walls[0, k], walls[1, k] = res[5], res[6]
    walls[2, k], walls[3, k] = coef_row[0], coef_row[1]


@njit(cache=True)
def fluxes(data, fr, fz, walls, a, b, c, memo, fns):
    """Fill the r-face rows :data:`R_ROWS` ``fr`` (rows, N_r + 1, N_z), the z-face rows
    :data:`Z_ROWS` ``fz`` (rows, N_r, N_z + 1) and the wall values :data:`WALL_ROWS`;
    return the cells' pressure and dissipation coefficient F_gamma (N_r, N_z)."""
    nr, nz, hr, hz, r_c, r_f = unpack(a, b)
    rho, d, g, p_top, c_m = b[4], b[5], b[6], b[7], b[8]
    model = b[MODEL:]
    nu_max = model[1]
    n = nr * nz
    gaps = packing_gaps(data, nu_max)
    tab = coefficient_table(data[2], gaps, nr, nz, b, memo, fns)
    u, T = data[0].reshape((nr, nz)), data[1].reshape((nr, nz))
    nu = data[2].reshape((nr, nz))
    p = np.empty((nr, nz))
    loss = np.empty((nr, nz))
    for i in range(nr):
        for j in range(nz):
            k = i * nz + j
            p[i, j] = core.kinetic_pressure(rho, T[i, j], tab[k, 3], tab[k, 7])
            loss[i, j] = tab[k, 6]
    rate_r = np.zeros((nr, nz))
    rate_z = np.zeros((nr, nz))
    friction = core.has_friction(model)
    if friction:
        cell_rates(u, r_c, hr, hz, rate_r, rate_z)
    for i in range(nr + 1):
        for j in range(nz):
            coef = tab[n + i * nz + j, 2:]
            across = across_r_face(rate_z, i, j) if friction else 0.0
            if 0 < i < nr:
                tf = 0.5 * (T[i - 1, j] + T[i, j])
                mu = rho * d * math.sqrt(tf) * coef[2]
                rate = r_f[i] * (u[i, j] / r_c[i] - u[i - 1, j] / r_c[i - 1]) / hr
                mf = core.frictional_viscosity(model, fns, coef[5],
                                               math.sqrt(rate * rate + across * across))[0]
                fr[0, i, j] = r_f[i] ** 2 * (mu + mf) * rate
                fr[1, i, j] = mu * rate * rate
                fr[2, i, j] = r_f[i] * rho * d * math.sqrt(tf) * coef[3] * (
                    T[i, j] - T[i - 1, j]) / hr
                fr[3, i, j] = rate
                fr[4, i, j] = mf * rate * rate
                continue
            side, i0, i1, sgn = (0, 0, 1, -1.0) if i == 0 else (1, nr - 1, nr - 2, 1.0)
            row = wall_row(c, side, j, nr, nz)
            s = slip_argument(side, u, r_c, r_f, 0, j, row[0]) if row[1] != AXIS else 0.0
            res = wall_face(row, s, across, T[i0, j], T[i1, j], coef,
                            tab[n + i * nz + j, 0], hr, rho, d, nu_max, model, fns)
            fr[0, i, j] = r_f[i] ** 2 * res[1]
            fr[1, i, j], fr[4, i, j], fr[3, i, j] = res[2], res[3], res[0]
            fr[2, i, j] = sgn * r_f[i] * res[4]
            store_wall(walls, side * nz + j, res, tab[n + i * nz + j])
    base = n + (nr + 1) * nz
    for i in range(nr):
        for j in range(nz + 1):
            coef = tab[base + i * (nz + 1) + j, 2:]
            across = across_z_face(rate_r, i, j) if friction else 0.0
            if 0 < j < nz:
                tf = 0.5 * (T[i, j - 1] + T[i, j])
                nf = 0.5 * (nu[i, j - 1] + nu[i, j])
                mu = rho * d * math.sqrt(tf) * coef[2]
                rate = (u[i, j] - u[i, j - 1]) / hz
                mf = core.frictional_viscosity(model, fns, coef[5],
                                               math.sqrt(rate * rate + across * across))[0]
                fz[0, i, j] = (mu + mf) * rate
                fz[1, i, j] = mu * rate * rate
                fz[2, i, j] = rho * d * math.sqrt(tf) * coef[3] * (T[i, j] - T[i, j - 1]) / hz
                fz[3, i, j] = rate
                fz[4, i, j] = mf * rate * rate
                mob = c_m * d / math.sqrt(rho * 0.5 * (p[i, j - 1] + p[i, j]))
                fz[5, i, j] = -nf * mob * ((p[i, j] - p[i, j - 1]) / hz + rho * nf * g)
                continue
            side, j0, j1, sgn = (2, 0, 1, -1.0) if j == 0 else (3, nz - 1, nz - 2, 1.0)
            row = wall_row(c, side, i, nr, nz)
            s = slip_argument(side, u, r_c, r_f, i, 0, row[0])
            res = wall_face(row, s, across, T[i, j0], T[i, j1], coef,
                            tab[base + i * (nz + 1) + j, 0], hz, rho, d, nu_max, model, fns)
            fz[0, i, j], fz[1, i, j], fz[4, i, j], fz[3, i, j] = res[1], res[2], res[3], res[0]
            fz[2, i, j] = sgn * res[4]
            fz[5, i, j] = 0.0
            if side == 3:  # the lid carries p_top: a pressure outlet for the solids
                mob = c_m * d / math.sqrt(rho * 0.5 * (p[i, j0] + p_top))
                fz[5, i, j] = -nu[i, j0] * mob * (2.0 * (p_top - p[i, j0]) / hz
                                                  + rho * nu[i, j0] * g)
            store_wall(walls, 2 * nz + (side - 2) * nr + i, res, tab[base + i * (nz + 1) + j])
    return p, loss


@njit(cache=True)
def _rates(data, out, a, b, c, memo, fns):
    nr, nz, hr, hz, r_c, r_f = unpack(a, b)
    rho, d = b[4], b[5]
    fr = np.empty((len(R_ROWS), nr + 1, nz))
    fz = np.empty((len(Z_ROWS), nr, nz + 1))
    walls = np.empty((len(WALL_ROWS), 2 * (nr + nz)))
    loss = fluxes(data, fr, fz, walls, a, b, c, memo, fns)[1]
    T, nu = data[1].reshape((nr, nz)), data[2].reshape((nr, nz))
    du = out[0].reshape((nr, nz))
    dt = out[1].reshape((nr, nz))
    dnu = out[2].reshape((nr, nz))
    inertia = rho * nu
    momentum_rates(fr[0], fz[0], r_c, hr, hz, inertia, du)
    heats = core.frictional_heating(b[MODEL:])
    wr, wz = fr[1] + heats * fr[4], fz[1] + heats * fz[4]
    for i in range(nr):
        for j in range(nz):
            heat = (0.5 * (wr[i, j] * r_f[i] + wr[i + 1, j] * r_f[i + 1]) / r_c[i]
                    + 0.5 * (wz[i, j] + wz[i, j + 1]))
            sink = rho * T[i, j] ** 1.5 * loss[i, j] / d
            dt[i, j] = ((fr[2, i + 1, j] - fr[2, i, j]) / (r_c[i] * hr)
                        + (fz[2, i, j + 1] - fz[2, i, j]) / hz + heat - sink) / (
                1.5 * inertia[i, j])
            dnu[i, j] = -(fz[5, i, j + 1] - fz[5, i, j]) / hz


@compiled_on_use(RATES)
def rates(data, out, a, b, c, w, fns):
    """The kinetic (r, z) cell's right-hand side (a :data:`~granpde.pdes.spec.RATES`
    function; NaN rates where a closure fails)."""
    try:
        _rates(data, out, a, b, c, w, fns)
    except Exception:
        out[:] = np.nan


class KineticKernel:
    """The compiled kinetic kernel bound to one scene: its run-time arrays."""

    def __init__(self, a, b, c, nr, nz, fns):
        self.a, self.b, self.c = a, b, c
        self.shape = (nr, nz)
        self.memo = np.zeros(1 + b.size + ROW * table_rows(nr, nz))
        self.fns = fns

    @property
    def args(self) -> tuple:
        return self.a, self.b, self.c, self.memo

    def fluxes(self, data):
        """Face rows, wall values and cell pressure of ``data`` (fields, cells)."""
        nr, nz = self.shape
        fr = np.empty((len(R_ROWS), nr + 1, nz))
        fz = np.empty((len(Z_ROWS), nr, nz + 1))
        walls = np.empty((len(WALL_ROWS), 2 * (nr + nz)))
        p = fluxes(np.ascontiguousarray(data), fr, fz, walls, *self.args, self.fns)[0]
        return dict(zip(R_ROWS, fr, strict=True)), dict(zip(Z_ROWS, fz, strict=True)), \
            walls, p
