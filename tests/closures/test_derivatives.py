"""Every closure's ``deriv`` against central finite differences, over its validity range."""

import math

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from granpde.closures import BULK_LUN, REGISTRIES, custom_closure
from granpde.closures.radial import carnahan_starling, carnahan_starling_prime
from granpde.closures.viscosity import gidaspow, gidaspow_prime
from granpde.testing import strategies as gst

EPS = np.finfo(float).eps
COEFFICIENT_FAMILIES = ("pressure", "viscosity", "conductivity", "dissipation")
RTOL = 1e-6


def closures_of(*families):
    return [REGISTRIES[f].get(n) for f in families for n in REGISTRIES[f].names()]


def ids(closure):
    return f"{closure.family}-{closure.name}"


def assert_derivative(f, df, x, h, scale=0.0):
    """Central difference of ``f`` at ``x`` (step ``h``) matches ``df(x)``.

    ``scale`` is the size of the terms that make up ``df`` where they may cancel.
    """
    h = 0.5 * ((x + h) - (x - h))  # the step actually taken in floating point
    assume(h > 0)
    f_plus, f_minus = f(x + h), f(x - h)
    fd, exact = (f_plus - f_minus) / (2 * h), df(x)
    rounding = 50 * EPS * max(abs(f_plus), abs(f_minus)) / h
    assert math.isfinite(exact)
    assert abs(fd - exact) <= RTOL * max(abs(exact), scale) + rounding


def step(x, *distances):
    """A step well inside the smooth part: 1e-5 of the distance to ends and kinks."""
    return 1e-5 * min(1.0, abs(x), *(abs(d) for d in distances))


@pytest.mark.parametrize("closure", closures_of("radial"), ids=ids)
@given(nu_max=gst.packing_limits(), data=st.data())
def test_radial_derivative(closure, nu_max, data):
    nu = data.draw(gst.volume_fractions(closure, nu_max=nu_max))
    par = closure.par()
    # torquato switches from Carnahan-Starling to a pole at nu_freeze (a kink)
    kinks = [nu - par[0]] if closure.name == "torquato" else []
    h = step(nu, closure.nu_upper(nu_max) - nu, *kinks)
    assume(h > 0)
    assert_derivative(
        lambda x: closure.func(x, nu_max, par), lambda x: closure.deriv(x, nu_max, par), nu, h
    )


@pytest.mark.parametrize("closure", [*closures_of(*COEFFICIENT_FAMILIES), BULK_LUN], ids=ids)
@given(
    nu=st.floats(1e-6, 0.63, exclude_max=True),
    e=gst.restitutions(),
    g0=gst.log_uniform(0.6, 1e8),
    slope=st.just(0.0) | st.floats(1e-3, 10.0),
)
def test_coefficient_total_derivative(closure, nu, e, g0, slope):
    # d/dnu F(nu, e, g0(nu)) = deriv(nu, e, g0, dg0) for any g0 and dg0: step along (1, dg0)
    par = closure.par()
    dg0 = slope * g0 / nu
    limits = [g0 / dg0] if dg0 else []  # g0 varies by a small fraction over the step
    if closure.name == "bocquet_b1":  # the factor (g0 / g0_ref)^(beta - 1) starts at g0_ref
        limits.append((g0 - par[1]) / dg0 if dg0 else math.inf)
    if "nu_c" in closure.params:  # pole of the pure dense form
        limits.append(par[closure.params.index("nu_c")] - nu)
    h = step(nu, *limits)
    assume(h > 0)
    partial_nu = closure.deriv(nu, e, g0, 0.0, par)
    partial_g0 = closure.deriv(nu, e, g0, dg0, par) - partial_nu
    assert_derivative(
        lambda x: closure.func(x, e, g0 + dg0 * (x - nu), par),
        lambda x: closure.deriv(x, e, g0, dg0, par),
        nu,
        h,
        scale=abs(partial_nu) + abs(partial_g0),
    )


@pytest.mark.parametrize("closure", closures_of("frictional_pressure"), ids=ids)
@given(data=st.data())
def test_frictional_pressure_derivative(closure, data):
    par = closure.par()
    nu = data.draw(gst.volume_fractions(closure))
    # onset nu_min and the end of the regularised pole are kinks
    kinks = [nu - par[closure.params.index("nu_min")]] if "nu_min" in closure.params else []
    if closure.name == "johnson_jackson":
        kinks.append(nu - (par[4] - par[5]))
    h = step(nu, 0.63 - nu, *kinks)
    assume(h > 0)
    assert_derivative(lambda x: closure.func(x, par), lambda x: closure.deriv(x, par), nu, h)


@pytest.mark.parametrize("closure", closures_of("frictional_viscosity"), ids=ids)
@given(rate=gst.log_uniform(1e-9, 1e4), p_f=gst.log_uniform(1e-3, 1e7))
def test_frictional_viscosity_derivative_in_shear_rate(closure, rate, p_f):
    par = closure.par()
    assert_derivative(
        lambda x: closure.func(p_f, x, par), lambda x: closure.deriv(p_f, x, par), rate, step(rate)
    )


@pytest.mark.parametrize("closure", closures_of("mu_i"), ids=ids)
@given(inertial=gst.inertial_numbers(1e-8, 1e2))
def test_mu_i_derivative_in_inertial_number(closure, inertial):
    par = closure.par()
    assert_derivative(
        lambda x: closure.func(x, par), lambda x: closure.deriv(x, par), inertial, step(inertial)
    )


RADIAL_FD = custom_closure("radial", carnahan_starling.py_func)
VISCOSITY_FD = custom_closure("viscosity", gidaspow.py_func)


@given(nu=st.floats(1e-3, 0.6))
def test_custom_closure_finite_difference_derivative(nu):
    # without deriv, custom_closure compiles a central difference (step 1e-7)
    par = np.zeros(0)
    assert RADIAL_FD.deriv(nu, 0.63, par) == pytest.approx(
        carnahan_starling_prime(nu, 0.63, par), rel=1e-6
    )
    assert VISCOSITY_FD.deriv(nu, 0.9, 2.0, 5.0, par) == pytest.approx(
        gidaspow_prime(nu, 0.9, 2.0, 5.0, par), rel=1e-6
    )
