r"""Compiled finite-volume kernel of the Couette cell (:ref:`physics-couette`).

Cell-centred unknowns :math:`u_\theta, T, \nu` on ``cells`` equal cells of
the gap. Face fluxes, with :math:`h` the cell width:

* torque :math:`G = r^2\tau_{r\theta}`, :math:`\tau = (\mu_{kc}+\mu_f)\dot\gamma`,
  :math:`\dot\gamma = r\,\partial_r(u/r)`;
* heat :math:`Q = r\kappa\,\partial_r T`;
* solids :math:`J = -r\,\nu M\,(\partial_r p - c\,\rho_s\nu u^2/r)` with the
  radial mobility :math:`M = c_M d/\sqrt{\rho_s p}` and :math:`c = 1` when the
  centrifugal term is on. Its steady state is the radial balance
  :math:`dp/dr = c\,\rho_s\nu u^2/r`.

Rates: :math:`\rho_s\nu\,\partial_t u = \Delta G/(r^2h)`,
:math:`\tfrac32\rho_s\nu\,\partial_t T = \Delta Q/(rh) + H - \gamma`,
:math:`\partial_t\nu = -\Delta J/(rh)`, where the shear heating :math:`H` of a
cell is the volume-weighted mean of its faces' :math:`\tau_{kc}\dot\gamma`
(frictional work does not heat). The discrete torque and solids inventory
are conserved exactly, and the discrete system is scale-free under
:math:`u\to\lambda u, T\to\lambda^2T` when friction is off.

Wall-face coefficients use second-order extrapolations of :math:`\log T` and
:math:`\operatorname{logit}(\nu/\nu_{max})`, which stay in range by
construction. The state may carry a fourth row, the packing gap
:math:`\nu_{max}-\nu` to full precision (the steady solver supplies it from
its logit unknown); closures with a pole at packing then use it.

Everything a scene decides is run-time data: the parameter vector
:func:`scene_parameters` (:data:`PARAMS`, then the model vector of
:func:`granpde.core.pack_model`) and the closure-function slots. The kernels are
module-level functions compiled once per installation (numba's disk cache), whatever
the model, its parameters or the walls.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .. import core
from ..closures.runtime import compiled_on_use
from ..scenes.couette import Couette
from .spec import BLOCK, RATES

#: rows of the face array filled by the kernel
FACE_ROWS = ("torque", "heating", "heat_flux", "solids_flux", "shear_rate", "friction_work")
#: the scene's entries of the parameter vector, in order; the model vector follows
PARAMS = ("h", "rho", "d", "u_in", "u_out", "cen", "c_m", "p_out",
          "t_in", "spec_in", "loss_in", "t_out", "spec_out", "loss_out",
          "slip_in", "jj_temperature_in", "fixed_temperature_in",
          "slip_out", "jj_temperature_out", "fixed_temperature_out", "outlet")
MODEL = len(PARAMS)
#: columns of a coefficient-memo row: nu, gap and the six coefficients of core.local
ROW = 8


def geometry(scene: Couette):
    """Cell centres, faces and width of the scene's grid."""
    h = scene.gap / scene.cells
    faces = scene.r_inner + h * np.arange(scene.cells + 1)
    centres = scene.r_inner + h * (np.arange(scene.cells) + 0.5)
    return centres, faces, h


def scene_parameters(scene: Couette) -> np.ndarray:
    """The run-time parameter vector: :data:`PARAMS`, then the model vector."""

    def wall(w):
        return (w.value if w.temperature == "fixed" else 0.0, w.specularity,
                1.0 - w.wall_restitution**2)

    def flags(w):
        return (float(w.slips), float(w.temperature == "johnson_jackson"),
                float(w.temperature == "fixed"))

    return np.concatenate([[
        scene.gap / scene.cells, scene.density, scene.diameter, scene.wall_speed,
        scene.outer_speed, 1.0 if scene.centrifugal else 0.0, scene.radial_mobility,
        scene.pressure if scene.pressure is not None else 0.0,
        *wall(scene.inner), *wall(scene.outer), *flags(scene.inner), *flags(scene.outer),
        float(scene.pressure is not None)], scene.model.runtime[0]])


def memo_size(cells: int, par_size: int, rows: int) -> int:
    """Length of a coefficient memo: a valid flag, the parameters it was filled for and
    ``rows`` rows of :data:`ROW` values."""
    return 1 + par_size + ROW * rows


@njit(cache=True)
def packing_gaps(data, nu_max):
    """nu_max - nu: the fourth data row when the caller supplies it (full precision)."""
    if data.shape[0] > 3:
        return data[3]
    return nu_max - data[2]


@njit(cache=True)
def memo_table(memo, par, rows):
    """The memo's table of ``rows`` rows of (nu, gap, the six coefficients of
    :func:`granpde.core.local`) and whether its rows were filled for these parameters;
    a memo of the wrong size is replaced by a fresh one (not kept)."""
    size = 1 + par.size + ROW * rows
    if memo.size != size:
        memo = np.zeros(size)
    tab = memo[1 + par.size:].reshape((rows, ROW))
    valid = memo[0] == 1.0
    if valid:
        for k in range(par.size):
            if memo[1 + k] != par[k]:
                valid = False
                break
    if not valid:
        memo[1:1 + par.size] = par
        memo[0] = 1.0
    return tab, valid


@njit(cache=True)
def cells_hold(tab, valid, nu, gap):
    """Whether the first rows of a valid table hold these cells' nu and gap already (then
    every row derived from them holds too)."""
    if not valid:
        return False
    for i in range(nu.size):  # noqa: SIM110 (a loop numba compiles, no generator)
        if tab[i, 0] != nu[i] or tab[i, 1] != gap[i]:
            return False
    return True


@njit(cache=True)
def fill_rows(tab, valid, nus, gaps, model, fns):
    """Rows of a coefficient table at (nus[row], gaps[row]); a row that holds these
    already is kept (the finite-difference columns of u and T, and the cells a column
    of nu leaves alone)."""
    for row in range(nus.size):
        nu, gap = nus[row], gaps[row]
        if valid and tab[row, 0] == nu and tab[row, 1] == gap:
            continue
        c = core.local(model, fns, nu, gap)
        tab[row, 0], tab[row, 1] = nu, gap
        tab[row, 2], tab[row, 3], tab[row, 4] = c[0], c[1], c[2]
        tab[row, 5], tab[row, 6], tab[row, 7] = c[3], c[4], c[5]


@njit(cache=True)
def coefficient_tables(nu, gap, par, memo, fns):
    """:func:`granpde.core.local` at the cells (rows 0..n-1), the faces (rows n + k; the
    inner ones, k = 1..n-1, at the mean of their cells) and the walls (rows 2n, 2n+1;
    wall nu and gap extrapolated)."""
    n = nu.size
    model = par[MODEL:]
    nu_max = model[1]
    tab, valid = memo_table(memo, par, 2 * n + 2)
    if cells_hold(tab, valid, nu, gap):
        return tab
    nus, gaps = np.empty(2 * n + 2), np.empty(2 * n + 2)
    nus[:n], gaps[:n] = nu, gap
    nus[n], gaps[n] = nu[0], gap[0]  # unused row (face 0 is the inner wall)
    for k in range(1, n):
        nus[n + k], gaps[n + k] = 0.5 * (nu[k - 1] + nu[k]), 0.5 * (gap[k - 1] + gap[k])
    for side in range(2):
        i0, i1 = (0, 1) if side == 0 else (n - 1, n - 2)
        nus[2 * n + side], gaps[2 * n + side] = core.logit_extrapolate(
            nu[i0], gap[i0], nu[i1], gap[i1], nu_max)
    fill_rows(tab, valid, nus, gaps, model, fns)
    return tab


@njit(cache=True)
def wall_rate(slip, k_jj, s, mu, p_f, h, model, fns):
    """Shear rate of a wall face: over the half cell to a no-slip wall (2 s / h), or the
    root of tau(rate) = k_jj (s - h rate / 2) at a Johnson-Jackson wall."""
    if slip:
        return core.shear_rate_at_stress(k_jj * s, mu, p_f, 0.5 * k_jj * h, model, fns)
    return 2.0 * s / h


@njit(cache=True)
def fluxes(data, faces, walls, r_c, r_f, par, memo, fns):
    """Face rows :data:`FACE_ROWS` on the ``cells + 1`` faces, and ``walls`` = (slip speed,
    wall temperature, wall nu, wall packing gap) of the inner then the outer wall; returns
    the cells' pressure and dissipation coefficient F_gamma."""
    h, rho, d, cen, c_m = par[0], par[1], par[2], par[5], par[6]
    model = par[MODEL:]
    nu_max = model[1]
    u, T, nu = data[0], data[1], data[2]
    gap = packing_gaps(data, nu_max)
    n = u.size
    G, W, Q, J, gam, fw = faces[0], faces[1], faces[2], faces[3], faces[4], faces[5]
    tab = coefficient_tables(nu, gap, par, memo, fns)
    friction = core.has_friction(model)
    heats = core.frictional_heating(model)
    p = np.empty(n)
    dissipation = np.empty(n)
    for i in range(n):
        p[i] = rho * T[i] * tab[i, 3] + tab[i, 7]
        dissipation[i] = tab[i, 6]
    for k in range(1, n):
        c = tab[n + k, 2:]
        nf = 0.5 * (nu[k - 1] + nu[k])
        tf = 0.5 * (T[k - 1] + T[k])
        rate = r_f[k] * (u[k] / r_c[k] - u[k - 1] / r_c[k - 1]) / h
        mu = rho * d * math.sqrt(tf) * c[2]
        tau_f = core.frictional_viscosity(model, fns, c[5], rate)[0] * rate if friction else 0.0
        G[k] = r_f[k] ** 2 * (mu * rate + tau_f)
        W[k] = (mu * rate + heats * tau_f) * rate
        fw[k] = tau_f * rate
        gam[k] = rate
        Q[k] = r_f[k] * rho * d * math.sqrt(tf) * c[3] * (T[k] - T[k - 1]) / h
        uf = 0.5 * (u[k - 1] + u[k])
        mob = c_m * d / math.sqrt(rho * 0.5 * (p[k - 1] + p[k]))
        J[k] = -r_f[k] * nf * mob * ((p[k] - p[k - 1]) / h - cen * rho * nf * uf * uf / r_f[k])
    for side in range(2):  # 0 inner (face 0, cell 0), 1 outer (face n, cell n - 1)
        if side == 0:
            k, i0, i1, sgn = 0, 0, 1, -1.0
            s = r_f[0] * u[0] / r_c[0] - par[3]
        else:
            k, i0, i1, sgn = n, n - 1, n - 2, 1.0
            s = par[4] - r_f[n] * u[n - 1] / r_c[n - 1]
        tv, spec, loss = par[8 + 3 * side], par[9 + 3 * side], par[10 + 3 * side]
        slip, jjt, fix = par[14 + 3 * side], par[15 + 3 * side], par[16 + 3 * side]
        c = tab[2 * n + side, 2:]
        nw, gw = tab[2 * n + side, 0], tab[2 * n + side, 1]
        tw = tv if fix else core.log_extrapolate(T[i0], T[i1])
        mu = rho * d * math.sqrt(tw) * c[2]
        k_jj = core.jj_slip_coefficient(spec, rho, nw, c[0], math.sqrt(tw), nu_max)
        rate = wall_rate(slip, k_jj, s, mu, c[5], h, model, fns)
        u_slip = abs(s - 0.5 * h * rate) if slip else 0.0
        tau_f = core.frictional_viscosity(model, fns, c[5], rate)[0] * rate
        G[k] = r_f[k] ** 2 * (mu * rate + tau_f)
        W[k] = (mu * rate + heats * tau_f) * rate
        fw[k] = tau_f * rate
        gam[k] = rate
        if fix:
            Q[k] = -sgn * r_f[k] * rho * d * math.sqrt(tv) * c[3] * 2.0 * (T[i0] - tv) / h
        elif jjt:
            Q[k] = sgn * r_f[k] * core.jj_heat_flux(spec, loss, rho, nw, c[0], tw, nu_max,
                                                    u_slip)
        else:
            Q[k] = 0.0
        J[k] = 0.0
        walls[4 * side] = u_slip
        walls[4 * side + 1] = tw
        walls[4 * side + 2] = nw
        walls[4 * side + 3] = gw
    if par[20]:  # pressure outlet at the outer wall
        i = n - 1
        mob = c_m * d / math.sqrt(rho * 0.5 * (p[i] + par[7]))
        J[n] = -r_f[n] * nu[i] * mob * (
            2.0 * (par[7] - p[i]) / h - cen * rho * nu[i] * u[i] * u[i] / r_c[i])
    return p, dissipation


@njit(cache=True)
def _rates(data, out, r_c, r_f, par, memo, fns):
    h, rho, d = par[0], par[1], par[2]
    n = data.shape[1]
    faces = np.empty((6, n + 1))
    walls = np.empty(8)
    dissipation = fluxes(data, faces, walls, r_c, r_f, par, memo, fns)[1]
    T, nu = data[1], data[2]
    for i in range(n):
        heat = 0.5 * (faces[1, i] * r_f[i] + faces[1, i + 1] * r_f[i + 1]) / r_c[i]
        loss = rho * T[i] ** 1.5 * dissipation[i] / d
        out[0, i] = (faces[0, i + 1] - faces[0, i]) / (r_c[i] ** 2 * h * rho * nu[i])
        out[1, i] = ((faces[2, i + 1] - faces[2, i]) / (r_c[i] * h) + heat - loss) / (
            1.5 * rho * nu[i]
        )
        out[2, i] = -(faces[3, i + 1] - faces[3, i]) / (r_c[i] * h)


@compiled_on_use(RATES)
def rates(data, out, r_c, r_f, par, memo, fns):
    """The PDE's right-hand side (a :data:`~granpde.solvers._compiled.RATES` function;
    NaN rates where a closure fails)."""
    try:
        _rates(data, out, r_c, r_f, par, memo, fns)
    except Exception:  # a division by zero on a pole: the solver sees NaN
        out[:] = np.nan


@njit(cache=True)
def _stress_slope(model, fns, mu, p_f, rate):
    """d tau / d shear rate at a face."""
    mf, dmf = core.frictional_viscosity(model, fns, p_f, rate)
    return mu + mf + rate * dmf


@njit(cache=True)
def _momentum_jacobian(data, lower, diag, upper, r_c, r_f, par, memo, fns):
    h, rho, d = par[0], par[1], par[2]
    model = par[MODEL:]
    nu_max = model[1]
    u, T, nu = data[0], data[1], data[2]
    gap = packing_gaps(data, nu_max)
    n = u.size
    dg_hi = np.zeros(n + 1)  # d G_k / d u_k      (cell above face k)
    dg_lo = np.zeros(n + 1)  # d G_k / d u_{k-1}  (cell below face k)
    faces = np.empty((6, n + 1))
    walls = np.empty(8)
    fluxes(data, faces, walls, r_c, r_f, par, memo, fns)
    tab = coefficient_tables(nu, gap, par, memo, fns)
    for k in range(1, n):
        c = tab[n + k, 2:]
        tf = 0.5 * (T[k - 1] + T[k])
        slope = _stress_slope(model, fns, rho * d * math.sqrt(tf) * c[2], c[5], faces[4, k])
        dg_hi[k] = r_f[k] ** 3 * slope / (r_c[k] * h)
        dg_lo[k] = -(r_f[k] ** 3) * slope / (r_c[k - 1] * h)
    for side in range(2):
        k, i0 = (0, 0) if side == 0 else (n, n - 1)
        tw, nw = walls[4 * side + 1], walls[4 * side + 2]
        c = tab[2 * n + side, 2:]
        slope = _stress_slope(model, fns, rho * d * math.sqrt(tw) * c[2], c[5], faces[4, k])
        ds_du = r_f[k] / r_c[i0] * (1.0 if side == 0 else -1.0)
        if par[14 + 3 * side]:
            k_jj = core.jj_slip_coefficient(par[9 + 3 * side], rho, nw, c[0], math.sqrt(tw),
                                            nu_max)
            drate = k_jj * ds_du / (slope + 0.5 * k_jj * h)
        else:
            drate = 2.0 * ds_du / h
        if side == 0:
            dg_hi[0] = r_f[0] ** 2 * slope * drate
        else:
            dg_lo[n] = r_f[n] ** 2 * slope * drate
    for i in range(n):
        den = r_c[i] ** 2 * h * rho * nu[i]
        lower[i] = -dg_lo[i] / den
        diag[i] = (dg_lo[i + 1] - dg_hi[i]) / den
        upper[i] = dg_hi[i + 1] / den


@compiled_on_use(BLOCK)
def momentum_jacobian(data, lower, diag, upper, r_c, r_f, par, memo, fns):
    """The exact tridiagonal derivative of the rate of u with respect to u (the steady
    solver's exact block for the steep regularised friction)."""
    try:
        _momentum_jacobian(data, lower, diag, upper, r_c, r_f, par, memo, fns)
    except Exception:
        diag[:] = np.nan


@njit(cache=True)
def _wall_state(side, T, r_c, r_f, par, tab, n):
    """(kinetic-collisional viscosity, p_f, JJ slip coefficient) of a wall face."""
    rho, d = par[1], par[2]
    nu_max = par[MODEL + 1]
    i0, i1 = (0, 1) if side == 0 else (n - 1, n - 2)
    tw = par[8 + 3 * side] if par[16 + 3 * side] else core.log_extrapolate(T[i0], T[i1])
    row = 2 * n + side
    k_jj = core.jj_slip_coefficient(par[9 + 3 * side], rho, tab[row, 0], tab[row, 2],
                                    math.sqrt(tw), nu_max)
    return rho * d * math.sqrt(tw) * tab[row, 4], tab[row, 7], k_jj


@njit(cache=True)
def _profile(torque, mu, pf, k_in, k_out, rates, u, r_c, r_f, par, fns):
    """u (into ``u``) carrying ``torque`` = r^2 tau on every face from the inner wall's
    condition outwards, the faces' shear rates into ``rates`` (also Newton's starts);
    returns the mismatch of the outer wall's condition and its derivative in the
    torque."""
    h, n = par[0], u.size
    model = par[MODEL:]
    slopes = 0.0  # d (sum of h rate_k / r_f[k] over the inner faces) / d torque
    for k in range(n + 1):
        tau = torque / r_f[k] ** 2
        rates[k] = core.shear_rate_from(tau, mu[k], pf[k], 0.0, rates[k], model, fns)
        dk = 1.0 / (r_f[k] ** 2 * core.stress_slope(mu[k], pf[k], rates[k], model, fns))
        if k == 0:
            if par[14]:
                s = (tau + 0.5 * k_in * h * rates[0]) / k_in
                ds = (1.0 / r_f[0] ** 2 + 0.5 * k_in * h * dk) / k_in
            else:
                s, ds = 0.5 * h * rates[0], 0.5 * h * dk
            u[0] = r_c[0] / r_f[0] * (par[3] + s)
            slopes = ds / r_f[0]
        elif k < n:
            u[k] = r_c[k] * (u[k - 1] / r_c[k - 1] + h * rates[k] / r_f[k])
            slopes += h * dk / r_f[k]
    if par[17]:
        s = -(torque / r_f[n] ** 2 + 0.5 * k_out * h * rates[n]) / k_out
        ds = -(1.0 / r_f[n] ** 2 + 0.5 * k_out * h * dk) / k_out
    else:
        s, ds = -0.5 * h * rates[n], -0.5 * h * dk
    return par[4] - r_f[n] * u[n - 1] / r_c[n - 1] - s, -r_f[n] * slopes - ds


@njit(cache=True)
def project_momentum(data, r_c, r_f, par, memo, fns):
    """Replace u (``data[0]``) by the profile that satisfies the discrete momentum
    equations exactly for the other fields: one torque on every face (each face's shear
    rate the root of its stress, friction included) and both walls' conditions; the
    torque by Newton safeguarded by bisection (the outer mismatch falls monotonically
    with it). A first guess so made is already steady in u, which the steep regularised
    friction term otherwise makes Newton's hardest part."""
    rho, d = par[1], par[2]
    T, nu = data[1], data[2]
    n = T.size
    gap = packing_gaps(data, par[MODEL + 1])
    tab = coefficient_tables(nu, gap, par, memo, fns)
    mu, pf = np.empty(n + 1), np.empty(n + 1)
    for k in range(1, n):
        mu[k] = rho * d * math.sqrt(0.5 * (T[k - 1] + T[k])) * tab[n + k, 4]
        pf[k] = tab[n + k, 7]
    mu[0], pf[0], k_in = _wall_state(0, T, r_c, r_f, par, tab, n)
    mu[n], pf[n], k_out = _wall_state(1, T, r_c, r_f, par, tab, n)
    u, rates = np.empty(n), np.full(n + 1, math.nan)
    scale = 0.0  # a torque beyond the root: a Newtonian cell's at the largest viscosity,
    for k in range(n + 1):  # plus the yield torque
        scale = max(scale, r_f[k] ** 3 * mu[k] * abs(par[3] / r_f[0] - par[4] / r_f[n]) /
                    (r_f[n] - r_f[0]) + r_f[k] ** 2 * pf[k])
    lo, hi = -scale, scale
    for _ in range(60):  # widen until the root is bracketed
        if (_profile(lo, mu, pf, k_in, k_out, rates, u, r_c, r_f, par, fns)[0] >= 0.0 >=
                _profile(hi, mu, pf, k_in, k_out, rates, u, r_c, r_f, par, fns)[0]):
            break
        lo, hi = 2.0 * lo, 2.0 * hi
    g = 0.0
    f, df = _profile(g, mu, pf, k_in, k_out, rates, u, r_c, r_f, par, fns)
    for _ in range(100):
        if f > 0.0:
            lo = g
        else:
            hi = g
        step = g - f / df if df < 0.0 else math.nan
        g = step if lo < step < hi else 0.5 * (lo + hi)
        f, df = _profile(g, mu, pf, k_in, k_out, rates, u, r_c, r_f, par, fns)
        if f == 0.0 or hi - lo <= 1e-14 * max(abs(lo), abs(hi)) or abs(
                f) <= 1e-13 * abs(par[3] - par[4]):
            break
    data[0, :] = u


class Kernel:
    """The compiled kernel bound to one scene: its grid, parameters and memo.

    ``fluxes(data, faces, walls)`` fills the rows of :data:`FACE_ROWS` and the wall
    values and returns the cell pressure; ``rates(data, out)`` is the PDE's right-hand
    side. :attr:`args` are the array arguments after ``data, out`` of the compiled
    functions, :attr:`fns` the model's closure-function slots.
    """

    def __init__(self, scene: Couette):
        self.r_c, self.r_f, _ = geometry(scene)
        self.par = scene_parameters(scene)
        self.memo = np.zeros(memo_size(scene.cells, self.par.size, 2 * scene.cells + 2))
        self.fns = scene.model.runtime[1]

    @property
    def args(self) -> tuple:
        return self.r_c, self.r_f, self.par, self.memo

    def fluxes(self, data, faces, walls):
        return fluxes(data, faces, walls, *self.args, self.fns)[0]

    def rates(self, data, out):
        _rates(data, out, *self.args, self.fns)

    def project_momentum(self, data):
        """u of ``data`` replaced in place (:func:`project_momentum`)."""
        project_momentum(data, *self.args, self.fns)
