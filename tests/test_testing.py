"""The hypothesis profile, the public strategies and ``granpde.check_closure``."""

import math
import os
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import granpde
from granpde import models
from granpde.closures import BULK_LUN, REGISTRIES, custom_closure
from granpde.testing import ClosureCheckError, check_closure
from granpde.testing import strategies as gst

ALL_CLOSURES = [reg.get(n) for reg in REGISTRIES.values() for n in reg.names()] + [BULK_LUN]
#: expected divergence of each g0 at nu_max = 0.63 (docs/physics/closures.rst, packing.rst)
RADIAL_EXPONENTS = {
    "carnahan_starling": 0.0,
    "ding_gidaspow": -1.0,
    "lun_savage": -2.5 * 0.63,
    "ma_ahmadi": -0.67802,
    "sinclair_jackson": -1.0,
    "torquato": -1.0,
}


def test_hypothesis_profile_is_loaded():
    expected = os.environ.get("GRANPDE_HYPOTHESIS_PROFILE", "granpde")
    assert settings.get_current_profile_name() == expected
    assert settings().deadline is None
    assert settings().max_examples == settings.get_profile("granpde").max_examples


def test_granpde_imports_without_hypothesis():
    code = (
        "import sys; sys.modules['hypothesis'] = None\n"
        "import granpde\n"
        "assert granpde.check_closure('lun', 'pressure').passed\n"
        "try:\n"
        "    import granpde.testing.strategies\n"
        "except ImportError:\n"
        "    print('strategies need hypothesis')\n"
    )
    run = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=False
    )
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == "strategies need hypothesis"


def test_check_closure_is_exported():
    assert granpde.check_closure is check_closure
    assert "check_closure" in granpde.__all__


# strategies draw inside the validity data


@given(closure=st.sampled_from(ALL_CLOSURES[:-1]), nu_max=gst.packing_limits(), data=st.data())
def test_volume_fractions_respect_closure_validity(closure, nu_max, data):
    nu = data.draw(gst.volume_fractions(closure, nu_max=nu_max))
    low, high = gst.nu_bounds(closure, nu_max)
    assert low == closure.nu_range[0]
    assert high == closure.nu_upper(nu_max) <= nu_max
    assert low < nu < high


@settings(max_examples=10)
@given(model=gst.models(restitution=st.sampled_from([0.5, 0.9])), data=st.data())
def test_volume_fractions_respect_model_validity(model, data):
    nu = data.draw(gst.volume_fractions(model))
    assert 0.0 < nu < model.nu_max
    model.check_nu(nu)
    nu_gap = data.draw(gst.volume_fractions(model, min_gap=1e-3, min_value=0.2))
    assert 0.2 < nu_gap < model.nu_max - 1e-3


def test_nu_bounds_of_a_model_intersect_its_closures():
    cs = custom_closure("radial", lambda nu, nu_max, par: 1.0 / (1.0 - nu), nu_range=(0.1, 0.5))
    model = models.ktgf(radial=cs, nu_max=0.63)
    assert gst.nu_bounds(model) == (0.1, 0.5)
    assert gst.nu_bounds(None) == (0.0, 0.63)


@given(
    e=gst.restitutions(),
    e_inelastic=gst.restitutions(elastic=False),
    d=gst.diameters(),
    rho=gst.densities(),
    rate=gst.shear_rates(),
    temperature=gst.temperatures(),
    angle=gst.friction_angles(),
    nu_max=gst.packing_limits(),
    inertial=gst.inertial_numbers(),
)
def test_scalar_strategies_are_physical(
    e, e_inelastic, d, rho, rate, temperature, angle, nu_max, inertial
):
    assert 0 < e <= 1
    assert 0 < e_inelastic < 1
    assert 1e-5 <= d <= 1e-1
    assert 1e2 <= rho <= 2e4
    assert 1e-3 <= rate <= 1e4
    assert 1e-10 <= temperature <= 1e2
    assert 0 < angle < 90
    assert 0.5 < nu_max <= models.NU_MAX_BOUND
    assert 1e-6 <= inertial <= 1.0


@settings(max_examples=10)
@given(options=gst.model_options("divergence", restitution=0.9, radial="sinclair_jackson"))
def test_model_options_draw_registered_names(options):
    assert options["restitution"] == 0.9
    assert options["form"] in ("B1", "B2", "B3")
    for role in ("pressure", "conductivity", "dissipation"):
        assert options[role] in REGISTRIES[role].names()
    assert gst.cached_model("divergence", **options).family == "divergence"


def test_cached_model_builds_once():
    assert gst.cached_model("ktgf", restitution=0.9) is gst.cached_model("ktgf", restitution=0.9)


def test_log_uniform_rejects_bad_bounds():
    with pytest.raises(ValueError, match="min_value"):
        gst.log_uniform(0.0, 1.0)
    with pytest.raises(ValueError, match="empty"):
        gst.volume_fractions(max_value=0.0)
    with pytest.raises(ValueError, match="unknown closure family"):
        gst.closure_names("nope")
    with pytest.raises(ValueError, match="unknown model family"):
        gst.model_options("nope")


# check_closure on the registered closures


@pytest.mark.parametrize("closure", ALL_CLOSURES, ids=lambda c: f"{c.family}-{c.name}")
def test_registered_closures_pass(closure):
    expected = RADIAL_EXPONENTS.get(closure.name) if closure.family == "radial" else None
    report = check_closure(closure, divergence_exponent=expected)
    assert report.passed, str(report)
    assert report.family == closure.family
    assert report["derivative"].value <= 1e-5
    if closure.family in ("radial", "pressure", "dissipation", "frictional_pressure"):
        assert "monotonic" in report.names()
    if closure.family in ("viscosity", "conductivity"):
        assert "monotonic" not in report.names()  # not monotonic for a Sinclair-Jackson g0


@pytest.mark.parametrize("name", sorted(RADIAL_EXPONENTS))
def test_check_closure_reports_the_divergence_exponent(name):
    report = check_closure(name, "radial")
    assert report["divergence"].value == pytest.approx(RADIAL_EXPONENTS[name], abs=2e-3)
    assert report["g0_at_zero"].value == (0.6 if name == "ding_gidaspow" else 1.0)


def test_coefficient_divergence_follows_g0():
    # B2 with a simple pole diverges as -beta; with Lun-Savage as -beta * 2.5 nu_max
    assert check_closure("bocquet_b2", "viscosity")["divergence"].value == pytest.approx(
        -1.75, abs=2e-3
    )
    lun_savage = check_closure("gidaspow", "viscosity", radial="lun_savage")
    assert lun_savage["divergence"].value == pytest.approx(-2.5 * 0.63, abs=2e-3)


# user-defined closures


def simple_pole(nu, nu_max, par):
    return 1.0 / (1.0 - nu / nu_max)


def double_pole(nu, nu_max, par):
    return 1.0 / (1.0 - nu / nu_max) ** 2


def decreasing_g0(nu, nu_max, par):
    return 1.0 - 0.5 * nu


def negative_viscosity(nu, e, g0, par):
    return 0.1 - nu


def elastic_dissipation(nu, e, g0, par):  # forgot the (1 - e^2) factor
    return 12.0 * nu * nu * g0 / 1.7724538509055159


def lun_dissipation(nu, e, g0, par):
    return 12.0 * (1.0 - e * e) * nu * nu * g0 / 1.7724538509055159


def test_user_closures_pass():
    g0 = check_closure(simple_pole, "radial", divergence_exponent=-1.0)
    assert g0.passed, str(g0)
    gamma = check_closure(custom_closure("dissipation", lun_dissipation))
    assert gamma.passed, str(gamma)
    assert gamma["elastic_limit"].value < 1e-6


@pytest.mark.parametrize(
    ("func", "family", "kwargs", "failing"),
    [
        (double_pole, "radial", {"divergence_exponent": -1.0}, {"divergence"}),
        (decreasing_g0, "radial", {}, {"monotonic"}),
        (negative_viscosity, "viscosity", {}, {"finite_positive", "divergence", "elastic_limit"}),
        (elastic_dissipation, "dissipation", {}, {"elastic_limit"}),
    ],
)
def test_broken_user_closures_fail(func, family, kwargs, failing):
    report = check_closure(func, family, **kwargs)
    assert not report.passed
    assert {c.name for c in report.failures} == failing
    with pytest.raises(ClosureCheckError) as info:
        check_closure(func, family, raise_on_failure=True, **kwargs)
    assert info.value.report.failures == report.failures
    assert "FAIL" in str(info.value)


def test_wrong_derivative_fails():
    wrong = custom_closure("radial", simple_pole, deriv=lambda nu, nu_max, par: 1.0 / nu_max)
    report = check_closure(wrong)
    assert [c.name for c in report.failures] == ["derivative"]
    assert report["derivative"].value > 0.1


def test_discontinuous_frictional_onset_fails():
    # n = 0: p_f jumps from 0 to Fr / (nu_max - nu_min)^p at the onset
    report = check_closure("johnson_jackson", "frictional_pressure", params={"n": 0.0})
    assert "zero_below_onset" in {c.name for c in report.failures}


def test_raise_on_failure_is_silent_for_a_good_closure():
    report = check_closure("gidaspow", "conductivity", raise_on_failure=True)
    assert report.passed
    assert str(report).startswith("conductivity closure 'gidaspow'")


@pytest.mark.parametrize(
    ("args", "kwargs", "match"),
    [
        ((simple_pole,), {}, "family must be one of"),
        ((simple_pole, "nope"), {}, "family must be one of"),
        (("nope", "radial"), {}, "unknown radial closure"),
        ((REGISTRIES["radial"].get("lun_savage"), "viscosity"), {}, "family 'viscosity' given"),
        (("lun", "pressure"), {"nu_max": 0.8}, "nu_max"),
        (("lun", "pressure"), {"restitution": 1.0}, "restitution"),
        (("lun", "pressure"), {"restitution": math.nan}, "restitution"),
        (("lun", "pressure"), {"radial": "nope"}, "unknown radial closure"),
        (("lun", "pressure"), {"rtol": 0.0}, "rtol"),
        (("lun", "viscosity"), {"params": {"beta": 1.0}}, "unknown parameter"),
    ],
)
def test_check_closure_rejects_bad_input(args, kwargs, match):
    with pytest.raises(ValueError, match=match):
        check_closure(*args, **kwargs)


def test_report_lookup():
    report = check_closure("lun", "dissipation")
    assert report.names()[:2] == ["finite_positive", "derivative"]
    with pytest.raises(KeyError, match="no check 'coulomb'"):
        report["coulomb"]
    assert report.domain[0] == 0.0
    assert report.domain[1] == pytest.approx(0.63)
    assert np.isfinite([c.value for c in report.checks]).all()
