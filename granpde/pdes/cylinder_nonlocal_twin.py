"""The nonlocal (r, z) discretisation written with numpy: the readable twin of
:mod:`.cylinder_nonlocal`, held against it in the tests.

Arrays are (N_r, N_z); face arrays (N_r + 1, N_z) on r-faces and (N_r, N_z + 1) on
z-faces. Pointwise physics comes from :mod:`granpde.core`.
"""

from __future__ import annotations

import itertools

import numpy as np

from .. import core
from .cylinder_common import AXIS, NC
from .cylinder_nonlocal import REST
from .cylinder_twin import _face_rates as face_rates


def sides(pde):
    """Wall-table rows and fluidity codes of the inner, outer, bottom and top faces."""
    nr, nz = pde.scene.shape
    n = 2 * (nr + nz)
    table = pde.walls[:NC * n].reshape(n, NC)
    codes = pde.walls[NC * n:]
    cuts = np.cumsum([0, nz, nz, nr, nr])
    return [(table[a:b], codes[a:b]) for a, b in itertools.pairwise(cuts)]


def nonlocal_rates(pde, u, g):
    """du/dt and dg/dt of the nonlocal family."""
    s = pde.scene
    model = s.model.runtime[0]
    nr, nz = s.shape
    hr, hz = s.gap / nr, s.height / nz
    r, rf = pde.r, pde.a[nr:2 * nr + 1]
    z_f = pde.a[2 * nr + 1 + nz:]
    rho, d = s.density, s.diameter
    coop = (s.model["nonlocal_fluidity"].par[2] * d) ** 2
    (inner, c_in), (outer, c_out), (bottom, c_bot), (top, c_top) = sides(pde)

    def pressure(depth):
        return core.hydrostatic_pressure(s.p_top, rho, s.hydrostatic_fraction, s.gravity, depth)

    # own shear rate (the viscous twin's; no transverse rate) and fluidity of every face
    rate_r, rate_z, _, _ = face_rates(pde, u)
    g_r = np.concatenate([g[:1], 0.5 * (g[1:] + g[:-1]), g[-1:]], axis=0)
    g_z = np.concatenate([g[:, :1], 0.5 * (g[:, 1:] + g[:, :-1]), g[:, -1:]], axis=1)
    p = np.broadcast_to(pressure(s.height - pde.z), (nr, nz))
    floor = s.regularisation
    torque = rf[:, None] ** 2 * pressure(s.height - pde.z)[None, :] * rate_r / (g_r + floor)
    stress = pressure(s.height - z_f)[None, :] * rate_z / (g_z + floor)
    # the cells' stress ratio and fluidity pair
    mu = np.hypot(0.5 * (torque[1:] + torque[:-1]) / r[:, None] ** 2,
                  0.5 * (stress[:, 1:] + stress[:, :-1])) / p
    pairs = np.vectorize(lambda pp, m: core.fluidity(model, pp, rho, d, m), otypes=[float, float])
    g_loc, weight = pairs(p, mu)

    def wall(codes, table, cell_g, cell_loc, h):
        local = (codes == 1) & (table[:, 1] != AXIS)
        return np.where(local, coop * 2 * (cell_loc - cell_g) / h, 0.0)

    flux_r = np.zeros((nr + 1, nz))
    flux_r[1:-1] = rf[1:-1, None] * coop * np.diff(g, axis=0) / hr
    flux_r[0] = -rf[0] * wall(c_in, inner, g[0], g_loc[0], hr)
    flux_r[-1] = rf[-1] * wall(c_out, outer, g[-1], g_loc[-1], hr)
    flux_z = np.zeros((nr, nz + 1))
    flux_z[:, 1:-1] = coop * np.diff(g, axis=1) / hz
    flux_z[:, 0] = -wall(c_bot, bottom, g[:, 0], g_loc[:, 0], hz)
    flux_z[:, -1] = wall(c_top, top, g[:, -1], g_loc[:, -1], hz)
    du = (np.diff(torque, axis=0) / (r[:, None] ** 2 * hr) + np.diff(stress, axis=1) / hz) / (
        rho * s.hydrostatic_fraction)
    lap = np.diff(flux_r, axis=0) / (r[:, None] * hr) + np.diff(flux_z, axis=1) / hz
    dg = (lap - weight * (g - g_loc - REST * floor)) * np.sqrt(p / rho) / d
    return du, dg

