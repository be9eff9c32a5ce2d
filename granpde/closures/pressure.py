r"""Kinetic-collisional granular pressure, :math:`p = \rho_s T F_p(\nu, e, g_0)`.

Signature of the coefficient families (pressure, viscosity, conductivity,
dissipation): ``F(nu, e, g0, par)`` and its total derivative in ``nu``,
``dF(nu, e, g0, dg0, par)``, with ``dg0 = dg0/dnu``. Formulas: :ref:`physics-pressure`.
"""

from __future__ import annotations

from numba import njit

from ._registry import Closure, Registry

PRESSURE = Registry("pressure", "F_p(nu, e, g0, par); p = rho_s T F_p")


@njit(cache=True)
def lun(nu, e, g0, par):
    return nu * (1.0 + 2.0 * (1.0 + e) * nu * g0)


@njit(cache=True)
def lun_prime(nu, e, g0, dg0, par):
    return 1.0 + (1.0 + e) * nu * (4.0 * g0 + 2.0 * dg0 * nu)


@njit(cache=True)
def syamlal_rogers_obrien(nu, e, g0, par):
    return 2.0 * (1.0 + e) * nu * nu * g0


@njit(cache=True)
def syamlal_rogers_obrien_prime(nu, e, g0, dg0, par):
    return 2.0 * (1.0 + e) * nu * (2.0 * g0 + nu * dg0)


PRESSURE.register(
    Closure(
        "lun", "pressure", lun, lun_prime,
        code=0, reference="C. K. K. Lun, S. B. Savage, D. J. Jeffrey, N. Chepurniy, "
        "J. Fluid Mech. 140, 223 (1984)",
        provenance="V-code",
        notes="kinetic (ideal-gas) plus collisional parts",
    )
)
PRESSURE.register(
    Closure(
        "syamlal_rogers_obrien", "pressure", syamlal_rogers_obrien,
        syamlal_rogers_obrien_prime,
        code=1, reference="M. Syamlal, W. Rogers, T. J. O'Brien, MFIX documentation, "
        "DOE/METC-94/1004 (1993)",
        provenance="V-code",
        notes="collisional part only, 2 (1 + e) nu^2 g0 (as in MFiX and OpenFOAM): below "
        "the Lun pressure by its kinetic part nu, which dominates when dilute",
    )
)
