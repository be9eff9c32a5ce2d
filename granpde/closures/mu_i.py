r"""Local mu(I) rheology (Jop, Forterre & Pouliquen 2006), :ref:`physics-mu-i`.

Family ``mu_i``: ``mu(I, par)`` and ``dmu/dI``, with the inertial number
:math:`I = \dot\gamma d / \sqrt{p/\rho_s}`. The companion dilatancy law
``nu(I) = nu_max - dilatancy * I`` closes the volume fraction.
"""

from __future__ import annotations

from numba import njit

from ._registry import Closure, Registry

MU_I = Registry("mu_i", "mu(I, par)")


@njit(cache=True)
def jop_forterre_pouliquen(inertial, par):
    mu_s, mu_2, i_0 = par[0], par[1], par[2]
    return mu_s + (mu_2 - mu_s) * inertial / (i_0 + inertial)


@njit(cache=True)
def jop_forterre_pouliquen_prime(inertial, par):
    mu_s, mu_2, i_0 = par[0], par[1], par[2]
    return (mu_2 - mu_s) * i_0 / (i_0 + inertial) ** 2


MU_I.register(
    Closure(
        "jop_forterre_pouliquen", "mu_i", jop_forterre_pouliquen, jop_forterre_pouliquen_prime,
        code=0, params=("mu_s", "mu_2", "i_0"), defaults=(0.3819, 0.6435, 0.279),
        reference="P. Jop, Y. Forterre, O. Pouliquen, Nature 441, 727 (2006)",
        provenance="V-code",
        nu_range=(0.0, None),
        notes="mu_s = tan 20.9 deg, mu_2 = tan 32.76 deg, I_0 = 0.279 (glass beads)",
    )
)
