r"""Compiled finite-volume kernel of the Couette cell (physics.md §7).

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
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from ..scenes.couette import JJ_FACTOR, Couette

#: rows of the face array filled by the kernel
FACE_ROWS = ("torque", "heating", "heat_flux", "solids_flux", "shear_rate", "friction_work")


@njit(cache=True)
def no_friction(p_f, rate, par):
    return 0.0


@njit(cache=True)
def no_friction_prime(p_f, rate, par):
    return 0.0


@njit(cache=True)
def _logit_extrapolate(nu0, gap0, nu1, gap1, nu_max):
    """Wall fraction and packing gap from logit(nu/nu_max) extrapolated to the wall."""
    z = 1.5 * math.log(nu0 / gap0) - 0.5 * math.log(nu1 / gap1)
    if z > 0.0:
        gap = nu_max * math.exp(-z) / (1.0 + math.exp(-z))
        return nu_max - gap, gap
    return nu_max / (1.0 + math.exp(-z)), nu_max / (1.0 + math.exp(z))


@njit(cache=True)
def packing_gaps(data, nu_max):
    """nu_max - nu: the fourth data row when the caller supplies it (full precision)."""
    if data.shape[0] > 3:
        return data[3]
    return nu_max - data[2]


@njit(cache=True)
def _log_extrapolate(t0, t1):
    return t0 * math.sqrt(t0 / t1)


@njit(cache=True)
def memo_size(cells: int) -> int:
    """Length of the coefficient memo of a grid (see ``coefficient_tables``)."""
    return 8 * (2 * cells + 4)


def geometry(scene: Couette):
    """Cell centres, faces and width of the scene's grid."""
    h = scene.gap / scene.cells
    faces = scene.r_inner + h * np.arange(scene.cells + 1)
    centres = scene.r_inner + h * (np.arange(scene.cells) + 0.5)
    return centres, faces, h


# runtime parameters of a scene, in this order (so sweeps reuse the compiled code)
PARAMS = ("h", "rho", "d", "u_in", "u_out", "cen", "c_m", "p_out",
          "t_in", "spec_in", "loss_in", "t_out", "spec_out", "loss_out", "friction...")


def scene_parameters(scene: Couette) -> np.ndarray:
    """The runtime parameter vector of :data:`PARAMS`."""

    def wall(w):
        return (w.value if w.temperature == "fixed" else 0.0, w.specularity,
                1.0 - w.wall_restitution**2)

    friction = scene.model["frictional_viscosity"].par if scene.model.has_friction else ()
    return np.array([
        scene.gap / scene.cells, scene.density, scene.diameter, scene.wall_speed,
        scene.outer_speed, 1.0 if scene.centrifugal else 0.0, scene.radial_mobility,
        scene.pressure if scene.pressure is not None else 0.0,
        *wall(scene.inner), *wall(scene.outer), *friction,
    ])


def structure(scene: Couette) -> tuple:
    """What the compiled code depends on: the model's closures and the kinds of wall and
    confinement (numbers, including the frictional-viscosity parameters, are runtime data)."""
    flags = tuple(
        (w.slips, w.temperature == "johnson_jackson", w.temperature == "fixed")
        for w in (scene.inner, scene.outer)
    )
    m = scene.model
    muf = m["frictional_viscosity"].closure.func if m.has_friction else None
    return (m.local, muf, scene.pressure is not None, flags)


class Kernel:
    """The compiled kernels of one scene, bound to its grid and parameters.

    ``fluxes(data, faces, walls)`` fills the rows of :data:`FACE_ROWS` on the
    ``cells + 1`` faces and ``walls`` = (slip speed, wall temperature, wall nu,
    wall packing gap) of the inner then outer wall, and returns the cell pressure
    (the compiled function also returns the cells' dissipation coefficient);
    ``rates(data, out)`` is the PDE's right-hand side. ``compiled`` holds the
    numba functions ``(fluxes, rates, momentum_jacobian)``, taking :attr:`args`
    after their own arrays; the last fills the exact derivative of the rate of
    ``u`` with respect to ``u`` (the steady solver's exact block).
    """

    def __init__(self, scene: Couette):
        self.r_c, self.r_f, _ = geometry(scene)
        self.par = scene_parameters(scene)
        self.memo = np.zeros(memo_size(scene.cells))
        self.compiled = _compile(scene)

    @property
    def args(self) -> tuple:
        """The array arguments after ``data, out`` of the compiled functions."""
        return self.r_c, self.r_f, self.par, self.memo

    def fluxes(self, data, faces, walls):
        return self.compiled[0](data, faces, walls, *self.args)[0]

    def rates(self, data, out):
        self.compiled[1](data, out, *self.args)


def make_wall_shear_rate(muf, mufp, friction: bool):
    """``rate(k_jj, s, mu, p_f, kh, muf_par)``: the shear rate of a Johnson-Jackson wall,
    the root of ``tau(rate) + kh rate = k_jj s`` (``kh rate`` is the slip the wall stencil
    adds to ``s``; ``tau`` includes friction), by Newton safeguarded by bisection."""

    @njit
    def wall_shear_rate(k_jj, s, mu, p_f, kh, muf_par):
        guess = k_jj * s / (mu + kh)
        if not friction or p_f == 0.0:
            return guess
        lo, hi = min(0.0, guess), max(0.0, guess)
        x = 0.5 * (lo + hi)
        for _ in range(200):  # the function is monotone in the rate
            mf = muf(p_f, x, muf_par)
            f = (mu + kh + mf) * x - k_jj * s
            if f == 0.0:
                return x
            if f > 0.0:
                hi = x
            else:
                lo = x
            if hi - lo <= 1e-15 * max(abs(lo), abs(hi)):
                break
            df = mu + kh + mf + x * mufp(p_f, x, muf_par)
            step = x - f / df
            x = step if lo <= step <= hi else 0.5 * (lo + hi)
        return x

    return wall_shear_rate


_CACHE: dict[tuple, tuple] = {}


def _compile(scene: Couette) -> tuple:
    key = structure(scene)
    if key not in _CACHE:
        _CACHE[key] = _build(scene)
    return _CACHE[key]


class Ingredients(NamedTuple):
    """What a kernel of a scene is compiled from (the second- and high-order ones)."""

    local: object  # the model's local(nu, gap) closure bundle
    nu_max: float
    muf: object  # frictional viscosity mu_f(p_f, rate, par) and its rate derivative
    mufp: object
    outlet: bool  # pressure confinement
    walls: tuple  # (slips, JJ temperature, fixed temperature) of the inner, outer wall
    wall_shear_rate: object  # make_wall_shear_rate of muf


def ingredients(scene: Couette) -> Ingredients:
    """The closures and flags of ``scene`` that its kernels are built from."""
    model = scene.model
    if model.has_friction:
        ch = model["frictional_viscosity"]
        muf, mufp = ch.closure.func, ch.closure.deriv
    else:
        muf, mufp = no_friction, no_friction_prime
    return Ingredients(model.local, model.nu_max, muf, mufp,
                       scene.pressure is not None, structure(scene)[3],
                       make_wall_shear_rate(muf, mufp, model.has_friction))


@njit(cache=True)
def flux_parameters(par):
    """The scalars of :data:`PARAMS` the flux functions read, and the friction parameters:
    ``(h, rho, d, u_in, u_out, cen, c_m, p_out, muf_par)``."""
    return par[0], par[1], par[2], par[3], par[4], par[5], par[6], par[7], par[14:]


@njit(cache=True)
def store_coefficients(m, row, nu, gap, c):
    """Row ``row`` of a coefficient memo: nu, gap and the six coefficients ``c`` of
    ``local``."""
    m[row, 0], m[row, 1] = nu, gap
    for j in range(6):
        m[row, 2 + j] = c[j]


@njit(cache=True)
def memo_holds(m, nu, gap) -> bool:
    """Whether the coefficient memo ``m`` (row 0: valid flag; rows 1..n: the cells' nu and
    gap first) was filled for these cells."""
    if m[0, 0] != 1.0:
        return False
    for i in range(nu.size):  # noqa: SIM110 (a loop numba compiles, no generator)
        if m[1 + i, 0] != nu[i] or m[1 + i, 1] != gap[i]:
            return False
    return True


def _build(scene: Couette):
    local, nu_max, muf, mufp, outlet, walls, wall_shear_rate = ingredients(scene)
    (slip_i, jjt_i, fix_i), (slip_o, jjt_o, fix_o) = walls

    @njit
    def coefficient_tables(nu, gap, memo):
        """``local`` at the cells, faces and walls: rows (nu, gap, g0, F_p, F_mu, F_kappa,
        F_gamma, p_f) of cells ``1..n``, faces ``n+1..2n+1`` and walls ``2n+2, 2n+3``
        (wall nu and gap extrapolated); kept in ``memo`` and reused while nu and the
        packing gap are unchanged (the finite-difference columns of u and T)."""
        n = nu.size
        if memo.size != memo_size(n):
            memo = np.zeros(memo_size(n))
        m = memo.reshape((2 * n + 4, 8))
        if memo_holds(m, nu, gap):
            return m
        for row in range(1, 2 * n + 4):
            if row <= n:
                a, b = nu[row - 1], gap[row - 1]
            elif row <= 2 * n + 1:
                k = row - n - 1
                if k == 0 or k == n:
                    continue
                a, b = 0.5 * (nu[k - 1] + nu[k]), 0.5 * (gap[k - 1] + gap[k])
            else:
                i0, i1 = (0, 1) if row == 2 * n + 2 else (n - 1, n - 2)
                a, b = _logit_extrapolate(nu[i0], gap[i0], nu[i1], gap[i1], nu_max)
            store_coefficients(m, row, a, b, local(a, b))
        m[0, 0] = 1.0
        return m

    @njit
    def fluxes(data, faces, walls, r_c, r_f, par, memo):
        h, rho, d, u_in, u_out, cen, c_m, p_out, muf_par = flux_parameters(par)
        u, T, nu = data[0], data[1], data[2]
        gap = packing_gaps(data, nu_max)
        n = u.size
        G, W, Q, J, gam, fw = faces[0], faces[1], faces[2], faces[3], faces[4], faces[5]
        tab = coefficient_tables(nu, gap, memo)
        p = np.empty(n)
        dissipation = np.empty(n)  # F_gamma of the cells
        for i in range(n):
            c = tab[1 + i, 2:]
            p[i] = rho * T[i] * c[1] + c[5]
            dissipation[i] = c[4]
        for k in range(1, n):
            nf = 0.5 * (nu[k - 1] + nu[k])
            tf = 0.5 * (T[k - 1] + T[k])
            c = tab[1 + n + k, 2:]
            rate = r_f[k] * (u[k] / r_c[k] - u[k - 1] / r_c[k - 1]) / h
            mu = rho * d * math.sqrt(tf) * c[2]
            tau_f = muf(c[5], rate, muf_par) * rate
            G[k] = r_f[k] ** 2 * (mu * rate + tau_f)
            W[k] = mu * rate * rate
            fw[k] = tau_f * rate
            gam[k] = rate
            Q[k] = r_f[k] * rho * d * math.sqrt(tf) * c[3] * (T[k] - T[k - 1]) / h
            uf = 0.5 * (u[k - 1] + u[k])
            mob = c_m * d / math.sqrt(rho * 0.5 * (p[k - 1] + p[k]))
            J[k] = -r_f[k] * nf * mob * ((p[k] - p[k - 1]) / h - cen * rho * nf * uf * uf / r_f[k])
        # the two walls: side 0 inner (face 0, cell 0), side 1 outer (face n, cell n-1)
        for side in range(2):
            if side == 0:
                k, i0, i1, sgn = 0, 0, 1, -1.0
                slip, jjt, fix = slip_i, jjt_i, fix_i
                tv, spec, loss = par[8], par[9], par[10]
                s = r_f[0] * u[0] / r_c[0] - u_in
            else:
                k, i0, i1, sgn = n, n - 1, n - 2, 1.0
                slip, jjt, fix = slip_o, jjt_o, fix_o
                tv, spec, loss = par[11], par[12], par[13]
                s = u_out - r_f[n] * u[n - 1] / r_c[n - 1]
            row = tab[2 * n + 2 + side]
            nw, gw, c = row[0], row[1], row[2:]
            tw = tv if fix else _log_extrapolate(T[i0], T[i1])
            mu = rho * d * math.sqrt(tw) * c[2]
            k_jj = JJ_FACTOR * spec * rho * nw * c[0] * math.sqrt(tw) / (6.0 * nu_max)
            rate = wall_shear_rate(k_jj, s, mu, c[5], 0.5 * k_jj * h, muf_par) if slip \
                else 2.0 * s / h
            u_slip = abs(s - 0.5 * h * rate) if slip else 0.0
            tau_f = muf(c[5], rate, muf_par) * rate
            G[k] = r_f[k] ** 2 * (mu * rate + tau_f)
            W[k] = mu * rate * rate
            fw[k] = tau_f * rate
            gam[k] = rate
            if fix:
                kappa = rho * d * math.sqrt(tv) * c[3]
                Q[k] = r_f[k] * kappa * 2.0 * (T[i0] - tv) / h * (-sgn)
            elif jjt:
                q_in = k_jj * u_slip * u_slip - JJ_FACTOR * loss * rho * nw * c[0] * tw**1.5 / (
                    4.0 * nu_max
                )
                Q[k] = sgn * r_f[k] * q_in
            else:
                Q[k] = 0.0
            J[k] = 0.0
            walls[4 * side] = u_slip
            walls[4 * side + 1] = tw
            walls[4 * side + 2] = nw
            walls[4 * side + 3] = gw
        if outlet:
            i = n - 1
            mob = c_m * d / math.sqrt(rho * 0.5 * (p[i] + p_out))
            J[n] = -r_f[n] * nu[i] * mob * (
                2.0 * (p_out - p[i]) / h - cen * rho * nu[i] * u[i] * u[i] / r_c[i]
            )
        return p, dissipation

    @njit
    def stress_slope(mu, p_f, rate, muf_par):
        """d tau / d shear rate at a face."""
        return mu + muf(p_f, rate, muf_par) + rate * mufp(p_f, rate, muf_par)

    @njit
    def momentum_jacobian(data, lower, diag, upper, r_c, r_f, par, memo):
        h, rho, d = par[0], par[1], par[2]
        muf_par = par[14:]
        u, T, nu = data[0], data[1], data[2]
        gap = packing_gaps(data, nu_max)
        n = u.size
        dg_hi = np.zeros(n + 1)  # d G_k / d u_k      (cell above face k)
        dg_lo = np.zeros(n + 1)  # d G_k / d u_{k-1}  (cell below face k)
        for k in range(1, n):
            c = local(0.5 * (nu[k - 1] + nu[k]), 0.5 * (gap[k - 1] + gap[k]))
            tf = 0.5 * (T[k - 1] + T[k])
            rate = r_f[k] * (u[k] / r_c[k] - u[k - 1] / r_c[k - 1]) / h
            slope = stress_slope(rho * d * math.sqrt(tf) * c[2], c[5], rate, muf_par)
            dg_hi[k] = r_f[k] ** 3 * slope / (r_c[k] * h)
            dg_lo[k] = -(r_f[k] ** 3) * slope / (r_c[k - 1] * h)
        faces = np.empty((6, n + 1))
        walls = np.empty(8)
        fluxes(data, faces, walls, r_c, r_f, par, memo)
        for side in range(2):
            k, i0 = (0, 0) if side == 0 else (n, n - 1)
            slip = slip_i if side == 0 else slip_o
            spec = par[9] if side == 0 else par[12]
            tw, nw, gw = walls[4 * side + 1], walls[4 * side + 2], walls[4 * side + 3]
            c = local(nw, gw)
            rate = faces[4, k]
            slope = stress_slope(rho * d * math.sqrt(tw) * c[2], c[5], rate, muf_par)
            ds_du = r_f[k] / r_c[i0] * (1.0 if side == 0 else -1.0)
            if slip:
                k_jj = JJ_FACTOR * spec * rho * nw * c[0] * math.sqrt(tw) / (6.0 * nu_max)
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

    @njit
    def rates(data, out, r_c, r_f, par, memo):
        h, rho, d = par[0], par[1], par[2]
        n = data.shape[1]
        faces = np.empty((6, n + 1))
        walls = np.empty(8)
        dissipation = fluxes(data, faces, walls, r_c, r_f, par, memo)[1]
        T, nu = data[1], data[2]
        for i in range(n):
            heat = 0.5 * (faces[1, i] * r_f[i] + faces[1, i + 1] * r_f[i + 1]) / r_c[i]
            loss = rho * T[i] ** 1.5 * dissipation[i] / d
            out[0, i] = (faces[0, i + 1] - faces[0, i]) / (r_c[i] ** 2 * h * rho * nu[i])
            out[1, i] = ((faces[2, i + 1] - faces[2, i]) / (r_c[i] * h) + heat - loss) / (
                1.5 * rho * nu[i]
            )
            out[2, i] = -(faces[3, i + 1] - faces[3, i]) / (r_c[i] * h)

    return fluxes, rates, momentum_jacobian
