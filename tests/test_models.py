"""Model factories: validation, parameter routing, user closures, dimensional coefficients."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import granpde
from granpde import models
from granpde.closures import VISCOSITY, custom_closure
from granpde.closures.viscosity import gidaspow
from granpde.testing import strategies as gst

FACTORY_CASES = [
    # (factory, keyword arguments, text the message must contain)
    ("ktgf", {"restitution": 0.0}, "restitution"),
    ("ktgf", {"restitution": -0.2}, "restitution"),
    ("ktgf", {"restitution": 1.0 + 1e-12}, "restitution"),
    ("ktgf", {"restitution": math.nan}, "restitution"),
    ("ktgf", {"restitution": math.inf}, "restitution"),
    ("ktgf", {"restitution": "0.9"}, "restitution"),
    ("ktgf", {"restitution": True}, "restitution"),
    ("ktgf", {"nu_max": 0.0}, "nu_max"),
    ("ktgf", {"nu_max": 0.75}, "nu_max"),
    ("ktgf", {"nu_max": math.nan}, "nu_max"),
    ("ktgf", {"radial": "nope"}, "unknown radial closure 'nope'; known: carnahan_starling"),
    ("ktgf", {"viscosity": "nope"}, "unknown viscosity closure"),
    ("ktgf", {"pressure": 3}, "pressure"),
    ("ktgf", {"conductivity": "nope"}, "unknown conductivity closure"),
    ("ktgf", {"dissipation": "nope"}, "unknown dissipation closure"),
    (
        "ktgf",
        {"viscosity": VISCOSITY.get("gidaspow"), "radial": VISCOSITY.get("lun")},
        "expected a radial closure",
    ),
    ("ktgf", {"gamma": 1.0}, "unknown model parameter 'gamma'"),
    ("ktgf", {"viscosity": "lun", "alpha": math.nan}, "alpha"),
    ("ktgf", {"radial": "torquato", "nu_max": 0.45}, "nu_freeze"),
    ("ktgf_friction", {"friction_angle_deg": 0.0}, "friction_angle_deg"),
    ("ktgf_friction", {"friction_angle_deg": 90.0}, "friction_angle_deg"),
    ("ktgf_friction", {"friction_angle_deg": math.nan}, "friction_angle_deg"),
    ("ktgf_friction", {"shear_rate_reg": -1.0}, "shear_rate_reg"),
    ("ktgf_friction", {"nu_min": 0.63}, "nu_min"),
    ("ktgf_friction", {"nu_min": -0.1}, "nu_min"),
    ("ktgf_friction", {"fr": 0.0}, "fr"),
    ("ktgf_friction", {"n": -1.0}, "n of the frictional_pressure"),
    ("ktgf_friction", {"frictional_pressure": "nope"}, "unknown frictional_pressure closure"),
    ("ktgf_friction", {"frictional_viscosity": "nope"}, "unknown frictional_viscosity closure"),
    ("divergence", {"form": "B4"}, "unknown divergence form 'B4'; known: B1, B2, B3"),
    ("divergence", {"beta": 0.9}, "beta"),
    ("divergence", {"beta": math.inf}, "beta"),
    ("divergence", {"form": "B3", "c_eta": -1.0}, "c_eta"),
    ("mu_i", {"dilatancy": 0.0}, "dilatancy"),
    ("mu_i", {"dilatancy": math.nan}, "dilatancy"),
    ("mu_i", {"mu_s": 0.7}, "mu_s"),
    ("mu_i", {"rheology": "nope"}, "unknown mu_i closure"),
]


@pytest.mark.parametrize(("factory", "kwargs", "match"), FACTORY_CASES)
def test_factories_reject_bad_input(factory, kwargs, match):
    with pytest.raises(ValueError, match=match):
        models.FACTORIES[factory](**kwargs)


def test_build_rejects_unknown_family_and_options():
    with pytest.raises(ValueError, match="unknown model family 'nope'; known: ktgf"):
        models.build("nope")
    with pytest.raises(ValueError, match="unknown model parameter 'colour'"):
        models.build("ktgf", colour=1.0)


@pytest.mark.parametrize("nu", [-0.1, 0.63, 0.7, math.nan, math.inf, "x", [0.3, math.nan]])
def test_coefficients_reject_bad_volume_fraction(nu):
    with pytest.raises(ValueError, match="nu"):
        gst.cached_model("ktgf").coefficients(nu)


def test_coefficients_need_a_kinetic_model():
    with pytest.raises(ValueError, match="no kinetic-theory coefficients"):
        gst.cached_model("mu_i").coefficients(0.3)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"temperature": 0.0}, "temperature"),
        ({"temperature": -1.0}, "temperature"),
        ({"temperature": math.nan}, "temperature"),
        ({"diameter": 0.0}, "diameter"),
        ({"density": -1.0}, "density"),
        ({"density": math.inf}, "density"),
        ({"nu": 0.63}, "nu"),
    ],
)
def test_transport_rejects_bad_input(kwargs, match):
    args = {"nu": 0.3, "temperature": 1e-3, "diameter": 1e-3, "density": 2500.0}
    args.update(kwargs)
    model = gst.cached_model("ktgf")
    with pytest.raises(ValueError, match=match):
        model.transport(args.pop("nu"), args.pop("temperature"), **args)


@given(
    temperature=gst.temperatures(),
    d=gst.diameters(),
    rho=gst.densities(),
    lam=gst.log_uniform(1e-3, 1e3),
    data=st.data(),
)
def test_transport_scales_as_kinetic_theory(temperature, d, rho, lam, data):
    # p ~ rho T, mu and kappa ~ rho d sqrt(T), gamma ~ rho T^1.5 / d (docs/physics/models.rst)
    model = gst.cached_model("ktgf_friction")
    nu = data.draw(gst.volume_fractions(model, min_value=1e-3))
    base = model.transport(nu, temperature, diameter=d, density=rho)
    hot = model.transport(nu, lam * temperature, diameter=d, density=rho)
    big = model.transport(nu, temperature, diameter=lam * d, density=lam * rho)
    assert hot["pressure"] == pytest.approx(lam * base["pressure"], rel=1e-12)
    assert hot["viscosity"] == pytest.approx(math.sqrt(lam) * base["viscosity"], rel=1e-12)
    assert hot["dissipation"] == pytest.approx(lam**1.5 * base["dissipation"], rel=1e-12)
    assert big["conductivity"] == pytest.approx(lam**2 * base["conductivity"], rel=1e-12)
    assert big["dissipation"] == pytest.approx(base["dissipation"], rel=1e-12)
    assert hot["frictional_pressure"] == base["frictional_pressure"] >= 0.0


def test_transport_broadcasts():
    out = gst.cached_model("ktgf").transport([0.1, 0.3, 0.5], 1e-3, diameter=1e-3, density=2500.0)
    assert all(v.shape == (3,) for v in out.values())
    assert np.all(np.diff(out["pressure"]) > 0)


def test_parameters_are_routed_to_their_closure():
    model = models.ktgf_friction(fr=0.1, n=3.0, friction_angle_deg=30.0)
    jj = dict(
        zip(
            model["frictional_pressure"].closure.params,
            model["frictional_pressure"].par,
            strict=True,
        )
    )
    assert (jj["fr"], jj["n"], jj["nu_max"]) == (0.1, 3.0, 0.63)
    assert model.friction_angle_deg == pytest.approx(30.0)
    b2 = models.divergence(beta=2.0, nu_max=0.64)
    assert b2["viscosity"].closure.name == "bocquet_b2"
    assert b2["viscosity"].par == (2.0,)
    b3 = models.divergence(form="B3", nu_max=0.64)
    assert b3["viscosity"].describe()["nu_c"] == 0.64  # nu_c follows the model's nu_max


def test_vary_changes_only_what_is_asked():
    model = models.divergence(beta=2.0)
    varied = model.vary(restitution=0.8)
    assert varied.restitution == 0.8
    assert varied["viscosity"].par == model["viscosity"].par
    assert model.restitution == 0.9
    with pytest.raises(ValueError, match="restitution"):
        model.vary(restitution=2.0)


def test_friction_angle_only_for_friction_models():
    with pytest.raises(ValueError, match="no friction angle"):
        gst.cached_model("ktgf").friction_angle_deg  # noqa: B018


def test_elastic_model_has_no_dissipation():
    # e = 1 is a valid model (the elastic limit); its dissipation vanishes for all nu
    coeffs = gst.cached_model("ktgf", restitution=1.0).coefficients(np.linspace(0.0, 0.62, 7))
    assert np.all(coeffs["F_gamma"] == 0.0)
    assert np.all(coeffs["F_mu"] > 0)


def user_viscosity(nu, e, g0, par):
    """A user's own closure: the Gidaspow viscosity written out in plain Python."""
    root_pi = 1.7724538509055159
    collisional = 0.8 * nu * nu * g0 * (1.0 + e) / root_pi
    kinetic = 10.0 * root_pi / (96.0 * (1.0 + e) * g0) * (1.0 + 0.8 * g0 * nu * (1.0 + e)) ** 2
    return collisional + kinetic


@pytest.mark.parametrize(
    "spec",
    [user_viscosity, custom_closure("viscosity", user_viscosity)],
    ids=["function", "custom_closure"],
)
def test_user_viscosity_in_a_model(spec):
    model = models.ktgf(viscosity=spec)
    reference = gst.cached_model("ktgf")
    nus = np.linspace(0.05, 0.62, 5)
    np.testing.assert_allclose(
        model.coefficients(nus)["F_mu"], reference.coefficients(nus)["F_mu"], rtol=1e-13
    )
    scene = granpde.SimpleShear(model, 0.55, 10.0, 1e-3, 2500.0)
    assert granpde.solve_simple_shear(scene).mu_eff == pytest.approx(0.3074, abs=1e-4)
    report = granpde.check_closure(model["viscosity"].closure, divergence_exponent=-1.0)
    assert report.passed, str(report)


def test_user_function_must_match_the_family_signature():
    with pytest.raises(ValueError, match=r"viscosity closure must take 4 arguments"):
        models.ktgf(viscosity=lambda nu, e, g0: nu)  # one argument short
    with pytest.raises(ValueError, match=r"radial derivative must take 3 arguments"):
        custom_closure("radial", lambda nu, nu_max, par: 1.0, deriv=lambda nu: 0.0)
    with pytest.raises(ValueError, match=r"viscosity derivative must take 5 arguments"):
        custom_closure("viscosity", user_viscosity, deriv=user_viscosity)


@pytest.mark.parametrize(
    ("args", "kwargs", "match"),
    [
        (("nope", user_viscosity), {}, "unknown closure family 'nope'"),
        (("viscosity", 3.0), {}, "func must be a function"),
        (("viscosity", user_viscosity), {"params": ("a",)}, "same length"),
        (("viscosity", user_viscosity), {"nu_range": (0.5, 0.4)}, "nu_range"),
        (("viscosity", user_viscosity), {"nu_range": (-0.1, None)}, "nu_range"),
    ],
)
def test_custom_closure_rejects_bad_input(args, kwargs, match):
    with pytest.raises(ValueError, match=match):
        custom_closure(*args, **kwargs)


@settings(max_examples=10)
@given(model=gst.models("ktgf", restitution=st.sampled_from([0.7, 0.9])), data=st.data())
def test_drawn_models_have_positive_coefficients(model, data):
    nu = data.draw(gst.volume_fractions(model, min_value=1e-6))
    coeffs = model.coefficients(nu)
    for key in ("g0", "F_p", "F_mu", "F_kappa", "F_gamma"):
        assert 0 < coeffs[key] < math.inf, key
    assert coeffs["p_f"] == 0.0


def test_gidaspow_reference_function_is_the_registered_one():
    # user_viscosity above must be a faithful copy for the user-closure test to mean anything
    par = np.zeros(0)
    assert user_viscosity(0.4, 0.8, 3.0, par) == pytest.approx(
        gidaspow(0.4, 0.8, 3.0, par), rel=1e-14
    )


G0_EXPONENT = {
    "carnahan_starling": 0.0,
    "ding_gidaspow": -1.0,
    "lun_savage": -2.5 * 0.63,
    "ma_ahmadi": -0.67802,
    "sinclair_jackson": -1.0,
    "torquato": -1.0,
}
DIVERGENCE_CASES = (
    [("ktgf", {"radial": name}, 1.0) for name in sorted(G0_EXPONENT)]
    + [
        ("divergence", {"radial": name, "form": "B2"}, 1.75)
        for name in ("sinclair_jackson", "ding_gidaspow", "torquato")
    ]
    + [("divergence", {"form": "B3"}, 1.75)]
)


@pytest.mark.parametrize(
    ("family", "options", "beta"),
    DIVERGENCE_CASES,
    ids=[f"{f}-{'-'.join(o.values())}" for f, o, _ in DIVERGENCE_CASES],
)
def test_model_coefficients_diverge_with_their_own_exponent(family, options, beta):
    # docs/physics/packing.rst: g0, F_p, F_kappa, F_gamma ~ (nu_max - nu)^a with a the g0 exponent;
    # F_mu ~ g0 (Enskog) or ~ (nu_max - nu)^-beta (divergence model, simple-pole g0)
    model = gst.cached_model(family, restitution=0.9, nu_max=0.63, **options)
    eps = 0.63 * np.array([1e-8, 1e-7, 1e-6])
    coeffs = model.coefficients(0.63 - eps)
    g0_exponent = G0_EXPONENT[options.get("radial", "sinclair_jackson")]
    expected = {key: g0_exponent for key in ("g0", "F_p", "F_kappa", "F_gamma")}
    expected["F_mu"] = g0_exponent if family == "ktgf" else -beta
    for key, exponent in expected.items():
        slope = np.polyfit(np.log(eps), np.log(coeffs[key]), 1)[0]
        assert slope == pytest.approx(exponent, abs=2e-3), key


def test_kinetic_families_are_those_with_a_temperature():
    assert {f for f in models.FAMILIES if models.build(f).is_kinetic} == set(
        models.KINETIC_FAMILIES)
