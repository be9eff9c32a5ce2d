"""A plan: which physics and which discretisation a scene needs for a tolerance.

:func:`plan` reads the scene's data only (no solve): the physics criteria of
:mod:`~granpde.planner.groups` propose reductions, ``reductions`` says which are taken,
and :mod:`~granpde.planner.discretisation` picks the cheapest (order, cells) predicted to
meet what the reductions leave of the tolerance. :meth:`Plan.solve` runs it and proves it
(:mod:`~granpde.planner.solve`).

``reductions``: ``"cost"`` (default) takes a proposed reduction where the cost model
predicts it saves time, proof included (the kinetic core of a frictional model: no
continuation in the regularisation, and the fourth and sixth orders open to it); the
local energy balance and a dropped centrifugal term solve the same unknowns at the same
cost, so they are reported as possible and the full terms kept. ``"always"`` takes every
proposed reduction (the simplest model that meets the tolerance); ``"never"`` none.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from .._checks import check_choice, check_range, check_scalar
from ..scenes.couette import Couette
from ..scenes.cylinder import Cylinder
from . import dimension
from .cost import CostModel, load
from .discretisation import Candidate, candidates, choose, coarsest, level
from .errors import RTOL_RANGE
from .groups import DIMENSION_RULES, Decision, physics, reduce

REDUCTIONS = ("cost", "always", "never")
#: the discretisation keeps at least this share of the tolerance, whatever the reductions
#: are estimated to take
DISCRETISATION_SHARE = 0.5
#: "order" of an exact solution (mu(I)): nothing to discretise
EXACT = 0
#: the families whose Couette cell granpde solves exactly (closed form and quadrature)
EXACT_FAMILIES = ("mu_i",)


@dataclass(frozen=True)
class Plan:
    """What to solve for ``scene`` at ``rtol``: the decisions, the scene actually solved
    (``target``: reductions applied, the planned cells) and its ``order``."""

    scene: Couette
    rtol: float
    decisions: tuple[Decision, ...]
    target: Couette
    order: int
    predicted: Candidate | None = None
    reductions_mode: str = "cost"
    #: the cost model it was made with (a plan made again uses it too)
    cost: CostModel | None = field(default=None, repr=False, compare=False)
    #: the coarsest grid of its sequence (:func:`~.discretisation.coarsest`)
    coarsest: int = 16
    #: the second-order error level on 32 cells it was planned for (a priori, or measured
    #: by a pilot: :func:`~.discretisation.level`)
    level: float = float("nan")
    #: the scene as given where it is not ``scene``: an (r, z) cell planned as its radial
    #: cross-section (:mod:`~granpde.planner.dimension`)
    given: Cylinder | None = None

    @property
    def cells(self) -> int:
        return self.target.cells

    @property
    def reductions(self) -> tuple[Decision, ...]:
        """The decisions that removed physics."""
        return tuple(d for d in self.decisions if d.reduces)

    @property
    def discretisation_target(self) -> float:
        """What the discretisation error may take of ``rtol``."""
        effects = sum(d.effect for d in self.reductions if not math.isnan(d.effect))
        return max(self.rtol - effects, DISCRETISATION_SHARE * self.rtol)

    def decision(self, topic: str) -> Decision:
        for d in self.decisions:
            if d.topic == topic:
                return d
        msg = f"no decision on {topic!r}"
        raise KeyError(msg)

    def solve(self, **options):
        """Run and prove the plan (:func:`granpde.planner.solve.execute`); ``options`` go
        to the steady solver (``tol``, ``max_iter``)."""
        from .solve import execute

        return execute(self, **options)

    def explain(self) -> str:
        """The decisions as a short table."""
        from .report import plan_table

        return plan_table(self)

    def as_dict(self) -> dict:
        return {"rtol": self.rtol, "reductions_mode": self.reductions_mode,
                "order": self.order, "cells": self.cells,
                "predicted_error": None if self.predicted is None else self.predicted.error,
                "predicted_seconds": None if self.predicted is None else
                self.predicted.seconds,
                "decisions": [d.as_dict() for d in self.decisions],
                "solved_scene": self.target.describe(),
                "given_scene": None if self.given is None else dimension.describe(self.given)}


def plan(scene: Couette | Cylinder, rtol: float = 1e-4, *, reductions: str = "cost",
         cost: CostModel | None = None) -> Plan:
    """The plan for ``scene`` at the relative tolerance ``rtol`` (of the inner-wall stress
    and of the profiles: :mod:`granpde.planner.errors`). An (r, z) cell is planned as its
    radial cross-section where it is uniform in z (:mod:`~granpde.planner.dimension`),
    otherwise in (r, z) (:mod:`~granpde.planner.twod`: the kinetic families; a ValueError
    names what stands in the way for the others)."""
    if not isinstance(scene, Couette | Cylinder):
        msg = f"scene must be a Couette or an (r, z) Cylinder scene, got {type(scene).__name__}"
        raise ValueError(msg)
    rtol = float(check_scalar("rtol", rtol))
    check_range("rtol", rtol, *RTOL_RANGE)
    check_choice("reductions", reductions, REDUCTIONS)
    if isinstance(scene, Cylinder):
        found = dimension.dependence(scene)
        if found:
            return _in_rz(scene, rtol, found, cost)
        decided, section = dimension.rule(scene)
        made = plan(section, rtol, reductions=reductions, cost=cost)
        return replace(made, given=scene, decisions=tuple(
            decided if d.topic == "dimension" else d for d in made.decisions))
    if not scene.model.is_kinetic and scene.model.family not in EXACT_FAMILIES:
        msg = (f"the planner plans the kinetic families and {', '.join(EXACT_FAMILIES)}, not "
               f"the {scene.model.family} family (it has no error estimate for it): solve it "
               "with a chosen order and cells")
        raise ValueError(msg)
    one_d = DIMENSION_RULES[type(scene)](scene, rtol)
    if not scene.model.is_kinetic:
        exact = Decision("discretisation", f"exact solution on {scene.cells} cells",
                         reason=f"the {scene.model.family} cell has a closed-form solution "
                         "(quadrature to round-off): no discretisation error")
        return Plan(scene, rtol, (one_d, exact), scene, EXACT, None, reductions)
    cost = load() if cost is None else cost
    proposed = physics(scene, rtol)
    lv = level(scene)
    taken = _taken(scene, proposed, reductions, rtol, cost, lv)
    decided = [d if d.topic in taken or not d.reduces else _kept(d, reductions)
               for d in proposed]
    return make(scene, rtol, (*decided, one_d), reductions, cost, level_=lv,
                measured=False)


def _in_rz(scene: Cylinder, rtol: float, found: list[str], cost: CostModel | None):
    """The plan of an (r, z) cell that depends on z (:mod:`~granpde.planner.twod`): the
    kinetic families only (the estimate needs u, T and nu)."""
    if not scene.model.is_kinetic:
        msg = (f"the planner plans an (r, z) cell of the {scene.model.family} family only "
               "where it is uniform in z (no gravity, a frictionless adiabatic floor and "
               "lid, one speed and wall per cylinder); here: " + "; ".join(found)
               + ": solve it without rtol (granpde.analysis.cylinder.solve_cylinder)")
        raise ValueError(msg)
    from .twod import plan_cells

    return plan_cells(scene, rtol, found, cost)


def make(scene: Couette, rtol: float, decisions, reductions: str, cost: CostModel,
         orders: tuple[int, ...] | None = None, level_: float | None = None,
         measured: bool = True) -> Plan:
    """The plan of these physics decisions (the discretisation chosen for the scene they
    leave; ``orders``: only these; ``level_``: the error level,
    :func:`~granpde.planner.discretisation.level` of the full scene by default, or a
    pilot's where ``measured``)."""
    target = scene
    for d in decisions:
        if d.reduces:
            target = reduce(target, d)
    first = coarsest(scene)
    lv = level(scene) if level_ is None else level_
    draft = Plan(scene, rtol, tuple(decisions), target, 2, None, reductions, cost, first, lv)
    proofs = len(draft.reductions)
    options = [c for c in candidates(target, cost, proofs=proofs, level_=lv, first=2 * first)
               if orders is None or c.order in orders]
    best, meets = choose(options, draft.discretisation_target)
    source = "measured by a pilot" if measured and level_ is not None else "a priori"
    reason = (f"predicted error {best.error:.2g} <= {draft.discretisation_target:.2g} in "
              f"{best.seconds * 1e3:.3g} ms, the cheapest of {len(options)} candidates "
              f"(second-order level {lv:.2g} on 32 cells, {source})"
              if meets else f"no candidate is predicted below "
              f"{draft.discretisation_target:.2g}: the most accurate one")
    grid = Decision("discretisation", best.label, "predicted error", best.error,
                    draft.discretisation_target, reason)
    return replace(draft, decisions=(*decisions, grid), target=target.with_(cells=best.cells),
                   order=best.order, predicted=best)


def _taken(scene: Couette, physics, reductions: str, rtol: float, cost: CostModel,
           level_: float) -> set[str]:
    """The topics of the proposed reductions the plan takes."""
    proposed = [d for d in physics if d.reduces]
    if reductions == "never" or not proposed:
        return set()
    if reductions == "always":
        return {d.topic for d in proposed}
    taken = set()
    for d in proposed:  # "cost": a reduction that changes what the solver runs
        if d.topic != "friction":
            continue
        share = max(rtol - d.effect, DISCRETISATION_SHARE * rtol)
        first = 2 * coarsest(scene)
        with_, _ = choose(candidates(reduce(scene, d), cost, proofs=1, level_=level_,
                                     first=first), share)
        without, _ = choose(candidates(scene, cost, level_=level_, first=first), rtol)
        if with_.seconds < without.seconds:
            taken.add(d.topic)
    return taken


def _kept(d: Decision, reductions: str) -> Decision:
    """A proposed reduction not taken: the number still says it could go."""
    why = ("reductions='never'" if reductions == "never" else
           "without it the solver runs the same unknowns at the same cost: no faster")
    choice = {"temperature": "conduction", "centrifugal": "kept", "friction": "kept"}[d.topic]
    return replace(d, choice=f"{choice} (could go)", reason=f"{d.reason}; kept: {why}",
                   reduces=False)
