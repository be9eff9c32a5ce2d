"""Running a plan and proving it: the planned solution with its error estimate.

:func:`execute` solves the plan's first rung (:mod:`~granpde.planner.ladder`), estimates
its discretisation error (:func:`~granpde.planner.errors.pair_estimate`) and refines the
grid at the observed order until the estimate is below what the reductions leave of
the tolerance. Then each reduction is proven against the full model
(:func:`~granpde.planner.proof.prove`: the full model's residual at the reduced solution
and one Newton correction); a reduction whose correction does not fit in the tolerance,
or whose reduced model does not solve, is undone and the plan made again without it.
The result records the plan as made and as finished, the estimates, and every step that
was re-done and why. Its ``met`` is True only where the estimate is below ``rtol`` *and*
reliable; otherwise ``why`` says what stands in the way.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace

from ..analysis.couette import solve_couette
from ..solvers.steady import TOL, SteadyStateError
from . import dimension, ladder
from .discretisation import FIRST_CELLS, LARGEST, candidates, next_cells
from .errors import NOISE, ZERO, Error, Estimate, Profiles, pair_estimate
from .groups import restore
from .planning import EXACT, Plan, make
from .proof import Proof, prove

#: most refinements of one plan's grid
MAX_REFINEMENTS = 5
#: a second-order pilot is tried where its estimate is predicted within this factor of the
#: target: the scatter of the second-order estimate about its model (1.8), so that it
#: stands a fair chance; a failed pilot costs its solves (a factor 10 made the catalogue's
#: median planned time 2.1 times the cheapest at rtol 1e-4, pilots failing)
PILOT_FACTOR = 2.0
#: a tolerance below this many times an estimate's floor cannot be told from round-off
RESOLVABLE = 10.0
#: what a plan carries again where a reduction is undone
UNDONE = {"temperature": "conduction", "centrifugal": "kept", "friction": "kept"}


@dataclass(frozen=True)
class PlannedSolution:
    """A planned solve: the solution, the plan as made (``first``) and as run (``plan``),
    the discretisation estimate, the proof of each reduction, the total estimated error
    (``error``, bounding both stress and profile errors), whether it meets the tolerance
    (``met``: below ``rtol`` and ``reliable``), what was re-done (``history``) and the wall
    time of planning, solving and proving (``seconds``)."""

    solution: object
    plan: Plan
    first: Plan
    estimate: Estimate
    proofs: dict[str, Proof]
    error: Error
    reliable: bool
    why: str
    history: tuple[str, ...]
    seconds: float
    grids: tuple[int, ...] = field(default_factory=tuple)

    @property
    def met(self) -> bool:
        return self.reliable and self.error.value <= self.plan.rtol

    def explain(self) -> str:
        from .report import solution_table

        return solution_table(self)

    def to_dict(self) -> dict:
        given = self.first.given
        scene = self.first.scene.describe() if given is None else dimension.describe(given)
        return {"scene": scene, "rtol": self.plan.rtol,
                "met": self.met, "reliable": self.reliable,
                "why": self.why, "error": self.error.as_dict(),
                "estimate": self.estimate.as_dict(),
                "proofs": {k: v.as_dict() for k, v in self.proofs.items()},
                "history": list(self.history), "grids": list(self.grids),
                "seconds": self.seconds, "plan": self.plan.as_dict(),
                "first_plan": self.first.as_dict()}


def execute(plan: Plan, **options) -> PlannedSolution:
    """Solve ``plan``, estimate, refine and prove (see the module docstring)."""
    start = time.perf_counter()
    if plan.order == EXACT:
        sol = solve_couette(plan.target)
        exact = Estimate(ZERO, "exact solution (quadrature to round-off)")
        return PlannedSolution(sol, plan, plan, exact, {}, ZERO, True, "", (),
                               time.perf_counter() - start, (plan.cells,))
    history: list[str] = []
    current = plan
    while True:
        try:
            current, grids, estimate = _discretise(current, history, options)
        except SteadyStateError as err:
            if not current.reductions:
                raise
            topics = ", ".join(d.topic for d in current.reductions)
            history.append(f"the reduced model ({topics}) did not solve ({err}): re-solved "
                           "with the full model")
            current = _undo(current, {d.topic for d in current.reductions})
            continue
        proofs, failed = _prove(current, grids[-1], estimate, options)
        if failed is None:
            break
        history.append(f"{failed[0]}: {failed[1]}: re-solved with it")
        current = _undo(current, {failed[0]})
    if plan.given is not None:  # an (r, z) cell solved as its cross-section
        proofs["dimension"] = dimension.prove(plan.given, grids[-1])
    total = estimate.error
    for p in proofs.values():
        total = total + p.error
    reliable, why = estimate.reliable, estimate.why
    if "dimension" in proofs and not proofs["dimension"].linear:
        reliable, why = False, ("the (r, z) model is not uniform in z at the radial "
                                f"solution (z-flux ratio {proofs['dimension'].residual:.2g})")
    if reliable and plan.rtol < RESOLVABLE * estimate.floor:
        reliable = False
        why = (f"rtol {plan.rtol:g} is within {RESOLVABLE:g} times the round-off of the "
               f"solved states ({estimate.floor:g}"
               + (": a region jammed to within round-off of nu_max)" if estimate.floor > NOISE
                  else ")"))
    if reliable and total.value > plan.rtol:
        why = (f"the estimated error {total.value:.2g} is above rtol {plan.rtol:g} on "
               f"{grids[-1].scene.cells} cells, as fine as the plan goes")
    return PlannedSolution(grids[-1], current, plan, estimate, proofs, total, reliable, why,
                           tuple(history), time.perf_counter() - start,
                           tuple(g.scene.cells for g in grids))


def _discretise(plan: Plan, history: list[str], options: dict):
    """The plan as run, its rungs and the estimate of the last one, refined to the
    target."""
    try:
        plan, grids = _first_rung(plan, history, options)
    except (SteadyStateError, ValueError) as err:
        if plan.order == 2:
            raise
        history.append(f"order {plan.order} on {plan.cells} cells did not solve ({err}): "
                       "planned again at order 2")
        return _discretise(make(plan.scene, plan.rtol, plan.decisions[:-1],
                                plan.reductions_mode, plan.cost, orders=(2,)),
                           history, options)
    target, order = plan.discretisation_target, plan.order
    estimate = _estimate(grids, order)
    for _ in range(MAX_REFINEMENTS):
        cells = grids[-1].scene.cells
        good = estimate is not None and estimate.error.value <= target
        if (good and estimate.reliable) or cells >= LARGEST[order]:
            break
        if estimate is None:
            goal, why = 2 * cells, "no coarser grid for an estimate"
        elif not estimate.reliable:  # not quantitative: one more grid, three to compare
            goal, why = 2 * cells, f"estimate unreliable ({estimate.why})"
        else:
            goal = next_cells(cells, order, estimate.error.value, target,
                              estimate.observed_order)
            why = f"estimated error {estimate.error.value:.2g} > {target:.2g}"
        history.append(f"order {order} on {cells} cells: {why}: refined to {goal} cells")
        while grids[-1].scene.cells < goal:
            grids.append(ladder.refined_or_solved(grids[-1], **options))
        estimate = _estimate(grids, order)
    return _as_run(plan, order, grids[-1].scene.cells), grids, estimate or _unestimated(grids)


def _first_rung(plan: Plan, history: list[str], options: dict):
    """The plan (as the pilot leaves it) and its first grids. A high-order plan whose
    cheapest second-order candidate is cheaper and predicted within :data:`PILOT_FACTOR`
    of the target solves that first: where its estimate meets the target it is the
    answer; otherwise its measured error level plans the discretisation again, and its
    grids are the base of the high-order solve where they can be."""
    if plan.order == 2:
        return plan, ladder.rung(plan.target, 2, coarsest=plan.coarsest, **options)
    trial = _pilot(plan)
    if trial is None:
        return plan, ladder.rung(plan.target, plan.order, coarsest=plan.coarsest, **options)
    grids = ladder.rung(plan.target.with_(cells=trial.cells), 2, coarsest=plan.coarsest,
                        **options)
    est = _estimate(grids, 2)
    if est is None or not est.reliable:
        history.append(f"second-order pilot on {trial.cells} cells: no reliable estimate: "
                       f"{plan.decision('discretisation').choice} as planned")
        return plan, ladder.rung(plan.target, plan.order, coarsest=plan.coarsest, **options)
    if est.error.value <= plan.discretisation_target:
        history.append(f"second-order pilot on {trial.cells} cells: estimated error "
                       f"{est.error.value:.2g} meets the target: kept")
        return _as_run(plan, 2, trial.cells), grids
    measured = est.error.value * (trial.cells / FIRST_CELLS) ** 2
    again = make(plan.scene, plan.rtol, plan.decisions[:-1], plan.reductions_mode,
                 plan.cost, level_=measured)
    history.append(f"second-order pilot on {trial.cells} cells: error level {measured:.2g} "
                   f"on 32 cells against {plan.level:.2g} predicted: planned again, "
                   f"{again.decision('discretisation').choice}")
    if again.order == 2:
        return again, grids
    bases = [g for g in grids if 2 * g.scene.cells == again.cells]
    if bases:
        return again, ladder.on_base(bases[-1], again.order, **options)
    return again, ladder.rung(again.target, again.order, coarsest=again.coarsest, **options)


def _pilot(plan: Plan):
    """The cheapest second-order candidate cheaper than the plan's and predicted within
    :data:`PILOT_FACTOR` of its target, if any."""
    options = [c for c in candidates(plan.target, plan.cost, proofs=len(plan.reductions),
                                     level_=plan.level, first=2 * plan.coarsest)
               if c.order == 2 and c.seconds < plan.predicted.seconds
               and c.error <= PILOT_FACTOR * plan.discretisation_target]
    return min(options, key=lambda c: c.seconds) if options else None


def _as_run(plan: Plan, order: int, cells: int) -> Plan:
    """The plan with the discretisation it ended with."""
    if order == plan.order and cells == plan.cells:
        return plan
    last = plan.decisions[-1]
    ran = replace(last, choice=f"order {order} on {cells} cells",
                  reason=f"{last.reason}; ran as order {order} on {cells} cells")
    return replace(plan, decisions=(*plan.decisions[:-1], ran), order=order,
                   target=plan.target.with_(cells=cells))


def _estimate(grids, order: int) -> Estimate | None:
    """The estimate of the finest grid from the consecutive doublings (up to three grids)
    of ``order`` that end at it (None where there is no coarser one)."""
    tail = [grids[-1]]
    for g in reversed(grids[:-1]):
        if g.order != order or g.scene.cells * 2 != tail[0].scene.cells or len(tail) == 3:
            break
        tail.insert(0, g)
    if len(tail) < 2:
        return None
    stalled = any(g.result.stalled for g in tail)
    return pair_estimate([Profiles.of(g) for g in tail], order, stalled=stalled)


def _unestimated(grids) -> Estimate:
    inf = Error(float("inf"), float("inf"))
    return Estimate(inf, "none", False, f"no coarser grid of order {grids[-1].order} "
                    "solved: no estimate")


def _prove(plan: Plan, sol, estimate: Estimate, options: dict):
    """The proof of each reduction, and the first that fails as ``(topic, why)``."""
    proofs: dict[str, Proof] = {}
    budget = plan.rtol - estimate.error.value
    for d in plan.reductions:
        proof = prove(restore(plan.target, plan.scene, d.topic), sol, options.get("tol", TOL))
        proofs[d.topic] = proof
        if not proof.linear:
            return proofs, (d.topic, "the full model's Newton correction left the linear "
                            f"range (residual {proof.residual:.2g})")
        if proof.error.value > budget:
            return proofs, (d.topic, f"the full model's correction {proof.error.value:.2g} "
                            "exceeds what the discretisation leaves of rtol "
                            f"({max(budget, 0.0):.2g})")
        budget -= proof.error.value
    return proofs, None


def _undo(plan: Plan, topics: set[str]) -> Plan:
    """The plan made again with the reductions of ``topics`` undone."""
    physics = [replace(d, choice=f"{UNDONE[d.topic]} (the reduction failed its proof)",
                       reduces=False) if d.topic in topics else d
               for d in plan.decisions[:-1]]
    return make(plan.scene, plan.rtol, physics, plan.reductions_mode, plan.cost)
