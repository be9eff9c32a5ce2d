r"""Collisional dissipation, :math:`\gamma = \rho_s T^{3/2} F_\gamma(\nu, e, g_0) / d`.

Same signature as the other coefficient families (see :mod:`.pressure`).
Formula: granpde physics reference, :ref:`physics-dissipation`.
"""

from __future__ import annotations

import math

from numba import njit

from ._registry import Closure, Registry

DISSIPATION = Registry("dissipation", "F_gamma(nu, e, g0, par); gamma = rho_s T^1.5 F_gamma / d")

_SQRT_PI = math.sqrt(math.pi)


@njit(cache=True)
def lun(nu, e, g0, par):
    return 12.0 * (1.0 - e * e) * nu * nu * g0 / _SQRT_PI


@njit(cache=True)
def lun_prime(nu, e, g0, dg0, par):
    return 12.0 * (1.0 - e * e) * (2.0 * nu * g0 + nu * nu * dg0) / _SQRT_PI


DISSIPATION.register(
    Closure(
        "lun", "dissipation", lun, lun_prime,
        code=0, reference="C. K. K. Lun, S. B. Savage, D. J. Jeffrey, N. Chepurniy, "
        "J. Fluid Mech. 140, 223 (1984)",
        provenance="V-code",
    )
)
