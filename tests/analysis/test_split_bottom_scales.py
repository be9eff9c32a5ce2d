"""Scale estimates of a split-bottom band, evaluated a second way."""

import math

import numpy as np
import pytest
from scipy.special import erf

from granpde.analysis.split_bottom_scales import band_scales
from granpde.closures import NONLOCAL_FLUIDITY
from granpde.closures import nonlocal_fluidity as nf


@pytest.mark.parametrize("width_in_grains", [10, 20, 50])
def test_scales_against_the_profile_and_the_closure(width_in_grains):
    d, omega, width, centre, fill = 3e-4, 0.16, width_in_grains * 3e-4, 0.08, 0.03
    est = band_scales(width, fill=fill, radius=centre, omega=omega, diameter=d)
    # shear rate r d(omega)/dr of the erf profile, differentiated numerically at its peak
    r = np.linspace(centre - 3 * width, centre + 3 * width, 600001)
    profile = omega * (0.5 + 0.5 * erf((r - centre) / width))
    rate = r * np.gradient(profile, r)
    mid = r.size // 2
    assert rate[mid] == pytest.approx(est.shear_rate, rel=1e-8)
    # the factor r moves the true peak out by W^2 / (2 R_c), raising it by O((W / R_c)^2)
    peak = np.argmax(rate)
    assert r[peak] - centre == pytest.approx(width**2 / (2 * centre), rel=0.02)
    assert rate[peak] / rate[mid] - 1 < (width / centre) ** 2
    # the pressure of a column of half the fill, and xi from the closure at mu = mu_s + b I
    assert est.pressure == pytest.approx(0.62 * 2450.0 * 9.81 * fill / 2, rel=1e-14)
    inertial = rate[mid] * d / math.sqrt(0.62 * 9.81 * fill / 2)
    assert est.inertial_number == pytest.approx(inertial, rel=1e-4)
    par = NONLOCAL_FLUIDITY.get("henann_kamrin").par()
    xi = nf.cooperativity_length(par[0] + par[1] * inertial, d, par)
    assert est.cooperativity_length == pytest.approx(xi, rel=1e-4)
    assert est.length_ratio == pytest.approx(xi / width, rel=1e-4)


def test_a_fenistein_band_is_quasi_static_and_as_wide_as_xi():
    # W = 10 d at mid-depth of a 30 mm fill: I ~ 1e-3 and xi ~ W
    est = band_scales(3e-3)
    assert 1e-3 < est.inertial_number < 1e-2
    assert 0.5 < est.length_ratio < 2.0


def test_bad_input():
    with pytest.raises(ValueError, match="width must be > 0"):
        band_scales(0.0)
    with pytest.raises(ValueError, match=r"depth_fraction must lie in \(0, 1\]"):
        band_scales(1e-3, depth_fraction=0.0)
