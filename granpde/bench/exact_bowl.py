r"""The exact Newtonian disc-impeller bowl: a Fourier-Bessel series in closed form,
independent of the solver.

Steady azimuthal Stokes flow :math:`u_\theta(r, z)` in a full cylinder
:math:`0 \le r \le R`, :math:`0 \le z \le H` solves
:math:`\partial_r(\tfrac1r\partial_r(ru)) + \partial_z^2u = 0` with :math:`u = 0` on the
axis, the floor :math:`u(r, 0) = \Omega r` on the disc :math:`r < R_d` and 0 on the
resting ring beyond, a stress-free lid :math:`\partial_z u(r, H) = 0`, and an outer
cylinder that either holds the material (``no_slip``, :math:`u(R) = 0`) or takes no shear
stress (``frictionless``, :math:`r\partial_r(u/r) = 0` at :math:`R`).

The order-1 Bessel functions :math:`J_1(kr)` solve the radial operator with
:math:`-k^2`; since :math:`r\,\mathrm d(J_1(kr)/r)/\mathrm dr = -krJ_2(kr)`, the wall
conditions pick the roots of :math:`J_1(kR) = 0` (no slip) or :math:`J_2(kR) = 0`
(frictionless; then the rigid rotation :math:`r`, the eigenvalue :math:`k = 0`, belongs to
the set too). With the lid, each mode decays from the floor as
:math:`\cosh(k(H - z))/\cosh(kH)`, and :math:`u = a_0r + \sum_n a_nJ_1(k_nr)\cosh(k_n(H
- z))/\cosh(k_nH)`. The modes are orthogonal with weight r, and both integrals are closed
forms: :math:`\int_0^{R_d}\Omega r^2J_1(kr)\,dr = \Omega R_d^2J_2(kR_d)/k` (from
:math:`(x^2J_2)' = x^2J_1`) and :math:`\int_0^RJ_1(kr)^2r\,dr = \tfrac{R^2}{2}J_2(kR)^2`
(no slip) or :math:`\tfrac{R^2}{2}J_1(kR)^2` (frictionless); the rigid part is
:math:`a_0 = \Omega(R_d/R)^4` with a frictionless wall (the rate at which the floor, its
disc driving and its ring braking, takes no net torque) and 0 otherwise. No quadrature,
no root search: scipy's tabulated Bessel zeros.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from scipy.special import jn_zeros, jv

WALLS = ("no_slip", "frictionless")


@dataclass(frozen=True)
class BowlSeries:
    """The series solution of a Newtonian bowl (full cylinder) with ``terms`` Bessel terms."""

    r_outer: float
    r_disc: float
    height: float
    omega: float = 1.0
    wall: str = "no_slip"
    terms: int = 60

    def __post_init__(self):
        if self.wall not in WALLS:
            msg = f"wall must be one of {', '.join(WALLS)}, got {self.wall!r}"
            raise ValueError(msg)
        if not 0 < self.r_disc <= self.r_outer:
            msg = f"r_disc must lie in (0, r_outer], got {self.r_disc}"
            raise ValueError(msg)

    @cached_property
    def roots(self) -> np.ndarray:
        """k_n: the zeros of J_1(k R) (no slip) or J_2(k R) (frictionless) over R."""
        order = 1 if self.wall == "no_slip" else 2
        return jn_zeros(order, self.terms) / self.r_outer

    @property
    def rigid(self) -> float:
        """a_0, the angular velocity of the rigid part [rad/s]."""
        return self.omega * (self.r_disc / self.r_outer) ** 4 if self.wall == "frictionless" \
            else 0.0

    @cached_property
    def coefficients(self) -> np.ndarray:
        """a_n = (Omega R_d^2 J_2(k R_d) / k) / (R^2 / 2 J_m(k R)^2), m = 2 (no slip) or 1."""
        k, big = self.roots, self.r_outer
        norm = 0.5 * big**2 * jv(2 if self.wall == "no_slip" else 1, k * big) ** 2
        return self.omega * self.r_disc**2 * jv(2, k * self.r_disc) / k / norm

    def u_theta(self, r, z) -> np.ndarray:
        """u_theta at points (r, z) (broadcast); the cosh ratio as
        e^{-kz}(1 + e^{-2k(H-z)})/(1 + e^{-2kH}), which cannot overflow."""
        r, z = np.broadcast_arrays(np.asarray(r, dtype=float), np.asarray(z, dtype=float))
        total = self.rigid * r
        for k, a in zip(self.roots, self.coefficients, strict=True):
            decay = np.exp(-k * z) * (1 + np.exp(-2 * k * (self.height - z))) / (
                1 + np.exp(-2 * k * self.height))
            total = total + a * jv(1, k * r) * decay
        return total
