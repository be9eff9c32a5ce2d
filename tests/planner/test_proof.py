"""The proof of a reduction (the full model at the reduced solution) against the full
model's own solution."""

from __future__ import annotations

import pytest

from granpde.analysis.couette import solve_couette
from granpde.bench import planner_catalogue as catalogue
from granpde.planner import groups
from granpde.planner.errors import Profiles, difference
from granpde.planner.proof import prove


@pytest.mark.parametrize(("name", "topic", "order"), [
    ("ktgf_p1e5_centrifugal", "centrifugal", 2),
    ("divergence_centrifugal", "centrifugal", 6),
    ("divergence_planar", "temperature", 6),
])
def test_one_newton_step_predicts_the_full_solution(name, topic, order):
    """The Newton correction's profile change is the full model's own difference from
    the reduced solution to within 5 %; its stress change bounds the stress difference."""
    full = catalogue.get(name).make(64)
    reduced = {"centrifugal": full.with_(centrifugal=False),
               "temperature": full.with_(conduction=False)}[topic]
    sol = solve_couette(reduced, order=order)
    proof = prove(full, sol)
    true = difference(Profiles.of(sol), Profiles.of(solve_couette(full, order=order)))
    assert proof.newton
    assert proof.linear
    assert proof.error.profiles == pytest.approx(true.profiles, rel=0.05)
    assert proof.error.stress >= 0.9 * true.stress


@pytest.mark.parametrize("order", [2, 6])
def test_the_kinetic_core_below_the_onset_is_the_frictional_model_exactly(order):
    """Below nu_min the frictional stress vanishes: the full model's residual at the
    kinetic solution is the kinetic one (no Newton step), and the frictional model's own
    solve lands on the same state to the solver's tolerance."""
    full = catalogue.get("friction_dilute").make(64)
    sol = solve_couette(full.with_(model=groups.kinetic_core(full.model)), order=order)
    proof = prove(full, sol)
    assert not proof.newton
    assert proof.error.value == 0.0
    assert sol.nu.max() < groups.onset_fraction(full.model)
    if order == 2:
        own = solve_couette(full)
        assert difference(Profiles.of(sol), Profiles.of(own)).value < 1e-7


def test_active_friction_fails_its_proof():
    full = catalogue.get("friction").make(64)
    sol = solve_couette(full.with_(model=groups.kinetic_core(full.model)))
    proof = prove(full, sol)
    assert proof.residual > 1.0
    assert (not proof.linear or proof.error.value > 0.1)
