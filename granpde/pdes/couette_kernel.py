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
construction.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..scenes.couette import Couette

_JJ = math.pi * math.sqrt(3.0)

#: rows of the face array filled by the kernel
FACE_ROWS = ("torque", "heating", "heat_flux", "solids_flux", "shear_rate", "friction_work")


@njit(cache=True)
def _no_friction(p_f, rate, par):
    return 0.0


@njit(cache=True)
def _no_friction_prime(p_f, rate, par):
    return 0.0


@njit(cache=True)
def _logit_extrapolate(nu0, nu1, nu_max):
    z0 = math.log(nu0 / (nu_max - nu0))
    z1 = math.log(nu1 / (nu_max - nu1))
    return nu_max / (1.0 + math.exp(-(1.5 * z0 - 0.5 * z1)))


@njit(cache=True)
def _log_extrapolate(t0, t1):
    return t0 * math.sqrt(t0 / t1)


def geometry(scene: Couette):
    """Cell centres, faces and width of the scene's grid."""
    h = scene.gap / scene.cells
    faces = scene.r_inner + h * np.arange(scene.cells + 1)
    centres = scene.r_inner + h * (np.arange(scene.cells) + 0.5)
    return centres, faces, h


def make_kernel(scene: Couette):
    """Compile ``fluxes(data, faces, walls)`` and ``rates(data, out)`` for ``scene``.

    ``faces`` has the rows of :data:`FACE_ROWS` on the ``cells + 1`` faces;
    ``walls`` holds (slip speed, wall temperature, wall nu) of the inner and
    outer wall.
    """
    model = scene.model
    local = model.local
    rho, d, nu_max = scene.density, scene.diameter, model.nu_max
    n = scene.cells
    r_c, r_f, h = geometry(scene)
    friction = model.has_friction
    if friction:
        ch = model["frictional_viscosity"]
        muf, mufp, muf_par = ch.closure.func, ch.closure.deriv, ch.array
    else:
        muf, mufp, muf_par = _no_friction, _no_friction_prime, np.zeros(0)
    u_in, u_out = scene.wall_speed, scene.outer_speed
    cen = 1.0 if scene.centrifugal else 0.0
    c_m = scene.radial_mobility
    p_out = scene.pressure if scene.pressure is not None else 0.0
    outlet = scene.pressure is not None

    def wall_params(wall):
        fixed = wall.temperature == "fixed"
        return (
            wall.slips,
            wall.temperature == "johnson_jackson",
            fixed,
            wall.value if fixed else 0.0,
            wall.specularity,
            1.0 - wall.wall_restitution**2,
        )

    slip_i, jjt_i, fix_i, tv_i, spec_i, loss_i = wall_params(scene.inner)
    slip_o, jjt_o, fix_o, tv_o, spec_o, loss_o = wall_params(scene.outer)

    @njit
    def wall_shear_rate(slip, k_jj, s, mu, p_f):
        """Solve tau(rate) + k_jj h/2 rate = k_jj s (no slip: rate = 2 s / h)."""
        if not slip:
            return 2.0 * s / h
        kh = 0.5 * k_jj * h
        guess = k_jj * s / (mu + kh)
        if not friction or p_f == 0.0:
            return guess
        lo, hi = min(0.0, guess), max(0.0, guess)
        x = 0.5 * (lo + hi)
        for _ in range(200):
            mf = muf(p_f, x, muf_par)
            f = (mu + kh + mf) * x - k_jj * s
            if f > 0.0:
                hi = x
            else:
                lo = x
            df = mu + kh + mf + x * mufp(p_f, x, muf_par)
            step = x - f / df
            x = step if lo < step < hi else 0.5 * (lo + hi)
            if hi - lo <= 1e-15 * max(abs(lo), abs(hi)) or f == 0.0:
                break
        return x

    @njit
    def fluxes(data, faces, walls):
        u, T, nu = data[0], data[1], data[2]
        G, W, Q, J, gam, fw = faces[0], faces[1], faces[2], faces[3], faces[4], faces[5]
        p = np.empty(n)
        for i in range(n):
            c = local(nu[i])
            p[i] = rho * T[i] * c[1] + c[5]
        for k in range(1, n):
            nf = 0.5 * (nu[k - 1] + nu[k])
            tf = 0.5 * (T[k - 1] + T[k])
            c = local(nf)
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
                slip, jjt, fix, tv, spec, loss = slip_i, jjt_i, fix_i, tv_i, spec_i, loss_i
                s = r_f[0] * u[0] / r_c[0] - u_in
            else:
                k, i0, i1, sgn = n, n - 1, n - 2, 1.0
                slip, jjt, fix, tv, spec, loss = slip_o, jjt_o, fix_o, tv_o, spec_o, loss_o
                s = u_out - r_f[n] * u[n - 1] / r_c[n - 1]
            nw = _logit_extrapolate(nu[i0], nu[i1], nu_max)
            tw = tv if fix else _log_extrapolate(T[i0], T[i1])
            c = local(nw)
            mu = rho * d * math.sqrt(tw) * c[2]
            k_jj = _JJ * spec * rho * nw * c[0] * math.sqrt(tw) / (6.0 * nu_max)
            rate = wall_shear_rate(slip, k_jj, s, mu, c[5])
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
                q_in = k_jj * u_slip * u_slip - _JJ * loss * rho * nw * c[0] * tw**1.5 / (
                    4.0 * nu_max
                )
                Q[k] = sgn * r_f[k] * q_in
            else:
                Q[k] = 0.0
            J[k] = 0.0
            walls[3 * side] = u_slip
            walls[3 * side + 1] = tw
            walls[3 * side + 2] = nw
        if outlet:
            i = n - 1
            uf = u[i]
            mob = c_m * d / math.sqrt(rho * 0.5 * (p[i] + p_out))
            J[n] = -r_f[n] * nu[i] * mob * (
                2.0 * (p_out - p[i]) / h - cen * rho * nu[i] * uf * uf / r_c[i]
            )
        return p

    @njit
    def rates(data, out):
        faces = np.empty((6, n + 1))
        walls = np.empty(6)
        fluxes(data, faces, walls)
        T, nu = data[1], data[2]
        for i in range(n):
            c = local(nu[i])
            heat = 0.5 * (faces[1, i] * r_f[i] + faces[1, i + 1] * r_f[i + 1]) / r_c[i]
            loss = rho * T[i] ** 1.5 * c[4] / d
            out[0, i] = (faces[0, i + 1] - faces[0, i]) / (r_c[i] ** 2 * h * rho * nu[i])
            out[1, i] = ((faces[2, i + 1] - faces[2, i]) / (r_c[i] * h) + heat - loss) / (
                1.5 * rho * nu[i]
            )
            out[2, i] = -(faces[3, i + 1] - faces[3, i]) / (r_c[i] * h)

    return fluxes, rates
