"""Error estimates on sequences with known errors, and the resampling they rest on."""

from __future__ import annotations

import math

import numpy as np
import pytest

from granpde.planner import errors
from granpde.planner.errors import Profiles, pair_estimate

R_IN, R_OUT = 0.05, 0.07


def centres(n: int) -> np.ndarray:
    h = (R_OUT - R_IN) / n
    return R_IN + h * (np.arange(n) + 0.5)


def test_resample_is_exact_for_polynomials_of_degree_seven():
    rng = np.random.default_rng(3)
    coef = rng.normal(size=8)
    fine, coarse = centres(64), centres(32)
    x = (fine - R_IN) / (R_OUT - R_IN)
    values = np.polynomial.polynomial.polyval(x, coef)[None, :]
    got = errors.resample(fine, values, coarse)[0]
    want = np.polynomial.polynomial.polyval((coarse - R_IN) / (R_OUT - R_IN), coef)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-11 * np.max(np.abs(want)))
    again = errors.resample(fine, values, coarse)[0]  # the cached stencil
    np.testing.assert_array_equal(got, again)


def synthetic(cells: int, order: int, amplitude: float = 1e-3) -> Profiles:
    """Profiles of an exact solution plus an error amplitude * (32 / cells)^order * g(r)."""
    r = centres(cells)
    x = (r - R_IN) / (R_OUT - R_IN)
    err = amplitude * (32 / cells) ** order
    u = 1.0 - x + err * np.sin(3 * x)
    temp = 0.1 * np.exp(-2 * x) * (1 + err * np.cos(2 * x))
    nu = 0.5 + 0.05 * x + err * 0.05 * x**2
    return Profiles(100.0 * (1 + err), r, np.array([u, temp, nu]), 0.63, 1.0)


def exact_error(cells: int, order: int) -> errors.Error:
    exact = synthetic(4096, order, amplitude=0.0)
    return errors.difference(synthetic(cells, order), exact)


@pytest.mark.parametrize("order", [2, 4, 6])
def test_three_grids_show_the_order_and_bound_the_error(order):
    grids = [synthetic(n, order) for n in (32, 64, 128)]
    est = pair_estimate(grids, order)
    true = exact_error(128, order)
    assert est.reliable
    assert abs(est.observed_order - order) < 0.05
    for a, b in ((est.error.stress, true.stress), (est.error.profiles, true.profiles)):
        assert b <= a <= 1.5 * b  # Roache's factor 1.25 on an exact sequence


@pytest.mark.parametrize("order", [2, 6])
def test_two_grids_bound_the_error_with_the_factor_three(order):
    est = pair_estimate([synthetic(n, order) for n in (32, 64)], order)
    true = exact_error(64, order)
    assert math.isnan(est.observed_order)
    assert true.value <= est.error.value <= 3.5 * true.value


def test_slower_convergence_than_the_order_is_flagged_and_still_bounded():
    """A sixth-order run converging at first order: unreliable, estimated at the observed
    rate (so the estimate still covers the error)."""
    grids = [synthetic(n, 1) for n in (32, 64, 128)]
    est = pair_estimate(grids, 6)
    assert not est.reliable
    assert "asymptotic" in est.why
    assert est.error.value >= exact_error(128, 1).value


def test_an_unresolved_pair_is_flagged():
    est = pair_estimate([synthetic(n, 2, amplitude=2.0) for n in (32, 64)], 2)
    assert not est.reliable
    assert "under-resolve" in est.why


def test_floors_of_round_off_and_of_stalled_solves():
    grids = [synthetic(n, 6, amplitude=0.0) for n in (32, 64)]
    assert pair_estimate(grids, 6).error.value == errors.NOISE
    stalled = pair_estimate(grids, 6, stalled=True)
    assert stalled.error.value == errors.STALL_NOISE == stalled.floor


def test_grids_must_double():
    with pytest.raises(ValueError, match="double"):
        pair_estimate([synthetic(32, 2), synthetic(96, 2)], 2)
