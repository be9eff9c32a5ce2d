r"""Pseudo-thermal conductivity, :math:`\kappa = \rho_s d \sqrt{T} F_\kappa(\nu, e, g_0)`.

Same signature as the other coefficient families (see :mod:`.pressure`).
Formulas: granpde physics reference, :ref:`physics-conductivity`.
"""

from __future__ import annotations

import math

from numba import njit

from ._registry import Closure, Registry

CONDUCTIVITY = Registry("conductivity", "F_kappa(nu, e, g0, par); kappa = rho_s d sqrt(T) F_kappa")

_SQRT_PI = math.sqrt(math.pi)


@njit(cache=True)
def gidaspow(nu, e, g0, par):
    a = 1.0 + 1.2 * nu * g0 * (1.0 + e)
    return 150.0 * _SQRT_PI / (384.0 * (1.0 + e) * g0) * a * a + (
        2.0 * nu * nu * g0 * (1.0 + e) / _SQRT_PI
    )


@njit(cache=True)
def gidaspow_prime(nu, e, g0, dg0, par):
    a = 1.0 + 1.2 * nu * g0 * (1.0 + e)
    da = 1.2 * (1.0 + e) * (g0 + nu * dg0)
    c = 150.0 * _SQRT_PI / (384.0 * (1.0 + e))
    kin = c * (2.0 * a * da / g0 - a * a * dg0 / g0**2)
    col = 2.0 * (1.0 + e) / _SQRT_PI * (2.0 * nu * g0 + nu * nu * dg0)
    return kin + col


@njit(cache=True)
def lun(nu, e, g0, par):
    eta = 0.5 * (1.0 + e)
    k_star = 75.0 * _SQRT_PI / (48.0 * eta * (41.0 - 33.0 * eta))
    a = 1.0 + 2.4 * eta * nu * g0
    b = 1.0 + 2.4 * eta * eta * (4.0 * eta - 3.0) * nu * g0
    c = 64.0 / (25.0 * math.pi) * (41.0 - 33.0 * eta) * eta * eta
    return k_star / g0 * (a * b + c * nu * nu * g0 * g0)


@njit(cache=True)
def lun_prime(nu, e, g0, dg0, par):
    eta = 0.5 * (1.0 + e)
    k_star = 75.0 * _SQRT_PI / (48.0 * eta * (41.0 - 33.0 * eta))
    ka = 2.4 * eta
    kb = 2.4 * eta * eta * (4.0 * eta - 3.0)
    c = 64.0 / (25.0 * math.pi) * (41.0 - 33.0 * eta) * eta * eta
    x = nu * g0  # the combination the brackets depend on
    dx = g0 + nu * dg0
    bracket = (1.0 + ka * x) * (1.0 + kb * x) + c * x * x
    dbracket = (ka * (1.0 + kb * x) + kb * (1.0 + ka * x) + 2.0 * c * x) * dx
    return k_star * (dbracket / g0 - bracket * dg0 / g0**2)


for _closure in (
    Closure(
        "gidaspow", "conductivity", gidaspow, gidaspow_prime,
        code=0, reference="D. Gidaspow, Multiphase Flow and Fluidization, Academic Press (1994)",
        provenance="V-code",
    ),
    Closure(
        "lun", "conductivity", lun, lun_prime,
        code=1, reference="C. K. K. Lun, S. B. Savage, D. J. Jeffrey, N. Chepurniy, "
        "J. Fluid Mech. 140, 223 (1984)",
        provenance="V-code",
        notes="MFiX GT_PDE_LUN form; the Dufour-like grad(nu) term is omitted as in MFiX",
    ),
):
    CONDUCTIVITY.register(_closure)
