"""The Couette cell as F(x, μ) for :func:`~granpde.sweep.arclength.follow`.

x are the steady solver's unknowns (log T, logit ν, scaled u: the residual it
drives to zero, the rates times the time scale), cell-interleaved; μ is the
swept scene value, or its logarithm for a positive parameter. F_x comes from
the solver's banded finite-difference Jacobian, F_μ from a difference in μ.

This reads :class:`granpde.solvers.steady.SteadyProblem` (its ``residual``,
``jacobian``, ``interleave``), the solver's own description of the problem.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from ..pdes.couette import CouettePDE
from ..scenes.couette import Couette
from ..solvers.steady import SteadyProblem

#: relative step of the difference quotient in μ
MU_STEP = 1e-7


class CouetteFamily:
    """The cell along one scene value: ``scene(value)`` builds the cell there."""

    def __init__(self, scene: Callable[[float], Couette], *, log: bool):
        self.scene, self.log = scene, log
        self._cache: dict[float, SteadyProblem] = {}

    def value(self, mu: float) -> float:
        return math.exp(mu) if self.log else mu

    def mu(self, value: float) -> float:
        return math.log(value) if self.log else value

    def problem(self, mu: float) -> SteadyProblem:
        if mu not in self._cache:
            if len(self._cache) > 8:
                self._cache.clear()
            self._cache[mu] = SteadyProblem(CouettePDE(self.scene(self.value(mu))))
        return self._cache[mu]

    def unknowns(self, mu: float, data: np.ndarray) -> np.ndarray:
        """x of the fields ``data`` (u, T, nu rows) at μ."""
        prob = self.problem(mu)
        return prob.interleave(prob.transforms.to_y(np.asarray(data, dtype=float)))

    def fields(self, mu: float, x: np.ndarray) -> np.ndarray:
        """The fields (u, T, nu rows) of x at μ."""
        prob = self.problem(mu)
        return prob.transforms.to_x(prob.deinterleave(x))[0]

    def residual(self, x: np.ndarray, mu: float) -> np.ndarray:
        prob = self.problem(mu)
        return prob.interleave(prob.residual(prob.deinterleave(x)))

    def jacobian(self, x: np.ndarray, mu: float) -> np.ndarray:
        prob = self.problem(mu)
        y = prob.deinterleave(x)
        r0 = prob.residual(y)
        ab = prob.jacobian(y, r0)
        n, bw = x.size, prob.bw
        dense = np.zeros((n, n + 1))
        for j in range(n):
            lo, hi = max(0, j - bw), min(n, j + bw + 1)
            dense[lo:hi, j] = ab[bw + lo - j:bw + hi - j, j]
        h = MU_STEP * max(1.0, abs(mu))
        dense[:, n] = (self.residual(x, mu + h) - prob.interleave(r0)) / h
        return dense
