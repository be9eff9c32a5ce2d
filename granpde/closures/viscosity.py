r"""Kinetic-collisional shear viscosity, :math:`\mu = \rho_s d \sqrt{T} F_\mu(\nu, e, g_0)`.

Same signature as the other coefficient families (see :mod:`.pressure`); the
viscosity-divergence forms live in :mod:`.divergence` and register here.
Bulk viscosity (Lun) is :func:`bulk_lun`; it plays no role in Couette flow
(div u = 0). Formulas: :ref:`physics-viscosity`.
"""

from __future__ import annotations

import math

from numba import njit

from ._registry import Closure, Registry

VISCOSITY = Registry("viscosity", "F_mu(nu, e, g0, par); mu = rho_s d sqrt(T) F_mu")

_SQRT_PI = math.sqrt(math.pi)
LUN_1984 = (
    "C. K. K. Lun, S. B. Savage, D. J. Jeffrey, N. Chepurniy, J. Fluid Mech. 140, 223 (1984)"
)


@njit(cache=True)
def gidaspow_kinetic(nu, e, g0):
    a = 1.0 + 0.8 * g0 * nu * (1.0 + e)
    return 10.0 * _SQRT_PI / (96.0 * (1.0 + e) * g0) * a * a


@njit(cache=True)
def gidaspow_kinetic_prime(nu, e, g0, dg0):
    a = 1.0 + 0.8 * g0 * nu * (1.0 + e)
    da = 0.8 * (1.0 + e) * (g0 + nu * dg0)
    c = 10.0 * _SQRT_PI / (96.0 * (1.0 + e))
    return c * (2.0 * a * da / g0 - a * a * dg0 / g0**2)


@njit(cache=True)
def collisional(nu, e, g0):
    """The Enskog collisional term (4/5) nu^2 g0 (1+e) / sqrt(pi)."""
    return 0.8 * nu * nu * g0 * (1.0 + e) / _SQRT_PI


@njit(cache=True)
def gidaspow(nu, e, g0, par):
    return collisional(nu, e, g0) + gidaspow_kinetic(nu, e, g0)


@njit(cache=True)
def gidaspow_prime(nu, e, g0, dg0, par):
    dcol = 0.8 * (1.0 + e) / _SQRT_PI * (2.0 * nu * g0 + nu * nu * dg0)
    return dcol + gidaspow_kinetic_prime(nu, e, g0, dg0)


@njit(cache=True)
def lun(nu, e, g0, par):
    alpha = par[0]
    eta = 0.5 * (1.0 + e)
    x = nu * g0
    kin = (1.0 + 1.6 * eta * x) * (1.0 + 1.6 * eta * (3.0 * eta - 2.0) * x) / (
        eta * (2.0 - eta) * g0
    )
    col = 768.0 / (25.0 * math.pi) * eta * nu * x
    return (2.0 + alpha) / 3.0 * 5.0 * _SQRT_PI / 96.0 * (kin + col)


@njit(cache=True)
def lun_prime(nu, e, g0, dg0, par):
    alpha = par[0]
    eta = 0.5 * (1.0 + e)
    x = nu * g0
    dx = g0 + nu * dg0
    ka = 1.6 * eta
    kb = 1.6 * eta * (3.0 * eta - 2.0)
    c = eta * (2.0 - eta)
    top = (1.0 + ka * x) * (1.0 + kb * x)
    dtop = (ka * (1.0 + kb * x) + kb * (1.0 + ka * x)) * dx
    dkin = (dtop / g0 - top * dg0 / g0**2) / c
    dcol = 768.0 / (25.0 * math.pi) * eta * (2.0 * nu * g0 + nu * nu * dg0)
    return (2.0 + alpha) / 3.0 * 5.0 * _SQRT_PI / 96.0 * (dkin + dcol)


@njit(cache=True)
def syamlal_obrien(nu, e, g0, par):
    kin = nu * _SQRT_PI / (6.0 * (3.0 - e)) * (1.0 + 0.4 * (1.0 + e) * (3.0 * e - 1.0) * nu * g0)
    return collisional(nu, e, g0) + kin


@njit(cache=True)
def syamlal_obrien_prime(nu, e, g0, dg0, par):
    k = 0.4 * (1.0 + e) * (3.0 * e - 1.0)
    dkin = _SQRT_PI / (6.0 * (3.0 - e)) * (1.0 + k * (2.0 * nu * g0 + nu * nu * dg0))
    dcol = 0.8 * (1.0 + e) / _SQRT_PI * (2.0 * nu * g0 + nu * nu * dg0)
    return dcol + dkin


@njit(cache=True)
def bulk_lun(nu, e, g0, par):
    """Bulk viscosity coefficient, lambda = rho_s d sqrt(T) * this."""
    return 4.0 / 3.0 * nu * nu * g0 * (1.0 + e) / _SQRT_PI


@njit(cache=True)
def bulk_lun_prime(nu, e, g0, dg0, par):
    return 4.0 / 3.0 * (1.0 + e) / _SQRT_PI * (2.0 * nu * g0 + nu * nu * dg0)


BULK_LUN = Closure(
    "bulk_lun", "bulk_viscosity", bulk_lun, bulk_lun_prime,
    reference=LUN_1984, provenance="V-code",
    notes="drops out of Couette flow, where div u = 0",
)

for _closure in (
    Closure(
        "gidaspow", "viscosity", gidaspow, gidaspow_prime,
        code=0, reference="D. Gidaspow, Multiphase Flow and Fluidization, Academic Press (1994)",
        provenance="V-code",
    ),
    Closure(
        "lun", "viscosity", lun, lun_prime,
        code=1, params=("alpha",), defaults=(1.0,),
        reference=LUN_1984, provenance="V-code",
        notes="(2 + alpha)/3 prefactor of MFiX (default alpha = 1.6 there); "
        "alpha = 1 is the original theory",
    ),
    Closure(
        "syamlal_obrien", "viscosity", syamlal_obrien, syamlal_obrien_prime,
        code=2, reference="M. Syamlal, W. Rogers, T. J. O'Brien, MFIX documentation, "
        "DOE/METC-94/1004 (1993)",
        provenance="V-code",
    ),
):
    VISCOSITY.register(_closure)
