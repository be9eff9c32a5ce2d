"""Nonlocal fluidity closures (Henann & Kamrin 2013): their limits, solved in 1-D.

The 1-D problems are solved here by second-order finite differences on a uniform
node grid (banded solve), independently of any granpde solver:
(A d)^2 g'' = m(mu) (g - g_loc) with zero flux (or a fixed fluidity) at the ends.
"""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.linalg import solve_banded
from scipy.optimize import brentq

from granpde.closures import MU_I, NONLOCAL_FLUIDITY
from granpde.closures import nonlocal_fluidity as nf
from granpde.testing import strategies as gst

EXACT = NONLOCAL_FLUIDITY.get("henann_kamrin")
CAPPED = NONLOCAL_FLUIDITY.get("henann_kamrin_capped")
CLOSURES = (EXACT, CAPPED)

stress_ratios_s = st.floats(0.2, 0.8)
slopes = st.floats(0.3, 3.0)
amplitudes = st.floats(0.1, 2.0)
pressures = gst.log_uniform(1.0, 1e5)


def solve_fluidity(x, mu, par, p, rho_s, d, closure=EXACT, left=None):
    """FD solution of (A d)^2 g'' = m (g - g_loc); zero flux, or g = ``left`` at x[0]."""
    n, h = x.size, x[1] - x[0]
    pairs = np.array([closure.func(m, par) for m in mu])
    g_loc = math.sqrt(p / rho_s) / d * pairs[:, 0]
    weight = pairs[:, 1]
    c = (par[2] * d / h) ** 2
    bands = np.zeros((3, n))
    bands[0, 1:] = c  # super-diagonal
    bands[2, :-1] = c  # sub-diagonal
    bands[1] = -2.0 * c - weight
    bands[0, 1] = 2.0 * c  # mirrored ghost node: zero flux at x[0]
    bands[2, -2] = 2.0 * c  # and at x[-1]
    rhs = -weight * g_loc
    if left is not None:
        bands[1, 0], bands[0, 1], rhs[0] = 1.0, 0.0, left
    return solve_banded((1, 1), bands, rhs), g_loc


# the local branch and the registry data


@given(mu_s=stress_ratios_s, b=slopes, inertial=gst.inertial_numbers(), p=pressures,
       rho_s=gst.densities(), d=gst.diameters())
def test_local_fluidity_is_the_linear_mu_i_law(mu_s, b, inertial, p, rho_s, d):
    # with g = g_loc the flow rule gives I = (mu - mu_s) / b at any mu > mu_s
    par = np.array([mu_s, b, 0.48])
    mu = mu_s + b * inertial
    rate = nf.flow_rule(nf.local_fluidity(mu, p, rho_s, d, par), mu)
    # mu - mu_s is computed from mu: rounding of mu relative to b I
    rounding = 4e-16 * mu / (b * inertial)
    assert rate == pytest.approx(inertial * math.sqrt(p / rho_s) / d, rel=1e-13 + rounding)
    assert nf.local_fluidity(mu_s * (1.0 - 1e-3 * inertial), p, rho_s, d, par) == 0.0


def test_glass_bead_b_is_the_initial_slope_of_jop():
    # Henann's b = (mu_2 - mu_s) / I_0 of Jop's law with its glass-bead constants
    jop = MU_I.get("jop_forterre_pouliquen")
    mu_s, b, _ = EXACT.defaults
    assert jop.defaults[0] == mu_s
    assert jop.deriv(0.0, jop.par()) == pytest.approx(b, rel=1e-4)
    # the 1 % validity bound of the linear branch quoted in the closure's notes
    par = jop.par()
    bound = brentq(lambda i: (mu_s + b * i) / jop.func(i, par) - 1.01, 1e-6, 1.0)
    assert round(bound, 3) == 0.037
    assert "0.037" in EXACT.notes


def test_capped_closure_is_henann_uel_cap():
    par = CAPPED.par()
    mu_s, a_coop, xi_cap = par[0], par[2], par[3]
    delta = (5.0 * a_coop / (4.0 * xi_cap)) ** 2
    assert delta == pytest.approx(3.6e-7, rel=1e-3)
    for side in (-1.0, 1.0):
        join = mu_s + side * delta
        inside, outside = join - side * 1e-13, join + side * 1e-13
        assert CAPPED.func(inside, par)[1] == pytest.approx(delta, rel=1e-5)  # continuous
        assert CAPPED.deriv(inside, par)[1] == pytest.approx(side, rel=1e-5)  # C^1
        assert CAPPED.func(outside, par) == EXACT.func(outside, par[:3])
    # at mu_s the cap is xi = xi_cap d: m = (A / xi_cap)^2 (no pole)
    assert CAPPED.func(mu_s, par)[1] == pytest.approx((a_coop / xi_cap) ** 2, rel=1e-14)
    assert EXACT.func(mu_s, par[:3])[1] == 0.0
    assert nf.cooperativity_length(mu_s, 1e-3, par) == math.inf


@pytest.mark.parametrize("closure", CLOSURES, ids=lambda c: c.name)
@given(mu_s=stress_ratios_s, b=slopes, a_coop=amplitudes, xi_cap=st.floats(10.0, 1e4),
       offset=st.floats(-0.9, 2.0), p=pressures, rho_s=gst.densities(), d=gst.diameters())
def test_derivatives_against_finite_differences(closure, mu_s, b, a_coop, xi_cap, offset, p,
                                                rho_s, d):
    par = np.array([mu_s, b, a_coop, xi_cap][: len(closure.params)])
    delta = (1.25 * a_coop / xi_cap) ** 2
    # mu off the kink at mu_s and off the cap's joins, by at least 10 steps
    mu = mu_s * (1.0 + math.copysign(max(abs(offset), 1e-3), offset))
    if abs(abs(mu - mu_s) - delta) < 1e-3 * mu_s:
        mu += 2e-3 * mu_s
    h = 1e-7 * mu
    analytic = closure.deriv(mu, par)
    for k in (0, 1):
        fd = (closure.func(mu + h, par)[k] - closure.func(mu - h, par)[k]) / (2 * h)
        assert fd == pytest.approx(analytic[k], rel=1e-6, abs=1e-9)
    g_mu, g_p = nf.local_fluidity_prime(mu, p, rho_s, d, par)
    hp = 1e-6 * p
    fd_p = (nf.local_fluidity(mu, p + hp, rho_s, d, par)
            - nf.local_fluidity(mu, p - hp, rho_s, d, par)) / (2 * hp)
    fd_mu = (nf.local_fluidity(mu + h, p, rho_s, d, par)
             - nf.local_fluidity(mu - h, p, rho_s, d, par)) / (2 * h)
    scale = math.sqrt(p / rho_s) / d
    assert fd_p == pytest.approx(g_p, rel=1e-6, abs=1e-12 * scale / p)
    assert fd_mu == pytest.approx(g_mu, rel=1e-6, abs=1e-12 * scale)


@settings(max_examples=20)
@given(mu_s=stress_ratios_s, b=slopes, xi_cap=st.floats(10.0, 1e4),
       excess=st.floats(-1.0, 1.0))
def test_capped_cooperativity_is_bounded_and_c1(mu_s, b, xi_cap, excess):
    par = np.array([mu_s, b, 0.48, xi_cap])
    delta = (1.25 * 0.48 / xi_cap) ** 2
    mu = mu_s + excess * 2.0 * delta
    m = CAPPED.func(mu, par)[1]
    assert m >= (0.48 / xi_cap) ** 2 * (1 - 1e-12)
    assert m >= abs(mu - mu_s) * (1 - 1e-12)  # the cap only shortens xi


# limits of the fluidity equation


def local_law_error(a_coop, n=2001):
    """max |mu - mu_s - b I| over a layer with mu > mu_s everywhere (zero end slopes)."""
    mu_s, b = EXACT.defaults[:2]
    p, rho_s, d, length = 100.0, 2450.0, 1e-3, 0.02
    x = np.linspace(0.0, length, n)
    mu = mu_s + 0.02 * (1.5 + np.cos(math.pi * x / length))
    g, _ = solve_fluidity(x, mu, np.array([mu_s, b, a_coop]), p, rho_s, d)
    inertial = g * mu * d / math.sqrt(p / rho_s)
    return float(np.max(np.abs(mu - mu_s - b * inertial)))


def test_vanishing_cooperativity_recovers_local_mu_i():
    # xi -> 0 (A -> 0): the error of the local law mu = mu_s + b I falls as A^2
    # (xi / L from 0.035 to 0.0044: the asymptotic order is approached from below)
    errors = [local_law_error(a) for a in (0.1, 0.05, 0.025, 0.0125)]
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(np.abs(orders - 2.0) < 0.1), orders
    assert np.all(np.diff(orders) > 0), orders
    assert errors[-1] < 1e-5


@given(mu_s=stress_ratios_s, b=slopes, a_coop=amplitudes, offset=st.floats(0.01, 1.0),
       sign=st.sampled_from([-1.0, 1.0]), p=pressures, d=gst.diameters())
def test_homogeneous_shear_has_the_local_fluidity(mu_s, b, a_coop, offset, sign, p, d):
    # uniform mu and p: the zero-flux steady fluidity is g_loc (0 where mu < mu_s)
    par = np.array([mu_s, b, a_coop])
    mu = mu_s * (1.0 + sign * offset * (0.9 if sign < 0 else 1.0))
    x = np.linspace(0.0, 30.0 * d, 61)
    g, g_loc = solve_fluidity(x, np.full_like(x, mu), par, p, 2450.0, d)
    scale = math.sqrt(p / 2450.0) / d
    np.testing.assert_allclose(g, g_loc, rtol=1e-12, atol=1e-14 * scale)
    assert (g_loc[0] > 0) == (sign > 0)


@given(mu_s=stress_ratios_s, b=slopes, a_coop=amplitudes, below=st.floats(0.02, 0.9),
       d=gst.diameters())
def test_quasi_static_layer_creeps_over_the_cooperativity_length(mu_s, b, a_coop, below, d):
    # mu < mu_s uniform, g fixed at x = 0, zero flux at x = L = 20 xi:
    # g = g0 cosh((L - x) / xi) / cosh(L / xi), i.e. exp(-x / xi) away from x = L
    par = np.array([mu_s, b, a_coop])
    mu = mu_s * (1.0 - below)
    xi = a_coop * d / math.sqrt(mu_s - mu)
    assert nf.cooperativity_length(mu, d, par) == pytest.approx(xi, rel=1e-14)
    length = 20.0 * xi
    x = np.linspace(0.0, length, 801)
    g, _ = solve_fluidity(x, np.full_like(x, mu), par, 100.0, 2450.0, d, left=1.0)
    exact = np.cosh((length - x) / xi) / np.cosh(length / xi)
    # the FD error of a second-order scheme at h = xi / 40: (h / xi)^2 x / (24 xi)
    assert np.all(np.abs(g - exact) <= 2e-4 * (1.0 + x / xi) * exact)
    mid = (x > 2 * xi) & (x < 8 * xi)
    decay = -1.0 / np.polyfit(x[mid], np.log(g[mid]), 1)[0]
    assert decay == pytest.approx(xi, rel=1e-4)


def test_creep_converges_at_second_order():
    par = np.array(EXACT.defaults)
    mu = 0.25
    xi = par[2] * 1e-3 / math.sqrt(par[0] - mu)
    errors = []
    for n in (101, 201, 401):
        x = np.linspace(0.0, 10.0 * xi, n)
        g, _ = solve_fluidity(x, np.full_like(x, mu), par, 100.0, 2450.0, 1e-3, left=1.0)
        exact = np.cosh((x[-1] - x) / xi) / np.cosh(x[-1] / xi)
        errors.append(np.max(np.abs(g - exact)))
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(np.abs(orders - 2.0) < 0.02), orders


# data for the model factory


def test_model_parameters_are_checked_with_their_range():
    par = CAPPED.par()
    assert nf.check_model_parameters(CAPPED, par, 0.62) == 0.62
    assert nf.check_model_parameters(EXACT, EXACT.par(A=0.0), nf.PACKING_FRACTION) == 0.62
    bad = [
        (EXACT, {"mu_s": 0.0}, 0.62, r"mu_s must lie in \(0, inf\)"),
        (EXACT, {"b": -1.0}, 0.62, r"b must lie in \(0, inf\)"),
        (EXACT, {"A": -0.1}, 0.62, r"A must lie in \[0, inf\)"),
        (EXACT, {"A": math.nan}, 0.62, "A must be finite"),
        (CAPPED, {"xi_cap": 0.0}, 0.62, r"xi_cap must lie in \(0, inf\)"),
        (EXACT, {}, 0.8, r"packing_fraction must lie in \(0, 0.74"),
        (EXACT, {}, "dense", "packing_fraction must be a number"),
    ]
    for closure, changes, phi, match in bad:
        with pytest.raises(ValueError, match=match):
            nf.check_model_parameters(closure, closure.par(**changes), phi)
    assert set(nf.MODEL_PARAMETERS) == {*CAPPED.params, "packing_fraction"}
