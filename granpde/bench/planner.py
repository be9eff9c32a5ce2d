"""The planner's benchmark: planned solves of the catalogue against their references, the
cheapest choice an exhaustive search finds, and the default solve.

For every scene of :mod:`.planner_catalogue` and every tolerance of :data:`RTOLS`:

* **planned**: ``granpde.plan(scene, rtol).solve()``, timed whole (planning, solves,
  estimate, proofs, re-solves; the median CPU time of at least ``repeats`` runs, more
  for millisecond solves: :func:`side_by_side`); its true error against the
  scene's reference (stress and profiles, :mod:`granpde.planner.errors`), its estimate
  and whether the estimate bounds the true error;
* **oracle**: the cheapest candidate the planner could have picked -- order 2, 4 or 6 (the
  high orders without friction), 32 to the largest cells, with any subset of the
  reductions the criteria propose -- whose true error meets the tolerance, each candidate
  timed as one plain :func:`~granpde.analysis.couette.solve_couette` (the median CPU
  time of :func:`_timed`); the planned solve and the oracle are then timed again in
  turn, round after round (:func:`side_by_side`), for their ratio; the error and time of
  every candidate are in the JSON;
* **default**: ``solve_couette(scene)`` (second order, 128 cells, every term), its true
  error e_d, and the planned solve at rtol = e_d (clamped to the planner's range): the
  speed-up at equal error;
* **reductions**: the planned solve with ``reductions="always"`` wherever the criteria
  propose one: its true error against the *full* model's reference.

Outputs (:func:`write`): ``planner.json``, ``planner.md`` and the cost model measured on
this machine, ``cost_model.json`` (``GRANPDE_COST_MODEL=.../cost_model.json`` makes the
planner use it).
"""

from __future__ import annotations

import itertools
import math
import os
import time
from pathlib import Path

import numpy as np

from .. import _output
from ..analysis.couette import solve_couette
from ..planner import cost as cost_model
from ..planner import plan
from ..planner.discretisation import FIRST_CELLS, LARGEST
from ..planner.errors import RTOL_RANGE, Profiles, difference
from ..planner.groups import physics, reduce
from ..solvers.steady import SteadyStateError
from . import machine
from . import planner_catalogue as catalogue

RTOLS = (1e-2, 1e-4, 1e-6)


#: the clock of every time here: the CPU time of this process, which the other work on a
#: shared machine does not add to (its wall time did: a 0.8 ms solve read 10 ms in one run)
clock = time.process_time
#: a function is timed until it has run this many CPU seconds in all, or ...
MIN_TOTAL = 0.1
#: ... this many runs (millisecond solves get many runs, a median of many)
MAX_RUNS = 31


def _timed(func, repeats: int):
    """Median CPU time of runs of ``func`` after one untimed call (loading a new scene
    structure's kernels, caches), and the last result: at least ``repeats`` runs (one
    where a run takes longer than a second), more while they total below
    :data:`MIN_TOTAL`, at most :data:`MAX_RUNS`."""
    out = func()
    times: list[float] = []
    while len(times) < MAX_RUNS:
        start = clock()
        out = func()
        times.append(clock() - start)
        if times[-1] > 1.0 or (len(times) >= max(1, repeats) and sum(times) >= MIN_TOTAL):
            break
    return float(np.median(times)), out


def side_by_side(funcs, repeats: int) -> list[float]:
    """Median CPU times of ``funcs`` run in turn (after one untimed round), round after
    round, as many as :func:`_timed` gives each: a ratio of two of them sees the
    same state of a shared machine (its caches, its clock)."""
    for func in funcs:
        func()
    times = [[] for _ in funcs]
    while True:
        for func, out in zip(funcs, times, strict=True):
            start = clock()
            func()
            out.append(clock() - start)
        rounds = len(times[0])
        slow = max(t[-1] for t in times) > 1.0
        if rounds >= MAX_RUNS or (rounds >= max(1, repeats) and (
                slow or min(sum(t) for t in times) >= MIN_TOTAL)):
            return [float(np.median(t)) for t in times]


def true_error(sol, ref: catalogue.Reference) -> dict:
    err = difference(Profiles.of(sol), ref.profiles)
    return err.as_dict() | {"value": err.value}


def planned_row(name: str, rtol: float, repeats: int, reductions: str = "cost",
                scene=None, ref: catalogue.Reference | None = None) -> dict:
    """One planned solve of catalogue scene ``name`` at ``rtol``, against its reference
    (``scene`` and ``ref``: another scene's, such as an (r, z) cell's)."""
    scene = catalogue.get(name).scene if scene is None else scene
    ref = catalogue.reference(name) if ref is None else ref
    seconds, planned = _timed(lambda: plan(scene, rtol, reductions=reductions).solve(),
                              repeats)
    true = true_error(planned.solution, ref)
    est = planned.error
    return {"scene": name, "rtol": rtol, "reductions": reductions, "seconds": seconds,
            "order": planned.plan.order, "cells": planned.grids[-1],
            "grids": list(planned.grids),
            "reduced": [d.topic for d in planned.plan.reductions],
            "estimate": est.as_dict(), "true": true, "met": planned.met,
            "reliable": planned.reliable, "why": planned.why,
            "history": list(planned.history),
            "within": true["value"] <= rtol,
            "judged": ref.error.value <= catalogue.JUDGED * rtol,
            # within the reference's own error, the estimate bounds the true error: of the
            # larger of stress and profiles (what rtol bounds), and of each
            "bounds": true["value"] <= est.value + ref.error.value,
            "bounds_stress": true["stress"] <= est.stress + ref.error.stress,
            "bounds_profiles": true["profiles"] <= est.profiles + ref.error.profiles}


def _subsets(scene, rtol: float) -> list[tuple[str, ...]]:
    proposed = [d for d in physics(scene, rtol) if d.reduces]
    return [tuple(d.topic for d in combo) for k in range(len(proposed) + 1)
            for combo in itertools.combinations(proposed, k)], proposed


def candidates(name: str, repeats: int, rtol_min: float = min(RTOLS)) -> list[dict]:
    """Every candidate (order, cells, reductions) of scene ``name`` up to the first grid
    meeting ``rtol_min`` per order and reduction set (the larger ones cost more), timed and
    against the reference."""
    scene, ref = catalogue.get(name).scene, catalogue.reference(name)
    rows = []
    topics_seen = set()
    for rtol in sorted(RTOLS, reverse=True):  # the proposals grow as rtol loosens
        subsets, proposed = _subsets(scene, rtol)
        for subset in subsets:
            if subset in topics_seen:
                continue
            topics_seen.add(subset)
            target = scene
            for d in proposed:
                if d.topic in subset:
                    target = reduce(target, d)
            for order in (2,) if target.model.has_friction else (2, 4, 6):
                cells = FIRST_CELLS
                while cells <= LARGEST[order]:
                    row = {"order": order, "cells": cells, "reductions": list(subset)}
                    candidate = target.with_(cells=cells)
                    try:
                        seconds, sol = _timed(lambda t=candidate, o=order:
                                              solve_couette(t, order=o), repeats)
                    except SteadyStateError as err:
                        rows.append(row | {"failed": str(err)[:120]})
                        cells *= 2
                        continue
                    true = true_error(sol, ref)
                    rows.append(row | {"seconds": seconds, "true": true})
                    if true["value"] <= rtol_min:
                        break
                    cells *= 2
    return rows


def oracle(rows: list[dict], rtol: float, proposed: set[str]) -> dict | None:
    """The cheapest candidate meeting ``rtol`` among those with reductions in
    ``proposed``."""
    good = [r for r in rows if "true" in r and r["true"]["value"] <= rtol
            and set(r["reductions"]) <= proposed]
    return min(good, key=lambda r: r["seconds"]) if good else None


def calibrate(names=None, grids=(32, 64, 128, 256), log=None) -> dict:
    """Fit the planner's a priori error model (:data:`granpde.planner.discretisation.
    ERROR_MODEL`) on the catalogue: for every kinetic scene, the second-order pilot's
    estimate E on 16 and 32 cells and the estimate each first rung of order p on N cells
    reports; per order, least squares of ``log(estimate) - p log(32/N)`` against
    ``log E``. Returns ``{order: {"K": ..., "alpha": ..., "scatter": ..., "points": n}}``
    (scatter: the standard deviation of the fit's residual, as a factor)."""
    from ..planner.ladder import rung
    from ..planner.solve import _estimate

    names = names or [s.name for s in catalogue.SCENES if s.scene.model.is_kinetic]
    rows = {2: [], 4: [], 6: []}
    for name in names:
        scene = catalogue.get(name).scene
        try:
            pilot = _estimate(rung(scene.with_(cells=32), 2), 2)
        except SteadyStateError:
            continue
        if pilot is None or not pilot.reliable:
            continue
        for order in (2,) if scene.model.has_friction else (2, 4, 6):
            for cells in grids:
                try:
                    est = _estimate(rung(scene.with_(cells=cells), order), order)
                except SteadyStateError:
                    continue
                if est is not None and est.error.value > 10 * est.floor:
                    rows[order].append((math.log(pilot.error.value),
                                        math.log(est.error.value)
                                        - order * math.log(FIRST_CELLS / cells)))
        if log:
            log(f"[calibrate] {name}: pilot {pilot.error.value:.2g}")
    out = {}
    for order, pts in rows.items():
        a = np.array(pts)
        design = np.column_stack([np.ones(len(a)), a[:, 0]])
        coef, *_ = np.linalg.lstsq(design, a[:, 1], rcond=None)
        resid = a[:, 1] - design @ coef
        out[order] = {"K": float(np.exp(coef[0])), "alpha": float(coef[1]),
                      "scatter": float(np.exp(resid.std())), "points": len(a)}
    return out


def scene_report(name: str, repeats: int = 3, log=print) -> dict:
    """Everything the benchmark measures for one catalogue scene."""
    entry = catalogue.get(name)
    start = time.perf_counter()
    out = {"scene": name, "description": entry.description, "family": entry.family,
           "fast": entry.fast, "planned": [], "always": [], "oracle": {}}
    try:
        ref = catalogue.reference(name)
    except SteadyStateError as err:  # the scene does not solve today: reported, not judged
        log(f"[planner] {name}: no reference ({err})")
        return out | {"reference": {"failed": str(err)[:200]}}
    out |= {"reference": {"method": ref.method, **ref.error.as_dict()},
            "reference_seconds": time.perf_counter() - start}
    if entry.family == "mu_i":
        out["planned"] = [planned_row(name, rtol, repeats) for rtol in RTOLS]
        return out
    rows = candidates(name, repeats)
    out["candidates"] = rows
    for rtol in RTOLS:
        row = planned_row(name, rtol, 1)  # timed again beside the oracle (_ratios)
        out["planned"].append(row)
        _, proposed = _subsets(entry.scene, rtol)
        best = oracle(rows, rtol, {d.topic for d in proposed})
        out["oracle"][str(rtol)] = best
        if best:  # planned, the oracle and the plan's choice timed in turn
            _ratios(row, best, entry.scene, proposed, rtol, repeats)
        if proposed:
            out["always"].append(planned_row(name, rtol, repeats, "always"))
    default = true_error(solve_couette(entry.scene), ref)
    rtol = min(max(default["value"], RTOL_RANGE[0]), RTOL_RANGE[1])
    equal = planned_row(name, rtol, 1)
    seconds, equal["seconds"] = side_by_side(
        [lambda: solve_couette(entry.scene),
         lambda: plan(entry.scene, rtol).solve()], repeats)
    out["default"] = {"seconds": seconds, "true": default, "planned": equal,
                      "speedup": seconds / equal["seconds"]}
    log(f"[planner] {name}: " + ", ".join(
        f"rtol {r['rtol']:g}: order {r['order']} x {r['cells']}, true {r['true']['value']:.1e}"
        f" est {r['estimate']['stress']:.1e}/{r['estimate']['profiles']:.1e}"
        f"{'' if r['met'] else ' (flagged)'}"
        + (f", x{r['ratio']:.2f} oracle" if r.get("ratio") else "")
        for r in out["planned"]) + f"; default x{out['default']['speedup']:.2f}")
    return out


def _ratios(row: dict, best: dict, scene, proposed, rtol: float, repeats: int) -> None:
    """The planned solve against the oracle, and the plan's own choice as one plain solve
    against the oracle, each pair timed side by side."""
    def plain(order, cells, topics):
        target = scene
        for d in proposed:
            if d.topic in topics:
                target = reduce(target, d)
        target = target.with_(cells=cells)
        return lambda: solve_couette(target, order=order)

    best_run = plain(best["order"], best["cells"], best["reductions"])
    planned_run, choice_run = (lambda: plan(scene, rtol).solve(),
                               plain(row["order"], row["cells"], row["reduced"]))
    planned_s, oracle_s, choice_s = side_by_side([planned_run, best_run, choice_run],
                                                 repeats)
    row.update(seconds=planned_s, oracle_seconds=oracle_s, ratio=planned_s / oracle_s,
               choice_ratio=choice_s / oracle_s)


def summary(scenes: list[dict]) -> dict:
    """Counts and ratios over every (scene, rtol) pair."""
    every = [r for s in scenes for r in s["planned"]]
    pairs = [r for r in every if r["judged"]]
    misses = [r for r in pairs if not r["within"]]
    ratios = [r["ratio"] for r in pairs if r.get("ratio")]
    choices = [r["choice_ratio"] for r in pairs if r.get("choice_ratio")]
    speedups = [s["default"]["speedup"] for s in scenes if "default" in s]
    reduced = [s["default"]["speedup"] for s in scenes if "default" in s
               and s["default"]["planned"]["reduced"]]
    always = [r for s in scenes for r in s["always"]]
    return {
        "pairs": len(pairs), "within": len(pairs) - len(misses),
        "not_judged": [f"{r['scene']} at {r['rtol']:g}" for r in every if not r["judged"]],
        "no_reference": [s["scene"] for s in scenes if "failed" in s["reference"]],
        "within_share": (len(pairs) - len(misses)) / len(pairs) if pairs else None,
        "misses": [{k: r[k] for k in ("scene", "rtol", "met", "why")} for r in misses],
        "misses_flagged": all(not r["met"] for r in misses),
        "bounded": sum(r["bounds"] for r in pairs),
        "bounded_stress": sum(r["bounds_stress"] for r in pairs),
        "bounded_profiles": sum(r["bounds_profiles"] for r in pairs),
        "flagged": sum(not r["met"] for r in pairs),
        "ratio_median": float(np.median(ratios)) if ratios else None,
        "ratio_worst": max(ratios) if ratios else None,
        "ratio_by_rtol": {str(t): float(np.median([r["ratio"] for r in pairs
                                                   if r["rtol"] == t and r.get("ratio")]))
                          for t in RTOLS if any(r["rtol"] == t and r.get("ratio")
                                                for r in pairs)},
        "choice_median": float(np.median(choices)) if choices else None,
        "choice_worst": max(choices) if choices else None,
        "speedup_median": float(np.median(speedups)) if speedups else None,
        "speedup_with_reduction": reduced,
        "always_pairs": len(always),
        "always_within": sum(r["within"] for r in always),
    }


def run(quick: bool = False, repeats: int = 5, log=print, measure: bool = True) -> dict:
    """The whole benchmark (``quick``: the CI subset); ``measure``: the cost model too."""
    start = time.perf_counter()
    info = machine.info()
    model = cost_model.measure(repeats, log=None) if measure else cost_model.load()
    names = [s.name for s in (catalogue.fast() if quick else catalogue.SCENES)]
    scenes = [scene_report(n, repeats, log) for n in names]
    from . import planner_cells, planner_depth  # they build on this module's rows

    cells = planner_cells.run(quick, repeats, log)
    depth = planner_depth.run(quick, repeats, log)
    return {"machine": info, "quick": quick, "repeats": repeats, "cost_model": model.as_dict(),
            "scenes": scenes, "summary": summary(scenes), "cells": cells, "depth": depth,
            "seconds": time.perf_counter() - start, "load_end": list(os.getloadavg()),
            "clock": "process_time", "min_total": MIN_TOTAL, "max_runs": MAX_RUNS}


def _e(value) -> str:
    return "-" if value is None or (isinstance(value, float) and not math.isfinite(value)) \
        else f"{value:.1e}"


def markdown(report: dict) -> str:
    """The catalogue table and the targets."""
    s = report["summary"]
    missed = ", ".join(f"{m['scene']} at {m['rtol']:g}" for m in s["misses"]) or "none"
    lines = ["# Planned solves", "",
             f"Machine: {machine.describe(report['machine'])}"
             + (f", at the end {tuple(round(x, 2) for x in report['load_end'])}"
                if report.get("load_end") else "")
             + f"; {report['seconds']:.0f} s in all. Times: CPU time of the process "
             f"(time.process_time: the other work on the shared machine does not add to it), "
             f"medians of at least {report['repeats']} runs, more for millisecond solves (up "
             f"to {MAX_RUNS}, until {MIN_TOTAL:g} s in all); the planned solve, the oracle and "
             "the plan's choice as one plain solve are timed in turn, round after round.",
             "",
             "Error: the larger of the relative error of the inner-wall shear stress and the "
             "max-norm of the profiles (u, T, nu) relative to their scales, against the "
             "scene's reference. *est*: the planned result's own estimate (stress / "
             "profiles); *bound*: the larger of the two bounds the true error (within the "
             "reference's own error); *flag*: the result says "
             "its tolerance is not met or its estimate unreliable. *oracle*: the cheapest "
             "(order x cells, reductions) of an exhaustive search that meets rtol, one plain "
             "solve; *x oracle*: planned time (planning, solves, estimate, proof) over it, "
             "the two timed in turn (medians). A pair whose reference's own error exceeds "
             f"{catalogue.JUDGED:g} rtol is not judged (listed).",
             "", f"- pairs within rtol: {s['within']} of {s['pairs']} "
             f"({100 * (s['within_share'] or 0):.0f} %); misses: {missed} (all flagged: "
             f"{s['misses_flagged']})",
             f"- the estimate bounds the true error (within the reference's own) in "
             f"{s['bounded']} of {s['pairs']} (the stress error in {s['bounded_stress']}, the "
             f"profile error in {s['bounded_profiles']}); flagged: {s['flagged']}",
             f"- planned time / oracle: median {s['ratio_median']:.2f}, worst "
             f"{s['ratio_worst']:.2f}; median by rtol: "
             + ", ".join(f"{float(k):g}: {v:.2f}" for k, v in s["ratio_by_rtol"].items()),
             f"- the plan's final (order, cells, reductions) as one plain solve / oracle (how "
             f"well it chose; the rest is the price of the estimate and the proof): median "
             f"{s['choice_median']:.2f}, worst {s['choice_worst']:.2f}",
             f"- speed-up against the default solve at its own error: median "
             f"{s['speedup_median']:.2f}; where a reduction applied: "
             + (", ".join(f"{v:.1f}" for v in s["speedup_with_reduction"]) or "none"),
             f"- reductions taken whenever proposed (reductions='always'): "
             f"{s['always_within']} of {s['always_pairs']} within rtol of the full model",
             "", "| scene | rtol | planned | reduced | est stress / profiles | true | bound | "
             "flag | time [ms] | oracle | oracle [ms] | x oracle |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for sc in report["scenes"]:
        for r in sc["planned"]:
            best = sc["oracle"].get(str(r["rtol"]))
            if best:
                red = f" ({', '.join(best['reductions'])})" if best["reductions"] else ""
                o = (f"{best['order']} x {best['cells']}{red} | "
                     f"{r['oracle_seconds'] * 1e3:.2f} | {r['ratio']:.2f}")
            else:
                o = "- | - | -"
            lines.append(
                f"| {sc['scene']} | {r['rtol']:g} | {r['order'] or 'exact'} x {r['cells']} | "
                f"{', '.join(r['reduced']) or '-'} | {_e(r['estimate']['stress'])} / "
                f"{_e(r['estimate']['profiles'])} | {_e(r['true']['value'])} | "
                f"{'yes' if r['bounds'] else 'no'} | {'' if r['met'] else 'flag'} | "
                f"{r['seconds'] * 1e3:.2f} | {o} |")
    lines += ["", "Against the default solve (second order, 128 cells, every term), the "
              "planned solve at the default's own true error:", "",
              "| scene | default error | default [ms] | planned | planned [ms] | speed-up |",
              "|---|---|---|---|---|---|"]
    for sc in report["scenes"]:
        d = sc.get("default")
        if d:
            p = d["planned"]
            lines.append(f"| {sc['scene']} | {_e(d['true']['value'])} | "
                         f"{d['seconds'] * 1e3:.2f} | {p['order']} x {p['cells']}"
                         f"{' (' + ', '.join(p['reduced']) + ')' if p['reduced'] else ''} | "
                         f"{p['seconds'] * 1e3:.2f} | {d['speedup']:.2f} |")
    always = [r for sc in report["scenes"] for r in sc["always"]]
    if always:
        lines += ["", "Every proposed reduction taken (reductions='always'), against the full "
                  "model's reference:", "",
                  "| scene | rtol | reduced | planned | true | within | flag | re-done |",
                  "|---|---|---|---|---|---|---|---|"]
        for r in always:
            lines.append(f"| {r['scene']} | {r['rtol']:g} | {', '.join(r['reduced']) or '-'} "
                         f"| {r['order']} x {r['cells']} | {_e(r['true']['value'])} | "
                         f"{'yes' if r['within'] else 'no'} | {'' if r['met'] else 'flag'} | "
                         f"{'; '.join(r['history']) or '-'} |")
    if report.get("cells"):
        from . import planner_cells

        lines += planner_cells.markdown(report["cells"])
    if report.get("depth"):
        from . import planner_depth

        lines += planner_depth.markdown(report["depth"])
    return "\n".join(lines) + "\n"


def write(report: dict, out_dir) -> dict[str, Path]:
    """Write planner.json, planner.md and cost_model.json into ``out_dir``."""
    from .workprecision import _jsonable

    out = _output.prepare_folder(out_dir)
    paths = {"planner_json": out / "planner.json", "planner_md": out / "planner.md",
             "cost_model": out / "cost_model.json"}
    _output.write_json(paths["planner_json"], _jsonable(report), indent=1)
    _output.write_text(paths["planner_md"], markdown(report))
    _output.write_json(paths["cost_model"], report["cost_model"], indent=1)
    return paths
