"""The physics criteria of the planner against the solutions they predict."""

from __future__ import annotations

import numpy as np
import pytest

from granpde import models
from granpde.analysis.couette import solve_couette
from granpde.bench import planner_catalogue as catalogue
from granpde.planner import groups
from granpde.planner.errors import Profiles, difference
from granpde.scenes.simple_shear import SimpleShear, solve_simple_shear
from granpde.solvers.steady import SteadyStateError


def scene(name: str, cells: int = 64):
    return catalogue.get(name).make(cells)


@pytest.mark.parametrize("name", ["ktgf_p1e3", "divergence_p1e5", "friction_p300"])
def test_reference_fraction_is_homogeneous_shear_at_the_imposed_pressure(name):
    """The dense-branch root against granpde's exact homogeneous shear (an independent
    formulation: SimpleShear's own pressure, frictional stress included)."""
    s = scene(name)
    nu = groups.reference_fraction(s)
    shear = solve_simple_shear(SimpleShear(s.model, nu, s.speed_scale / s.gap, s.diameter,
                                           s.density))
    assert shear.pressure == pytest.approx(s.pressure, rel=1e-3)
    assert 0.3 < nu < s.model.nu_max


def test_centrifugal_group_is_the_order_of_the_solved_pressure_change():
    """Pi_c bounds the pressure change the centrifugal term makes across the gap of the
    solved cell, and is within a factor 10 of it (u <= V, nu near its reference)."""
    for name in ("ktgf_p1e5_centrifugal", "ktgf_p1e3_centrifugal"):
        s = scene(name)
        group = groups.centrifugal(s, 1e-2, groups.reference_fraction(s)).value
        sol = solve_couette(s)
        change = (sol.pressure[-1] - sol.pressure[0]) / s.pressure
        assert 0.1 * group < change < group, (name, change, group)


def test_local_balance_where_the_criterion_allows_it_is_within_its_estimate():
    """Nearly planar divergence cell: the criterion proposes the local balance at rtol
    1e-2, the reduced cell solves, and its difference from the conducting one is below
    the estimated effect (and above a tenth of it: the estimate is not idle)."""
    s = scene("divergence_planar", 128)
    d = groups.temperature(s, 1e-2, groups.reference_fraction(s))
    assert d.reduces
    assert d.choice == "local balance"
    assert not groups.temperature(s, 1e-4, groups.reference_fraction(s)).reduces
    full = solve_couette(s, order=6)
    reduced = solve_couette(groups.reduce(s, d), order=6)
    effect = difference(Profiles.of(reduced), Profiles.of(full)).value
    assert 0.1 * d.effect < effect < d.effect


@pytest.mark.parametrize("name", ["ktgf", "divergence"])
def test_local_balance_refused_where_it_has_no_steady_state(name):
    """Curved cells: the local stress ratio mu_eff(nu) varies too little to follow the
    torque's (r_o/r_i)^2 within the room nu has; the criterion says so, and the solver
    indeed finds no steady state with the local balance."""
    s = scene(name, 32)
    d = groups.temperature(s, 1e-2, groups.reference_fraction(s))
    assert not d.reduces
    assert d.group == "dnu/room"
    assert d.value > 1
    with pytest.raises(SteadyStateError):
        solve_couette(s.with_(conduction=False))


def test_local_balance_of_kinetic_theory_varies_too_fast_even_when_nearly_planar():
    """Pure KTGF's flat mu_eff(nu) makes the local balance's T follow the stress steeply
    (A = |dlnF_p/dnu| / |dln mu_eff/dnu| ~ 100): even at r = 10 m the conduction length is
    5 % of L_T, and conduction stays."""
    s = scene("ktgf_planar", 32)
    d = groups.temperature(s, 1e-2, groups.reference_fraction(s))
    assert not d.reduces
    assert d.group == "l/L_T"
    assert d.effect > 10 * d.threshold


def test_heat_exchanging_walls_keep_conduction():
    s = scene("ktgf_fixed_t")
    d = groups.temperature(s, 0.05, groups.reference_fraction(s))
    assert not d.reduces
    assert "exchanges heat" in d.reason


@pytest.mark.parametrize("options", [{}, {"restitution": 0.8, "radial": "carnahan_starling"},
                                     {"friction_angle_deg": 20.0, "nu_min": 0.45}])
def test_kinetic_core_is_the_model_without_friction(options):
    """Same kinetic coefficients at every fraction, no frictional pressure, and the
    frictional pressure of the full model exactly zero below its onset."""
    full = models.ktgf_friction(**options)
    core = groups.kinetic_core(full)
    assert core.family == "ktgf"
    assert not core.has_friction
    assert groups.kinetic_core(full) is core  # one core per model
    nu = np.linspace(0.05, 0.62, 40)
    a, b = full.coefficients(nu), core.coefficients(nu)
    for key in ("g0", "F_p", "F_mu", "F_kappa", "F_gamma"):
        np.testing.assert_array_equal(a[key], b[key])
    onset = groups.onset_fraction(full)
    assert onset == options.get("nu_min", 0.5)
    assert np.all(a["p_f"][nu <= onset] == 0.0)
    assert np.all(a["p_f"][nu > onset] > 0.0)


def test_friction_reduction_proposed_below_the_onset_only():
    for name, expected in (("friction_dilute", True), ("friction_p30", True),
                           ("friction", False), ("friction_onset", False)):
        s = scene(name)
        assert groups.friction(s, 1e-4, groups.reference_fraction(s)).reduces is expected


def test_every_criterion_names_its_number():
    for entry in catalogue.SCENES:
        s = entry.scene
        if not s.model.is_kinetic:
            continue
        for d in groups.physics(s, 1e-4):
            assert d.topic in ("temperature", "centrifugal", "friction")
            assert d.reason
            if d.reduces:
                assert np.isfinite(d.value)
                assert d.group
                assert d.effect <= d.threshold
