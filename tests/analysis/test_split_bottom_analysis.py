"""Shear-zone measures of split-bottom fields, on fields whose answers are known."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from granpde.analysis import split_bottom as sb

R = np.linspace(0.065, 0.105, 160)


@settings(max_examples=40, deadline=None)
@given(centre=st.floats(0.075, 0.095), width=st.floats(2e-4, 8e-3),
       noise=st.floats(0.0, 1e-3), seed=st.integers(0, 2**16))
@example(centre=0.083984375, width=0.0008849869399175726, noise=0.0, seed=0)  # rms 1.2e-9
@example(centre=0.083984375, width=0.0008849869399175726, noise=1e-11, seed=0)
def test_erf_fit_recovers_centre_and_width(centre, width, noise, seed):
    """An erf profile with noise: the fit returns its centre and width within a few of its
    own standard errors (and to the fit's tolerance without noise: its rms then ~1e-9)."""
    rng = np.random.default_rng(seed)
    ratio = 0.5 + 0.5 * sb.erf((R - centre) / width) + noise * rng.standard_normal(R.size)
    fit = sb.erf_fit(R, ratio)
    if noise == 0.0:
        assert fit.centre == pytest.approx(centre, abs=1e-9)
        assert fit.width == pytest.approx(width, rel=1e-6)
    else:
        assert abs(fit.centre - centre) < 6 * fit.centre_error + 1e-9
        assert abs(fit.width - width) < 6 * fit.width_error + 1e-6 * width  # fit tolerance
    assert fit.rms <= 2 * noise + 1e-8


def test_the_ten_ninety_width_of_an_erf_is_its_constant():
    width = 3e-3
    ratio = 0.5 + 0.5 * sb.erf((R - 0.085) / width)
    assert sb.zone_width(R, ratio) == pytest.approx(sb.ERF_ZONE * width, rel=2e-3)
    assert abs(sb.ERF_ZONE - 1.8124) < 1e-4


def test_trajectory_and_strain_rate_path_of_a_tilted_zone():
    """A zone whose centre moves inward linearly with height: the half crossing and the
    strain-rate maximum both follow it (to a cell)."""
    z = np.linspace(0.0, 0.03, 12)
    centres = 0.085 - 0.3 * z
    ratio = 0.5 + 0.5 * sb.erf((R[:, None] - centres[None, :]) / 2e-3)
    np.testing.assert_allclose(sb.band_trajectory(R, ratio), centres, atol=1e-6)
    np.testing.assert_allclose(sb.strain_rate_path(R, ratio), centres, atol=R[1] - R[0])


def test_rate_change_and_refusals():
    a = 0.5 + 0.5 * sb.erf((R - 0.08) / 2e-3)
    assert sb.rate_change(a, a) == 0.0
    assert sb.rate_change(a, a + 0.01) == pytest.approx(0.01)
    with pytest.raises(ValueError, match="no shear zone"):
        sb.erf_fit(R, np.zeros_like(R))
    with pytest.raises(ValueError, match="differ in shape"):
        sb.rate_change(a, a[:-1])
    assert np.isnan(sb.crossing(R, np.full_like(R, 0.2), 0.5))
