"""Verdicts say yes, no or not decided, and every answer but yes says why; fits say why they
could not be made; stress exponents are fitted per regime of the sheared wall."""

import json

import numpy as np
import pytest

from granpde.analysis import Profile, regimes
from granpde.analysis.regimes import FAILURES, fit_decay_length, stress_exponents_by_regime
from granpde.experiments import (
    ANSWERS,
    Verdict,
    check_exponential_fluctuations,
    check_fluctuation_exponent,
    check_rate_independent_profile,
    check_rate_independent_stress,
    check_shear_band,
)

D = 1e-3  # grain diameter [m]


def planar(q_u, q_t=None, *, width=20.0, cells=200, speed=1.0, nu=0.55, pressure=1e3,
           wall_stress=None, rate=None):
    """A planar Profile on ``width`` grain diameters; q_u(y), q_t(y) of the distance y [d]."""
    y = (np.arange(cells) + 0.5) * width / cells
    u = speed * q_u(y)
    temp = None if q_t is None else (0.1 * speed) ** 2 * q_t(y)
    if rate is None:
        shear = -np.gradient(u, y * D)
    else:
        shear = rate(y) if callable(rate) else rate * np.ones_like(y)
    return Profile(y * D, u, temp, shear, diameter=D, density=2500.0, speed=speed,
                   nu=np.full_like(y, nu), pressure=np.full_like(y, pressure),
                   wall_stress=wall_stress, wall=0.0, far_wall=width * D, geometry="planar")


def test_a_verdict_that_is_not_yes_needs_a_reason():
    assert Verdict("shear_band", True, 1.0, "l_u <= 10 d").answer == "yes"
    for reproduced in (False, None):
        with pytest.raises(ValueError, match="needs a reason"):
            Verdict("shear_band", reproduced, None, "l_u <= 10 d")
        verdict = Verdict("shear_band", reproduced, None, "l_u <= 10 d", "why")
        assert verdict.answer == ANSWERS[reproduced]
        assert json.loads(json.dumps(verdict.as_dict()))["answer"] == verdict.answer
    assert set(ANSWERS.values()) == {"yes", "no", "not decided"}


@pytest.mark.parametrize(("q", "window", "failure", "words"), [
    (lambda x: np.exp(x / 3.0), (0.0, 10.0), "no_decay", "does not decay"),
    (lambda x: np.exp(-x / 50.0), None, "no_decay", "falls only to"),
    (lambda x: -np.exp(-x), None, "no_data", "no positive wall value"),
    (lambda x: np.exp(-x / 1e-3), None, "unresolved", "within one cell"),
    (lambda x: np.exp(-x / 2.0), (0.0, 3.0), "short_window", "fewer than the 2 required"),
])
def test_a_refused_fit_names_its_failure(q, window, failure, words):
    x = np.linspace(0.0, 10.0, 50)
    fit = fit_decay_length(x, q(x), window=window)
    assert not fit.ok
    assert fit.failure == failure
    assert failure in FAILURES
    assert words in fit.reason
    assert (fit.provisional is not None) is (failure == "short_window")
    json.dumps(fit.as_dict(), allow_nan=False)


def test_a_short_window_keeps_the_length_it_would_have_given():
    x = np.linspace(0.0, 3.0, 40)
    fit = fit_decay_length(x, np.exp(-x / 2.0), window=(0.0, 3.0))
    assert fit.provisional == pytest.approx(2.0, rel=1e-9)
    assert "spans 1.5 decay lengths of 2" in fit.reason


def test_few_points_are_unresolved():
    x = np.linspace(0.0, 10.0, 50)
    fit = fit_decay_length(x, np.exp(-x / 2.0), window=(0.0, 0.5))
    assert fit.failure == "unresolved"
    assert "fewer than 5" in fit.reason


def test_a_band_too_wide_for_the_gap_is_no_band_and_says_why():
    # l = 3.5 d in a 20 d gap: the tail from u/V = 0.1 (8.1 d) to two lengths before the far
    # wall (13 d) spans 1.4 lengths
    verdict = check_shear_band(planar(lambda y: np.exp(-y / 3.5)))
    assert verdict.answer == "no"
    assert verdict.value is None
    assert "fitting window of u/V" in verdict.reason
    assert "fewer than the 2 required" in verdict.reason


def test_a_band_sharper_than_the_grid_is_not_decided():
    verdict = check_shear_band(planar(lambda y: np.exp(-y / 0.01), cells=40))
    assert verdict.answer == "not decided"
    assert "within one cell" in verdict.reason


def test_a_wide_band_is_no_with_the_number_against_the_threshold():
    verdict = check_shear_band(planar(lambda y: np.exp(-y / 12.0), width=200.0, cells=800))
    assert verdict.answer == "no"
    assert verdict.value == pytest.approx(12.0, rel=1e-6)
    assert verdict.reason == f"l_u = {verdict.value:.3g} d > 10 d"


def test_fluctuations_too_slow_for_the_gap_are_not_decided():
    prof = planar(lambda y: np.exp(-y), lambda y: np.exp(-2.0 * y / 3.5))  # sqrt(T): 3.5 d
    verdict = check_exponential_fluctuations(prof)
    assert verdict.answer == "not decided"
    assert "fitting window of sqrt(T)" in verdict.reason
    growing = planar(lambda y: np.exp(-y), lambda y: np.exp(y / 5.0))
    assert check_exponential_fluctuations(growing).answer == "no"


def test_without_a_temperature_facts_3_and_4_are_not_decided():
    prof = planar(lambda y: np.exp(-y))
    for check in (check_exponential_fluctuations, check_fluctuation_exponent):
        verdict = check(prof)
        assert verdict.answer == "not decided"
        assert "no granular temperature" in verdict.reason


def test_a_missed_exponent_says_by_how_much():
    # sqrt(T) ~ shear_rate^0.5 exactly: |n - 0.4| = 0.1
    prof = planar(lambda y: np.exp(-y / 2.0), lambda y: np.exp(-y / 2.0),
                  rate=lambda y: np.exp(-y / 2.0) / (2.0 * D))
    verdict = check_fluctuation_exponent(prof)
    assert verdict.answer == "no"
    assert verdict.value == pytest.approx(0.5, abs=1e-12)
    assert "|n - 0.4| = 0.1 > 0.05" in verdict.reason


def test_sweep_checks_with_one_speed_are_not_decided():
    one = [planar(lambda y: np.exp(-y), wall_stress=3.0)]
    for check in (check_rate_independent_profile, check_rate_independent_stress):
        verdict = check(one)
        assert verdict.answer == "not decided"
        assert "two or more" in verdict.reason


def test_a_rate_dependent_stress_names_its_exponent_and_speeds():
    speeds = np.array([0.1, 1.0, 10.0])
    verdict = check_rate_independent_stress(speeds=speeds, stresses=4.0 * speeds**2)
    assert verdict.answer == "no"
    assert verdict.reason == "|n| = 2 >= 0.2 over V = 0.1 to 10 m/s"


def test_a_rate_dependent_profile_names_the_speeds_that_differ():
    sweep = [planar(lambda y: np.exp(-y), speed=1.0), planar(lambda y: np.exp(-y / 2.0), speed=3.0)]
    verdict = check_rate_independent_profile(sweep)
    assert verdict.answer == "no"
    assert "V = 3 m/s differs from u/V at V = 1 m/s" in verdict.reason


def _sweep_through_two_regimes():
    """Wall inertial number I = 0.158 V: dense liquid up to 0.1 m/s, gas-like from 1 m/s;
    a Coulomb plateau (50 Pa) in the first, Bagnold (500 V^2 Pa) in the second."""
    speeds = (0.01, 0.03, 0.1, 1.0, 3.0, 10.0)
    stress = {v: 50.0 if v <= 0.1 else 500.0 * v**2 for v in speeds}
    return [planar(lambda y: np.exp(-y), speed=v, rate=100.0 * v, wall_stress=stress[v])
            for v in speeds]


def test_stress_exponents_are_fitted_per_regime_of_the_wall():
    sweep = _sweep_through_two_regimes()
    assert [regimes.wall_regime(p) for p in sweep] == ["dense_liquid"] * 3 + ["gas_like"] * 3
    fits = stress_exponents_by_regime(sweep)
    assert list(fits) == ["dense_liquid", "gas_like"]
    assert fits["dense_liquid"].value == pytest.approx(0.0, abs=1e-12)
    assert fits["gas_like"].value == pytest.approx(2.0, abs=1e-12)
    assert fits["dense_liquid"].window == pytest.approx((0.01, 0.1))
    one_law = check_rate_independent_stress(sweep)
    assert 0.2 < one_law.value < 2.0  # one power law averages the two laws
    assert one_law.answer == "no"


def test_a_regime_met_at_one_speed_has_no_fit():
    sweep = _sweep_through_two_regimes()[2:]  # 0.1 m/s alone in the dense-liquid regime
    fits = stress_exponents_by_regime(sweep)
    assert fits["dense_liquid"].value is None
    assert fits["dense_liquid"].failure == "no_data"
    assert fits["gas_like"].value == pytest.approx(2.0, abs=1e-12)
