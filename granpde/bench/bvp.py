r"""The Couette cell as a boundary-value problem for :func:`scipy.integrate.solve_bvp`.

The steady equations of the Couette cell (:ref:`physics-couette`) as first-order
ODEs in :math:`r`, with
the same closures as the finite-volume kernel (the model's compiled
``local(nu)`` bundle, i.e. :meth:`Model.coefficients`, and its frictional
viscosity):

.. math::

    u' = u/r + \dot\gamma,\quad
    T' = Q/(r\kappa),\quad
    Q' = r\,(\gamma(\nu,T) - \mu_{kc}\dot\gamma^2),\quad
    p' = c\,\rho_s\nu u^2/r,\quad
    m' = \nu r,

with the unknown constant torque :math:`G = r^2\tau` as a parameter; at each
point :math:`\nu` solves :math:`p = \rho_s T F_p(\nu) + p_f(\nu)` and
:math:`\dot\gamma` solves :math:`(\mu_{kc} + \mu_f(p_f, \dot\gamma))\dot\gamma
= G/r^2`. :math:`Q = r\kappa T'` is the heat flux of the kernel (so the
unknowns are u, T, T' in the form Q, p, and m = the inventory integral). The
boundary conditions are those of the scene: no slip or Johnson-Jackson slip
(:math:`G/R^2 = k_{JJ}\,u_{sl}`), adiabatic, fixed or Johnson-Jackson
temperature, and the inventory :math:`m(R_o) = \bar\nu(R_o^2-R_i^2)/2` (fill)
or :math:`p(R_o) = p_{out}` (pressure; no ``m`` equation). The unknowns are
made dimensionless (``u/V``, ``log(T/T_0)``, ``Q/Q_0``, ``p/p_0``, ``m/m_0``,
``G/G_0``) on :math:`x = (r - R_i)/W`.

The initial guess is the one granpde's steady solver starts from
(:meth:`CouettePDE.initial_state`, ``"uniform"``), so both methods get the same
information.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
from numba import njit
from scipy.integrate import solve_bvp

from .. import core
from ..pdes.couette import CouettePDE
from ..scenes.couette import Couette


@njit(cache=True)
def _closures(model, fns, rho, d, temp, p, g_r2, out):
    """Per point: nu from p, then coefficients and the shear rate from G/r^2 (the core's
    :func:`~granpde.core.fraction_at_pressure` and
    :func:`~granpde.core.shear_rate_at_stress`).

    ``out`` rows: nu, mu_kc, kappa, dissipation, shear rate, g0, p_f.
    """
    for i in range(temp.size):
        t = temp[i]
        nu, gap = core.fraction_at_pressure(model, fns, rho, t, p[i])
        c = core.local(model, fns, nu, gap)
        mu = rho * d * math.sqrt(t) * c[2]
        out[0, i] = nu
        out[1, i] = mu
        out[2, i] = rho * d * math.sqrt(t) * c[3]
        out[3, i] = rho * t**1.5 * c[4] / d
        out[4, i] = core.shear_rate_at_stress(g_r2[i], mu, c[5], 0.0, model, fns)
        out[5, i] = c[0]
        out[6, i] = c[5]


@dataclass
class BVPResult:
    """Outcome of one :func:`solve_couette_bvp` call."""

    success: bool
    status: int
    message: str
    tol: float
    seconds: float
    nodes: int
    tau_inner: float = float("nan")
    solution: object = field(default=None, repr=False)
    scales: dict = field(default_factory=dict, repr=False)

    def profiles(self, r: np.ndarray) -> dict[str, np.ndarray]:
        """u [m/s] and T [m^2/s^2] at radii ``r`` (from the collocation solution)."""
        s = self.scales
        x = (np.asarray(r) - s["r_inner"]) / s["gap"]
        y = self.solution.sol(x)
        return {"u_theta": y[0] * s["V"], "temperature": s["T0"] * np.exp(y[1])}


class CouetteBVP:
    """The ODE system, boundary conditions and scales of one scene."""

    def __init__(self, scene: Couette):
        self.scene = s = scene
        m = s.model
        self.fill = s.fill is not None
        self.pde = CouettePDE(s.with_(cells=64))
        guess = self.pde.initial_state("uniform")
        temp0 = float(np.mean(guess.data[1]))
        nu0 = float(np.mean(guess.data[2]))
        c0 = {k: float(v) for k, v in m.coefficients(nu0).items()}
        self.V = s.speed_scale
        self.W = s.gap
        self.T0 = temp0
        self.p0 = s.density * temp0 * c0["F_p"] + c0["p_f"]
        mu0 = s.density * s.diameter * math.sqrt(temp0) * c0["F_mu"]
        kappa0 = s.density * s.diameter * math.sqrt(temp0) * c0["F_kappa"]
        self.Q0 = s.r_inner * kappa0 * temp0 / s.gap
        self.G0 = s.r_inner**2 * mu0 * self.V / s.gap
        self.m0 = (s.fill if self.fill else nu0) * 0.5 * (s.r_outer**2 - s.r_inner**2)
        self.mu0 = mu0
        self._out = np.empty((7, 1))

    # closures ---------------------------------------------------------------------
    def closures(self, temp, p, g_r2) -> np.ndarray:
        n = temp.size
        if self._out.shape[1] != n:
            self._out = np.empty((7, n))
        s = self.scene
        _closures(*s.model.runtime, s.density, s.diameter, np.ascontiguousarray(temp, dtype=float),
                  np.ascontiguousarray(p, dtype=float),
                  np.ascontiguousarray(g_r2, dtype=float), self._out)
        return self._out.copy()

    def radius(self, x):
        return self.scene.r_inner + self.W * x

    # ODE ----------------------------------------------------------------------------
    def fun(self, x, y, par):
        s = self.scene
        r = self.radius(x)
        u = y[0] * self.V
        temp = self.T0 * np.exp(y[1])
        q = y[2] * self.Q0
        p = y[3] * self.p0
        g = par[0] * self.G0
        c = self.closures(temp, p, g / r**2)
        nu, mu, kappa, diss, rate = c[0], c[1], c[2], c[3], c[4]
        cen = 1.0 if s.centrifugal else 0.0
        dy = [
            self.W * (u / r + rate) / self.V,
            self.W * q / (r * kappa * temp),
            self.W * r * (diss - mu * rate**2) / self.Q0,
            self.W * cen * s.density * nu * u**2 / (r * self.p0),
        ]
        if self.fill:
            dy.append(self.W * nu * r / self.m0)
        return np.vstack(dy)

    def _wall(self, wall, side, ya, g):
        """Momentum and energy residuals of one wall (``ya``: the unknowns there)."""
        s = self.scene
        r_w = s.r_inner if side == "inner" else s.r_outer
        u_w = s.wall_speed if side == "inner" else s.outer_speed
        u = ya[0] * self.V
        temp = self.T0 * math.exp(ya[1])
        q = ya[2] * self.Q0
        p = ya[3] * self.p0
        c = self.closures(np.array([temp]), np.array([p]), np.array([g / r_w**2]))
        nu, g0 = c[0, 0], c[5, 0]
        slip = u - u_w if side == "inner" else u_w - u  # signed, as the kernel's s
        nu_max = s.model.nu_max
        k_jj = core.jj_slip_coefficient(wall.specularity, s.density, nu, g0, math.sqrt(temp),
                                        nu_max)
        if wall.slips:
            mom = (g / r_w**2 - k_jj * slip) / (self.G0 / s.r_inner**2)
        else:
            mom = slip / self.V
        if wall.temperature == "adiabatic":
            energy = q / self.Q0
        elif wall.temperature == "fixed":
            energy = math.log(temp / wall.value)
        else:
            q_in = core.jj_heat_flux(wall.specularity, 1.0 - wall.wall_restitution**2,
                                     s.density, nu, g0, temp, nu_max,
                                     slip if wall.slips else 0.0)
            sgn = -1.0 if side == "inner" else 1.0
            energy = (q - sgn * r_w * q_in) / self.Q0
        return mom, energy

    def bc(self, ya, yb, par):
        s = self.scene
        g = par[0] * self.G0
        mi, ei = self._wall(s.inner, "inner", ya, g)
        mo, eo = self._wall(s.outer, "outer", yb, g)
        out = [mi, mo, ei, eo]
        if self.fill:
            out += [ya[4], yb[4] - 1.0]
        else:
            out.append(yb[3] - s.pressure / self.p0)
        return np.array(out)

    # initial guess -------------------------------------------------------------------
    def guess_from(self, sol, nodes: int | None = None):
        """Initial guess from a finite-volume :class:`CouetteSolution` (a warm start)."""
        s = self.scene
        n = nodes or sol.scene.cells + 2
        x = np.linspace(0.0, 1.0, n)
        r = self.radius(x)
        xc = (sol.r - s.r_inner) / self.W
        rf = sol.pde.r_faces
        ny = 5 if self.fill else 4
        y = np.zeros((ny, n))
        y[0] = np.interp(x, xc, sol.u_theta, left=s.wall_speed, right=s.outer_speed) / self.V
        y[1] = np.log(np.interp(x, xc, sol.temperature) / self.T0)
        y[2] = np.interp(r, rf, sol.faces["heat_flux"]) / self.Q0
        y[3] = np.interp(x, xc, sol.pressure) / self.p0
        if self.fill:
            nu = np.interp(x, xc, sol.nu)
            m = np.concatenate([[0.0], np.cumsum(0.5 * (nu[1:] * r[1:] + nu[:-1] * r[:-1])
                                                 * np.diff(r))])
            y[4] = m / m[-1]
        g = float(np.mean(sol.faces["torque"]))
        return x, y, np.array([g / self.G0])

    def guess(self, nodes: int):
        s = self.scene
        x = np.linspace(0.0, 1.0, nodes)
        r = self.radius(x)
        r_i, r_o = s.r_inner, s.r_outer
        om_i, om_o = s.wall_speed / r_i, s.outer_speed / r_o
        a = (om_o * r_o**2 - om_i * r_i**2) / (r_o**2 - r_i**2)
        b = (om_i - om_o) * r_i**2 * r_o**2 / (r_o**2 - r_i**2)
        u = a * r + b / r
        g = -2.0 * self.mu0 * b
        ny = 5 if self.fill else 4
        y = np.zeros((ny, nodes))
        y[0] = u / self.V
        y[1] = 0.0
        y[2] = 0.0
        y[3] = 1.0
        if self.fill:
            y[4] = (r**2 - r_i**2) / (r_o**2 - r_i**2)
        return x, y, np.array([g / self.G0])


def solve_couette_bvp(scene: Couette, tol: float = 1e-6, *, nodes: int = 64,
                      max_nodes: int = 100_000, initial=None, verbose: int = 0) -> BVPResult:
    """Solve a Couette scene with :func:`scipy.integrate.solve_bvp`.

    Args:
        scene: the scene (its ``cells`` are ignored: solve_bvp refines its own mesh).
        tol: solve_bvp's relative collocation tolerance.
        nodes: initial mesh size.
        max_nodes: solve_bvp's node limit (status 1 when reached).
        initial: a :class:`CouetteSolution` of the same scene to start from (its
            profiles on ``cells + 2`` nodes); default the steady solver's own
            ``"uniform"`` first guess on ``nodes`` nodes.

    Failures (status != 0, or a non-finite result) are returned, not raised.
    """
    prob = CouetteBVP(scene)
    x, y, par = prob.guess(nodes) if initial is None else prob.guess_from(initial)
    prob.fun(x, y, par)  # compile the closure kernel outside the timing
    start = time.perf_counter()
    try:
        with np.errstate(all="ignore"):
            sol = solve_bvp(prob.fun, prob.bc, x, y, p=par, tol=tol, max_nodes=max_nodes,
                            verbose=verbose)
    except ZeroDivisionError as err:
        msg = (f"the Newton iterate left the closures' domain (T overflow or nu on the "
               f"pole; ZeroDivisionError: {err})")
        return BVPResult(False, -1, msg, tol, time.perf_counter() - start, 0)
    except (ValueError, FloatingPointError, OverflowError, np.linalg.LinAlgError) as err:
        return BVPResult(False, -1, f"{type(err).__name__}: {err}", tol,
                         time.perf_counter() - start, 0)
    seconds = time.perf_counter() - start
    tau = abs(float(sol.p[0]) * prob.G0) / scene.r_inner**2
    ok = bool(sol.status == 0 and np.isfinite(tau) and np.all(np.isfinite(sol.y)))
    scales = {"r_inner": scene.r_inner, "gap": prob.W, "V": prob.V, "T0": prob.T0}
    return BVPResult(ok, int(sol.status), str(sol.message), tol, seconds, int(sol.x.size),
                     tau, sol, scales)
