"""Exact homogeneous simple shear (docs/physics/exact.rst): tables, limits and scaling laws."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from granpde import models
from granpde.closures import DISSIPATION, RADIAL, VISCOSITY
from granpde.scenes import SimpleShear, solve_simple_shear
from granpde.scenes.simple_shear import dense_limit_exponents, dilute_temperature_limit
from granpde.testing import strategies as gst

#: docs/physics/exact.rst, homogeneous shear, e = 0.9 [V-calc]: T/(d gd)^2 | tau/(rho d^2 gd^2) |
#: p/(rho d^2 gd^2) | mu_eff, as printed, for Lun pressure and dissipation and nu_max = 0.63.
#: Printed values off by more than half a unit in the last digit (exact evaluation):
#:   Sinclair-Jackson + Gidaspow, nu = 0.30, p*: printed 1.953, exact 1.95249;
#:   Lun-Savage + Gidaspow, nu = 0.50, mu_eff: printed 0.305, exact 0.304487.
E09_COLUMNS = {
    "CS + Gidaspow": {"radial": "carnahan_starling", "viscosity": "gidaspow"},
    "CS + Lun": {"radial": "carnahan_starling", "viscosity": "lun"},
    "Sinclair-Jackson(0.63) + Gidaspow": {"radial": "sinclair_jackson", "viscosity": "gidaspow"},
    "Lun-Savage(0.63) + Gidaspow": {"radial": "lun_savage", "viscosity": "gidaspow"},
}
E09_TABLE = {
    "CS + Gidaspow": {
        0.10: ("7.052", "0.3139", "1.054", "0.298"),
        0.30: ("1.287", "0.4188", "1.477", "0.284"),
        0.50: ("0.926", "1.720", "5.742", "0.300"),
        0.55: ("0.898", "2.633", "8.703", "0.303"),
        0.60: ("0.878", "4.167", "13.66", "0.305"),
    },
    "CS + Lun": {
        0.10: ("6.597", "0.2840", "0.986", "0.288"),
        0.30: ("1.210", "0.3820", "1.389", "0.275"),
        0.50: ("0.883", "1.602", "5.477", "0.293"),
        0.55: ("0.858", "2.460", "8.318", "0.296"),
        0.60: ("0.840", "3.903", "13.08", "0.298"),
    },
    "Sinclair-Jackson(0.63) + Gidaspow": {
        0.10: ("3.483", "0.1823", "0.637", "0.286"),
        0.30: ("1.049", "0.5679", "1.953", "0.291"),
        0.50: ("0.877", "3.562", "11.67", "0.305"),
        0.55: ("0.860", "7.014", "22.81", "0.307"),
        0.60: ("0.847", "22.39", "72.37", "0.309"),
    },
    "Lun-Savage(0.63) + Gidaspow": {
        0.10: ("6.973", "0.3110", "1.045", "0.298"),
        0.30: ("1.227", "0.4358", "1.530", "0.285"),
        0.50: ("0.882", "3.196", "10.50", "0.305"),
        0.55: ("0.858", "7.975", "25.91", "0.308"),
        0.60: ("0.844", "43.45", "140.2", "0.310"),
    },
}
QUANTITIES = ("temperature_scaled", "shear_stress_scaled", "pressure_scaled", "mu_eff")
E09_CASES = [(col, nu) for col in E09_TABLE for nu in E09_TABLE[col]]


def ktgf(**options):
    return gst.cached_model("ktgf", restitution=0.9, nu_max=0.63, **options)


def solve(model, nu, rate=1.0, d=1.0, rho=1.0):
    return solve_simple_shear(SimpleShear(model, nu, rate, d, rho))


def last_digit_unit(printed: str) -> float:
    return 10.0 ** -len(printed.partition(".")[2])


def fitted_slope(x, y):
    return np.polyfit(np.log(x), np.log(y), 1)[0]


@pytest.mark.parametrize(("column", "nu"), E09_CASES, ids=[f"{c}-{n}" for c, n in E09_CASES])
def test_e09_homogeneous_shear_table(column, nu):
    result = solve(ktgf(**E09_COLUMNS[column]), nu)
    for quantity, printed in zip(QUANTITIES, E09_TABLE[column][nu], strict=True):
        assert abs(getattr(result, quantity) - float(printed)) <= last_digit_unit(printed), quantity


BAGNOLD_MODELS = [
    ("ktgf", {"restitution": 0.9, "nu_max": 0.63}),
    (
        "ktgf",
        {"restitution": 0.9, "nu_max": 0.63, "radial": "carnahan_starling", "viscosity": "lun"},
    ),
    ("divergence", {"restitution": 0.9}),
]


@given(
    spec=st.sampled_from(BAGNOLD_MODELS),
    rates=st.tuples(gst.shear_rates(), gst.shear_rates()),
    diameters=st.tuples(gst.diameters(), gst.diameters()),
    densities=st.tuples(gst.densities(), gst.densities()),
    data=st.data(),
)
def test_bagnold_scaling(spec, rates, diameters, densities, data):
    # tau/(rho d^2 gd^2), p/(rho d^2 gd^2) and T/(d gd)^2 do not depend on gd, d or rho_s
    model = gst.cached_model(spec[0], **spec[1])
    nu = data.draw(gst.volume_fractions(model, min_value=1e-3))
    scaled = []
    for rate, d, rho in zip(rates, diameters, densities, strict=True):
        r = solve(model, nu, rate, d, rho)
        bagnold = rho * d * d * rate * rate
        scaled.append(
            (
                r.shear_stress / bagnold,
                r.pressure / bagnold,
                r.temperature / (d * rate) ** 2,
                r.mu_eff,
            )
        )
    np.testing.assert_allclose(scaled[0], scaled[1], rtol=1e-12)


@given(
    scene=gst.simple_shear_scenes(
        st.sampled_from(BAGNOLD_MODELS).map(lambda spec: gst.cached_model(spec[0], **spec[1]))
    )
)
def test_steady_state_balances_heating_and_dissipation(scene):
    # at the returned T: mu gd^2 = gamma, tau = mu gd and p = rho_s T F_p (no friction)
    r = solve_simple_shear(scene)
    c = scene.model.transport(
        scene.nu, r.temperature, diameter=scene.diameter, density=scene.density
    )
    heating = c["viscosity"] * scene.shear_rate**2
    assert heating == pytest.approx(c["dissipation"], rel=1e-11)
    assert r.shear_stress == pytest.approx(c["viscosity"] * scene.shear_rate, rel=1e-11)
    assert r.pressure == pytest.approx(c["pressure"], rel=1e-11)
    assert r.inertial_number == pytest.approx(
        scene.shear_rate * scene.diameter / math.sqrt(r.pressure / scene.density), rel=1e-12
    )


def lun_dilute_temperature(nu, e, viscosity="lun"):
    """T nu^2 / (d gd)^2 = nu^2 F_mu / F_gamma with a Carnahan-Starling g0."""
    cs, mu, gamma = (
        RADIAL.get("carnahan_starling"),
        VISCOSITY.get(viscosity),
        DISSIPATION.get("lun"),
    )
    g0 = cs.func(nu, 0.63, cs.par())
    return nu * nu * mu.func(nu, e, g0, mu.par()) / gamma.func(nu, e, g0, gamma.par())


@given(e=st.floats(0.05, 0.999))
def test_dilute_limit_of_the_lun_viscosity(e):
    # docs/physics/exact.rst: T nu^2/(d gd)^2 -> 5 pi / (4608 eta^2 (2 - eta)(1 - eta)), Lun
    # viscosity
    # (alpha = 1); the approach is linear in nu
    limit = dilute_temperature_limit(e)
    eta = (1 + e) / 2
    assert limit == pytest.approx(5 * math.pi / (4608 * eta**2 * (2 - eta) * (1 - eta)), rel=1e-15)
    nus = np.array([1e-6, 1e-5, 1e-4])
    errors = np.abs([lun_dilute_temperature(nu, e) / limit - 1 for nu in nus])
    assert np.all(errors < 10 * nus)
    assert fitted_slope(nus, errors) == pytest.approx(1.0, abs=0.05)


@given(e=st.floats(0.05, 0.999))
def test_dilute_limit_of_gidaspow_is_two_minus_eta_times_luns(e):
    # why the limit needs Lun's viscosity: Gidaspow's dilute part is 5 sqrt(pi)/(96 eta),
    # Lun's 5 sqrt(pi)/(96 eta (2 - eta)); the two agree only for e = 1
    eta = (1 + e) / 2
    ratio = lun_dilute_temperature(1e-9, e, "gidaspow") / lun_dilute_temperature(1e-9, e)
    assert ratio == pytest.approx(2 - eta, rel=1e-7)


@pytest.mark.parametrize(
    ("e", "limit", "at_1e4"),
    # docs/physics/exact.rst [V-calc]: limit and the value at nu = 1e-4 (CS g0, Lun viscosity)
    [(0.8, "0.0382587", "0.038249"), (0.9, "0.071945", "0.071929")],
)
def test_dilute_limit_values(e, limit, at_1e4):
    assert abs(dilute_temperature_limit(e) - float(limit)) <= last_digit_unit(limit)
    r = solve(
        gst.cached_model("ktgf", restitution=e, radial="carnahan_starling", viscosity="lun"), 1e-4
    )
    assert abs(r.temperature_scaled * 1e-8 - float(at_1e4)) <= last_digit_unit(at_1e4)


def test_dilute_limit_for_e09_to_two_digits():
    # the dilute limit for e = 0.9 to two digits: 0.072/nu^2
    assert abs(dilute_temperature_limit(0.9) - 0.072) <= 1e-3


def test_ktgf_stays_finite_at_jamming():
    # docs/physics/packing.rst: with a simple-pole g0, T/(d gd)^2 and mu_eff stay finite and
    # p* ~ 1/eps,
    # i.e. the dense-limit exponents of beta = 1 (Enskog)
    model = ktgf()
    eps = 0.63 * np.array([1e-8, 1e-7, 1e-6])
    results = [solve(model, 0.63 - x) for x in eps]
    for quantity, exponent in dense_limit_exponents(1.0).items():
        values = [getattr(r, quantity) for r in results]
        assert fitted_slope(eps, values) == pytest.approx(exponent, abs=1e-3), quantity
    # and mu_eff approaches the dense limit of docs/physics/exact.rst (Gidaspow, e = 0.9: 0.3105)
    assert abs(results[0].mu_eff - 0.311) <= 1e-3


@pytest.mark.parametrize(("form", "beta"), [("B2", 1.5), ("B2", 1.75), ("B2", 2.5), ("B3", 1.75)])
def test_divergence_model_dense_limit_exponents(form, beta):
    # docs/physics/exact.rst: T* ~ eps^(1-beta), p* ~ eps^-beta, tau* ~ eps^-(3 beta-1)/2,
    # mu_eff ~ eps^-(beta-1)/2 for a simple-pole g0 (Sinclair-Jackson)
    model = gst.cached_model("divergence", form=form, beta=beta, restitution=0.9, nu_max=0.63)
    eps = 0.63 * np.array([1e-9, 1e-8, 1e-7])
    results = [solve(model, 0.63 - x) for x in eps]
    for quantity, exponent in dense_limit_exponents(beta).items():
        values = [getattr(r, quantity) for r in results]
        assert fitted_slope(eps, values) == pytest.approx(exponent, abs=2e-3), quantity


def test_bagnold_crossover_with_friction():
    # docs/physics/exact.rst: rate-independent stress below the crossover, Bagnold (~ gd^2) above it
    model = gst.cached_model("ktgf_friction", shear_rate_reg=0.0)
    nu = 0.55
    crossover = solve(model, nu, 1.0, 3e-3, 2500.0).crossover_shear_rate
    assert crossover == pytest.approx(10.74, abs=0.01)
    slow = crossover * np.array([1e-4, 3e-4, 1e-3])
    fast = crossover * np.array([1e3, 3e3, 1e4])
    for quantity in ("shear_stress", "pressure"):
        low = [getattr(solve(model, nu, g, 3e-3, 2500.0), quantity) for g in slow]
        high = [getattr(solve(model, nu, g, 3e-3, 2500.0), quantity) for g in fast]
        assert fitted_slope(slow, low) == pytest.approx(0.0, abs=1e-5), quantity
        assert fitted_slope(fast, high) == pytest.approx(2.0, abs=1e-5), quantity
    # at the crossover the Bagnold and Coulomb parts of the shear stress are equal
    at = solve(model, nu, crossover, 3e-3, 2500.0)
    coulomb = at.frictional_pressure * math.sin(math.radians(28.5))
    assert at.shear_stress == pytest.approx(2 * coulomb, rel=1e-12)


@settings(max_examples=20)
@given(fill=st.floats(0.4, 0.62), rate=gst.shear_rates(), d=gst.diameters())
def test_mu_i_scene(fill, rate, d):
    # I = (nu_max - fill) / dilatancy, mu_eff = mu(I), p = rho d^2 gd^2 / I^2
    model = gst.cached_model("mu_i", nu_max=0.63, dilatancy=0.2)
    r = solve(model, fill, rate, d, 2500.0)
    inertial = (0.63 - fill) / 0.2
    mu_s, mu_2, i_0 = model["mu_i"].par
    assert r.inertial_number == pytest.approx(inertial, rel=1e-12)
    assert r.mu_eff == pytest.approx(mu_s + (mu_2 - mu_s) * inertial / (i_0 + inertial), rel=1e-12)
    assert r.pressure == pytest.approx(2500.0 * (d * rate / inertial) ** 2, rel=1e-12)
    assert mu_s <= r.mu_eff < mu_2
    assert r.temperature is None


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"nu": 0.63}, "fill"),
        ({"nu": -0.1}, "fill"),
        ({"nu": 0.0}, "fill"),
        ({"nu": math.nan}, "fill"),
        ({"nu": "0.3"}, "fill"),
        ({"shear_rate": 0.0}, "shear_rate"),
        ({"shear_rate": -1.0}, "shear_rate"),
        ({"shear_rate": math.inf}, "shear_rate"),
        ({"diameter": 0.0}, "diameter"),
        ({"diameter": math.nan}, "diameter"),
        ({"density": -2500.0}, "density"),
        ({"density": math.inf}, "density"),
        ({"model": "ktgf"}, "model"),
    ],
)
def test_scene_rejects_bad_input(kwargs, match):
    args = {"model": ktgf(), "nu": 0.3, "shear_rate": 10.0, "diameter": 1e-3, "density": 2500.0}
    with pytest.raises(ValueError, match=match):
        SimpleShear(**{**args, **kwargs})


def test_scene_rejects_elastic_grains():
    with pytest.raises(ValueError, match="restitution must be < 1"):
        SimpleShear(gst.cached_model("ktgf", restitution=1.0), 0.3, 10.0, 1e-3, 2500.0)


@pytest.mark.parametrize(
    ("rate", "d", "nu"),
    [(1e200, 1e-3, 0.3), (1e-200, 1e-3, 0.3), (1.0, 1e-170, 0.3), (10.0, 1e-3, 1e-300)],
)
def test_solve_rejects_out_of_range_results(rate, d, nu):
    with pytest.raises(ValueError, match="floating-point range"):
        solve(ktgf(), nu, rate, d, 2500.0)


def test_solve_rejects_non_scenes():
    with pytest.raises(ValueError, match="SimpleShear"):
        solve_simple_shear({"fill": 0.3})


@pytest.mark.parametrize("e", [0.0, 1.0, -0.5, 1.5, math.nan, math.inf, "0.9"])
def test_dilute_limit_rejects_bad_restitution(e):
    with pytest.raises(ValueError, match="restitution"):
        dilute_temperature_limit(e)


@pytest.mark.parametrize("beta", [0.5, math.nan, -math.inf, None])
def test_dense_exponents_reject_bad_beta(beta):
    with pytest.raises(ValueError, match="beta"):
        dense_limit_exponents(beta)


def test_scene_describe():
    # the scene stores the model it was given; describe() names the fill and the model
    model = ktgf()
    scene = SimpleShear(model, 0.3, 10.0, 1e-3, 2500.0)
    assert scene.describe()["model"] == model.describe()
    assert scene.describe()["fill"] == 0.3
    assert models.build("ktgf", restitution=0.9, nu_max=0.63).describe() == model.describe()
