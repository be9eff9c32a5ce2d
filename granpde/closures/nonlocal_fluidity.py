r"""Nonlocal granular fluidity (Henann & Kamrin, PNAS 110, 6730, 2013).

Family ``nonlocal_fluidity``. The model carries a fluidity field g [1/s] with

* flow rule :math:`\dot\gamma = g\mu` (so the viscosity is :math:`\eta = p/g`),
  :math:`\mu = \bar\tau/p` the stress ratio;
* local fluidity :math:`g_{loc}(\mu, p) = \sqrt{p/\rho_s}\,(1 - \mu_s/\mu)/(b d)` for
  :math:`\mu > \mu_s`, else 0: with :math:`g = g_{loc}` the flow rule is the
  linearised local law :math:`\mu = \mu_s + bI`;
* cooperativity length :math:`\xi(\mu) = A d/\sqrt{|\mu - \mu_s|}`;
* steady fluidity equation :math:`\xi^2\nabla^2 g = g - g_{loc}`.

:math:`\xi` has a pole at :math:`\mu = \mu_s`, exactly where the flow changes from
fluid to creeping, so the equation is solved here in the form without it,

.. math:: (A d)^2\,\nabla^2 g = m(\mu)\,(g - g_{loc}(\mu, p)),
          \qquad m(\mu) \equiv (A d/\xi)^2 = |\mu - \mu_s|,

with a fixed coefficient on the Laplacian and a finite, continuous reaction
coefficient m. It is exact (no extra parameter) and keeps the local limit
A = 0 regular too (the equation becomes g = g_loc). The closure
``henann_kamrin_capped`` is instead the C¹ cap of Henann's Abaqus UEL, for
comparing with runs of that code: :math:`\xi/d = \xi_{cap} - a(\mu-\mu_s)^2` for
:math:`|\mu - \mu_s| < \delta\mu = (5A/(4\xi_{cap}))^2`, :math:`a = A/(4\delta\mu^{5/2})`,
so that m stays above :math:`(A/\xi_{cap})^2`; it changes m only within
:math:`\delta\mu` (3.6e-7 for the defaults) of :math:`\mu_s`.

A closure is the pointwise pair ``func(mu, par) -> (G, m)`` with the
dimensionless local fluidity :math:`G = g_{loc} d/\sqrt{p/\rho_s}` and the
weight m, and ``deriv(mu, par) -> (dG/dmu, dm/dmu)``. ``par`` starts with
``(mu_s, b, A)`` in every closure. The dimensional helpers below
(:func:`local_fluidity`, :func:`local_fluidity_prime`, :func:`cooperativity_length`,
:func:`flow_rule`) add p, rho_s and d. Both pieces have a kink at mu_s (G is
C⁰ there, m is |mu - mu_s|); the derivatives return the right-hand (G) and the
zero (m, exactly at mu_s) one-sided values.

:data:`MODEL_PARAMETERS` and :func:`check_model_parameters` hold what a model
factory needs (names, defaults, allowed ranges); the packing fraction enters
only through the load (hydrostatic pressure).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from numba import njit

from .._checks import check_range, check_scalar
from ._registry import Closure, Registry

NONLOCAL_FLUIDITY = Registry(
    "nonlocal_fluidity", "(g_loc d / sqrt(p / rho_s), (A d / xi)^2)(mu, par)"
)

HENANN_KAMRIN_2013 = "D. L. Henann and K. Kamrin, Proc. Natl. Acad. Sci. USA 110, 6730 (2013)"
#: glass-bead constants mu_s, b, A of Henann's input files (V-code); b is the slope at
#: I = 0 of Jop's mu(I) with mu_2 = 0.6435, I_0 = 0.279: (mu_2 - mu_s) / I_0 = 0.93763
GLASS_BEADS = (0.3819, 0.9377, 0.48)
#: xi_cap (in grain diameters) of Henann's UEL
XI_CAP = 1000.0
#: packing fraction of Henann's gravity load (V-code)
PACKING_FRACTION = 0.62
#: densest sphere packing, the bound on the packing fraction
_FCC = math.pi / (3.0 * math.sqrt(2.0))


@njit(cache=True)
def _local(mu, mu_s, b):
    if mu <= mu_s:
        return 0.0, 0.0
    return (1.0 - mu_s / mu) / b, mu_s / (b * mu * mu)


@njit(cache=True)
def henann_kamrin(mu, par):
    mu_s, b = par[0], par[1]
    return _local(mu, mu_s, b)[0], abs(mu - mu_s)


@njit(cache=True)
def henann_kamrin_prime(mu, par):
    mu_s, b = par[0], par[1]
    dm = 0.0 if mu == mu_s else math.copysign(1.0, mu - mu_s)
    return _local(mu, mu_s, b)[1], dm


@njit(cache=True)
def _capped_weight(mu, par):
    """(m, dm/dmu) of the UEL cap; the exact |mu - mu_s| outside the cap."""
    mu_s, a_coop, xi_cap = par[0], par[2], par[3]
    excess = mu - mu_s
    delta = (1.25 * a_coop / xi_cap) ** 2
    if a_coop == 0.0 or abs(excess) >= delta:
        return abs(excess), (0.0 if excess == 0.0 else math.copysign(1.0, excess))
    a = a_coop / (4.0 * delta**2.5)
    xi = xi_cap - a * excess * excess
    return (a_coop / xi) ** 2, 4.0 * a * a_coop * a_coop * excess / xi**3


@njit(cache=True)
def henann_kamrin_capped(mu, par):
    return _local(mu, par[0], par[1])[0], _capped_weight(mu, par)[0]


@njit(cache=True)
def henann_kamrin_capped_prime(mu, par):
    return _local(mu, par[0], par[1])[1], _capped_weight(mu, par)[1]


@njit(cache=True)
def local_fluidity(mu, p, rho_s, d, par):
    """g_loc [1/s] at stress ratio ``mu``, pressure ``p`` [Pa] (``par`` = (mu_s, b, ...))."""
    return math.sqrt(p / rho_s) / d * _local(mu, par[0], par[1])[0]


@njit(cache=True)
def local_fluidity_prime(mu, p, rho_s, d, par):
    """(dg_loc/dmu, dg_loc/dp); the mu-derivative is the right-hand one at mu_s."""
    scale = math.sqrt(p / rho_s) / d
    value, slope = _local(mu, par[0], par[1])
    return scale * slope, 0.5 * scale * value / p


@njit(cache=True)
def cooperativity_length(mu, d, par):
    """xi = A d / sqrt|mu - mu_s| [m], without a cap (inf at mu = mu_s)."""
    excess = abs(mu - par[0])
    if excess == 0.0:
        return math.inf
    return par[2] * d / math.sqrt(excess)


@njit(cache=True)
def flow_rule(g, mu):
    """Shear rate [1/s] of fluidity ``g`` at stress ratio ``mu``."""
    return g * mu


_COMMON = dict(
    family="nonlocal_fluidity",
    reference=HENANN_KAMRIN_2013,
    provenance="V-code",
    nu_range=(0.0, None),
)

for _closure in (
    Closure(
        "henann_kamrin", func=henann_kamrin, deriv=henann_kamrin_prime, code=0,
        params=("mu_s", "b", "A"), defaults=GLASS_BEADS,
        notes="exact cooperativity, equation written as (A d)^2 lap g = |mu - mu_s| "
        "(g - g_loc): no pole at mu_s and a regular local limit A = 0. Glass-bead "
        "constants of Henann's input files; b = (mu_2 - mu_s)/I_0 of Jop's law. The local "
        "branch mu_s + b I stays within 1 % of Jop's mu(I) for I below 0.037",
        **_COMMON,
    ),
    Closure(
        "henann_kamrin_capped", func=henann_kamrin_capped, deriv=henann_kamrin_capped_prime,
        code=1, params=("mu_s", "b", "A", "xi_cap"), defaults=(*GLASS_BEADS, XI_CAP),
        notes="Henann's UEL cap: xi/d = xi_cap - a (mu - mu_s)^2 within "
        "delta = (5 A / (4 xi_cap))^2 of mu_s (C^1 join, a = A / (4 delta^2.5)), so "
        "(A d / xi)^2 >= (A / xi_cap)^2; xi_cap in grain diameters",
        **_COMMON,
    ),
):
    NONLOCAL_FLUIDITY.register(_closure)


# data for a model factory ---------------------------------------------------------------


@dataclass(frozen=True)
class ParameterRange:
    """Allowed interval of a model parameter, with open or closed ends."""

    low: float
    high: float
    low_open: bool = True
    high_open: bool = True
    meaning: str = ""

    def check(self, name: str, value) -> float:
        value = check_scalar(name, value)
        check_range(name, value, self.low, self.high, low_open=self.low_open,
                    high_open=self.high_open)
        return value


#: every parameter a ``nonlocal`` model takes, with its allowed range (defaults are in
#: the closures and in :data:`PACKING_FRACTION`)
MODEL_PARAMETERS = {
    "mu_s": ParameterRange(0.0, math.inf, meaning="static stress ratio [-]"),
    "b": ParameterRange(0.0, math.inf, meaning="slope of the local law mu = mu_s + b I [-]"),
    "A": ParameterRange(0.0, math.inf, low_open=False,
                        meaning="nonlocal amplitude [-] (0: the local limit)"),
    "xi_cap": ParameterRange(0.0, math.inf, meaning="cap of xi / d (capped closure) [-]"),
    "packing_fraction": ParameterRange(0.0, _FCC, high_open=False,
                                       meaning="uniform packing fraction of the load [-]"),
}


def check_model_parameters(closure: Closure, par, packing_fraction: float) -> float:
    """Check a nonlocal closure's parameters and the packing fraction; return the latter.

    Raises:
        ValueError: naming the parameter and its allowed range.
    """
    for name, value in zip(closure.params, par, strict=True):
        MODEL_PARAMETERS[name].check(name, value)
    return MODEL_PARAMETERS["packing_fraction"].check("packing_fraction", packing_fraction)
