"""Frictional pressure (Johnson-Jackson, Schaeffer) and Schaeffer viscosity
(docs/physics/closures.rst, exact.rst)."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from granpde import models
from granpde.closures import FRICTIONAL_PRESSURE, FRICTIONAL_VISCOSITY
from granpde.scenes import SimpleShear, solve_simple_shear
from granpde.testing import strategies as gst

JJ = FRICTIONAL_PRESSURE.get("johnson_jackson")
SCHAEFFER_P = FRICTIONAL_PRESSURE.get("schaeffer")
SCHAEFFER_MU = FRICTIONAL_VISCOSITY.get("schaeffer")

#: docs/physics/exact.rst, homogeneous shear with friction: Gidaspow, Sinclair-Jackson g0
#: (0.63), e = 0.9, JJ with
#: Fr = 0.05 Pa, n = 2, p = 5, nu_min = 0.5, nu_max = 0.63, phi = 28.5 deg, rho_s = 2500 kg/m^3,
#: d = 3 mm. Columns: p_f [Pa] and the crossover shear rate [1/s], as printed; the last two
#: rates (printed 140 and 1460) are read as three significant digits.
#: Printed values off by more than half a unit in the last digit (exact evaluation):
#:   p_f(0.55) = 38.2 (exact 38.147).
FRICTION_TABLE = {
    0.52: ("1.24", "2.4"),
    0.55: ("38.2", "10.7"),
    0.58: ("1.0e3", "42"),
    0.60: ("2.1e4", "1.40e2"),
    0.62: ("7.2e6", "1.46e3"),
}


def last_digit_unit(printed: str) -> float:
    mantissa, _, exponent = printed.lower().partition("e")
    decimals = len(mantissa.partition(".")[2])
    return 10.0 ** (int(exponent or 0) - decimals)


@pytest.fixture(scope="module")
def friction_model():
    return gst.cached_model(
        "ktgf_friction",
        restitution=0.9,
        nu_max=0.63,
        radial="sinclair_jackson",
        viscosity="gidaspow",
        fr=0.05,
        n=2.0,
        p=5.0,
        nu_min=0.5,
        friction_angle_deg=28.5,
    )


@pytest.mark.parametrize("nu", FRICTION_TABLE)
def test_friction_table_physics_md(friction_model, nu):
    printed_pf, printed_rate = FRICTION_TABLE[nu]
    result = solve_simple_shear(SimpleShear(friction_model, nu, 1.0, 3e-3, 2500.0))
    assert abs(result.frictional_pressure - float(printed_pf)) <= last_digit_unit(printed_pf)
    assert abs(result.crossover_shear_rate - float(printed_rate)) <= last_digit_unit(printed_rate)


def test_friction_table_exact_p_f_at_055(friction_model):
    # the NOTE of the brief: Fr (nu - nu_min)^n / (nu_max - nu)^p = 38.147 at nu = 0.55
    p_f = friction_model.coefficients(0.55)["p_f"]
    assert p_f == pytest.approx(0.05 * 0.05**2 / 0.08**5, rel=1e-13)
    assert p_f == pytest.approx(38.147, abs=1e-3)


jj_parameters = st.fixed_dictionaries(
    {
        "fr": gst.log_uniform(1e-3, 1e3),
        "n": st.floats(0.5, 4.0),
        "p": st.floats(1.0, 8.0),
        "nu_min": st.floats(0.3, 0.6),
    }
)


@given(par=jj_parameters, data=st.data())
def test_johnson_jackson_formula(par, data):
    # [V-code] Fr (nu - nu_min)^n / (nu_max - nu)^p above nu_min, zero at and below it
    array = JJ.par(**par)
    nu = data.draw(gst.volume_fractions(JJ, nu_max=0.63))
    expected = 0.0
    if nu > par["nu_min"]:
        expected = par["fr"] * (nu - par["nu_min"]) ** par["n"] / (0.63 - nu) ** par["p"]
    assert JJ.func(nu, array) == pytest.approx(expected, rel=1e-12, abs=0.0)


@pytest.mark.parametrize("closure", [JJ, SCHAEFFER_P], ids=lambda c: c.name)
@given(nu_min=st.floats(0.3, 0.6), data=st.data())
def test_frictional_pressure_zero_below_onset_and_continuous(closure, nu_min, data):
    par = closure.par(nu_min=nu_min)
    nu = data.draw(st.floats(0.0, nu_min))
    assert closure.func(nu, par) == 0.0
    assert closure.deriv(nu, par) == 0.0
    # continuous at nu_min: p_f(nu_min + delta) -> 0 as delta -> 0
    above = [closure.func(nu_min + d, par) for d in (1e-4, 1e-6, 1e-8)]
    assert 0 < above[2] < above[1] < above[0]
    assert above[2] < 1e-6 * closure.func(0.62, par)


@given(nu_a=st.floats(0.0, 0.62), nu_b=st.floats(0.0, 0.62))
def test_frictional_pressure_nondecreasing(nu_a, nu_b):
    low, high = sorted((nu_a, nu_b))
    for closure in (JJ, SCHAEFFER_P):
        par = closure.par()
        assert 0.0 <= closure.func(low, par) <= closure.func(high, par)


def test_johnson_jackson_pole_and_regularisation():
    # pure law: p_f ~ (nu_max - nu)^-p; with delta (OpenFOAM alphaDeltaMin) it stays finite
    par = JJ.par()
    eps = 0.63 * np.array([1e-6, 1e-5, 1e-4])
    slope = np.polyfit(np.log(eps), np.log([JJ.func(0.63 - x, par) for x in eps]), 1)[0]
    assert slope == pytest.approx(-5.0, abs=1e-3)
    reg = JJ.par(delta=0.01)
    for nu in (0.625, 0.63, 0.64):  # the gap is capped at delta from nu_max - delta on
        assert JJ.func(nu, reg) == pytest.approx(0.05 * (nu - 0.5) ** 2 / 0.01**5, rel=1e-12)


def test_schaeffer_plastic_pressure_value():
    # [V-code] 1e24 (nu - nu_min)^10 Pa
    assert SCHAEFFER_P.func(0.6, SCHAEFFER_P.par()) == pytest.approx(1e24 * 0.1**10, rel=1e-12)


def test_friction_angle_degrees_outside_radians_inside():
    model = models.ktgf_friction(friction_angle_deg=30.0, shear_rate_reg=0.0)
    choice = model["frictional_viscosity"]
    assert choice.par[0] == pytest.approx(math.pi / 6, rel=1e-15)
    assert model.friction_angle_deg == pytest.approx(30.0, rel=1e-14)
    p_f = 123.0
    for rate in (1e-3, 1.0, 1e3):
        # sin(30 deg) = 1/2: the frictional stress is p_f / 2 at every shear rate
        stress = choice.closure.func(p_f, rate, choice.array) * rate
        assert stress == pytest.approx(0.5 * p_f, rel=1e-15)


def test_friction_angle_reaches_the_simple_shear_stress():
    # the same fill and rate with and without friction: the difference is p_f sin(30 deg)
    frictional = gst.cached_model("ktgf_friction", friction_angle_deg=30.0, shear_rate_reg=0.0)
    kinetic = gst.cached_model("ktgf")
    with_f, without = (
        solve_simple_shear(SimpleShear(m, 0.58, 5.0, 1e-3, 2500.0)) for m in (frictional, kinetic)
    )
    assert with_f.frictional_pressure > 100.0
    tau_f = with_f.shear_stress - without.shear_stress
    assert tau_f == pytest.approx(0.5 * with_f.frictional_pressure, rel=1e-12)
    assert with_f.pressure - without.pressure == pytest.approx(
        with_f.frictional_pressure, rel=1e-12
    )


@given(
    p_f=gst.log_uniform(1e-3, 1e7),
    rate=gst.shear_rates(),
    angle=gst.friction_angles(),
    reg=st.just(0.0) | gst.log_uniform(1e-9, 1e2),
)
def test_schaeffer_stress_is_coulomb(p_f, rate, angle, reg):
    # mu_f = p_f sin(phi) / sqrt(rate^2 + reg^2): the stress p_f sin(phi) for rate >> reg
    phi = math.radians(angle)
    par = SCHAEFFER_MU.par(phi=phi, shear_rate_reg=reg)
    stress = SCHAEFFER_MU.func(p_f, rate, par) * rate
    assert stress == pytest.approx(p_f * math.sin(phi) * rate / math.hypot(rate, reg), rel=1e-12)
    if reg == 0.0:
        assert stress == pytest.approx(p_f * math.sin(phi), rel=1e-14)
    assert SCHAEFFER_MU.func(p_f, 2 * rate, par) < SCHAEFFER_MU.func(p_f, rate, par)
