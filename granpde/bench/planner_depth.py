"""The planner's (r, z) cells that depend on z, planned in (r, z), against (r, z)
references.

Each scene is the small annular cell of :mod:`.planner_cells` (r = 50..70 mm, 10 mm deep,
d = 2 mm, 200 Pa on the lid, inner cylinder at 1 m/s) made to depend on z: gravity
(rho_s nu g H / p_top = 0.57: the pressure grows by half with depth) or a floor that
exchanges heat. **References**: the (r, z) model on the two grids of
:data:`REFERENCE_SHAPES` (both axes halved), the finer one's error estimated by
Richardson from the pair (a few 1e-6: such a reference judges rtol 1e-2 and, where it is
below 1e-5, 1e-4). The planned solution
is held against it at its own cell centres (:func:`granpde.planner.twod.difference`).
**Default**: :func:`~granpde.analysis.cylinder.solve_cylinder` on the scene's own
32 x 32 cells, and the planned solve at its true error, the two timed in turn.
"""

from __future__ import annotations

from functools import cache

from .. import models
from ..analysis.cylinder import solve_cylinder
from ..planner import plan
from ..planner.errors import RTOL_RANGE, Error
from ..planner.twod import Fields, difference
from ..scenes.cylinder import CellWall, Cylinder
from .planner import _timed, side_by_side
from .planner_catalogue import JUDGED
from .planner_cells import TOL, Cell, _cell

#: the two reference grids (cells_r, cells_z) of each cell: finer along the direction
#: whose error the planner found the larger (the floor's layer: z)
REFERENCE_SHAPES = {"depth_ktgf": ((256, 32), (512, 64)),
                    "depth_ktgf_floor": ((128, 128), (256, 256)),
                    "depth_divergence": ((256, 32), (512, 64))}
#: the tolerances judged (1e-6 needs more than the plan's largest grid at second order)
RTOLS = (1e-2, 1e-4)


def depth_cell(model: models.Model | None = None, **changes) -> Cylinder:
    """The (r, z) cell of :mod:`.planner_cells` with gravity (9.81 m/s^2)."""
    return _cell(models.ktgf() if model is None else model, gravity=9.81, **changes)


SCENES: tuple[Cell, ...] = (
    Cell("depth_ktgf", "ktgf, gravity (the pressure grows by half with depth)", depth_cell(),
         fast=True),
    Cell("depth_ktgf_floor", "ktgf, no gravity, a frictionless floor held at T = 3e-3 "
         "m^2/s^2 (a cooler layer over it)",
         _cell(models.ktgf(), bottom=CellWall("frictionless", "fixed", value=3e-3))),
    Cell("depth_divergence", "divergence, gravity", depth_cell(models.divergence())),
)
CATALOGUE = {c.name: c for c in SCENES}


@cache
def reference(name: str) -> tuple[Fields, Error, str]:
    """The (r, z) reference of cell ``name``, its error and how it was made."""
    scene = CATALOGUE[name].scene
    coarse, fine = (Fields.of(solve_cylinder(scene.with_(cells_r=a, cells_z=b), tol=TOL))
                    for a, b in REFERENCE_SHAPES[name])
    diff = difference(coarse, fine)
    error = Error(max(diff.stress / 3.0, 1e-12), max(diff.profiles / 3.0, 1e-12),
                  diff.worst_field)
    shapes = " and ".join(f"{a} x {b}" for a, b in REFERENCE_SHAPES[name])
    return fine, error, f"(r, z) order 2 on {shapes} cells, Richardson"


def row(name: str, rtol: float, repeats: int) -> dict:
    """One planned solve of cell ``name`` at ``rtol`` against the reference."""
    scene = CATALOGUE[name].scene
    ref, ref_error, _ = reference(name)
    seconds, planned = _timed(lambda: plan(scene, rtol).solve(), repeats)
    true = difference(Fields.of(planned.solution), ref)
    est = planned.error
    return {"scene": name, "rtol": rtol, "seconds": seconds,
            "shape": list(planned.solution.scene.shape),
            "grids": [list(g) for g in planned.grids], "estimate": est.as_dict(),
            "true": true.as_dict() | {"value": true.value}, "met": planned.met,
            "reliable": planned.reliable, "why": planned.why,
            "history": list(planned.history), "within": true.value <= rtol,
            "judged": ref_error.value <= JUDGED * rtol,
            "bounds": true.value <= est.value + ref_error.value}


def scene_report(name: str, repeats: int = 3, log=print) -> dict:
    """Planned solves of cell ``name`` at :data:`RTOLS`, and the default (r, z) solve
    against the planned one at its error."""
    cell = CATALOGUE[name]
    ref, ref_error, method = reference(name)
    rows = [row(name, rtol, repeats) for rtol in RTOLS]
    default = solve_cylinder(cell.scene)
    err = difference(Fields.of(default), ref)
    rtol = min(max(err.value, RTOL_RANGE[0]), RTOL_RANGE[1])
    t_default, t_planned = side_by_side(
        [lambda: solve_cylinder(cell.scene), lambda: plan(cell.scene, rtol).solve()], repeats)
    equal = row(name, rtol, 1)
    if log:
        log(f"{name}: " + ", ".join(f"{r['rtol']:g}: {r['shape'][0]} x {r['shape'][1]} "
                                    f"true {r['true']['value']:.1e} est "
                                    f"{r['estimate']['stress']:.1e}/"
                                    f"{r['estimate']['profiles']:.1e}" for r in rows)
            + f"; default {err.value:.1e} in {t_default:.3g} s, x{t_default / t_planned:.2f}")
    return {"scene": name, "description": cell.description, "reference": method,
            "reference_error": ref_error.as_dict(), "planned": rows,
            "default": {"cells": list(cell.scene.shape), "seconds": t_default,
                        "true": err.as_dict() | {"value": err.value}, "rtol": rtol,
                        "planned_seconds": t_planned, "planned": equal,
                        "speedup": t_default / t_planned}}


def run(quick: bool = False, repeats: int = 5, log=print) -> list[dict]:
    return [scene_report(c.name, repeats, log) for c in SCENES if c.fast or not quick]


def summary(reports: list[dict]) -> dict:
    """Judged pairs, those within rtol, those whose estimate bounds the true error."""
    rows = [r for sc in reports for r in sc["planned"]]
    judged = [r for r in rows if r["judged"]]
    return {"pairs": len(judged), "within": sum(r["within"] for r in judged),
            "bounded": sum(r["bounds"] for r in judged),
            "misses_flagged": all(not r["met"] for r in judged if not r["within"]),
            "speedups": [sc["default"]["speedup"] for sc in reports]}


def markdown(reports: list[dict]) -> list[str]:
    """The table of the (r, z) cells that depend on z."""
    s = summary(reports)
    lines = ["", f"(r, z) cells that depend on z: {s['within']} of {s['pairs']} judged pairs "
             f"within rtol, the estimate bounding the true error in {s['bounded']} (misses "
             f"flagged: {s['misses_flagged']}); speed-up against the default 32 x 32 solve at "
             "its own error: " + ", ".join(f"{x:.1f}" for x in s["speedups"]) + ".",
             "", "(r, z) cells that depend on z, planned in (r, z) (the grid from a pilot's "
             "estimate of each direction and the measured cost), against (r, z) references "
             "(two grids, Richardson: the column *reference*):", "",
             "| cell | reference | rtol | planned (r x z) | grids | est | true | judged | "
             "within | bound | flag | time [s] |", "|---" * 12 + "|"]
    for sc in reports:
        for r in sc["planned"]:
            grids = ", ".join(f"{a}x{b}" for a, b in r["grids"])
            lines.append(
                f"| {sc['scene']} | {sc['reference']} ({sc['reference_error']['profiles']:.0e}) "
                f"| {r['rtol']:g} | {r['shape'][0]} x {r['shape'][1]} | "
                f"{grids} | {r['estimate']['stress']:.1e} / "
                f"{r['estimate']['profiles']:.1e} | {r['true']['value']:.1e} | "
                f"{'yes' if r['judged'] else 'no'} | "
                f"{('yes' if r['within'] else 'no') if r['judged'] else '-'} | "
                f"{'yes' if r['bounds'] else 'no'} | {'' if r['met'] else 'flag'} | "
                f"{r['seconds']:.3f} |")
    lines += ["", "| cell | default (r, z) cells | default error | default [s] | planned at "
              "that error | planned [s] | speed-up |", "|---|---|---|---|---|---|---|"]
    for sc in reports:
        d = sc["default"]
        shape = d["planned"]["shape"]
        lines.append(f"| {sc['scene']} | {d['cells'][0]} x {d['cells'][1]} | "
                     f"{d['true']['value']:.1e} | {d['seconds']:.3f} | {shape[0]} x "
                     f"{shape[1]} | {d['planned_seconds']:.3f} | {d['speedup']:.2f} |")
    return lines
