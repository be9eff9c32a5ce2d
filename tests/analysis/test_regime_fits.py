"""Decay-length and power-law fits: exact recovery, calibrated errors, the §6.3 solution."""

import json
import math

import numpy as np
import pytest
from dense_limit import planar_profile, planar_profiles
from hypothesis import given
from hypothesis import strategies as st

from granpde.analysis import analyze, decay_length, fit_decay_length, fit_power_law
from granpde.analysis.regimes import fluctuation_exponent, stress_exponent


def _json(fit):
    return json.dumps(fit.as_dict(), allow_nan=False)


# --- exact synthetic data -----------------------------------------------------------------


@given(ell=st.floats(0.3, 20.0), amplitude=st.floats(1e-3, 1e3), cells=st.integers(150, 400))
def test_exponential_recovers_length_within_its_uncertainty(ell, amplitude, cells):
    x = np.linspace(0.0, 20.0 * ell, cells)
    fit = fit_decay_length(x, amplitude * np.exp(-x / ell))
    assert fit.ok, fit.reason
    assert abs(fit.value - ell) <= 3.0 * fit.stderr + 1e-10 * ell
    assert fit.interval[0] <= fit.value <= fit.interval[1]
    assert fit.r_squared == pytest.approx(1.0, abs=1e-12)
    # the automatic window is the tail between a tenth and a millionth of the wall value
    ratio = np.exp(-np.asarray(fit.window) / ell)
    assert ratio[0] <= 0.1
    assert ratio[1] >= 1e-6
    assert ratio[0] > 0.1 * math.exp(-20.0 / (cells - 1)) - 1e-12  # first cell below 0.1


@given(n=st.floats(-3.0, 3.0), amplitude=st.floats(1e-3, 1e3), points=st.integers(3, 50))
def test_power_law_recovers_exponent(n, amplitude, points):
    x = np.geomspace(1e-2, 1e3, points)
    fit = fit_power_law(x, amplitude * x**n)
    assert fit.value == pytest.approx(n, abs=1e-10)
    assert fit.stderr < 1e-10
    assert fit.window == pytest.approx((1e-2, 1e3))


def test_two_points_give_an_exponent_without_uncertainty():
    fit = stress_exponent([1.0, 10.0], [3.0, 300.0])
    assert fit.value == pytest.approx(2.0)
    assert fit.stderr is None
    assert fit.interval is None
    assert "two points" in fit.reason
    _json(fit)


def test_constant_stress_has_exponent_zero_and_undefined_r_squared():
    fit = stress_exponent([0.1, 1.0, 10.0], [5.0, 5.0, 5.0])
    assert fit.value == pytest.approx(0.0, abs=1e-14)
    assert fit.r_squared is None
    _json(fit)


# --- calibrated uncertainties on noisy data ----------------------------------------------


def test_decay_length_uncertainty_is_calibrated(rng):
    """Gaussian noise on ln q: the 95 % interval covers the true ell at its nominal rate."""
    ell, sigma, trials = 2.5, 0.05, 400
    x = np.linspace(0.0, 10.0, 25)
    fits = [fit_decay_length(x, np.exp(0.3 - x / ell + sigma * rng.standard_normal(x.size)),
                             window=(0.0, 10.0)) for _ in range(trials)]
    assert all(f.ok for f in fits)
    inside = np.mean([f.interval[0] <= ell <= f.interval[1] for f in fits])
    one_se = np.mean([abs(f.value - ell) <= f.stderr for f in fits])
    # binomial sd at 400 trials: 0.011 (95 %) and 0.023 (68 %)
    assert 0.92 <= inside <= 0.98
    assert 0.61 <= one_se <= 0.76


def test_power_law_uncertainty_is_calibrated(rng):
    n, sigma, trials = 0.4, 0.1, 400
    x = np.geomspace(1.0, 1e3, 20)
    fits = [fit_power_law(x, 2.0 * x**n * np.exp(sigma * rng.standard_normal(x.size)))
            for _ in range(trials)]
    inside = np.mean([f.interval[0] <= n <= f.interval[1] for f in fits])
    one_se = np.mean([abs(f.value - n) <= f.stderr for f in fits])
    assert 0.92 <= inside <= 0.98
    assert 0.61 <= one_se <= 0.76


# --- windows and refusals ----------------------------------------------------------------


def test_user_window_is_used_as_given():
    x = np.linspace(0.0, 10.0, 101)
    q = np.where(x < 5.0, np.exp(-x), np.exp(-5.0 - (x - 5.0) / 2.0))
    assert fit_decay_length(x, q, window=(0.0, 4.9)).value == pytest.approx(1.0)
    fit = fit_decay_length(x, q, window=(5.0, 10.0))
    assert fit.value == pytest.approx(2.0)
    assert fit.window == pytest.approx((5.0, 10.0))


def test_far_margin_drops_the_cells_near_the_far_wall():
    x = np.linspace(0.0, 30.0, 301)
    fit = fit_decay_length(x, np.exp(-x / 2.0), far_margin=2.0)
    assert fit.window[1] <= 30.0 - 2.0 * fit.value + 1e-12
    fit = fit_decay_length(x, np.exp(-x / 2.0), far_margin=2.0, end=40.0)
    assert fit.window[1] == pytest.approx(27.6, abs=0.1)  # q = 1e-6 comes first


@pytest.mark.parametrize(("q", "words"), [
    (lambda x: 1.0 + 0.0 * x, "falls only to 1"),
    (lambda x: np.exp(-x / 50.0), "falls only to"),
    (lambda x: -np.exp(-x), "no positive wall value"),
])
def test_fit_refusals_give_reasons_and_no_nan(q, words):
    x = np.linspace(0.0, 10.0, 50)
    fit = fit_decay_length(x, q(x))
    assert not fit.ok
    assert fit.value is None
    assert words in fit.reason
    _json(fit)


def test_growing_profile_does_not_decay():
    x = np.linspace(0.0, 10.0, 50)
    fit = fit_decay_length(x, np.exp(x / 3.0), window=(0.0, 10.0))
    assert not fit.ok
    assert "does not decay" in fit.reason


def test_window_shorter_than_min_span_is_refused():
    x = np.linspace(0.0, 3.0, 40)
    fit = fit_decay_length(x, np.exp(-x / 2.0), window=(0.0, 3.0))
    assert not fit.ok
    assert "min_span" in fit.reason
    assert fit.r_squared == pytest.approx(1.0)
    assert fit_decay_length(x, np.exp(-x / 2.0), window=(0.0, 3.0), min_span=1.0).ok


def test_argument_checks():
    x = np.linspace(0.0, 1.0, 5)
    with pytest.raises(ValueError, match="stop < start"):
        fit_decay_length(x, np.exp(-x), start=1e-6, stop=0.1)
    with pytest.raises(ValueError, match="increase"):
        fit_decay_length(x[::-1], np.exp(-x))
    with pytest.raises(ValueError, match="confidence"):
        fit_power_law(x + 1.0, x + 1.0, confidence=1.0)
    with pytest.raises(ValueError, match="equal length"):
        fit_power_law(x, x[:-1])


# --- the planar dense-limit solution (docs/physics/exact.rst) -------------------------


@pytest.mark.parametrize("beta", [1.5, 1.75, 2.5])
def test_dense_limit_solves_the_energy_balance(beta):
    """The fixture itself: 2K w'' + S w^(2 beta - 1) - G w = 0 with l = sqrt(2K/G)."""
    ell, y = 2.4, np.linspace(0.0, 20.0, 4001)
    w, g, u = planar_profiles(beta, ell, 0.3, y)
    big_g = 1.0
    k, s = 0.5 * ell**2 * big_g, beta * big_g  # w_max = 1
    h = y[1] - y[0]
    wpp = (w[2:] - 2.0 * w[1:-1] + w[:-2]) / h**2
    residual = 2.0 * k * wpp + s * w[1:-1] ** (2.0 * beta - 1.0) - big_g * w[1:-1]
    assert np.max(np.abs(residual)) < 1e-5 * np.max(w)
    np.testing.assert_allclose(g, w ** (2.0 * beta - 1.0), rtol=1e-12)
    np.testing.assert_allclose(-np.gradient(u, y)[1:-1], g[1:-1], rtol=2e-4, atol=1e-12)


def test_dense_limit_fluctuation_length_and_exponent():
    beta, ell = 1.75, 2.4
    prof = planar_profile(beta, ell)
    fit = decay_length(prof, "fluctuation")
    assert fit.value == pytest.approx(ell, rel=1e-3)
    exponent = fluctuation_exponent(prof)
    assert exponent.value == pytest.approx(1.0 / (2.0 * beta - 1.0), abs=1e-10)


def test_dense_limit_velocity_decays_2beta_minus_1_times_faster():
    """Ratio of decay lengths -> 2 beta - 1 = 2.5, converging as the window moves out.

    The tail corrections are O(e^(-2x)) against e^(-m x) for u (m = 10/3): they
    fall only as (u/u0)^0.6, hence 1.2 % at the default window, 0.4 % from a
    hundredth of the wall speed.
    """
    beta = 1.75
    prof = planar_profile(beta)
    errors = []
    for start in (1e-1, 1e-2, 1e-3):
        result = analyze(prof, start=start, stop=1e-8)
        ratio, stderr = result.decay_ratio
        assert stderr > 0
        errors.append(abs(ratio / (2.0 * beta - 1.0) - 1.0))
        g_ratio = result.decays["fluctuation"].value / result.decays["shear_rate"].value
        assert g_ratio == pytest.approx(2.0 * beta - 1.0, rel=2e-2)
    assert errors[0] < 2e-2
    assert errors[1] < 6e-3
    assert errors[0] > errors[1] > errors[2]
    json.dumps(result.as_dict(), allow_nan=False)


@given(beta=st.floats(1.5, 2.5), y0=st.floats(0.0, 1.0))
def test_dense_limit_ratio_and_exponent_for_any_beta(beta, y0):
    prof = planar_profile(beta, 2.4, y0, cells=300)
    result = analyze(prof, start=1e-2, stop=1e-8)
    ratio, _ = result.decay_ratio
    assert ratio == pytest.approx(2.0 * beta - 1.0, rel=1.5e-2)
    assert result.exponent.value == pytest.approx(1.0 / (2.0 * beta - 1.0), abs=1e-9)
