"""The five verified facts of Losert et al. (2000) and Bocquet et al. (2001), and their checks."""

import json
from types import SimpleNamespace

import numpy as np
import pytest
from dense_limit import planar_profile

from granpde.analysis import Profile
from granpde.experiments import (
    FACTS,
    FACTS_BY_ID,
    check_exponential_fluctuations,
    check_facts,
    check_fluctuation_exponent,
    check_rate_independent_profile,
    check_rate_independent_stress,
    check_shear_band,
)


def test_five_verified_facts_as_data():
    assert [f.number for f in FACTS] == [1, 2, 3, 4, 5]
    assert len(FACTS_BY_ID) == 5
    for fact in FACTS:
        assert fact.provenance == "[V-abs]"
        assert "1428" in fact.citation or "011307" in fact.citation
        json.dumps(fact.as_dict(), allow_nan=False)
    # the only measured number: dV ~ (dV/dy)^(0.40 +- 0.05)
    measured = [f for f in FACTS if f.measured is not None]
    assert [f.id for f in measured] == ["fluctuation_power_law"]
    assert measured[0].measured.interval == pytest.approx((0.35, 0.45))


def test_exact_dense_limit_reproduces_the_profile_facts():
    prof = planar_profile(1.75, 2.4)
    band = check_shear_band(prof)
    assert band.reproduced
    assert band.value == pytest.approx(2.4 / 2.5, rel=3e-2)
    fluct = check_exponential_fluctuations(prof)
    assert fluct.reproduced
    assert fluct.value > 0.9999
    exponent = check_fluctuation_exponent(prof)
    assert exponent.reproduced
    assert exponent.value == pytest.approx(0.4, abs=1e-9)
    for verdict in (band, fluct, exponent):
        assert verdict.reason is None
        json.dumps(verdict.as_dict(), allow_nan=False)


def test_stiffer_divergence_misses_the_measured_exponent():
    verdict = check_fluctuation_exponent(planar_profile(2.5, 2.4))
    assert not verdict.reproduced
    assert verdict.value == pytest.approx(0.25, abs=1e-9)
    assert check_fluctuation_exponent(planar_profile(2.5, 2.4), tolerance=0.2).reproduced


def _newtonian(speed=1.0):
    """Plane Couette flow of a Newtonian fluid: linear u, uniform T and shear rate."""
    y = (np.arange(40) + 0.5) * 0.25e-3
    ones = np.ones(40)
    return Profile(y, speed * (1.0 - y / 0.01), 0.01 * ones, -speed / 0.01 * ones,
                   diameter=1e-3, density=2500.0, speed=speed, wall=0.0, far_wall=0.01,
                   geometry="planar")


def test_newtonian_flow_reproduces_no_profile_fact():
    prof = _newtonian()
    for check in (check_shear_band, check_exponential_fluctuations, check_fluctuation_exponent):
        verdict = check(prof)
        assert not verdict.reproduced
        assert verdict.value is None
        assert verdict.reason
        json.dumps(verdict.as_dict(), allow_nan=False)


@pytest.mark.parametrize(("gap", "reproduced", "value"), [(20.0, False, None),
                                                          (200.0, False, 12.0),
                                                          (200.0, True, 8.0)])
def test_wide_bands_are_not_shear_bands(gap, reproduced, value):
    ell = 12.0 if value is None else value  # in d; d = 1 mm
    y = (np.arange(400) + 0.5) * gap / 400 * 1e-3
    u = np.exp(-y / (ell * 1e-3))
    prof = Profile(y, u, u, -u / (ell * 1e-3), diameter=1e-3, density=2500.0, speed=1.0,
                   wall=0.0, geometry="planar")
    verdict = check_shear_band(prof)
    assert verdict.reproduced is reproduced
    if value is None:  # a 12 d band in a 20 d gap fills it: no tail to fit
        assert verdict.value is None
        assert verdict.reason
    else:
        assert verdict.value == pytest.approx(value)


def _exponential(ell, speed):
    y = (np.arange(300) + 0.5) * 0.1e-3
    u = speed * np.exp(-y / (ell * 1e-3))
    return Profile(y, u, u**2, -u / (ell * 1e-3), diameter=1e-3, density=2500.0, speed=speed,
                   wall=0.0, geometry="planar")


def test_collapsed_profiles_are_rate_independent():
    verdict = check_rate_independent_profile([_exponential(1.0, 0.1), _exponential(1.0, 3.0)])
    assert verdict.reproduced
    assert verdict.value == pytest.approx(0.0, abs=1e-12)


def test_widening_band_is_rate_dependent():
    # max over y of e^(-y/2) - e^(-y) is 1/4, at y = 2 ln 2
    verdict = check_rate_independent_profile([_exponential(1.0, 0.1), _exponential(2.0, 1.0)])
    assert not verdict.reproduced
    assert verdict.value == pytest.approx(0.25, abs=1e-3)


def test_profile_check_needs_two_speeds():
    verdict = check_rate_independent_profile([_exponential(1.0, 1.0), _exponential(2.0, 1.0)])
    assert not verdict.reproduced
    assert verdict.value is None
    assert "two or more" in verdict.reason


@pytest.mark.parametrize(("n", "reproduced"), [(0.0, True), (0.1, True), (-0.15, True),
                                               (-0.43, False), (1.0, False), (2.0, False)])
def test_stress_exponent_decides_rate_independence(n, reproduced):
    speeds = np.geomspace(0.01, 10.0, 6)
    verdict = check_rate_independent_stress(speeds=speeds, stresses=50.0 * speeds**n)
    assert verdict.reproduced is reproduced
    assert verdict.value == pytest.approx(n, abs=1e-12)


def test_stress_check_reads_solutions_and_needs_two_speeds():
    sols = [SimpleNamespace(scene=SimpleNamespace(speed_scale=v), shear_stress_inner=3.0 * v**2,
                            **{k: np.linspace(1.0, 2.0, 4) for k in (
                                "r", "u_theta", "temperature", "nu", "pressure", "shear_rate")})
            for v in (0.5, 1.0, 2.0)]
    for sol in sols:
        sol.scene.diameter, sol.scene.density = 1e-3, 2500.0
    verdict = check_rate_independent_stress(sols)
    assert verdict.value == pytest.approx(2.0)
    assert not verdict.reproduced
    one = check_rate_independent_stress(sols[:1])
    assert one.value is None
    assert "two or more" in one.reason


def test_check_facts_on_a_sweep_of_profiles():
    sweep = [Profile(p.r, p.u_theta * v, p.temperature * v**2, p.shear_rate * v,
                     diameter=p.diameter, density=p.density, speed=v, wall_stress=10.0,
                     wall=0.0, geometry="planar")
             for v, p in ((v, planar_profile()) for v in (0.5, 2.0))]
    verdicts = check_facts(sweep)
    assert list(verdicts) == [f.id for f in FACTS]
    assert all(v.reproduced for v in verdicts.values()), verdicts
    json.dumps({k: v.as_dict() for k, v in verdicts.items()}, allow_nan=False)
