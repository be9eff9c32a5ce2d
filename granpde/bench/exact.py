r"""Couette scenes with exact solutions, for errors that need no reference grid.

* :func:`newtonian` (cylindrical, exact at any curvature): a user viscosity
  closure :math:`F_\mu = c\sqrt{F_p}` (Lun's :math:`F_p`) in a
  pressure-confined cell. Then :math:`\mu = \rho_s d\sqrt T\,c\sqrt{F_p} =
  c\,d\sqrt{\rho_s p}`, and the radial balance makes p uniform (= the imposed
  :math:`p_{out}`), so the viscosity is uniform *whatever* T and nu do:
  :math:`u = ar + b/r`, :math:`\tau_i = 2\mu|b|/R_i^2`. T, nu follow from the
  ordinary KTGF energy balance (Gidaspow conductivity, Lun dissipation).
* :func:`homogeneous` (:ref:`physics-homogeneous-shear`): the planar limit (:math:`R_i = 10^6` m,
  ``W/R_i = 2e-8``) of a KTGF cell with adiabatic no-slip walls is uniform
  shear at :math:`\dot\gamma = V/W`; T, tau and p are those of
  :func:`~granpde.scenes.simple_shear.solve_simple_shear`. The finite-volume
  scheme reproduces a linear profile exactly, so the error is the curvature,
  O(W/R_i), at every grid size.
* :func:`dense_limit` (:ref:`physics-dense-limit`): user closures of the exact dense-limit
  form (:math:`F_p = c_p/\epsilon`, :math:`F_\kappa = c_\kappa/\epsilon`,
  :math:`F_\gamma = (1-e^2)c_\Gamma/\epsilon`, :math:`F_\mu = c_\eta\epsilon^{-\beta}`,
  :math:`\epsilon = \nu_c - \nu`), pressure confinement, an adiabatic moving
  wall, planar limit (:math:`R_i = 10^6` m). The semi-infinite solution
  :math:`\sqrt T = w_{max}\cosh^{-1/(\beta-1)}[(\beta-1)y/\ell]` is exact on the
  gap :math:`W = 4\ell` when the outer wall is held at its temperature
  :math:`T(W)` and the wall speed is :math:`\int_0^W\dot\gamma\,dy`.

Each function returns an :class:`ExactCase`: ``scene(cells)`` and the exact
inner-wall stress and profiles.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from functools import cache

import numpy as np
from scipy.integrate import quad

from .. import models
from ..scenes.couette import Couette, Wall
from ..scenes.simple_shear import SimpleShear, solve_simple_shear

#: viscosity prefactor c and confining pressure [Pa] of the Newtonian case
NEWTONIAN_C, NEWTONIAN_P = 1.0, 1e3
#: dense-limit constants (docs/physics/exact.rst, dense limit)
C_P, C_KAPPA, C_GAMMA, C_ETA, BETA, NU_C = 1.0, 1.0, 1.0, 1.0, 1.75, 0.63


@dataclass(frozen=True)
class ExactCase:
    """A scene family with its exact solution.

    Attributes:
        name: ``"newtonian"``, ``"homogeneous"`` or ``"dense_limit"``.
        description: one line.
        scene: ``cells -> Couette``.
        tau_inner: exact |tau_r_theta| at the inner wall [Pa].
        profiles: ``r -> {"u_theta": ..., "temperature": ...}`` (exact, SI).
        floor: the error the exact solution itself leaves (curvature, truncation).
    """

    name: str
    description: str
    scene: Callable[[int], Couette]
    tau_inner: float
    profiles: Callable[[np.ndarray], dict]
    floor: float


# Newtonian -------------------------------------------------------------------------------
def _sqrt_pressure_viscosity(nu, e, g0, par):
    # c sqrt(F_p) with Lun's F_p = nu (1 + 2 (1 + e) nu g0): mu = c d sqrt(rho_s p)
    return NEWTONIAN_C * math.sqrt(nu * (1.0 + 2.0 * (1.0 + e) * nu * g0))


@cache
def _newtonian_model() -> models.Model:
    # one model object: user closures compile once per model (numba types are per function)
    return models.ktgf(pressure="lun", viscosity=_sqrt_pressure_viscosity)


@cache
def newtonian() -> ExactCase:
    """Uniform-viscosity Couette flow, r = 50..70 mm, V = 1 m/s, p = 1e3 Pa, no slip."""
    model = _newtonian_model()
    r_i, r_o, v, d, rho = 0.05, 0.07, 1.0, 2e-3, 2500.0
    mu = NEWTONIAN_C * d * math.sqrt(rho * NEWTONIAN_P)
    om = v / r_i
    a = -om * r_i**2 / (r_o**2 - r_i**2)
    b = om * r_i**2 * r_o**2 / (r_o**2 - r_i**2)

    def scene(cells: int) -> Couette:
        return Couette(model, r_i, r_o, v, d, rho, pressure=NEWTONIAN_P, cells=cells)

    def profiles(r):
        r = np.asarray(r, dtype=float)
        return {"u_theta": a * r + b / r, "temperature": np.full_like(r, np.nan)}

    return ExactCase("newtonian", "uniform viscosity c d sqrt(rho p) (user closure "
                     "c sqrt(F_p), pressure-confined): u = a r + b/r", scene,
                     2.0 * mu * abs(b) / r_i**2, profiles, floor=0.0)


# homogeneous shear ----------------------------------------------------------------------
@cache
def homogeneous(family: str = "ktgf", fill: float = 0.55) -> ExactCase:
    """Planar-limit cell (R_i = 1e6 m, W = 20 mm, V = 1 m/s) against homogeneous shear
    (:ref:`physics-homogeneous-shear`)."""
    model = models.build(family)
    r_i, gap, v, d, rho = 1e6, 0.02, 1.0, 2e-3, 2500.0
    exact = solve_simple_shear(SimpleShear(model, fill, v / gap, d, rho))

    def scene(cells: int) -> Couette:
        return Couette(model, r_i, r_i + gap, v, d, rho, fill=fill, cells=cells)

    def profiles(r):
        r = np.asarray(r, dtype=float)
        return {"u_theta": v * (1.0 - (r - r_i) / gap),
                "temperature": np.full_like(r, exact.temperature)}

    return ExactCase("homogeneous", f"{family}, planar limit W/R = {gap / r_i:.0e}: "
                     "uniform shear (docs/physics/exact.rst)", scene, exact.shear_stress, profiles,
                     floor=gap / r_i)


# planar dense limit ---------------------------------------------------------------------
def _dl_pressure(nu, e, g0, par):
    return C_P / (NU_C - nu)


def _dl_conductivity(nu, e, g0, par):
    return C_KAPPA / (NU_C - nu)


def _dl_dissipation(nu, e, g0, par):
    return (1.0 - e * e) * C_GAMMA / (NU_C - nu)


def _dl_viscosity(nu, e, g0, par):
    return C_ETA * (NU_C - nu) ** (-BETA)


@cache
def dense_limit_model(restitution: float = 0.9) -> models.Model:
    """A ktgf model whose closures are exactly the dense-limit forms
    (:ref:`physics-dense-limit`)."""
    return models.ktgf(restitution=restitution, nu_max=NU_C, pressure=_dl_pressure,
                       conductivity=_dl_conductivity, dissipation=_dl_dissipation,
                       viscosity=_dl_viscosity)


@cache
def dense_limit(*, pressure: float = 1e3, eps_wall: float = 0.05, lengths: float = 4.0,
                restitution: float = 0.9, r_inner: float = 1e6) -> ExactCase:
    """The exponential shear band of :ref:`physics-dense-limit` (d = 1 mm, rho_s = 2500 kg/m^3).

    Args:
        pressure: confining pressure [Pa] (uniform: no centrifugal term).
        eps_wall: nu_c - nu at the moving wall.
        lengths: gap in decay lengths ell.
        restitution: e.
        r_inner: inner radius [m] (planar limit).
    """
    d, rho, e, beta = 1e-3, 2500.0, restitution, BETA
    model = dense_limit_model(e)
    big_k = d * C_KAPPA * pressure / C_P
    big_g = (1.0 - e**2) * C_GAMMA * pressure / (C_P * d)
    ell = math.sqrt(2.0 * big_k / big_g)
    gap = lengths * ell
    w_max = math.sqrt(eps_wall * pressure / (rho * C_P))
    big_s = beta * big_g / w_max ** (2 * beta - 2)
    sigma = math.sqrt(big_s * rho * d * C_ETA * (pressure / (rho * C_P)) ** beta)
    rate_coeff = sigma * (rho * C_P / pressure) ** beta / (rho * d * C_ETA)

    def w(y):
        return w_max * np.cosh((beta - 1.0) * np.asarray(y) / ell) ** (-1.0 / (beta - 1.0))

    def rate(y):
        return rate_coeff * w(y) ** (2 * beta - 1)

    def speed(y):  # u(y) with u(W) = 0
        return quad(rate, y, gap, epsabs=0.0, epsrel=1e-13, limit=200)[0]

    v_wall = speed(0.0)
    t_out = float(w(gap)) ** 2

    def scene(cells: int) -> Couette:
        return Couette(model, r_inner, r_inner + gap, v_wall, d, rho, pressure=pressure,
                       outer=Wall(temperature="fixed", value=t_out), cells=cells)

    def profiles(r):
        y = np.asarray(r, dtype=float) - r_inner
        return {"u_theta": np.array([speed(v) for v in np.atleast_1d(y)]).reshape(y.shape),
                "temperature": w(y) ** 2}

    return ExactCase("dense_limit", f"dense-limit shear band (docs/physics/exact.rst), beta "
                     f"{beta}, gap {lengths:g} ell, ell = {ell / d:.3g} d", scene, sigma,
                     profiles, floor=gap / r_inner)


EXACT: dict[str, Callable[[], ExactCase]] = {
    "newtonian": newtonian,
    "homogeneous": homogeneous,
    "dense_limit": dense_limit,
}
