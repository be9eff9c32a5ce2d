r"""Pseudo-arclength continuation on a problem with a known fold: the Bratu problem.

u'' + λ e^u = 0 on (0, 1), u(0) = u(1) = 0, has two solutions for λ below
λ_c = 3.513830719125162 and none above. Exactly, u(x) = -2 ln[cosh((x - 1/2) θ/2) /
cosh(θ/4)] with θ = √(2λ) cosh(θ/4), so u(1/2) = 2 ln cosh(θ/4); at the fold
θ/4 tanh(θ/4) = 1. The three-point discretisation moves both by O(h²).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from granpde.sweep.arclength import fd_jacobian, follow


def _bratu(n):
    h = 1.0 / (n + 1)
    off = np.ones(n - 1) / h**2

    def residual(u, lam):
        up = np.concatenate(([0.0], u, [0.0]))
        return (up[:-2] - 2 * up[1:-1] + up[2:]) / h**2 + lam * np.exp(u)

    def jacobian(u, lam):
        a = np.diag(-2 / h**2 + lam * np.exp(u)) + np.diag(off, 1) + np.diag(off, -1)
        return np.column_stack([a, np.exp(u)])

    def newton(lam, u):
        for _ in range(40):
            du = np.linalg.solve(jacobian(u, lam)[:, :-1], -residual(u, lam))
            u = u + du
            if np.max(np.abs(du)) < 1e-13:
                return u
        raise AssertionError("Newton did not converge")

    return residual, jacobian, newton


LAMBDA_C = 3.513830719125162


def test_exact_fold_value():
    x = brentq(lambda t: t * math.tanh(t) - 1.0, 0.5, 2.0, xtol=1e-15)  # x = θ/4 at the fold
    assert 8.0 * x**2 / math.cosh(x) ** 2 == pytest.approx(LAMBDA_C, rel=1e-13)


def _fold(n):
    residual, jacobian, newton = _bratu(n)
    u0 = newton(1.0, np.zeros(n))
    u1 = newton(1.1, u0)
    branch = follow(residual, jacobian, (1.0, u0), (1.1, u1), target=1.0, ds=0.1)
    assert branch.stop == "target"
    assert len(branch.folds) == 1
    return branch


def test_fold_converges_at_second_order_to_the_exact_value():
    cells = (20, 40, 80)
    h = [1.0 / (n + 1) for n in cells]
    folds = [_fold(n).folds[0] for n in cells]
    errors = [LAMBDA_C - f for f in folds]
    assert all(e > 0 for e in errors)  # the discrete fold lies below the exact one
    orders = [math.log(errors[i] / errors[i + 1]) / math.log(h[i] / h[i + 1]) for i in (0, 1)]
    assert all(1.9 < p < 2.1 for p in orders), orders
    extrapolated = (folds[2] * h[1]**2 - folds[1] * h[2]**2) / (h[1]**2 - h[2]**2)
    assert extrapolated == pytest.approx(LAMBDA_C, abs=2e-5)


def test_both_branches_match_the_exact_solutions():
    lam = 2.0
    roots = [brentq(lambda t: t - math.sqrt(2 * lam) * math.cosh(t / 4), a, b)
             for a, b in ((0.1, 4.0), (4.0, 20.0))]
    exact = [2 * math.log(math.cosh(t / 4)) for t in roots]
    errors = []
    for n in (21, 41):  # odd: a grid point at x = 1/2
        residual, jacobian, newton = _bratu(n)
        u0 = newton(1.0, np.zeros(n))
        branch = follow(residual, jacobian, (1.0, u0), (1.1, newton(1.1, u0)), ds=0.1,
                        steps=80)
        mu = np.array(branch.mu)
        crossings = np.flatnonzero(np.diff(np.sign(mu - lam)))
        assert crossings.size == 2, "the branch crosses lambda = 2 once on each side"
        centres = sorted(newton(lam, branch.x[k])[n // 2] for k in crossings)
        errors.append([abs(c - e) for c, e in zip(centres, exact, strict=True)])
    for low, high in zip(*errors, strict=True):
        assert 3.5 < low / high < 4.5  # second order on both branches


def test_finite_difference_jacobian_matches_the_analytic_one():
    residual, jacobian, newton = _bratu(12)
    u = newton(2.0, np.zeros(12))
    np.testing.assert_allclose(fd_jacobian(residual, u, 2.0), jacobian(u, 2.0),
                               rtol=1e-5, atol=1e-4)
