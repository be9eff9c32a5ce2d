"""Inertial number, regime labels, volume fractions and the Profile container."""

import json
import math
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from granpde.analysis import (
    REGIMES,
    Profile,
    RegimeThresholds,
    analyze,
    as_profile,
    classify,
    inertial_number,
    regime_fractions,
)
from granpde.testing import strategies as gst


def test_inertial_number_formula():
    # I = |gd| d / sqrt(p / rho): 10 * 2e-3 / sqrt(1000 / 2500)
    value = inertial_number([-10.0], [1000.0], 2e-3, 2500.0)
    assert value[0] == pytest.approx(0.02 / math.sqrt(0.4))


def test_unconfined_cells_have_infinite_inertial_number_and_are_gas_like():
    value = inertial_number([1.0, 0.0], [0.0, -1.0], 1e-3, 2500.0)
    assert np.all(np.isinf(value))
    assert list(classify(value, [0.5, 0.5])) == [2, 2]


def test_default_thresholds_label_each_regime():
    codes = classify([1e-4, 1e-3, 0.05, 0.1, 1.0, 1e-2], [0.6, 0.6, 0.6, 0.6, 0.6, 0.1])
    assert [REGIMES[k] for k in codes] == [
        "quasi_static", "dense_liquid", "dense_liquid", "gas_like", "gas_like", "gas_like"]


def test_nu_dense_keeps_dense_cells_liquid():
    th = RegimeThresholds(nu_dense=0.55)
    assert list(classify([1.0, 1.0, 1e-4], [0.56, 0.5, 0.56], th)) == [1, 2, 0]


@pytest.mark.parametrize("kwargs", [
    {"quasi_static": 0.2, "gas": 0.1}, {"quasi_static": 0.0}, {"nu_dilute": 1.0},
    {"nu_dense": 0.1}, {"nu_dense": 1.0},
])
def test_bad_thresholds_are_rejected(kwargs):
    with pytest.raises(ValueError, match=r"must lie|need"):
        RegimeThresholds(**kwargs)


@given(
    inertial=st.lists(gst.inertial_numbers(1e-6, 10.0), min_size=2, max_size=30),
    nu=st.floats(0.0, 0.64),
    low=st.floats(1e-5, 1e-2),
    factor=st.floats(1.5, 1e3),
    nu_dense=st.none() | st.floats(0.3, 0.64),
)
def test_classification_is_monotone_in_inertial_number(inertial, nu, low, factor, nu_dense):
    th = RegimeThresholds(quasi_static=low, gas=low * factor, nu_dense=nu_dense)
    order = np.sort(inertial)
    codes = classify(order, nu, th)
    assert np.all(np.diff(codes) >= 0)


@given(codes=st.lists(st.integers(0, 2), min_size=1, max_size=40), data=st.data())
def test_fractions_sum_to_one(codes, data):
    weights = data.draw(st.lists(st.floats(1e-6, 1e3), min_size=len(codes),
                                 max_size=len(codes)))
    fractions = regime_fractions(codes, weights)
    assert set(fractions) == set(REGIMES)
    assert sum(fractions.values()) == pytest.approx(1.0)
    assert all(0.0 <= f <= 1.0 for f in fractions.values())


def _profile(geometry="cylindrical", **kw):
    r = 0.05 + (np.arange(20) + 0.5) * 1e-3
    ones = np.ones(20)
    return Profile(r, ones, ones, ones, diameter=1e-3, density=2500.0, speed=1.0,
                   geometry=geometry, **kw)


def test_cell_volumes_are_annuli_or_slabs():
    cyl = _profile(wall=0.05, far_wall=0.07)
    assert cyl.weights.sum() == pytest.approx(math.pi * (0.07**2 - 0.05**2))
    assert cyl.distance[0] == pytest.approx(0.5)
    assert cyl.extent == pytest.approx(20.0)
    assert _profile("planar").weights.sum() == pytest.approx(0.02)


def test_volume_weighting_favours_the_outer_cells():
    prof = _profile(wall=0.05, far_wall=0.07)
    codes = np.r_[np.zeros(10, int), np.full(10, 2)]
    fractions = regime_fractions(codes, prof.weights)
    inner = (0.06**2 - 0.05**2) / (0.07**2 - 0.05**2)
    assert fractions["quasi_static"] == pytest.approx(inner)
    assert fractions["gas_like"] == pytest.approx(1.0 - inner)


def test_profile_reads_solution_like_objects():
    r = np.linspace(0.051, 0.069, 10)
    scene = SimpleNamespace(diameter=2e-3, density=2500.0, speed_scale=1.5,
                            r_inner=0.05, r_outer=0.07)
    sol = SimpleNamespace(r=r, u_theta=np.ones(10), temperature=np.ones(10), nu=np.ones(10),
                          pressure=np.ones(10), shear_rate=np.ones(10), scene=scene,
                          shear_stress_inner=7.0)
    prof = as_profile(sol)
    assert prof.speed == 1.5
    assert prof.wall_stress == 7.0
    assert prof.faces[0] == 0.05
    assert prof.faces[-1] == 0.07
    assert as_profile(prof) is prof


def test_profile_rejects_bad_input():
    r = np.linspace(0.0, 1.0, 5)
    with pytest.raises(ValueError, match="increasing"):
        Profile(r[::-1], r, r, r, diameter=1.0, density=1.0, speed=1.0)
    with pytest.raises(ValueError, match="shape"):
        Profile(r, r[:-1], r, r, diameter=1.0, density=1.0, speed=1.0)
    with pytest.raises(ValueError, match="speed"):
        Profile(r, r, r, r, diameter=1.0, density=1.0, speed=0.0)
    with pytest.raises(ValueError, match="geometry"):
        Profile(r, r, r, r, diameter=1.0, density=1.0, speed=1.0, geometry="spherical")
    with pytest.raises(ValueError, match="pressure"):
        Profile(r, r, r, r, diameter=1.0, density=1.0, speed=1.0).inertial_number()


def test_thresholds_serialise():
    assert json.loads(json.dumps(RegimeThresholds().as_dict())) == {
        "quasi_static": 1e-3, "gas": 0.1, "nu_dilute": 0.15, "nu_dense": None}


def test_solutions_without_temperature_get_reasons_not_errors():
    """A mu(I)-like solution: no granular temperature, a plug at rest beyond the band."""
    r = 0.05 + (np.arange(64) + 0.5) * 0.04 / 64
    y = (r - 0.05) / 2e-3
    u = np.where(y < 12.0, np.exp(-y / 1.5) - np.exp(-8.0), 0.0)
    scene = SimpleNamespace(diameter=2e-3, density=2500.0, speed_scale=1.0,
                            r_inner=0.05, r_outer=0.09)
    sol = SimpleNamespace(r=r, u_theta=u, temperature=None, nu=np.full(64, 0.6),
                          pressure=np.full(64, 500.0), shear_rate=np.gradient(u, r),
                          scene=scene, shear_stress_inner=100.0)
    result = analyze(sol)
    assert result.decays["velocity"].ok
    assert not result.decays["fluctuation"].ok
    assert "temperature" in result.decays["fluctuation"].reason
    assert "temperature" in result.exponent.reason
    assert result.decay_ratio is None
    assert result.fractions["quasi_static"] > 0.5  # the plug, I = 0
    json.dumps(result.as_dict(), allow_nan=False)
