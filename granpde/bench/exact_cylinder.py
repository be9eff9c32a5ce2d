r"""The exact Newtonian split-bottom cell: a Fourier-Bessel series, independent of the solver.

Steady azimuthal Stokes flow :math:`u_\theta(r, z)` solves
:math:`\partial_r(\tfrac1r\partial_r(ru)) + \partial_z^2u = 0` on
:math:`R_i < r < R_o, 0 < z < H` with :math:`u(R_i) = 0`, :math:`u(R_o) = \Omega R_o`,
:math:`u(r, 0) = \Omega r\,\mathrm{H}(r - R_s)` (the outer ring turns with the outer
cylinder) and a stress-free top :math:`\partial_z u(r, H) = 0`. With the Couette profile
:math:`u_C = Ar + B/r` carrying the side walls, the rest separates:
:math:`u = u_C + \sum_n c_n\phi_n(r)\cosh(k_n(H - z))/\cosh(k_nH)`, where
:math:`\phi_n = J_1(k_nr)Y_1(k_nR_i) - Y_1(k_nr)J_1(k_nR_i)` are the order-1
Bessel eigenfunctions (:math:`\phi'' + \phi'/r - \phi/r^2 = -k^2\phi`) vanishing at
:math:`R_i` and, for the roots :math:`k_n` of :math:`\phi(R_o) = 0`, at :math:`R_o`;
they are orthogonal with weight r, so
:math:`c_n = \int(\Omega r\mathrm{H}(r-R_s) - u_C)\phi_n r\,dr / \int\phi_n^2 r\,dr`
(Gauss-Legendre quadrature split at :math:`R_s`). The cosh ratio is evaluated as
:math:`e^{-kz}(1 + e^{-2k(H-z)})/(1 + e^{-2kH})` (no overflow).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from scipy.optimize import brentq
from scipy.special import j1, y1


@dataclass(frozen=True)
class SplitBottomSeries:
    """The series solution of a Newtonian split-bottom cell with ``terms`` terms."""

    r_inner: float
    r_outer: float
    r_split: float
    height: float
    omega: float = 1.0
    terms: int = 200

    def _phi(self, k, r):
        return j1(k * r) * y1(k * self.r_inner) - y1(k * r) * j1(k * self.r_inner)

    @cached_property
    def roots(self) -> np.ndarray:
        """The first ``terms`` roots k_n of phi(R_o; k) = 0 (bracketed on a fine scan)."""
        gap = self.r_outer - self.r_inner
        ks = np.linspace(0.05, (self.terms + 2) * np.pi / gap, 40 * (self.terms + 2))
        f = self._phi(ks, self.r_outer)
        sign = np.nonzero(np.sign(f[:-1]) * np.sign(f[1:]) < 0)[0]
        roots = [brentq(lambda k: self._phi(k, self.r_outer), ks[i], ks[i + 1], xtol=1e-14)
                 for i in sign[:self.terms]]
        if len(roots) < self.terms:
            msg = f"found {len(roots)} of {self.terms} eigenvalues"
            raise RuntimeError(msg)
        return np.array(roots)

    def couette(self, r):
        """The side walls' Couette profile A r + B / r."""
        a = self.omega * self.r_outer**2 / (self.r_outer**2 - self.r_inner**2)
        return a * r - a * self.r_inner**2 / r

    @cached_property
    def coefficients(self) -> np.ndarray:
        """c_n by Gauss-Legendre quadrature on [R_i, R_s] and [R_s, R_o] separately (the
        floor's step at R_s), 8 points per half-wave of the last eigenfunction."""
        nodes, weights = np.polynomial.legendre.leggauss(8 * (self.terms + 8))
        out = np.empty(self.terms)
        pieces = [(self.r_inner, self.r_split, 0.0), (self.r_split, self.r_outer, self.omega)]
        for n, k in enumerate(self.roots):
            num = den = 0.0
            for lo, hi, turning in pieces:
                r = 0.5 * (hi - lo) * nodes + 0.5 * (hi + lo)
                w = 0.5 * (hi - lo) * weights
                phi = self._phi(k, r)
                num += np.sum(w * (turning * r - self.couette(r)) * phi * r)
                den += np.sum(w * phi**2 * r)
            out[n] = num / den
        return out

    def u_theta(self, r, z) -> np.ndarray:
        """u_theta at points (r, z) (broadcast)."""
        r, z = np.broadcast_arrays(np.asarray(r, dtype=float), np.asarray(z, dtype=float))
        total = self.couette(r)
        for k, c in zip(self.roots, self.coefficients, strict=True):
            decay = np.exp(-k * z) * (1 + np.exp(-2 * k * (self.height - z))) / (
                1 + np.exp(-2 * k * self.height))
            total = total + c * self._phi(k, r) * decay
        return total
