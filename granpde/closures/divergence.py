r"""Viscosity-divergence shear viscosities (Bocquet et al. 2001),
:ref:`physics-divergence-forms`.

They register in the viscosity family (same signature) under the names
``bocquet_b1``, ``bocquet_b2`` (the default form) and ``bocquet_b3``.
Near random close packing a simple-pole g0 makes them diverge as
:math:`(\nu_c - \nu)^{-\beta}`, faster than Enskog's :math:`(\nu_c-\nu)^{-1}`.
"""

from __future__ import annotations

import math

from numba import njit

from ._registry import Closure
from .viscosity import (
    VISCOSITY,
    gidaspow,
    gidaspow_kinetic,
    gidaspow_kinetic_prime,
    gidaspow_prime,
)

_SQRT_PI = math.sqrt(math.pi)
BOCQUET_2001 = (
    "L. Bocquet, W. Losert, D. Schalk, T. C. Lubensky, J. P. Gollub, "
    "Phys. Rev. E 65, 011307 (2001)"
)


@njit(cache=True)
def bocquet_b1(nu, e, g0, par):
    beta, g0_ref = par[0], par[1]
    ratio = max(g0 / g0_ref, 1.0)
    return gidaspow(nu, e, g0, par) * ratio ** (beta - 1.0)


@njit(cache=True)
def bocquet_b1_prime(nu, e, g0, dg0, par):
    beta, g0_ref = par[0], par[1]
    base = gidaspow(nu, e, g0, par)
    dbase = gidaspow_prime(nu, e, g0, dg0, par)
    if g0 <= g0_ref:
        return dbase
    ratio = g0 / g0_ref
    dratio = dg0 / g0_ref
    return dbase * ratio ** (beta - 1.0) + base * (beta - 1.0) * ratio ** (beta - 2.0) * dratio


@njit(cache=True)
def bocquet_b2(nu, e, g0, par):
    beta = par[0]
    return 0.8 * nu * nu * g0**beta * (1.0 + e) / _SQRT_PI + gidaspow_kinetic(nu, e, g0)


@njit(cache=True)
def bocquet_b2_prime(nu, e, g0, dg0, par):
    beta = par[0]
    c = 0.8 * (1.0 + e) / _SQRT_PI
    dcol = c * (2.0 * nu * g0**beta + beta * nu * nu * g0 ** (beta - 1.0) * dg0)
    return dcol + gidaspow_kinetic_prime(nu, e, g0, dg0)


@njit(cache=True)
def bocquet_b3(nu, e, g0, par):
    c_eta, beta, nu_c = par[0], par[1], par[2]
    return c_eta * ((nu_c - nu) / nu_c) ** (-beta)


@njit(cache=True)
def bocquet_b3_prime(nu, e, g0, dg0, par):
    c_eta, beta, nu_c = par[0], par[1], par[2]
    return c_eta * beta / nu_c * ((nu_c - nu) / nu_c) ** (-beta - 1.0)


for _closure in (
    Closure(
        "bocquet_b1", "viscosity", bocquet_b1, bocquet_b1_prime,
        code=3, params=("beta", "g0_ref"), defaults=(1.75, 1.0),
        reference=BOCQUET_2001, provenance="R",
        notes="(B1) Gidaspow viscosity times (g0/g0_ref)^(beta-1) where g0 > g0_ref",
    ),
    Closure(
        "bocquet_b2", "viscosity", bocquet_b2, bocquet_b2_prime,
        code=4, params=("beta",), defaults=(1.75,),
        reference=BOCQUET_2001, provenance="R",
        notes="(B2) Gidaspow viscosity with g0 -> g0^beta in the collisional term only; "
        "beta = 1.75 from the measured dV ~ shear_rate^0.4 (docs/physics/models.rst)",
    ),
    Closure(
        "bocquet_b3", "viscosity", bocquet_b3, bocquet_b3_prime,
        code=5, params=("c_eta", "beta", "nu_c"), defaults=(1.0, 1.75, 0.63),
        reference=BOCQUET_2001, provenance="R",
        notes="(B3) pure dense form c_eta (1 - nu/nu_c)^(-beta); c_eta is a fit "
        "parameter (the paper's value is not known here); models set nu_c = nu_max",
    ),
):
    VISCOSITY.register(_closure)
