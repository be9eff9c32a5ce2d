r"""Frictional stress: frictional pressure and frictional viscosity,
:ref:`physics-friction`.

Two families:

* ``frictional_pressure``: ``p_f(nu, par)`` [Pa] and ``dp_f/dnu``;
* ``frictional_viscosity``: ``mu_f(p_f, shear_rate, par)`` [Pa s] and
  ``dmu_f/d shear_rate``.

Angles enter the public API in degrees (see :mod:`granpde.models`); the
``par`` arrays here hold radians.
"""

from __future__ import annotations

import math

from numba import njit

from ._registry import Closure, Registry

FRICTIONAL_PRESSURE = Registry("frictional_pressure", "p_f(nu, par) [Pa]")
FRICTIONAL_VISCOSITY = Registry("frictional_viscosity", "mu_f(p_f, shear_rate, par) [Pa s]")


@njit(cache=True)
def johnson_jackson_gap(nu, gap, par):
    fr, n, p, nu_min, delta = par[0], par[1], par[2], par[3], par[5]
    if nu <= nu_min:
        return 0.0
    return fr * (nu - nu_min) ** n / max(gap, delta) ** p


@njit(cache=True)
def johnson_jackson(nu, par):
    return johnson_jackson_gap(nu, par[4] - nu, par)


@njit(cache=True)
def johnson_jackson_prime(nu, par):
    fr, n, p, nu_min, nu_max, delta = par[0], par[1], par[2], par[3], par[4], par[5]
    if nu <= nu_min:
        return 0.0
    gap = nu_max - nu
    if gap < delta:
        return fr * n * (nu - nu_min) ** (n - 1.0) / delta**p
    return fr * (n * (nu - nu_min) ** (n - 1.0) * gap + p * (nu - nu_min) ** n) / gap ** (p + 1.0)


@njit(cache=True)
def schaeffer(nu, par):
    coeff, exponent, nu_min = par[0], par[1], par[2]
    if nu <= nu_min:
        return 0.0
    return coeff * (nu - nu_min) ** exponent


@njit(cache=True)
def schaeffer_prime(nu, par):
    coeff, exponent, nu_min = par[0], par[1], par[2]
    if nu <= nu_min:
        return 0.0
    return coeff * exponent * (nu - nu_min) ** (exponent - 1.0)


@njit(cache=True)
def no_pressure(nu, par):
    return 0.0


@njit(cache=True)
def no_pressure_prime(nu, par):
    return 0.0


@njit(cache=True)
def schaeffer_viscosity(p_f, shear_rate, par):
    phi, reg = par[0], par[1]
    return p_f * math.sin(phi) / math.sqrt(shear_rate * shear_rate + reg * reg)


@njit(cache=True)
def schaeffer_viscosity_prime(p_f, shear_rate, par):
    phi, reg = par[0], par[1]
    return -p_f * math.sin(phi) * shear_rate / (shear_rate * shear_rate + reg * reg) ** 1.5


for _closure in (
    Closure(
        "johnson_jackson", "frictional_pressure", johnson_jackson, johnson_jackson_prime,
        code=0, gap_func=johnson_jackson_gap,
        params=("fr", "n", "p", "nu_min", "nu_max", "delta"),
        defaults=(0.05, 2.0, 5.0, 0.5, 0.63, 0.0),
        reference="P. C. Johnson and R. Jackson, J. Fluid Mech. 176, 67 (1987)",
        provenance="V-code",
        notes="Fr (nu - nu_min)^n / max(nu_max - nu, delta)^p; delta is the "
        "regularisation of the pole (OpenFOAM alphaDeltaMin = 0.01); delta = 0 "
        "keeps the pure law. Zero below nu_min, continuous there for n > 0",
    ),
    Closure(
        "schaeffer", "frictional_pressure", schaeffer, schaeffer_prime,
        code=1, params=("coefficient", "exponent", "nu_min"), defaults=(1e24, 10.0, 0.5),
        reference="D. G. Schaeffer, J. Differ. Equations 66, 19 (1987)",
        provenance="V-code",
        notes="10^24 (nu - nu_min)^10 Pa (MFiX / OpenFOAM plastic pressure)",
    ),
    Closure(
        "none", "frictional_pressure", no_pressure, no_pressure_prime,
        code=2, reference="switch-off model (no frictional stress), as OpenFOAM's 'none' models",
        provenance="R", notes="no frictional pressure",
    ),
):
    FRICTIONAL_PRESSURE.register(_closure)

FRICTIONAL_VISCOSITY.register(
    Closure(
        "schaeffer", "frictional_viscosity", schaeffer_viscosity, schaeffer_viscosity_prime,
        code=0,
        params=("phi", "shear_rate_reg"), defaults=(math.radians(28.5), 1e-3),
        reference="D. G. Schaeffer, J. Differ. Equations 66, 19 (1987)",
        provenance="V-code",
        notes="p_f sin(phi) / (2 sqrt(I2D)) with 2 sqrt(I2D) = |shear rate| in simple "
        "shear, regularised as sqrt(shear_rate^2 + shear_rate_reg^2) [1/s] so that "
        "the frictional stress p_f sin(phi) tanh-like in the shear rate is smooth; "
        "phi in radians here, in degrees in the model API",
    )
)
