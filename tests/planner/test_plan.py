"""Planned solves of the catalogue's CI subset against fine references: the tolerance met
or the miss said; each reduction against the full model; the fallbacks."""

from __future__ import annotations

import functools

import pytest

import granpde
from granpde.bench import planner_catalogue as catalogue
from granpde.bench.cases import base
from granpde.planner import cost, groups
from granpde.planner.errors import Profiles, difference
from granpde.planner.groups import Decision
from granpde.planner.planning import make
from granpde.scenes.simple_shear import SimpleShear

RTOLS = (1e-2, 1e-4, 1e-6)
FAST = [s.name for s in catalogue.fast()]


@functools.cache
def planned(name: str, rtol: float, reductions: str = "cost"):
    return granpde.plan(catalogue.get(name).scene, rtol, reductions=reductions).solve()


def true_error(name: str, sol):
    return difference(Profiles.of(sol), catalogue.reference(name).profiles)


def test_the_fast_subset_covers_every_family_and_reduction():
    scenes = [catalogue.get(n).scene for n in FAST]
    assert {s.model.family for s in scenes} >= {"ktgf", "ktgf_friction", "divergence"}
    assert any(s.pressure is not None for s in scenes)
    assert any(s.fill for s in scenes)
    assert any(s.inner.slips for s in scenes)
    assert any(s.centrifugal for s in scenes)
    assert len(catalogue.SCENES) >= 30


def test_planned_solves_meet_their_tolerance_or_say_so():
    """Every (scene, rtol) pair of the fast subset whose reference is fine enough: the
    true error is within rtol or the result is flagged; at most one pair in twenty
    misses, and the estimate bounds the true error in most pairs."""
    judged = within = bounded = 0
    for name in FAST:
        ref = catalogue.reference(name)
        for rtol in RTOLS:
            if ref.error.value > catalogue.JUDGED * rtol:
                continue
            result = planned(name, rtol)
            true = true_error(name, result.solution)
            judged += 1
            ok = true.value <= rtol
            within += ok
            bounded += true.value <= result.error.value + ref.error.value
            assert ok or not result.met, (name, rtol, true, result.error)
            assert result.error.value <= rtol or not result.met
    assert judged >= 3 * len(FAST) - 2
    assert within >= 0.95 * judged
    assert bounded >= 0.8 * judged


@pytest.mark.parametrize("rtol", RTOLS)
def test_below_the_friction_onset_the_kinetic_core_is_solved_at_high_order(rtol):
    result = planned("friction_dilute", rtol)
    assert [d.topic for d in result.plan.reductions] == ["friction"]
    assert result.proofs["friction"].error.value == 0.0
    if rtol < 1e-2:
        assert result.plan.order > 2  # the frictional model allows only the second order
    assert true_error("friction_dilute", result.solution).value <= rtol


def test_every_proposed_reduction_meets_the_tolerance_against_the_full_model():
    """reductions='always' on the scenes where one is proposed: the reduced solution
    against the full model's reference within rtol, each reduction proven."""
    cases = 0
    for name in ("divergence_planar", "ktgf_large_centrifugal", "friction_dilute"):
        for rtol in RTOLS:
            result = planned(name, rtol, "always")
            for d in result.plan.reductions:
                assert d.topic in result.proofs
            cases += bool(result.plan.reductions)
            assert true_error(name, result.solution).value <= rtol or not result.met
    assert cases >= 5


def test_a_reduction_whose_proof_fails_is_undone():
    """The centrifugal term of the base cell moves the answer by ~10 %: forced off at rtol
    1e-4, the proof's Newton step shows it, and the plan is made again with it."""
    scene = catalogue.get("ktgf_centrifugal").scene
    forced = Decision("centrifugal", "dropped", "Pi_c", 1.0, 1.0, "forced", True, 0.0)
    plan = make(scene, 1e-4, [forced], "always", cost.load())
    result = plan.solve()
    assert "centrifugal" in result.history[0]
    assert not result.plan.reductions
    assert result.solution.scene.centrifugal
    assert result.met
    assert true_error("ktgf_centrifugal", result.solution).value <= 1e-4


def test_a_reduced_model_that_does_not_solve_falls_back_to_the_full_one():
    scene = base(cells=64)  # curved KTGF cell: the local balance has no steady state
    forced = Decision("temperature", "local balance", "l/L_T", 0.0, 1.0, "forced", True, 0.0)
    result = make(scene, 1e-2, [forced], "always", cost.load()).solve()
    assert "did not solve" in result.history[0]
    assert result.solution.scene.conduction
    assert result.met


def test_mu_i_is_exact():
    result = planned("mu_i", 1e-6)
    assert result.plan.order == 0
    assert result.met
    assert result.error.value == 0.0


def test_a_tolerance_below_the_round_off_of_a_jammed_cell_is_not_claimed():
    """A jammed cell solved at its round-off floor: at 1e-7 the estimate cannot be told
    from that floor, and the result says so."""
    result = granpde.plan(catalogue.get("ktgf_p1e5").scene, 1e-8).solve()
    assert not result.met
    assert "round-off" in result.why


def test_the_plan_names_every_number():
    plan = granpde.plan(catalogue.get("ktgf_large_centrifugal").scene, 1e-2)
    text = plan.explain()
    for topic in ("temperature", "centrifugal", "friction", "dimension", "discretisation"):
        assert topic in text
    assert "Pi_c" in text
    assert "predicted error" in text
    d = plan.decision("centrifugal")
    assert "could go" in d.choice
    assert d.value == pytest.approx(6.3e-5, rel=0.05)
    result = plan.solve()
    table = result.explain()
    assert "estimated error" in table
    assert ("met" in table.splitlines()[-1])
    data = result.to_dict()
    assert data["met"]
    assert data["plan"]["decisions"][1]["group"] == "Pi_c"


@pytest.mark.parametrize(("args", "match"), [
    ((1e-4,), "scene must be a Couette"),
    ((0.5,), "rtol must lie in"),
    ((1e-12,), "rtol must lie in"),
    (("1e-4",), "rtol must be a number"),
])
def test_bad_input_is_refused_by_name(args, match):
    scene = catalogue.get("ktgf").scene
    if match.startswith("scene"):
        scene = SimpleShear(scene.model, 0.5, 10.0, 1e-3, 2500.0)
    with pytest.raises(ValueError, match=match):
        granpde.plan(scene, *args)
    if not match.startswith("scene"):
        return
    with pytest.raises(ValueError, match="reductions must be one of"):
        granpde.plan(catalogue.get("ktgf").scene, 1e-4, reductions="some")


def test_kinetic_core_is_what_the_plan_solves():
    result = planned("friction_dilute", 1e-4)
    assert result.solution.scene.model == groups.kinetic_core(
        catalogue.get("friction_dilute").scene.model)


def test_a_family_without_an_error_estimate_is_refused():
    """The nonlocal family is neither exact nor estimated: no plan claims a tolerance."""
    from pathlib import Path

    from granpde import io

    path = Path(__file__).parents[2] / "gallery" / "scenes" / "couette_nonlocal.toml"
    _, scene, _ = io.load_scene(path)
    with pytest.raises(ValueError, match="not the nonlocal family"):
        granpde.plan(scene, 1e-3)
