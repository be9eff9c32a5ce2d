r"""Steady Couette flow of a local mu(I) rheology, for any rheology the model holds.

With no centrifugal term the pressure p is uniform and the torque balance
gives :math:`\tau = \tau_i R_i^2/r^2`, so :math:`\mu(r) = m R_i^2/r^2` with
:math:`m = \tau_i/p`. The material flows where :math:`\mu > \mu_s = \mu(I=0)`,
at the inertial number :math:`I(\mu)` that inverts the rheology, with
:math:`r\,d\omega/dr = -I\sqrt{p/\rho_s}/d`; with :math:`dr/r = -d\mu/(2\mu)`

.. math::

    \omega(r) = \omega_o + \frac{\sqrt{p/\rho_s}}{d}\int_{\mu_*}^{\mu(r)}
    \frac{I(\mu')}{2\mu'}\,d\mu', \qquad \mu_* = \max(\mu(R_o), \mu_s),

evaluated by Gauss-Legendre quadrature between the cells' stress ratios, the
inversion by a bracketed Newton iteration on the model's own rheology (a
user's closure included). The relative rotation of the walls fixes ``m``; a
fill fixes ``p`` through the dilatancy law :math:`\nu = \nu_{max} - aI`. The
cell rotating the other way is the mirror image (the profile's sign flips).

A static zone (:math:`\mu \le \mu_s`, I = 0) reports the dilatancy law's
:math:`\nu = \nu_{max}` there: the mu(I) solution's fraction lies in
:math:`(0, \nu_{max}]`, unlike the kinetic models' open interval.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
from numba import njit
from scipy.optimize import brentq

from .. import core
from ..scenes.couette import Couette

#: Gauss-Legendre points per interval between consecutive cells' stress ratios
GAUSS_POINTS = 12
#: relative accuracy of the stress ratio and the pressure roots
ROOT_RTOL = 1e-14


class MuICouetteError(ValueError):
    """The mu(I) cell has no steady state for these parameters; ``reason`` classifies the
    failure as :attr:`granpde.solvers.steady.SteadyStateError.reason` does."""

    def __init__(self, message: str, reason: str = "no_steady_state"):
        super().__init__(message)
        self.reason = reason


@dataclass(frozen=True)
class MuIProfile:
    """Cell-centre profiles of the steady mu(I) Couette solution (SI units)."""

    r: np.ndarray
    u_theta: np.ndarray
    nu: np.ndarray
    pressure: float
    shear_rate: np.ndarray
    inertial_number: np.ndarray
    stress_ratio_inner: float
    seconds: float


@njit(cache=True)
def inertial_numbers(model, fns, mus, out):
    """I with mu(I) = mus[k] (0 where mus[k] <= mu(0), NaN above the rheology's
    supremum), by Newton safeguarded by a bracket in I."""
    mu_s = core.mu_of_inertial(model, fns, 0.0)[0]
    for k in range(mus.size):
        target = mus[k]
        if target <= mu_s:
            out[k] = 0.0
            continue
        lo, hi = 0.0, 1.0
        while core.mu_of_inertial(model, fns, hi)[0] <= target and hi < 1e300:
            lo, hi = hi, 10.0 * hi
        if hi >= 1e300:
            out[k] = math.nan
            continue
        x = 0.5 * (lo + hi)
        for _ in range(200):
            value, slope = core.mu_of_inertial(model, fns, x)
            x, lo, hi, done = core.bracketed_newton(x, value - target, slope, lo, hi, False)
            if done:
                break
        out[k] = x


class _Cell:
    """The scene's rheology, radii and the quadrature of the angular velocity."""

    def __init__(self, scene: Couette):
        self.scene = scene
        self.model, self.fns = scene.model.runtime
        h = scene.gap / scene.cells
        self.r = scene.r_inner + h * (np.arange(scene.cells) + 0.5)
        self.mu_s = self.mu_of(0.0)
        self.turn = scene.wall_speed / scene.r_inner - scene.outer_speed / scene.r_outer
        self.nodes, self.weights = np.polynomial.legendre.leggauss(GAUSS_POINTS)

    def mu_of(self, inertial: float) -> float:
        return float(core.mu_of_inertial(self.model, self.fns, inertial)[0])

    def inertial(self, mus: np.ndarray) -> np.ndarray:
        out = np.empty(mus.size)
        inertial_numbers(self.model, self.fns, np.ascontiguousarray(mus, dtype=float), out)
        return out

    def sup(self) -> float:
        """The rheology's supremum of mu: mu(I -> inf) where it levels off (still rising
        by less than 1e-6 of its range between I = 1e6 and 1e12), else inf."""
        far, farther = self.mu_of(1e6), self.mu_of(1e12)
        levels_off = farther - far <= 1e-6 * (far - self.mu_s)
        return farther if levels_off and math.isfinite(farther) else math.inf

    def rotation(self, m: float, r: np.ndarray) -> np.ndarray:
        """(omega(r) - omega_o) d / sqrt(p / rho_s) for the wall stress ratio ``m``: the
        cumulative integral of I(mu)/(2 mu) from mu_* up to mu(r)."""
        s = self.scene
        star = max(m * s.r_inner**2 / s.r_outer**2, self.mu_s)
        mus = np.maximum(m * s.r_inner**2 / r**2, star)
        edges = np.concatenate([[star], mus[::-1]])  # increasing towards the inner wall
        half = 0.5 * np.diff(edges)
        mid = 0.5 * (edges[1:] + edges[:-1])
        points = mid[:, None] + half[:, None] * self.nodes[None, :]
        values = self.inertial(points.ravel()).reshape(points.shape) / (2.0 * points)
        parts = half * (values @ self.weights)
        return np.cumsum(parts)[::-1]

    def stress_ratio(self, p: float) -> float:
        """m = tau_i / p that turns the inner wall against the outer one at the scene's
        relative rotation."""
        s = self.scene
        scale = math.sqrt(p / s.density) / s.diameter
        target = abs(self.turn) / scale
        inner = np.array([s.r_inner])

        def mismatch(m):
            return self.rotation(m, inner)[0] - target

        lo, top = self.mu_s * (1.0 + 1e-12), self.sup()
        hi = top * (1.0 - 1e-15) if math.isfinite(top) else 2.0 * lo
        while not math.isfinite(top) and mismatch(hi) < 0.0 and hi < 1e300:
            hi *= 2.0
        bad = mismatch(hi)
        if not bad >= 0.0:
            msg = (f"the mu(I) cell cannot turn its walls against each other at "
                   f"{abs(self.turn):g} rad/s at pressure {p:g} Pa: the stress ratio would "
                   f"exceed the rheology's largest, {top:g}")
            raise MuICouetteError(msg)
        return brentq(mismatch, lo, hi, xtol=1e-300, rtol=ROOT_RTOL)

    def fractions(self, p: float) -> tuple[float, np.ndarray, np.ndarray]:
        """(m, I, nu) at the cell centres for pressure ``p``."""
        m = self.stress_ratio(p)
        inertial = self.inertial(m * self.scene.r_inner**2 / self.r**2)
        return m, inertial, self.scene.model.nu_max - self.scene.model.dilatancy * inertial


def _pressure_for_fill(cell: _Cell) -> float:
    """The pressure whose steady state holds the scene's mean fill. The mean fill rises
    with p (a higher pressure slows the inertial numbers) from -inf, where the walls'
    turn needs the largest stress ratio, to nu_max."""
    s = cell.scene
    w = cell.r / cell.r.sum()

    def reachable(log_p):
        try:
            cell.stress_ratio(math.exp(log_p))
        except MuICouetteError:
            return False
        return True

    lo, hi = math.log(1e-12), math.log(1e12)
    if not reachable(hi):
        msg = f"no mu(I) steady state at fill {s.fill:g}: even 1e12 Pa cannot turn the walls"
        raise MuICouetteError(msg)
    if not reachable(lo):  # the lowest pressure at which the walls can turn
        a, b = lo, hi
        for _ in range(200):
            mid = 0.5 * (a + b)
            a, b = (a, mid) if reachable(mid) else (mid, b)
            if b - a < 1e-13:
                break
        lo = b

    def excess(log_p):
        return float(w @ cell.fractions(math.exp(log_p))[2]) - s.fill

    if excess(hi) < 0.0:
        msg = (f"no mu(I) steady state at fill {s.fill:g}: the dilatancy law "
               f"nu = nu_max - {s.model.dilatancy:g} I cannot reach it")
        raise MuICouetteError(msg)
    if excess(lo) > 0.0:
        msg = (f"no mu(I) steady state at fill {s.fill:g}: the lowest pressure that turns "
               f"the walls, {math.exp(lo):.3g} Pa, packs the cell more densely (mu(I) "
               "describes dense flows; this fill is looser than its loosest state here)")
        raise MuICouetteError(msg, "outside_validity")
    return math.exp(brentq(excess, lo, hi, xtol=1e-14, rtol=ROOT_RTOL))


def solve_mu_i_couette(scene: Couette) -> MuIProfile:
    """The steady state of a mu(I) Couette scene (no-slip walls, no centrifugal term),
    for the rheology the model holds."""
    if scene.model.family != "mu_i":
        msg = f"solve_mu_i_couette needs a mu_i model, not {scene.model.family!r}"
        raise ValueError(msg)
    start = time.perf_counter()
    cell = _Cell(scene)
    p = scene.pressure if scene.pressure is not None else _pressure_for_fill(cell)
    m, inertial, nu = cell.fractions(p)
    if np.any(nu <= 0.0):
        msg = "the dilatancy law gives nu <= 0 near the wall: the flow is too fast for mu(I)"
        raise MuICouetteError(msg, "outside_validity")
    if scene.fill is not None:
        mean = float(cell.r @ nu / cell.r.sum())
        if abs(mean - scene.fill) > 1e-9 * scene.fill:
            msg = (f"the mu(I) solution holds a mean fill of {mean:.6g}, not the requested "
                   f"{scene.fill:g}")
            raise MuICouetteError(msg, "not_converged")
    scale = math.sqrt(p / scene.density) / scene.diameter
    sign = 1.0 if cell.turn > 0 else -1.0
    omega = scene.outer_speed / scene.r_outer + sign * scale * cell.rotation(m, cell.r)
    rate = -sign * inertial * scale
    return MuIProfile(cell.r, omega * cell.r, nu, p, rate, inertial, m,
                      time.perf_counter() - start)
