"""Starts of the nonlocal (r, z) cell's steady solve: its two linear halves solved exactly.

At fixed fluidity g the momentum balance is linear in u (the viscosity p / (g + g_min) does
not depend on the rate): :func:`velocity_at_fluidity`. At fixed stress ratio and
pressure the fluidity equation is linear in g: :func:`fluidity_at_stress`. Alternating
the two (:func:`alternate`) turns a guess whose velocity and fluidity do not fit each
other (a Newtonian flow, or a solution interpolated from a coarser grid, whose velocity
errors of ~1e-5 V the rigid zones' viscosity p / g_min turns into O(1) errors of the
stress ratio) into one where both halves hold and the fluidity of the rigid zones has
decayed already: Newton's steps, bounded in log g, need not walk it down there decade by
decade.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.linalg import spsolve

from .. import core
from .cylinder_common import AXIS, NO_SLIP
from .cylinder_nonlocal import REST
from .cylinder_nonlocal_twin import sides

#: the smallest fluidity of a start, of the drive's shear rate V / gap (its logarithm is
#: the solver's unknown)
SMALLEST = 1e-200


class _Operator:
    """A sparse operator on the cells of an (N_r, N_z) grid, assembled by faces."""

    def __init__(self, shape):
        self.shape = shape
        self.index = np.arange(shape[0] * shape[1]).reshape(shape)
        self.rows, self.cols, self.vals = [], [], []
        self.rhs = np.zeros(shape)

    def add(self, cells, others, values):
        self.rows.append(self.index[cells].ravel())
        self.cols.append(self.index[others].ravel())
        self.vals.append(np.broadcast_to(values, self.index[cells].shape).ravel())

    def face(self, axis, into_hi, out_of_lo, lo_weight=1.0, hi_weight=1.0):
        """An interior face between cells lo and hi along ``axis`` carrying
        ``hi_weight x_hi - lo_weight x_lo`` (times the coefficients): it enters cell hi with
        ``-into_hi`` and cell lo with ``+out_of_lo``."""
        lo, hi = (np.s_[:-1], np.s_[1:]) if axis == 0 else (np.s_[:, :-1], np.s_[:, 1:])
        self.add(hi, hi, -into_hi * hi_weight)
        self.add(hi, lo, into_hi * lo_weight)
        self.add(lo, hi, out_of_lo * hi_weight)
        self.add(lo, lo, -out_of_lo * lo_weight)

    def solve(self) -> np.ndarray:
        n = self.index.size
        matrix = coo_matrix((np.concatenate(self.vals), (np.concatenate(self.rows),
                                                         np.concatenate(self.cols))),
                            shape=(n, n)).tocsc()
        return spsolve(matrix, -self.rhs.ravel()).reshape(self.shape)


def _walls(pde):
    """Per wall: (table, cell slice, radius or None, cell size, cell area factor)."""
    s = pde.scene
    nr, nz = s.shape
    hr, hz = s.gap / nr, s.height / nz
    r, rf = pde.r, pde.a[nr:2 * nr + 1]
    (inner, c_in), (outer, c_out), (bottom, c_bot), (top, c_top) = sides(pde)
    return ((inner, c_in, np.s_[0, :], rf[0], hr, r[0] ** 2 * hr, r[0] * hr),
            (outer, c_out, np.s_[-1, :], rf[-1], hr, r[-1] ** 2 * hr, r[-1] * hr),
            (bottom, c_bot, np.s_[:, 0], None, hz, hz, hz),
            (top, c_top, np.s_[:, -1], None, hz, hz, hz))


def velocity_at_fluidity(pde, data) -> np.ndarray:
    """The u (N_r, N_z) whose momentum rates vanish at the fluidity ``data[1]``: the
    kernel's face viscosities in the torque-flux balance, the wall speeds on its right
    side."""
    s = pde.scene
    nr, nz = s.shape
    hr, hz = s.gap / nr, s.height / nz
    r, rf = pde.r, pde.a[nr:2 * nr + 1]
    faces = pde.fluxes(data)
    eta_r, eta_z = faces["r"]["viscosity"], faces["z"]["viscosity"]
    op = _Operator(s.shape)
    # r-faces: G = r_f^3 eta (u_i / r_i - u_{i-1} / r_{i-1}) / h_r, over r_c^2 h_r
    k = rf[1:-1, None] ** 3 * eta_r[1:-1] / hr
    op.face(0, k / (r[1:, None] ** 2 * hr), k / (r[:-1, None] ** 2 * hr),
            1.0 / r[:-1, None], 1.0 / r[1:, None])
    k = eta_z[:, 1:-1] / hz**2  # z-faces: F = eta (u_j - u_{j-1}) / h_z, over h_z
    op.face(1, k, k)
    etas = (eta_r[0], eta_r[-1], eta_z[:, 0], eta_z[:, -1])
    for (table, _, cell, radius, h, area, _), eta in zip(_walls(pde), etas, strict=True):
        stuck = table[:, 1] == NO_SLIP  # the half-cell rate 2 (cell value - wall speed) / h
        lever, ratio = (radius**2, radius / r[cell[0]]) if radius is not None else (1.0, 1.0)
        op.add(cell, cell, np.where(stuck, -2.0 * lever * ratio * eta / (h * area), 0.0))
        op.rhs[cell] += np.where(stuck, 2.0 * lever * eta * table[:, 0] / (h * area), 0.0)
    return op.solve()


def fluidity_at_stress(pde, data) -> np.ndarray:
    """The g (N_r, N_z) of the steady fluidity equation at the stress ratio and pressure of
    ``data``, (A d)^2 lap g = m(mu) (g - g_loc(mu, p)), with the walls' conditions (the
    wall value of a ``local`` wall the wall cell's g_loc; the rest fluidity of
    :data:`~.cylinder_nonlocal.REST` added to g_loc as in the kernel); at least
    :data:`SMALLEST` V / gap."""
    s = pde.scene
    nr, nz = s.shape
    hr, hz = s.gap / nr, s.height / nz
    r, rf = pde.r, pde.a[nr:2 * nr + 1]
    coop = (s.model["nonlocal_fluidity"].par[2] * s.diameter) ** 2
    faces = pde.fluxes(data)
    model = s.model.runtime[0]
    pair = np.vectorize(lambda p, mu: core.fluidity(model, p, s.density, s.diameter, mu),
                        otypes=[float, float])
    g_loc, weight = pair(faces["pressure"], faces["stress_ratio"])
    op = _Operator(s.shape)
    k = rf[1:-1, None] * coop / hr
    op.face(0, k / (r[1:, None] * hr), k / (r[:-1, None] * hr))
    op.face(1, coop / hz**2, coop / hz**2)
    op.add(np.s_[:, :], np.s_[:, :], -weight)
    op.rhs += weight * (g_loc + REST * s.regularisation)
    for table, codes, cell, radius, h, _, volume in _walls(pde):
        local = (codes == 1) & (table[:, 1] != AXIS)
        k = np.where(local, 2.0 * coop * (radius if radius is not None else 1.0) / (h * volume),
                     0.0)
        op.add(cell, cell, -k)
        op.rhs[cell] += k * g_loc[cell]
    return np.maximum(op.solve(), SMALLEST * s.speed_scale / s.gap)


def alternate(pde, data, sweeps: int = 3) -> np.ndarray | None:
    """``sweeps`` alternations of :func:`velocity_at_fluidity` and
    :func:`fluidity_at_stress` from ``data`` (fields, cells), ending with the velocity;
    None where that does not lower the :func:`misfit` (the alternation need not converge:
    near a steady state at another speed, where g and g_loc differ in the flowing zone,
    it can overshoot into a rigid state)."""
    out = np.array(data, dtype=float).reshape(2, -1)
    out[0] = velocity_at_fluidity(pde, out).ravel()
    for _ in range(sweeps):
        out[1] = fluidity_at_stress(pde, out).ravel()
        out[0] = velocity_at_fluidity(pde, out).ravel()
    return out if misfit(pde, out) < misfit(pde, data) else None


def misfit(pde, data) -> float:
    """The largest rate of ``data`` in the steady solver's units: du/dt over V, and
    d(log g)/dt, times the PDE's time scale (NaN counts as infinite)."""
    x = np.asarray(data, dtype=float).reshape(2, -1)
    rates = pde.rates(x)
    worst = max(np.abs(rates[0]).max() / pde.scene.speed_scale, np.abs(rates[1] / x[1]).max())
    return float(worst * pde.time_scale) if np.isfinite(worst) else np.inf
