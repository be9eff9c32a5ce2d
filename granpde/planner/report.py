"""The plan and the planned solution as short tables a user can read (``--explain``)."""

from __future__ import annotations

import math


def _num(value) -> str:
    return "-" if value is None or (isinstance(value, float) and math.isnan(value)) else \
        f"{value:.2g}"


def plan_table(plan) -> str:
    """One line per decision: topic, choice, the number that decided it against its
    limit, why."""
    rows = []
    for d in plan.decisions:
        number = f"{d.group} {_num(d.value)}" if d.group else "-"
        if d.effect == d.effect and d.effect and d.group:
            number += f" (effect {_num(d.effect)})"
        limit = _num(d.threshold) if d.threshold == d.threshold else "-"
        rows.append((d.topic, d.choice, number, limit, d.reason))
    widths = [max(len(r[i]) for r in [("topic", "choice", "number", "limit", ""), *rows])
              for i in range(4)]
    lines = [f"plan for rtol {plan.rtol:g} (inner-wall stress and profiles, relative):"]
    for row in [("topic", "choice", "number", "limit", "why"), *rows]:
        lines.append("  " + "  ".join(f"{c:<{w}s}" for c, w in zip(row, widths,
                                                                   strict=False))
                     + f"  {row[4]}")
    return "\n".join(lines)


def solution_table(planned) -> str:
    """The plan as run, the estimates, the proofs, what was re-done, the verdict."""
    plan, est = planned.plan, planned.estimate
    lines = [plan_table(plan)]
    grids = ", ".join(map(str, planned.grids))
    lines.append(f"solved: order {plan.order or 'exact'} on {grids} cells in "
                 f"{planned.seconds * 1e3:.3g} ms (planning, solves, estimate and proofs)")
    lines.append(f"  discretisation estimate: stress {_num(est.error.stress)}, profiles "
                 f"{_num(est.error.profiles)} ({est.method}"
                 + (f", observed order {est.observed_order:.2g}"
                    if est.observed_order == est.observed_order else "") + ")")
    for topic, proof in planned.proofs.items():
        if topic == "dimension":
            lines.append("  dimension reduction: the (r, z) model at the radial solution "
                         f"extruded along z: z-face fluxes and pressure change "
                         f"{_num(proof.residual)} (relative); uniform in z: "
                         + ("holds" if proof.linear else "does NOT hold"))
            continue
        how = ("the full model holds at the reduced solution" if not proof.newton else
               "one Newton step of the full model")
        lines.append(f"  {topic} reduction: full-model residual {_num(proof.residual)}; "
                     f"{how}: stress {_num(proof.error.stress)}, profiles "
                     f"{_num(proof.error.profiles)}")
    for step in planned.history:
        lines.append(f"  re-done: {step}")
    err = planned.error
    verdict = ("met" if planned.met else "NOT MET: " + planned.why if planned.why else
               "NOT MET")
    lines.append(f"estimated error: stress {_num(err.stress)}, profiles {_num(err.profiles)} "
                 f"(largest in {err.worst_field or '-'}) against rtol {plan.rtol:g}: {verdict}")
    return "\n".join(lines)


def cylinder_table(planned) -> str:
    """An (r, z) planned solve: the plan, the grids, the estimate of each direction, what
    was re-done, the verdict."""
    est, err = planned.estimate, planned.error
    shape = planned.solution.scene.shape
    grids = ", ".join(f"{a} x {b}" for a, b in planned.grids)
    lines = [plan_table(planned.plan),
             f"solved: order {planned.plan.order} on {grids} cells in "
             f"{planned.seconds:.3g} s (pilot, solves and estimates)",
             f"  discretisation estimate on {shape[0]} x {shape[1]}: along r stress "
             f"{_num(est.parts['r'].stress)}, profiles {_num(est.parts['r'].profiles)}; "
             f"along z stress {_num(est.parts['z'].stress)}, profiles "
             f"{_num(est.parts['z'].profiles)} ({est.method})"]
    lines += [f"  re-done: {step}" for step in planned.history]
    verdict = "met" if planned.met else "NOT MET: " + (planned.why or "-")
    lines.append(f"estimated error: stress {_num(err.stress)}, profiles {_num(err.profiles)} "
                 f"(largest in {err.worst_field or '-'}) against rtol {planned.plan.rtol:g}: "
                 f"{verdict}")
    return "\n".join(lines)
