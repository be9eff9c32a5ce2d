r"""Exact steady Couette flow of the local mu(I) rheology (no PDE needed).

With no centrifugal term the pressure p is uniform and the torque balance
gives :math:`\tau = \tau_i R_i^2/r^2`, so :math:`\mu(r) = m R_i^2/r^2` with
:math:`m = \tau_i/p`. The material flows where :math:`\mu > \mu_s`, with
:math:`I = I_0(\mu-\mu_s)/(\mu_2-\mu)` and :math:`\dot\gamma = r\,d\omega/dr =
-I\sqrt{p/\rho_s}/d`; with :math:`dr/r = -d\mu/(2\mu)` the angular velocity
integrates in closed form,
:math:`\omega(r) = \omega_o + \frac{I_0\sqrt{p/\rho_s}}{2d}[F(\mu(r)) - F(\mu_*)]`,
:math:`F(\mu) = -\frac{\mu_s}{\mu_2}\ln\mu - \frac{\mu_2-\mu_s}{\mu_2}\ln(\mu_2-\mu)`,
:math:`\mu_* = \max(\mu(R_o), \mu_s)`. The wall speed fixes ``m``; a fill
fixes ``p`` through the dilatancy law :math:`\nu = \nu_{max} - aI`.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from ..scenes.couette import Couette


class MuICouetteError(ValueError):
    """The mu(I) cell has no steady state for these parameters."""


@dataclass(frozen=True)
class MuIProfile:
    """Cell-centre profiles of the exact mu(I) Couette solution (SI units)."""

    r: np.ndarray
    u_theta: np.ndarray
    nu: np.ndarray
    pressure: float
    shear_rate: np.ndarray
    inertial_number: np.ndarray
    stress_ratio_inner: float
    seconds: float


def _angular(scene: Couette, m: float, p: float, r: np.ndarray) -> np.ndarray:
    mu_s, mu_2, i_0 = scene.model["mu_i"].par
    mu = m * scene.r_inner**2 / r**2
    mu_out = m * scene.r_inner**2 / scene.r_outer**2
    star = max(mu_out, mu_s)

    def big_f(x):
        return -(mu_s / mu_2) * np.log(x) - ((mu_2 - mu_s) / mu_2) * np.log(mu_2 - x)

    scale = i_0 * math.sqrt(p / scene.density) / (2.0 * scene.diameter)
    omega_out = scene.outer_speed / scene.r_outer
    flowing = mu > star
    return omega_out + np.where(flowing, scale * (big_f(np.where(flowing, mu, star))
                                                  - big_f(star)), 0.0)


def _stress_ratio(scene: Couette, p: float) -> float:
    """m = tau_i / p that makes the inner wall move at its speed."""
    mu_s, mu_2, _ = scene.model["mu_i"].par
    target = scene.wall_speed / scene.r_inner

    def mismatch(m):
        return _angular(scene, m, p, np.array([scene.r_inner]))[0] - target

    lo, hi = mu_s * (1.0 + 1e-12), mu_2 * (1.0 - 1e-15)
    if mismatch(hi) < 0:
        msg = (f"the mu(I) cell cannot reach wall_speed {scene.wall_speed:g} m/s at "
               f"pressure {p:g} Pa: the stress ratio would exceed mu_2 = {mu_2:g}")
        raise MuICouetteError(msg)
    return brentq(mismatch, lo, hi, xtol=1e-15, rtol=1e-14)


def _profile(scene: Couette, p: float, r: np.ndarray):
    mu_s, mu_2, i_0 = scene.model["mu_i"].par
    m = _stress_ratio(scene, p)
    mu = m * scene.r_inner**2 / r**2
    inertial = np.where(mu > mu_s, i_0 * (mu - mu_s) / (mu_2 - mu), 0.0)
    nu = scene.model.nu_max - scene.model.dilatancy * inertial
    return m, inertial, nu


def solve_mu_i_couette(scene: Couette) -> MuIProfile:
    """The exact steady state of a mu(I) Couette scene (no-slip walls, no centrifugal term)."""
    if scene.model.family != "mu_i":
        msg = f"solve_mu_i_couette needs a mu_i model, not {scene.model.family!r}"
        raise ValueError(msg)
    start = time.perf_counter()
    h = scene.gap / scene.cells
    r = scene.r_inner + h * (np.arange(scene.cells) + 0.5)
    w = r / r.sum()
    if scene.pressure is not None:
        p = scene.pressure
    else:
        def excess(log_p):
            try:
                return w @ _profile(scene, math.exp(log_p), r)[2] - scene.fill
            except MuICouetteError:  # too low a pressure: unbounded I, nu far below fill
                return -1.0

        lo, hi = math.log(1e-12), math.log(1e12)
        if excess(hi) < 0:
            msg = (f"no mu(I) steady state at fill {scene.fill:g}: the dilatancy law "
                   f"nu = nu_max - {scene.model.dilatancy:g} I cannot reach it")
            raise MuICouetteError(msg)
        p = math.exp(brentq(excess, lo, hi, xtol=1e-13))
    m, inertial, nu = _profile(scene, p, r)
    if np.any(nu <= 0):
        msg = "the dilatancy law gives nu <= 0 near the wall: the flow is too fast for mu(I)"
        raise MuICouetteError(msg)
    omega = _angular(scene, m, p, r)
    rate = -inertial * math.sqrt(p / scene.density) / scene.diameter
    return MuIProfile(r, omega * r, nu, p, rate, inertial, m, time.perf_counter() - start)
