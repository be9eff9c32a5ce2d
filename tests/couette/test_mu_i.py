"""The mu(I) Couette cell: the model's own rheology (a user's included), held against
closed forms derived here; the fill it was asked for; mirror symmetry; static zones."""

from __future__ import annotations

import math

import numpy as np
import pytest

from granpde import models
from granpde.analysis.couette import solve_couette
from granpde.scenes.couette import Couette
from granpde.solvers.mu_i_couette import MuICouetteError

RHO, D = 2500.0, 1e-3


def cell(model, **changes):
    base = dict(r_inner=0.05, r_outer=0.07, wall_speed=1.0, diameter=D, density=RHO,
                pressure=1000.0, cells=64)
    return Couette(model, **{**base, **changes})


def closed_form_omega(scene, m, p, antiderivative, mu_s):
    """omega(r) of a no-slip cell with the outer wall at rest from the antiderivative of
    I(mu)/(2 mu) (the torque balance mu = m R_i^2 / r^2)."""
    r = scene.r_inner + scene.gap / scene.cells * (np.arange(scene.cells) + 0.5)
    mu = m * scene.r_inner**2 / r**2
    star = max(m * scene.r_inner**2 / scene.r_outer**2, mu_s)
    flowing = mu > star
    scale = math.sqrt(p / RHO) / D
    return np.where(flowing, scale * (antiderivative(np.maximum(mu, star))
                                      - antiderivative(star)), 0.0)


def test_jop_rheology_against_its_closed_form():
    """I = I_0 (mu - mu_s)/(mu_2 - mu): the integral of I/(2 mu) is
    -(I_0/2)[(mu_s/mu_2) ln mu + ((mu_2 - mu_s)/mu_2) ln(mu_2 - mu)]."""
    model = models.mu_i()
    mu_s, mu_2, i_0 = model["mu_i"].par
    scene = cell(model)
    sol = solve_couette(scene)

    def big_f(mu):
        return -0.5 * i_0 * ((mu_s / mu_2) * np.log(mu) + (mu_2 - mu_s) / mu_2
                             * np.log(mu_2 - mu))

    omega = closed_form_omega(scene, sol.profile.stress_ratio_inner, 1000.0, big_f, mu_s)
    np.testing.assert_allclose(sol.u_theta / sol.r, omega, rtol=1e-10, atol=1e-12)


def linear(inertial, par):
    return par[0] + par[1] * inertial


def test_a_users_rheology_is_solved_not_replaced():
    """A user's linear law mu = mu_s + b I (I = (mu - mu_s)/b, antiderivative
    (mu - mu_s ln mu)/(2 b)) gives its own profile, not Jop's."""
    law = models.custom_closure("mu_i", linear, params=("mu_s", "b"), defaults=(0.38, 0.9))
    model = models.mu_i(rheology=law)
    scene = cell(model)
    sol = solve_couette(scene)

    def antiderivative(mu):
        return (mu - 0.38 * np.log(mu)) / (2.0 * 0.9)

    omega = closed_form_omega(scene, sol.profile.stress_ratio_inner, 1000.0, antiderivative,
                              0.38)
    np.testing.assert_allclose(sol.u_theta / sol.r, omega, rtol=1e-10, atol=1e-12)
    jop = solve_couette(cell(models.mu_i()))
    assert abs(sol.shear_stress_inner - jop.shear_stress_inner) > 1e-3 * jop.shear_stress_inner


def test_a_parameter_free_rheology_works():
    def constant_slope(inertial, par):
        return 0.4 + 0.5 * inertial

    sol = solve_couette(cell(models.mu_i(rheology=constant_slope)))
    assert sol.profile.stress_ratio_inner > 0.4
    assert np.all(np.isfinite(sol.u_theta))


def test_the_requested_fill_or_a_clear_refusal():
    """Never a steady state holding another fill than the one asked for (the case that
    returned 0.626 for 0.014): dilute fills are refused (the dilatancy law would need
    inertial numbers of order one and more), dense ones held."""
    held, refusals = 0, []
    for fill in [*np.linspace(0.01, 0.625, 25), *np.linspace(0.59, 0.625, 8)]:
        scene = cell(models.mu_i(), pressure=None, fill=float(fill))
        try:
            sol = solve_couette(scene)
        except MuICouetteError as err:
            refusals.append(str(err))
            continue
        assert sol.inventory() == pytest.approx(fill, rel=1e-9)
        held += 1
    assert all("fill" in msg or "nu <= 0" in msg for msg in refusals)
    assert held >= 10
    assert len(refusals) >= 20


def test_the_small_fill_of_the_fuzzed_case_is_refused_or_held():
    scene = cell(models.mu_i(), pressure=None, fill=0.014)
    with pytest.raises(MuICouetteError):
        solve_couette(scene)


def test_the_reversed_cell_is_the_mirror_image():
    forward = solve_couette(cell(models.mu_i()))
    backward = solve_couette(cell(models.mu_i(), wall_speed=-1.0))
    np.testing.assert_allclose(backward.u_theta, -forward.u_theta, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(backward.shear_rate, -forward.shear_rate, rtol=1e-12)
    assert backward.shear_stress_inner == pytest.approx(forward.shear_stress_inner)


def test_static_zones_report_random_close_packing():
    """Far from a slow inner wall mu < mu_s: I = 0 there and the dilatancy law gives
    nu = nu_max exactly; flowing cells hold less."""
    model = models.mu_i()
    sol = solve_couette(cell(model, wall_speed=1e-3))
    static = sol.profile.inertial_number == 0.0
    assert static.any()
    assert not static.all()
    assert np.all(sol.nu[static] == model.nu_max)
    assert np.all(sol.nu[~static] < model.nu_max)


@pytest.mark.parametrize("family", ["mu_i", "nonlocal"])
def test_families_without_temperature_refuse_what_they_would_ignore(family):
    """A wall temperature, conduction off or a high order would be silently ignored by
    the families without granular temperature: each is a ValueError naming the argument."""
    from granpde.scenes.couette import Wall

    scene = Couette(models.build(family), 0.05, 0.07, 0.1, 1e-3, 2500.0, pressure=1000.0)
    with pytest.raises(ValueError, match=r"^inner: .* no granular temperature"):
        scene.with_(inner=Wall(temperature="fixed", value=1e-3))
    with pytest.raises(ValueError, match=r"^outer: .* no granular temperature"):
        scene.with_(outer=Wall(temperature="johnson_jackson"))
    with pytest.raises(ValueError, match=r"^conduction: "):
        scene.with_(conduction=False)
    with pytest.raises(ValueError, match=r"^order=4: "):
        solve_couette(scene, order=4)
