"""Radial distribution functions g0 (docs/physics/closures.rst, exact.rst, packing.rst)."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from granpde.closures import RADIAL
from granpde.testing import strategies as gst

#: docs/physics/exact.rst, the g0 values behind the homogeneous-shear table (nu = 0.1, 0.3,
#: 0.5, 0.55, 0.6; nu_max = 0.63), 4 digits.
#: Printed values off by more than half a unit in the last digit (exact evaluation):
#:   Sinclair-Jackson, nu = 0.55: printed 22.60, exact 22.5948.
G0_TABLE = {
    "carnahan_starling": ("1.303", "2.478", "6.000", "7.956", "10.94"),
    "sinclair_jackson": ("2.181", "4.564", "13.49", "22.60", "61.99"),
    "lun_savage": ("1.313", "2.769", "12.01", "25.80", "120.9"),
}
G0_TABLE_NU = (0.1, 0.3, 0.5, 0.55, 0.6)


def last_digit_unit(printed: str) -> float:
    """One unit in the last printed digit, e.g. '13.49' -> 0.01."""
    mantissa = printed.lower().split("e")[0]
    decimals = len(mantissa.split(".")[1]) if "." in mantissa else 0
    exponent = int(printed.lower().split("e")[1]) if "e" in printed.lower() else 0
    return 10.0 ** (exponent - decimals)


def g0(name, nu, nu_max=0.63):
    cl = RADIAL.get(name)
    return cl.func(nu, nu_max, cl.par())


def near_pole_slope(f, nu_max, gaps=(1e-7, 1e-6, 1e-5)):
    """Fitted d ln f / d ln(nu_max - nu) close to nu_max."""
    eps = nu_max * np.array(gaps)
    values = np.array([f(nu_max - x) for x in eps])
    return np.polyfit(np.log(eps), np.log(values), 1)[0]


def own_exponent(name, nu_max):
    """The divergence exponent of each g0 at its packing limit (docs/physics/closures.rst,
    packing.rst)."""
    return {
        "carnahan_starling": 0.0,  # finite at random close packing
        "lun_savage": -2.5 * nu_max,
        "sinclair_jackson": -1.0,
        "ding_gidaspow": -1.0,
        "torquato": -1.0,
        "ma_ahmadi": -0.67802,
    }[name]


@pytest.mark.parametrize(("name", "nu_index"), [(n, i) for n in G0_TABLE for i in range(5)])
def test_g0_table_physics_md(name, nu_index):
    printed = G0_TABLE[name][nu_index]
    value = g0(name, G0_TABLE_NU[nu_index])
    assert abs(value - float(printed)) <= last_digit_unit(printed)


def test_carnahan_starling_finite_at_random_close_packing():
    # docs/physics/closures.rst: g0(0.6) = 10.9, g0(0.63) = 13.5 (3 digits); no pole below nu = 1
    assert g0("carnahan_starling", 0.6) == pytest.approx(10.9, abs=0.1)
    assert g0("carnahan_starling", 0.63) == pytest.approx(13.5, abs=0.1)
    assert g0("carnahan_starling", 0.63, nu_max=0.63) == g0("carnahan_starling", 0.63, nu_max=0.7)
    assert abs(near_pole_slope(lambda nu: g0("carnahan_starling", nu), 0.63)) < 1e-3


@given(nu=st.floats(0.0, 0.99))
def test_carnahan_starling_equals_its_series_form(nu):
    series = 1 / (1 - nu) + 3 * nu / (2 * (1 - nu) ** 2) + nu**2 / (2 * (1 - nu) ** 3)
    assert g0("carnahan_starling", nu) == pytest.approx(series, rel=1e-12)


@pytest.mark.parametrize("name", RADIAL.names())
def test_g0_at_zero(name):
    # g0(0) = 1 (ideal gas); Ding-Gidaspow is 3/5 of Sinclair-Jackson everywhere
    assert g0(name, 0.0) == (0.6 if name == "ding_gidaspow" else 1.0)


@pytest.mark.parametrize("name", ["carnahan_starling", "lun_savage", "ma_ahmadi", "torquato"])
def test_low_density_slope(name):
    # the Enskog second virial term: g0 = 1 + 2.5 nu + O(nu^2)
    slopes = [(g0(name, nu) - 1.0) / nu for nu in (1e-4, 1e-5)]
    assert slopes[1] == pytest.approx(2.5, abs=1e-3)
    assert abs(slopes[1] - 2.5) < abs(slopes[0] - 2.5)


@given(name=gst.closure_names("radial"), nu_max=gst.packing_limits(), data=st.data())
def test_g0_positive_and_increasing(name, nu_max, data):
    nus = gst.volume_fractions(RADIAL.get(name), nu_max=nu_max)
    nu_a, nu_b = sorted((data.draw(nus), data.draw(nus)))
    g_a, g_b = g0(name, nu_a, nu_max), g0(name, nu_b, nu_max)
    assert 0 < g_a <= g_b < math.inf
    if nu_b - nu_a > 1e-9:  # a change g0 resolves in double precision
        assert g_b > g_a


@given(name=gst.closure_names("radial"), nu_max=gst.packing_limits())
def test_divergence_exponent_near_packing(name, nu_max):
    slope = near_pole_slope(lambda nu: g0(name, nu, nu_max), nu_max)
    assert slope == pytest.approx(own_exponent(name, nu_max), abs=2e-3)


def test_ding_gidaspow_is_three_fifths_of_sinclair_jackson():
    nus = np.linspace(0.01, 0.62, 9)
    ratio = [g0("ding_gidaspow", nu) / g0("sinclair_jackson", nu) for nu in nus]
    np.testing.assert_allclose(ratio, 0.6, rtol=1e-14)


def test_sinclair_jackson_simple_pole_residue():
    # docs/physics/closures.rst: g0 ~ 3 nu_max / (nu_max - nu)
    eps = 1e-7
    assert g0("sinclair_jackson", 0.63 - eps) * eps == pytest.approx(3 * 0.63, rel=1e-5)


def test_torquato_continuous_at_freezing_point():
    nu_f = RADIAL.get("torquato").par()[0]
    below, above = g0("torquato", nu_f * (1 - 1e-12)), g0("torquato", nu_f)
    assert above == pytest.approx(below, rel=1e-10)
    assert above == pytest.approx(g0("carnahan_starling", nu_f), rel=1e-14)
