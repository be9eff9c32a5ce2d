"""The planner's (r, z) catalogue: cells with depth that are uniform in z, planned as their
radial cross-section, against references of the (r, z) model itself.

Each scene is a small annular cell (r = 50..70 mm, 10 mm deep, d = 2 mm, rho_s =
2500 kg/m^3, inner cylinder at 1 m/s) with no gravity and a frictionless adiabatic floor
and lid (:mod:`granpde.planner.dimension`). **References**: the (r, z) model solved at
second order on :data:`REFERENCE_GRIDS` x :data:`LAYERS` cells (z-uniform: a few layers
show it), its error the three-grid estimate of those grids (a few 1e-6: such a reference
judges the tolerances 1e-2 and 1e-4, not 1e-6). The planned 1-D solution is held against
one layer of the finest. **Default**: :func:`~granpde.analysis.cylinder.solve_cylinder`
on the scene's own 32 x 32 cells, every term, and the planned solve at its true error.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cache

import numpy as np

from .. import models
from ..analysis.cylinder import solve_cylinder
from ..planner import plan
from ..planner.errors import RTOL_RANGE, Error, Profiles, difference, pair_estimate
from ..scenes.cylinder import CellWall, Cylinder, couette_depth
from .planner import RTOLS, planned_row, side_by_side
from .planner_catalogue import JUDGED, Reference

#: radial cells of the three (r, z) reference grids, and their layers along z
REFERENCE_GRIDS = (128, 256, 512)
LAYERS = 4
#: the (r, z) solver's residual tolerance for the references
TOL = 1e-11
_SLIP = CellWall("frictionless")


def _cell(model: models.Model, **changes) -> Cylinder:
    options = dict(r_inner=0.05, r_outer=0.07, height=0.01, omega=1.0 / 0.05, diameter=2e-3,
                   density=2500.0, p_top=200.0, gravity=0.0, bottom=_SLIP)
    return couette_depth(model, **(options | changes))


@dataclass(frozen=True)
class Cell:
    """One (r, z) catalogue scene and what it exercises; ``fast``: in the CI subset."""

    name: str
    description: str
    scene: Cylinder
    fast: bool = False


SCENES: tuple[Cell, ...] = (
    Cell("cell_ktgf", "ktgf, (r, z) cell without gravity, frictionless floor and lid, 200 Pa",
         _cell(models.ktgf()), fast=True),
    Cell("cell_divergence_jj", "divergence, Johnson-Jackson inner wall, outer wall at "
         "T = 1e-3 m^2/s^2", _cell(models.divergence(),
                                   inner=CellWall("johnson_jackson", "johnson_jackson"),
                                   outer=CellWall("no_slip", "fixed", value=1e-3))),
    Cell("cell_friction_30", "ktgf_friction at 30 Pa (nu below the friction onset: the "
         "kinetic core and the radial cross-section)", _cell(models.ktgf_friction(),
                                                             p_top=30.0)),
)
CATALOGUE = {c.name: c for c in SCENES}


def layer(sol) -> Profiles:
    """The profiles of the first layer of an (r, z) solution; the inner-wall stress from
    the inner cylinder's torque, |M| / (2 pi r_i^2 H)."""
    s = sol.scene
    stress = abs(sol.torque["inner"]) / (2.0 * math.pi * s.r_inner**2 * s.height)
    rows = [sol.u_theta[:, 0], sol.temperature[:, 0], sol.nu[:, 0]]
    return Profiles(float(stress), np.asarray(sol.r, dtype=float), np.array(rows),
                    s.model.nu_max, s.speed_scale)


@cache
def reference(name: str) -> Reference:
    """The (r, z) reference of cell ``name`` (see the module docstring)."""
    scene = CATALOGUE[name].scene
    grids = [layer(solve_cylinder(scene.with_(cells_r=n, cells_z=LAYERS), tol=TOL))
             for n in REFERENCE_GRIDS]
    est = pair_estimate(grids, 2)
    error = Error(max(est.error.stress, 1e-12), max(est.error.profiles, 1e-12),
                  est.error.worst_field)
    grid = ", ".join(map(str, REFERENCE_GRIDS))
    return Reference(grids[-1], error, f"(r, z) order 2 on {grid} x {LAYERS} cells, the "
                     "three-grid estimate")


def scene_report(name: str, repeats: int = 3, log=print) -> dict:
    """Planned solves of cell ``name`` at every tolerance, and against the default
    (r, z) solve at its own error (the two timed in turn)."""
    cell, ref = CATALOGUE[name], reference(name)
    rows = [planned_row(name, rtol, repeats, scene=cell.scene, ref=ref) for rtol in RTOLS]
    default = solve_cylinder(cell.scene)
    err = difference(layer(default), ref.profiles)
    rtol = min(max(err.value, RTOL_RANGE[0]), RTOL_RANGE[1])
    t_default, t_planned = side_by_side(
        [lambda: solve_cylinder(cell.scene), lambda: plan(cell.scene, rtol).solve()], repeats)
    planned = planned_row(name, rtol, 1, scene=cell.scene, ref=ref)
    if log:
        log(f"{name}: " + ", ".join(f"{r['rtol']:g}: {r['order']} x {r['cells']} "
                                    f"{r['true']['value']:.1e}" for r in rows)
            + f"; default {err.value:.1e} in {t_default:.3g} s, x{t_default / t_planned:.0f}")
    return {"scene": name, "description": cell.description, "reference": ref.method,
            "reference_error": ref.error.as_dict(), "planned": rows,
            "default": {"cells": list(cell.scene.shape), "seconds": t_default,
                        "true": err.as_dict() | {"value": err.value}, "rtol": rtol,
                        "planned_seconds": t_planned, "planned": planned,
                        "speedup": t_default / t_planned}}


def run(quick: bool = False, repeats: int = 5, log=print) -> list[dict]:
    return [scene_report(c.name, repeats, log) for c in SCENES if c.fast or not quick]


def markdown(reports: list[dict]) -> list[str]:
    """The (r, z) table: each pair's plan, true error against the (r, z) reference, the
    estimate, the verdict, and the default (r, z) solve against the planned one."""
    lines = ["", "(r, z) cells uniform in z, planned as their radial cross-section, against "
             "(r, z) references (second order on "
             f"{', '.join(map(str, REFERENCE_GRIDS))} x {LAYERS} cells; a pair is judged "
             f"where the reference's own error is below {JUDGED:g} rtol):", "",
             "| cell | rtol | planned | reduced | est | true | judged | within | bound | flag "
             "| time [ms] |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for sc in reports:
        for r in sc["planned"]:
            lines.append(
                f"| {sc['scene']} | {r['rtol']:g} | {r['order']} x {r['cells']} | "
                f"{', '.join(['dimension', *r['reduced']])} | "
                f"{max(r['estimate']['stress'], r['estimate']['profiles']):.1e} | "
                f"{r['true']['value']:.1e} | {'yes' if r['judged'] else 'no'} | "
                f"{('yes' if r['within'] else 'no') if r['judged'] else '-'} | "
                f"{'yes' if r['bounds'] else 'no'} | "
                f"{'' if r['met'] else 'flag'} | {r['seconds'] * 1e3:.2f} |")
    lines += ["", "| cell | default (r, z) cells | default error | default [s] | planned at "
              "that error [ms] | speed-up |", "|---|---|---|---|---|---|"]
    for sc in reports:
        d = sc["default"]
        lines.append(f"| {sc['scene']} | {d['cells'][0]} x {d['cells'][1]} | "
                     f"{d['true']['value']:.1e} | {d['seconds']:.3f} | "
                     f"{d['planned_seconds'] * 1e3:.2f} | {d['speedup']:.0f} |")
    return lines
