r"""Radial distribution function at contact, :math:`g_0(\nu)`.

Signature of the family: ``g0(nu, nu_max, par) -> float`` and
``dg0(nu, nu_max, par) -> float`` (derivative in ``nu``), where ``nu_max`` is the
packing limit of the model and ``par`` the closure's own parameters. Formulas:
granpde physics reference, :ref:`physics-radial`.
"""

from __future__ import annotations

from numba import njit

from ._registry import Closure, Registry

RADIAL = Registry("radial", "g0(nu, nu_max, par)")


@njit(cache=True)
def carnahan_starling(nu, nu_max, par):
    return (1.0 - 0.5 * nu) / (1.0 - nu) ** 3


@njit(cache=True)
def carnahan_starling_prime(nu, nu_max, par):
    return (2.5 - nu) / (1.0 - nu) ** 4


# Near the pole, 1 - nu/nu_max is formed as (nu_max - nu)/nu_max, which is exact for
# nu close to nu_max, and 1 - c with c = (nu/nu_max)^(1/3) as (1 - c^3)/(1 + c + c^2):
# both stay accurate, and nonzero, up to the last floating-point number below nu_max.


@njit(cache=True)
def lun_savage_gap(nu, gap, nu_max, par):
    return (gap / nu_max) ** (-2.5 * nu_max)


@njit(cache=True)
def lun_savage(nu, nu_max, par):
    return lun_savage_gap(nu, nu_max - nu, nu_max, par)


@njit(cache=True)
def lun_savage_prime(nu, nu_max, par):
    return 2.5 * ((nu_max - nu) / nu_max) ** (-2.5 * nu_max - 1.0)


@njit(cache=True)
def sinclair_jackson_gap(nu, gap, nu_max, par):
    c = (nu / nu_max) ** (1.0 / 3.0)
    return (1.0 + c + c * c) * nu_max / gap


@njit(cache=True)
def sinclair_jackson(nu, nu_max, par):
    return sinclair_jackson_gap(nu, nu_max - nu, nu_max, par)


@njit(cache=True)
def sinclair_jackson_prime(nu, nu_max, par):
    c = (nu / nu_max) ** (1.0 / 3.0)
    g0 = (1.0 + c + c * c) * nu_max / (nu_max - nu)
    return c * g0 * g0 / (3.0 * nu)


@njit(cache=True)
def ding_gidaspow_gap(nu, gap, nu_max, par):
    return 0.6 * sinclair_jackson_gap(nu, gap, nu_max, par)


@njit(cache=True)
def ding_gidaspow(nu, nu_max, par):
    return 0.6 * sinclair_jackson(nu, nu_max, par)


@njit(cache=True)
def ding_gidaspow_prime(nu, nu_max, par):
    return 0.6 * sinclair_jackson_prime(nu, nu_max, par)


@njit(cache=True)
def ma_ahmadi_gap(nu, gap, nu_max, par):
    num = 1.0 + 2.5 * nu + 4.5904 * nu**2 + 4.515439 * nu**3
    x = nu / nu_max
    return num / (gap / nu_max * (1.0 + x + x * x)) ** 0.67802


@njit(cache=True)
def ma_ahmadi(nu, nu_max, par):
    return ma_ahmadi_gap(nu, nu_max - nu, nu_max, par)


@njit(cache=True)
def ma_ahmadi_prime(nu, nu_max, par):
    num = 1.0 + 2.5 * nu + 4.5904 * nu**2 + 4.515439 * nu**3
    dnum = 2.5 + 9.1808 * nu + 13.546317 * nu**2
    x = nu / nu_max
    den = (nu_max - nu) / nu_max * (1.0 + x + x * x)  # 1 - x^3
    dden = -3.0 * nu**2 / nu_max**3
    return dnum / den**0.67802 - 0.67802 * num * dden / den**1.67802


@njit(cache=True)
def torquato_gap(nu, gap, nu_max, par):
    nu_f = par[0]
    if nu < nu_f:
        return carnahan_starling(nu, nu_max, par)
    return carnahan_starling(nu_f, nu_max, par) * (nu_max - nu_f) / gap


@njit(cache=True)
def torquato(nu, nu_max, par):
    return torquato_gap(nu, nu_max - nu, nu_max, par)


@njit(cache=True)
def torquato_prime(nu, nu_max, par):
    nu_f = par[0]
    if nu < nu_f:
        return carnahan_starling_prime(nu, nu_max, par)
    return carnahan_starling(nu_f, nu_max, par) * (nu_max - nu_f) / (nu_max - nu) ** 2


for _closure in (
    Closure(
        "carnahan_starling", "radial", carnahan_starling, carnahan_starling_prime,
        code=0, reference="N. F. Carnahan and K. E. Starling, J. Chem. Phys. 51, 635 (1969)",
        provenance="V-code", nu_range=(0.0, 0.99),
        notes="no divergence at random close packing: g0(0.63) = 13.5; ignores nu_max",
    ),
    Closure(
        "lun_savage", "radial", lun_savage, lun_savage_prime, gap_func=lun_savage_gap,
        code=1, reference="C. K. K. Lun and S. B. Savage, Acta Mech. 63, 15 (1986)",
        provenance="V-code",
        notes="power-law divergence (nu_max - nu)^(-2.5 nu_max)",
    ),
    Closure(
        "sinclair_jackson", "radial", sinclair_jackson, sinclair_jackson_prime,
        gap_func=sinclair_jackson_gap,
        code=2, reference=(
            "S. Ogawa, A. Umemura, N. Oshima, ZAMP 31, 483 (1980); "
            "J. L. Sinclair and R. Jackson, AIChE J. 35, 1473 (1989)"
        ),
        provenance="V-code",
        notes="simple pole 3 nu_max/(nu_max - nu); derivative singular at nu = 0; "
        "unlike OpenFOAM, g0 is not frozen above the friction onset",
    ),
    Closure(
        "ding_gidaspow", "radial", ding_gidaspow, ding_gidaspow_prime, gap_func=ding_gidaspow_gap,
        code=3, reference="J. Ding and D. Gidaspow, AIChE J. 36, 523 (1990)",
        provenance="M",
        notes="3/5 of Sinclair-Jackson; g0(0) = 0.6",
    ),
    Closure(
        "ma_ahmadi", "radial", ma_ahmadi, ma_ahmadi_prime, gap_func=ma_ahmadi_gap,
        code=4, reference="D. Ma and G. Ahmadi, J. Chem. Phys. 84, 3449 (1986)",
        provenance="V-code",
        notes="exponent 0.67802, packing limit 0.64356 in the original; cubic "
        "coefficient 4.5904 (the hard-sphere virial value; MFiX prints 4.5094)",
    ),
    Closure(
        "torquato", "radial", torquato, torquato_prime, gap_func=torquato_gap,
        params=("nu_freeze",), defaults=(0.49,),
        code=5, reference="S. Torquato, Phys. Rev. E 51, 3170 (1995)",
        provenance="M",
        notes="Carnahan-Starling below the freezing point, simple pole above",
    ),
):
    RADIAL.register(_closure)

