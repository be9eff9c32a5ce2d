"""The (r, z) discretisation written with numpy: the readable twin of the compiled kernels
(:mod:`.cylinder_kinetic`, :mod:`.cylinder_viscous`), held against them in the tests.

Arrays are (N_r, N_z); face arrays (N_r + 1, N_z) on r-faces and (N_r, N_z + 1) on
z-faces. Pointwise physics comes from :mod:`granpde.core`; a wall face's physics (slip
root, Johnson-Jackson heat) is the kernel's :func:`~.cylinder_kinetic.wall_face`.
"""

from __future__ import annotations

import numpy as np

from .. import core
from .cylinder_common import AXIS, NC, NO_SLIP
from .cylinder_kinetic import wall_face


def cell_rates(u, r, hr, hz):
    """Cell-centred r d(u/r)/dr and du/dz: central, one-sided at the edges."""
    w = u / r[:, None]
    rate_r = r[:, None] * np.gradient(w, hr, axis=0, edge_order=1)
    return rate_r, np.gradient(u, hz, axis=1, edge_order=1)


def _sides(pde):
    """The boundary-face table split by side: inner, outer, bottom, top."""
    nr, nz = pde.scene.shape
    table = pde.c.reshape(-1, NC)
    return table[:nz], table[nz:2 * nz], table[2 * nz:2 * nz + nr], table[2 * nz + nr:]


def _face_rates(pde, u):
    """Own shear rate of every face (interior faces and the no-slip or frictionless
    walls' half-cell rates), and each face's transverse rate."""
    s = pde.scene
    nr, nz = s.shape
    hr, hz = s.gap / nr, s.height / nz
    r, rf = pde.r, pde.a[nr:2 * nr + 1]
    inner, outer, bottom, top = _sides(pde)
    fr = np.empty((nr + 1, nz))
    fr[1:-1] = rf[1:-1, None] * np.diff(u / r[:, None], axis=0) / hr
    fr[0] = np.where(inner[:, 1] == NO_SLIP, 2.0 * (rf[0] * u[0] / r[0] - inner[:, 0]) / hr, 0.0)
    fr[-1] = np.where(outer[:, 1] == NO_SLIP,
                      2.0 * (outer[:, 0] - rf[-1] * u[-1] / r[-1]) / hr, 0.0)
    fz = np.empty((nr, nz + 1))
    fz[:, 1:-1] = np.diff(u, axis=1) / hz
    fz[:, 0] = np.where(bottom[:, 1] == NO_SLIP, 2.0 * (u[:, 0] - bottom[:, 0]) / hz, 0.0)
    fz[:, -1] = np.where(top[:, 1] == NO_SLIP, 2.0 * (top[:, 0] - u[:, -1]) / hz, 0.0)
    cr, cz = cell_rates(u, r, hr, hz)
    across_r = np.concatenate([cz[:1], 0.5 * (cz[1:] + cz[:-1]), cz[-1:]], axis=0)
    across_z = np.concatenate([cr[:, :1], 0.5 * (cr[:, 1:] + cr[:, :-1]), cr[:, -1:]], axis=1)
    return fr, fz, across_r, across_z


def _divergence(pde, g_r, f_z, inertia):
    s = pde.scene
    hr, hz = s.gap / s.cells_r, s.height / s.cells_z
    return (np.diff(g_r, axis=0) / (pde.r[:, None] ** 2 * hr) + np.diff(f_z, axis=1) / hz) \
        / inertia


def viscous_rates(pde, u):
    """du/dt of the newtonian and mu_i families."""
    s, m = pde.scene, pde.scene.model
    nr = s.cells_r
    rf = pde.a[nr:2 * nr + 1]
    z_f = pde.a[2 * nr + 1 + s.cells_z:]
    fr, fz, across_r, across_z = _face_rates(pde, u)

    def eta(rate, across, depth):
        if m.family == "newtonian":
            return np.full_like(rate, m.viscosity)
        model, fns = m.runtime
        p = core.hydrostatic_pressure(s.p_top, s.density, s.hydrostatic_fraction, s.gravity,
                                      depth)
        mag = np.hypot(rate, across)
        return np.vectorize(lambda pp, g: core.mu_i_viscosity(
            model, fns, pp, g, s.diameter, s.density, s.regularisation)[0])(
            np.broadcast_to(p, mag.shape), mag)

    g_r = rf[:, None] ** 2 * eta(fr, across_r, s.height - pde.z[None, :]) * fr
    f_z = eta(fz, across_z, s.height - z_f[None, :]) * fz
    return _divergence(pde, g_r, f_z, s.density * s.hydrostatic_fraction)


def kinetic_rates(pde, u, temp, nu):
    """du/dt, dT/dt and dnu/dt of the kinetic families."""
    s, m = pde.scene, pde.scene.model
    model, fns = m.runtime
    rho, d, g, nu_max = s.density, s.diameter, s.gravity, m.nu_max
    nr, nz = s.shape
    hr, hz = s.gap / nr, s.height / nz
    r, rf = pde.r, pde.a[nr:2 * nr + 1]
    fr, fz, across_r, across_z = _face_rates(pde, u)
    friction = m.has_friction
    heats = core.frictional_heating(model)
    if not friction:
        across_r, across_z = np.zeros_like(across_r), np.zeros_like(across_z)
    cells = m.coefficients(nu)
    p = core.kinetic_pressure(rho, temp, cells["F_p"], cells["p_f"])

    def mu_f(p_f, rate, across):
        return np.vectorize(lambda a, b: core.frictional_viscosity(model, fns, a, b)[0])(
            p_f, np.hypot(rate, across))

    # interior faces
    shape_r, shape_z = (nr + 1, nz), (nr, nz + 1)
    g_r, w_r, q_r = np.zeros(shape_r), np.zeros(shape_r), np.zeros(shape_r)
    f_z, w_z, q_z, j_z = (np.zeros(shape_z) for _ in range(4))
    tf, nf = 0.5 * (temp[1:] + temp[:-1]), 0.5 * (nu[1:] + nu[:-1])
    c = m.coefficients(nf)
    mu = rho * d * np.sqrt(tf) * c["F_mu"]
    rate = fr[1:-1]
    mf = mu_f(c["p_f"], rate, across_r[1:-1])
    g_r[1:-1] = rf[1:-1, None] ** 2 * (mu + mf) * rate
    w_r[1:-1] = (mu + heats * mf) * rate**2
    q_r[1:-1] = rf[1:-1, None] * rho * d * np.sqrt(tf) * c["F_kappa"] * np.diff(temp, axis=0) / hr
    tf, nf = 0.5 * (temp[:, 1:] + temp[:, :-1]), 0.5 * (nu[:, 1:] + nu[:, :-1])
    c = m.coefficients(nf)
    mu = rho * d * np.sqrt(tf) * c["F_mu"]
    rate = fz[:, 1:-1]
    mf = mu_f(c["p_f"], rate, across_z[:, 1:-1])
    f_z[:, 1:-1] = (mu + mf) * rate
    w_z[:, 1:-1] = (mu + heats * mf) * rate**2
    q_z[:, 1:-1] = rho * d * np.sqrt(tf) * c["F_kappa"] * np.diff(temp, axis=1) / hz
    pf = 0.5 * (p[:, 1:] + p[:, :-1])
    mob = s.radial_mobility * d / np.sqrt(rho * pf)
    j_z[:, 1:-1] = -nf * mob * (np.diff(p, axis=1) / hz + rho * nf * g)
    # wall faces
    inner, outer, bottom, top = _sides(pde)
    for side, table in enumerate((inner, outer, bottom, top)):
        for k, row in enumerate(table):
            if side < 2:
                i0, i1 = (0, 1) if side == 0 else (nr - 1, nr - 2)
                cell, next_cell, h = (i0, k), (i1, k), hr
                radius = rf[0] if side == 0 else rf[-1]
                s_arg = (radius * u[cell] / r[i0] - row[0]) * (1 if side == 0 else -1)
                across = across_r[0 if side == 0 else -1, k]
            else:
                j0, j1 = (0, 1) if side == 2 else (nz - 1, nz - 2)
                cell, next_cell, h = (k, j0), (k, j1), hz
                s_arg = (u[cell] - row[0]) * (1 if side == 2 else -1)
                across = across_z[k, 0 if side == 2 else -1]
            nw, gw = core.logit_extrapolate(nu[cell], nu_max - nu[cell], nu[next_cell],
                                            nu_max - nu[next_cell], nu_max)
            coef = np.asarray(core.local(model, fns, nw, gw))
            if row[1] == AXIS:
                continue
            _, tau, heating, work, heat, _, _ = wall_face(
                row, s_arg, across, temp[cell], temp[next_cell], coef, nw, h, rho, d, nu_max,
                model, fns)
            heating += heats * work
            sgn = -1.0 if side in (0, 2) else 1.0
            if side < 2:
                at = (0 if side == 0 else -1, k)
                g_r[at], w_r[at], q_r[at] = radius**2 * tau, heating, sgn * radius * heat
            else:
                at = (k, 0 if side == 2 else -1)
                f_z[at], w_z[at], q_z[at] = tau, heating, sgn * heat
                if side == 3:
                    mob = s.radial_mobility * d / np.sqrt(rho * 0.5 * (p[cell] + s.p_top))
                    j_z[at] = -nu[cell] * mob * (2.0 * (s.p_top - p[cell]) / hz
                                                 + rho * nu[cell] * g)
    inertia = rho * nu
    du = _divergence(pde, g_r, f_z, inertia)
    heat = (0.5 * (w_r[:-1] * rf[:-1, None] + w_r[1:] * rf[1:, None]) / r[:, None]
            + 0.5 * (w_z[:, :-1] + w_z[:, 1:]))
    sink = rho * temp**1.5 * cells["F_gamma"] / d
    dtemp = (np.diff(q_r, axis=0) / (r[:, None] * hr) + np.diff(q_z, axis=1) / hz + heat
             - sink) / (1.5 * inertia)
    dnu = -np.diff(j_z, axis=1) / hz
    return du, dtemp, dnu
