r"""Reference solution of the nonlocal-fluidity Couette cell, by shooting on the torque.

An annulus :math:`R_i < r < R_o`, the inner cylinder turning at :math:`\Omega`, the
outer at rest, no slip at both, uniform pressure p (no gravity, no centrifugal
term) and zero fluidity flux at both walls. The torque balance makes the stress
ratio known once the inner-wall stress ratio :math:`\mu_w` is:
:math:`\mu(r) = \mu_w R_i^2/r^2`. For that trial torque the fluidity equation of
:mod:`granpde.closures.nonlocal_fluidity`,

.. math:: (A d)^2\,\frac{1}{r}\bigl(r g'\bigr)' = m(\mu)\,(g - g_{loc}(\mu, p)),
          \qquad g'(R_i) = g'(R_o) = 0,

is *linear* in g. It is solved by Chebyshev collocation on two subdomains split at
the local band edge :math:`r_c = R_i\sqrt{\mu_w/\mu_s}` (where m and
:math:`g_{loc}` have their kinks, so each piece is analytic and the collocation
converges spectrally), with g and g' continuous across :math:`r_c`. The flow rule
gives :math:`-r\,d\omega/dr = g\mu`, so :math:`\omega(r) = \int_r^{R_o} g\mu\,dr'/r'`
(spectral quadrature) and :func:`scipy.optimize.brentq` adjusts :math:`\mu_w` until
:math:`\omega(R_i) = \Omega`. The error estimate is the change of the solution
from ``points`` to 1.5 ``points`` collocation points per subdomain.

:func:`local_couette` is the closed form of the local limit A = 0 (the linearised
law :math:`\mu = \mu_s + bI`): with :math:`q = \mu_w/\mu_s` and
:math:`s = \Omega b d/(\mu_s\sqrt{p/\rho_s})`, the band edge is inside the gap
when :math:`q - 1 - \ln q = 2s` has its root :math:`q < (R_o/R_i)^2`, and then

.. math:: \omega(r) = \frac{\mu_s\sqrt{p/\rho_s}}{b d}\Bigl[\frac{q R_i^2}{2}
          \Bigl(\frac{1}{r^2} - \frac{1}{r_c^2}\Bigr) - \ln\frac{r_c}{r}\Bigr]
          \quad (r < r_c), \qquad 0 \text{ beyond};

otherwise the band fills the gap (replace :math:`r_c` by :math:`R_o` and solve the
linear condition :math:`\omega(R_i) = \Omega` for :math:`\mu_w`).

The default cell is Henann's ``AnnularShear_2D_noGrav`` input (R_i = 60 mm,
R_o = 80 mm, d = 1 mm, p = 100 Pa, rho_s = 2450 kg/m^3,
:math:`\Omega = 10^{-3}\sqrt{p/\rho_s}/R_i`) with the glass-bead constants.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from functools import cache

import numpy as np
from numpy.polynomial import chebyshev
from scipy.interpolate import BarycentricInterpolator
from scipy.optimize import brentq
from scipy.special import lambertw

from .._checks import check_positive, check_scalar
from ..closures.nonlocal_fluidity import (
    GLASS_BEADS,
    NONLOCAL_FLUIDITY,
    PACKING_FRACTION,
    check_model_parameters,
)

__all__ = [
    "LocalCouette",
    "NonlocalCouetteCell",
    "NonlocalCouetteSolution",
    "local_couette",
    "solve_nonlocal_couette",
]


@dataclass(frozen=True)
class NonlocalCouetteCell:
    """The annular cell (SI units); ``omega=None`` is Henann's 1e-3 sqrt(p/rho_s)/R_i."""

    inner_radius: float = 0.060
    outer_radius: float = 0.080
    diameter: float = 1e-3
    pressure: float = 100.0
    density: float = 2450.0
    omega: float | None = None
    mu_s: float = GLASS_BEADS[0]
    b: float = GLASS_BEADS[1]
    A: float = GLASS_BEADS[2]
    closure: str = "henann_kamrin"

    def __post_init__(self):
        for name in ("inner_radius", "outer_radius", "diameter", "pressure", "density"):
            object.__setattr__(self, name, float(check_positive(name, getattr(self, name))))
        if self.outer_radius <= self.inner_radius:
            msg = (f"outer_radius must be > inner_radius = {self.inner_radius:g} m, "
                   f"got {self.outer_radius:g}")
            raise ValueError(msg)
        if self.omega is None:
            object.__setattr__(self, "omega", 1e-3 * self.velocity_scale / self.inner_radius)
        omega = check_scalar("omega", self.omega)
        if omega <= 0:
            msg = f"omega must be > 0 [rad/s], got {omega}"
            raise ValueError(msg)
        object.__setattr__(self, "omega", omega)
        closure = NONLOCAL_FLUIDITY.get(self.closure)
        check_model_parameters(closure, self.par, PACKING_FRACTION)

    @property
    def velocity_scale(self) -> float:
        """sqrt(p / rho_s) [m/s]."""
        return math.sqrt(self.pressure / self.density)

    @property
    def par(self) -> np.ndarray:
        return NONLOCAL_FLUIDITY.get(self.closure).par(mu_s=self.mu_s, b=self.b, A=self.A)

    def with_(self, **changes) -> NonlocalCouetteCell:
        return replace(self, **changes)


@dataclass(frozen=True)
class NonlocalCouetteSolution:
    """Steady state of a :class:`NonlocalCouetteCell`.

    Attributes:
        cell: the cell.
        r: collocation radii [m] (increasing; the band edge is one of them).
        omega: angular velocity [rad/s]; ``u_theta = r omega`` [m/s].
        fluidity: g [1/s]; ``mu``: stress ratio; ``shear_rate``: g mu [1/s].
        wall_stress_ratio: mu at the inner wall.
        torque: torque on the inner cylinder per unit height, 2 pi R_i^2 mu_w p [N].
        band_edge: local band edge R_i sqrt(mu_w / mu_s) [m] (where mu = mu_s).
        error: max |omega - omega_coarse| / Omega against the coarser collocation.
        torque_error: relative change of the torque against the coarser collocation.
        points: collocation points per subdomain.
    """

    cell: NonlocalCouetteCell
    r: np.ndarray
    omega: np.ndarray
    u_theta: np.ndarray
    fluidity: np.ndarray
    mu: np.ndarray
    shear_rate: np.ndarray
    wall_stress_ratio: float
    torque: float
    band_edge: float
    error: float
    torque_error: float
    points: int
    _pieces: tuple = field(repr=False, default=())

    def profiles(self, r) -> dict[str, np.ndarray]:
        """omega, u_theta, fluidity and mu at radii ``r`` (spectral interpolation)."""
        r = np.asarray(r, dtype=float)
        cell = self.cell
        if np.any((r < cell.inner_radius) | (r > cell.outer_radius)):
            msg = f"r must lie in [{cell.inner_radius:g}, {cell.outer_radius:g}] m"
            raise ValueError(msg)
        omega, g = _evaluate(self._pieces, r)
        mu = self.wall_stress_ratio * (cell.inner_radius / r) ** 2
        return {"omega": omega, "u_theta": r * omega, "fluidity": g, "mu": mu}

    def radius_at(self, fraction: float) -> float:
        """Radius [m] where omega / Omega = ``fraction`` in (0, 1)."""
        if not 0.0 < fraction < 1.0:
            msg = f"fraction must lie in (0, 1), got {fraction!r}"
            raise ValueError(msg)
        cell = self.cell
        return brentq(lambda x: self.profiles(np.array([x]))["omega"][0] / cell.omega - fraction,
                      cell.inner_radius, cell.outer_radius, xtol=1e-15)


@dataclass(frozen=True)
class LocalCouette:
    """Closed-form local (A = 0) solution: wall stress ratio, band edge, omega(r)."""

    cell: NonlocalCouetteCell
    wall_stress_ratio: float
    band_edge: float

    def omega(self, r) -> np.ndarray:
        cell, r = self.cell, np.asarray(r, dtype=float)
        edge = np.minimum(r, self.band_edge)
        scale = cell.velocity_scale / (cell.b * cell.diameter)
        integral = (self.wall_stress_ratio * cell.inner_radius**2 / 2
                    * (1 / edge**2 - 1 / self.band_edge**2)
                    - cell.mu_s * np.log(self.band_edge / edge))
        return scale * integral


def local_couette(cell: NonlocalCouetteCell) -> LocalCouette:
    """The local linearised mu(I) Couette solution (closed form, see the module doc)."""
    s = cell.omega * cell.b * cell.diameter / (cell.mu_s * cell.velocity_scale)
    # q - ln q = 1 + 2 s, q > 1: the -1 branch of Lambert W, then one Newton step on
    # x - log1p(x) = 2 s (x = q - 1) written without cancellation in q - 1
    x = float(-lambertw(-math.exp(-1.0 - 2.0 * s), -1).real) - 1.0
    x -= (x - math.log1p(x) - 2.0 * s) * (1.0 + x) / x
    r_i, r_o = cell.inner_radius, cell.outer_radius
    if 1.0 + x < (r_o / r_i) ** 2:
        return LocalCouette(cell, cell.mu_s * (1.0 + x), r_i * math.sqrt(1.0 + x))
    # the band fills the gap: omega(R_i) = Omega is linear in mu_w
    mu_w = (2 * s * cell.mu_s + 2 * cell.mu_s * math.log(r_o / r_i)) / (1 - (r_i / r_o) ** 2)
    return LocalCouette(cell, mu_w, r_o)


# Chebyshev collocation -------------------------------------------------------------------


@cache
def _chebyshev(n: int):
    """Lobatto nodes t in [-1, 1] (increasing), d/dt, and the cumulative integral from -1."""
    t = -np.cos(np.pi * np.arange(n + 1) / n)
    w = (-1.0) ** np.arange(n + 1)
    w[0] *= 0.5
    w[-1] *= 0.5
    diff = t[:, None] - t[None, :]
    np.fill_diagonal(diff, 1.0)
    d = (w[None, :] / w[:, None]) / diff
    np.fill_diagonal(d, 0.0)
    np.fill_diagonal(d, -d.sum(axis=1))
    to_coefficients = np.linalg.inv(chebyshev.chebvander(t, n))
    antiderivative = chebyshev.chebint(np.eye(n + 1), lbnd=-1.0, axis=0)
    cumulative = chebyshev.chebvander(t, n + 1) @ antiderivative @ to_coefficients
    return t, d, cumulative


class _Trial:
    """The linear fluidity problem and omega for one trial wall stress ratio."""

    def __init__(self, cell: NonlocalCouetteCell, mu_w: float, n: int):
        closure = NONLOCAL_FLUIDITY.get(cell.closure)
        par = cell.par
        r_i, r_o = cell.inner_radius, cell.outer_radius
        edge = r_i * math.sqrt(mu_w / cell.mu_s)
        cuts = [r_i, edge, r_o] if r_i < edge < r_o else [r_i, r_o]
        t, dt, cumulative = _chebyshev(n)
        k = len(cuts) - 1
        size = k * (n + 1)
        matrix, rhs = np.zeros((size, size)), np.zeros(size)
        self.r, self.d1, self.q = [], [], []
        for j in range(k):
            low, high = cuts[j], cuts[j + 1]
            half = 0.5 * (high - low)
            r = low + half * (t + 1.0)
            d1 = dt / half
            mu = mu_w * (r_i / r) ** 2
            terms = np.array([closure.func(x, par) for x in mu])
            g_loc = cell.velocity_scale / cell.diameter * terms[:, 0]
            block = slice(j * (n + 1), (j + 1) * (n + 1))
            operator = (cell.A * cell.diameter) ** 2 * (d1 @ d1 + d1 / r[:, None])
            matrix[block, block] = operator - np.diag(terms[:, 1])
            rhs[block] = -terms[:, 1] * g_loc
            self.r.append(r)
            self.d1.append(d1)
            self.q.append(cumulative * half)
        # zero flux at the walls; g and g' continuous at the band edge
        first, last = 0, size - 1
        matrix[first], rhs[first] = 0.0, 0.0
        matrix[first, : n + 1] = self.d1[0][0]
        matrix[last], rhs[last] = 0.0, 0.0
        matrix[last, size - n - 1:] = self.d1[-1][-1]
        if k == 2:
            left, right = n, n + 1
            matrix[left], matrix[right], rhs[left], rhs[right] = 0.0, 0.0, 0.0, 0.0
            matrix[left, left], matrix[left, right] = 1.0, -1.0
            matrix[right, : n + 1] = self.d1[0][-1]
            matrix[right, n + 1:] = -self.d1[1][0]
        g = np.linalg.solve(matrix, rhs)
        self.g = [g[j * (n + 1):(j + 1) * (n + 1)] for j in range(k)]
        self.mu = [mu_w * (r_i / r) ** 2 for r in self.r]
        self.mu_w, self.edge = mu_w, edge
        # omega(r) = integral from r to R_o of g mu / r'
        rates = [q @ (g * mu / r) for q, g, mu, r in zip(self.q, self.g, self.mu, self.r,
                                                          strict=True)]
        totals = [float(c[-1]) for c in rates]
        self.omega = [sum(totals[j + 1:]) + totals[j] - c for j, c in enumerate(rates)]
        self.inner_omega = sum(totals)

    def pieces(self):
        return tuple(
            (r[0], r[-1], BarycentricInterpolator(r, w), BarycentricInterpolator(r, g))
            for r, w, g in zip(self.r, self.omega, self.g, strict=True)
        )


def _evaluate(pieces, r):
    """omega and g at radii ``r`` from the subdomains' interpolants."""
    omega, g = np.empty_like(r), np.empty_like(r)
    for low, high, omega_of, g_of in pieces:
        inside = (r >= low) & (r <= high)
        omega[inside], g[inside] = omega_of(r[inside]), g_of(r[inside])
    return omega, g


def _shoot(cell: NonlocalCouetteCell, n: int) -> _Trial:
    def mismatch(excess):
        return _Trial(cell, cell.mu_s + excess, n).inner_omega / cell.omega - 1.0

    # the local solution's excess stress ratio is the first guess of the bracket
    high = max(local_couette(cell).wall_stress_ratio - cell.mu_s, 1e-12 * cell.mu_s)
    while mismatch(high) < 0.0:
        high *= 4.0
    excess = brentq(mismatch, 0.0, high, xtol=1e-15 * cell.mu_s, rtol=1e-14)
    return _Trial(cell, cell.mu_s + excess, n)


def _stitch(parts):
    """One array from the subdomains' node values (the shared band-edge node once)."""
    return np.concatenate([parts[0], *(x[1:] for x in parts[1:])])


def solve_nonlocal_couette(cell: NonlocalCouetteCell | None = None, *,
                           points: int = 48) -> NonlocalCouetteSolution:
    """Steady nonlocal Couette flow of ``cell`` (default: Henann's noGrav cell).

    Args:
        cell: the cell.
        points: Chebyshev intervals per subdomain (>= 12); the error estimate solves
            with 2/3 of them as well, so it bounds the error of the returned solution
            from above (by orders of magnitude where the convergence is fast).

    Returns:
        The :class:`NonlocalCouetteSolution`.
    """
    cell = NonlocalCouetteCell() if cell is None else cell
    if cell.A == 0.0:
        msg = "A must be > 0 for the nonlocal solution; its local limit A = 0 is local_couette"
        raise ValueError(msg)
    if isinstance(points, bool) or not isinstance(points, int) or points < 12:
        msg = f"points must be an integer >= 12, got {points!r}"
        raise ValueError(msg)
    fine, coarse = _shoot(cell, points), _shoot(cell, (2 * points) // 3)
    r, omega, g, mu = (_stitch(parts) for parts in (fine.r, fine.omega, fine.g, fine.mu))
    coarse_omega = _evaluate(coarse.pieces(), r)[0]
    return NonlocalCouetteSolution(
        cell, r, omega, r * omega, g, mu, g * mu, fine.mu_w,
        2.0 * math.pi * cell.inner_radius**2 * fine.mu_w * cell.pressure, fine.edge,
        error=float(np.max(np.abs(coarse_omega - omega))) / cell.omega,
        torque_error=abs(coarse.mu_w / fine.mu_w - 1.0), points=points, _pieces=fine.pieces(),
    )
