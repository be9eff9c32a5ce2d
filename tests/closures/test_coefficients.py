"""Kinetic-theory coefficients (pressure, viscosity, conductivity, dissipation),
docs/physics/closures.rst."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from granpde.closures import (
    BULK_LUN,
    CONDUCTIVITY,
    DISSIPATION,
    PRESSURE,
    RADIAL,
    VISCOSITY,
)
from granpde.testing import strategies as gst

SQRT_PI = math.sqrt(math.pi)
COEFFICIENTS = [
    reg.get(name)
    for reg in (PRESSURE, VISCOSITY, CONDUCTIVITY, DISSIPATION)
    for name in reg.names()
] + [BULK_LUN]
SIMPLE_POLES = ["sinclair_jackson", "ding_gidaspow", "torquato"]

#: docs/physics/exact.rst, homogeneous shear, dense limit (g0 -> infinity), mu_eff for
#: Gidaspow / Lun, 3 digits.
#: Printed values off by more than half a unit in the last digit (exact evaluation):
#:   Gidaspow, e = 0.9: printed 0.311, exact 0.310474.
DENSE_MU_EFF = {
    0.5: ("0.694", "0.634"),
    0.7: ("0.538", "0.508"),
    0.8: ("0.439", "0.422"),
    0.9: ("0.311", "0.304"),
    0.95: ("0.220", "0.217"),
    0.99: ("0.098", "0.098"),
}


def evaluate(closure, nu, e, g0):
    return closure.func(nu, e, g0, closure.par())


def with_g0(closure, radial, nu, e, nu_max):
    """The coefficient at nu, g0 from ``radial``; a packing parameter of the closure
    (nu_c of the pure dense divergence form) set to nu_max, as the models set it."""
    g = radial.func(nu, nu_max, radial.par())
    fixed = {"nu_c": nu_max} if "nu_c" in closure.params else {}
    return closure.func(nu, e, g, closure.par(**fixed))


def dense_mu_eff(viscosity, e, g0):
    """sqrt(F_mu F_gamma) / F_p of homogeneous shear (docs/physics/exact.rst) at a given g0."""
    nu = 0.6  # the dense limit does not depend on nu
    f_mu = evaluate(VISCOSITY.get(viscosity), nu, e, g0)
    f_gamma = evaluate(DISSIPATION.get("lun"), nu, e, g0)
    f_p = evaluate(PRESSURE.get("lun"), nu, e, g0)
    return math.sqrt(f_mu * f_gamma) / f_p


@given(
    closure=st.sampled_from(COEFFICIENTS),
    radial=gst.closures("radial"),
    nu_max=gst.packing_limits(),
    e=gst.restitutions(elastic=False),
    data=st.data(),
)
def test_coefficients_positive(closure, radial, nu_max, e, data):
    nu = data.draw(gst.volume_fractions(radial, nu_max=nu_max, min_value=1e-150))
    value = with_g0(closure, radial, nu, e, nu_max)
    assert 0 < value < math.inf


@pytest.mark.parametrize(
    "closure",
    [*PRESSURE.items.values(), *DISSIPATION.items.values()],
    ids=lambda c: f"{c.family}-{c.name}",
)
@given(radial=gst.closures("radial"), e=gst.restitutions(elastic=False), data=st.data())
def test_pressure_and_dissipation_increase_with_nu(closure, radial, e, data):
    nus = gst.volume_fractions(radial, min_value=1e-6)
    nu_a, nu_b = sorted((data.draw(nus), data.draw(nus)))
    f_a, f_b = (with_g0(closure, radial, nu, e, 0.63) for nu in (nu_a, nu_b))
    assert f_a <= f_b
    if nu_b - nu_a > 1e-9:
        assert f_a < f_b


@pytest.mark.parametrize("closure", DISSIPATION.items.values(), ids=lambda c: c.name)
@given(nu=st.floats(1e-6, 0.6), g0=gst.log_uniform(0.6, 1e8))
def test_dissipation_vanishes_in_the_elastic_limit(closure, nu, g0):
    assert evaluate(closure, nu, 1.0, g0) == 0.0
    # and linearly in (1 - e): F(1 - delta) / delta converges
    slopes = [evaluate(closure, nu, 1.0 - d, g0) / d for d in (1e-4, 1e-7)]
    assert slopes[0] == pytest.approx(slopes[1], rel=1e-3)
    assert slopes[1] > 0


@pytest.mark.parametrize("family", [VISCOSITY, CONDUCTIVITY], ids=lambda r: r.family)
@given(nu=st.floats(0.0, 0.64), g0=gst.log_uniform(0.6, 1e8))
def test_gidaspow_equals_lun_for_elastic_grains(family, nu, g0):
    # docs/physics/closures.rst [V-calc]: mu_G == mu_L and kappa_G == kappa_L at e = 1,
    # for all nu, g0
    gidaspow, lun = (evaluate(family.get(n), nu, 1.0, g0) for n in ("gidaspow", "lun"))
    assert gidaspow == pytest.approx(lun, rel=1e-12)


@pytest.mark.parametrize("family", [VISCOSITY, CONDUCTIVITY], ids=lambda r: r.family)
def test_gidaspow_and_lun_differ_for_inelastic_grains(family):
    gidaspow, lun = (evaluate(family.get(n), 0.3, 0.7, 2.5) for n in ("gidaspow", "lun"))
    assert abs(gidaspow / lun - 1) > 0.02


@pytest.mark.parametrize(
    ("family", "printed"),
    [(VISCOSITY, "0.0923"), (CONDUCTIVITY, "0.346")],
    ids=["viscosity", "conductivity"],
)
@pytest.mark.parametrize("name", ["gidaspow", "lun"])
def test_chapman_enskog_dilute_values(family, printed, name):
    # docs/physics/closures.rst: mu_0 = 5 sqrt(pi)/96 (0.0923), kappa_0 = 75 sqrt(pi)/384 (0.346)
    exact = 5 * SQRT_PI / 96 if family is VISCOSITY else 75 * SQRT_PI / 384
    value = evaluate(family.get(name), 1e-12, 1.0, 1.0)
    assert value == pytest.approx(exact, rel=1e-9)
    assert abs(value - float(printed)) <= 10.0 ** -(len(printed) - 2)


@pytest.mark.parametrize("e", DENSE_MU_EFF)
@pytest.mark.parametrize(("column", "viscosity"), [(0, "gidaspow"), (1, "lun")])
def test_dense_limit_mu_eff_table(e, column, viscosity):
    printed = DENSE_MU_EFF[e][column]
    limit = dense_mu_eff(viscosity, e, 1e12)
    assert dense_mu_eff(viscosity, e, 1e8) == pytest.approx(limit, rel=1e-6)  # converged
    assert abs(limit - float(printed)) <= 1e-3


@given(e=st.floats(0.5, 0.999))
def test_dense_mu_eff_vanishes_like_sqrt_one_minus_e(e):
    # docs/physics/exact.rst: mu_eff ~ sqrt(1 - e) as e -> 1
    ratio = [dense_mu_eff("gidaspow", x, 1e12) / math.sqrt(1 - x) for x in (e, 1 - 1e-8)]
    assert 0.5 < ratio[0] / ratio[1] < 2.0
    assert dense_mu_eff("gidaspow", 1 - 1e-8, 1e12) < 1e-3


@pytest.mark.parametrize("name", ["gidaspow", "lun"])
def test_dense_elastic_viscosity_coefficient(name):
    # docs/physics/packing.rst: mu -> (2 sqrt(pi)/15 + 8/(5 sqrt(pi))) nu^2 g0 rho d sqrt(T) ~ 1.139
    nu, g0 = 0.6, 1e12
    value = evaluate(VISCOSITY.get(name), nu, 1.0, g0) / (nu * nu * g0)
    assert value == pytest.approx(2 * SQRT_PI / 15 + 8 / (5 * SQRT_PI), rel=1e-9)
    assert abs(value - 1.139) <= 1e-3


def coefficient_exponent(closure, radial, nu_max):
    """Expected d ln F / d ln(nu_max - nu) from the g0 exponent (docs/physics/models.rst,
    packing.rst)."""
    g0_exponent = {
        "carnahan_starling": 0.0,
        "lun_savage": -2.5 * nu_max,
        "ma_ahmadi": -0.67802,
    }.get(radial.name, -1.0)
    if closure.name == "bocquet_b3":
        return -closure.par()[closure.params.index("beta")]
    if closure.name in ("bocquet_b1", "bocquet_b2"):
        return closure.par()[0] * g0_exponent
    return g0_exponent


@given(
    closure=st.sampled_from(COEFFICIENTS),
    radial=gst.closures("radial"),
    nu_max=gst.packing_limits(),
    e=gst.restitutions(elastic=False, min_value=0.1),
)
def test_coefficients_diverge_with_the_models_own_exponent(closure, radial, nu_max, e):
    par = closure.par(nu_c=nu_max) if "nu_c" in closure.params else closure.par()
    g0_par = radial.par()
    eps = nu_max * np.array([1e-8, 1e-7, 1e-6])
    values = [
        closure.func(nu_max - x, e, radial.func(nu_max - x, nu_max, g0_par), par) for x in eps
    ]
    slope = np.polyfit(np.log(eps), np.log(values), 1)[0]
    assert slope == pytest.approx(coefficient_exponent(closure, radial, nu_max), abs=3e-3)


@pytest.mark.parametrize("radial", SIMPLE_POLES)
@given(beta=st.floats(1.5, 3.0))
def test_bocquet_b2_viscosity_diverges_as_minus_beta(radial, beta):
    # docs/physics/models.rst (B2) with a simple-pole g0: mu ~ (nu_c - nu)^(-beta); the kinetic
    # part ~ g0 shifts the fitted slope by ~ g0^(1 - beta), hence beta >= 1.5 here
    cl, g = VISCOSITY.get("bocquet_b2"), RADIAL.get(radial)
    eps = 0.63 * np.array([1e-8, 1e-7, 1e-6])
    par = np.array([beta])
    values = [cl.func(0.63 - x, 0.9, g.func(0.63 - x, 0.63, g.par()), par) for x in eps]
    assert np.polyfit(np.log(eps), np.log(values), 1)[0] == pytest.approx(-beta, abs=1e-3)


def test_lun_alpha_prefactor():
    # docs/physics/closures.rst: MFiX's (2 + alpha)/3 with alpha = 1.6 multiplies mu by 1.2
    cl = VISCOSITY.get("lun")
    assert cl.func(0.3, 0.9, 2.5, cl.par(alpha=1.6)) == pytest.approx(
        1.2 * cl.func(0.3, 0.9, 2.5, cl.par()), rel=1e-14
    )


@given(nu=st.floats(1e-4, 0.62), e=st.floats(0.05, 1.0), g0=st.floats(1.0, 1e4))
def test_syamlal_rogers_obrien_pressure_is_the_collisional_part(nu, e, g0):
    """Syamlal, Rogers & O'Brien's solids pressure (as MFiX and OpenFOAM implement it)
    has no kinetic (ideal-gas) term: it is Lun's pressure less nu."""
    sro, lun = PRESSURE.get("syamlal_rogers_obrien"), PRESSURE.get("lun")
    empty = np.zeros(0)
    assert sro.func(nu, e, g0, empty) == pytest.approx(lun.func(nu, e, g0, empty) - nu,
                                                       rel=1e-12, abs=1e-15)


def test_syamlal_rogers_obrien_pressure_vanishes_faster_than_the_gas_when_dilute():
    """The collisional pressure per unit fraction vanishes as nu -> 0 (Lun's tends to the
    ideal gas, 1): the two differed by 19 % at nu = 0.3 and 4x at 0.05 (e = 0.9,
    Sinclair-Jackson g0 with nu_max = 0.63)."""
    sro, lun = PRESSURE.get("syamlal_rogers_obrien"), PRESSURE.get("lun")
    g0 = RADIAL.get("sinclair_jackson").func
    empty = np.zeros(0)
    ratios = {nu: lun.func(nu, 0.9, g0(nu, 0.63, empty), empty)
              / sro.func(nu, 0.9, g0(nu, 0.63, empty), empty) for nu in (1e-4, 0.05, 0.3)}
    assert ratios[0.3] == pytest.approx(1.19, abs=0.01)
    assert ratios[0.05] == pytest.approx(4.0, rel=0.1)
    assert ratios[1e-4] > 1e3
