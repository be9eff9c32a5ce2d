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
"""

from __future__ import annotations

import numpy as np
from numba import njit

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
from .spec import RATES

#: rows of the r-face and z-face arrays the kernel fills
ROWS = ("torque", "shear_rate", "viscosity")


@njit(cache=True)
def viscosity(model, fns, eta, pressure, rate, d, rho, reg):
    """The face viscosity: ``eta`` of a Newtonian model, else the regularised mu(I) one."""
    if int(model[2 + core.MU_I]) == core.ABSENT:
        return eta
    return core.mu_i_viscosity(model, fns, pressure, rate, d, rho, reg)[0]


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
                           reg)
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
                           reg)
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
