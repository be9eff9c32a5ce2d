"""The split-bottom cell at Fenistein and van Hecke's fills: the nonlocal family against local
mu(I), the band's centre and width, its rate dependence and its local limit.

For each family and fill the report solves Fenistein's cell (Omega = 0.16 rad/s) on one
grid, then warm at Omega x 10 and Omega / 10, and gives:

* the surface profile's error-function fit (centre R_c, width W with standard errors, rms),
  the width in grain diameters, the torque imbalance, time and iterations;
* the rate change: the largest change of omega/Omega over the cell under Omega x 10 and
  under Omega / 10 (0: rate independent);
* the minimum-dissipation band centre (:mod:`granpde.analysis.min_dissipation`, computed
  without the flow solver): the centre a local band must approach as Omega -> 0;
* over the fills whose band stays clear of the inner cylinder, the exponent of W ~ h^alpha
  (least squares in logs) and, beside each R_c, the recollected centre law
  (R_s - R_c)/R_s = (h/R_s)^{5/2}: a recollection, unchecked, shown for an informal reading
  only.
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from .. import models
from ..analysis import split_bottom as zones
from ..analysis.cylinder import solve_cylinder
from ..analysis.min_dissipation import FENISTEIN_FILLS, SplitBottomCell, minimum_dissipation_surface
from ..scenes.cylinder import split_bottom

FAMILIES = ("nonlocal", "mu_i")
#: Fenistein and van Hecke's drive [rad/s]
OMEGA = 0.16
#: the rate factors of the rate-dependence columns
FACTORS = (10.0, 0.1)


def _row(family: str, fill: float, cells: tuple[int, int]) -> dict:
    scene = split_bottom(models.build(family), height=fill, cells_r=cells[0], cells_z=cells[1])
    start = time.perf_counter()
    sol = solve_cylinder(scene)
    seconds = time.perf_counter() - start
    ratio = sol.omega / OMEGA
    fit = zones.erf_fit(sol.r, ratio[:, -1])
    changes = {}
    for factor in FACTORS:
        faster = scene.with_(patches=tuple(replace(p, omega=p.omega * factor)
                                           for p in scene.patches))
        other = solve_cylinder(faster, initial=sol)
        changes[factor] = zones.rate_change(ratio, other.omega / (OMEGA * factor))
    phi = scene.hydrostatic_fraction
    cell = SplitBottomCell(fill=fill, lid_depth=scene.p_top / (phi * scene.density * scene.gravity))
    local = minimum_dissipation_surface(cell, segments=256)
    return {"family": family, "fill": fill, "cells": list(cells), **fit.as_dict(),
            "width_in_diameters": fit.width / scene.diameter,
            "zone_10_90": zones.zone_width(sol.r, ratio[:, -1]),
            "clear": bool(ratio[0, -1] < 0.1),  # the band clear of the inner cylinder
            "torque_imbalance": sol.torque_imbalance, "seconds": seconds,
            "iterations": sol.result.iterations,
            "rate_change_x10": changes[10.0], "rate_change_div10": changes[0.1],
            "min_dissipation_centre": local.centre,
            "recollected_centre": cell.split_radius * (1.0 - (fill / cell.split_radius) ** 2.5)}


def width_exponent(rows: list[dict]) -> float:
    """alpha of W ~ h^alpha over the rows whose band is clear of the inner cylinder (its
    surface profile below 0.1 there; NaN with fewer than two)."""
    clear = [r for r in rows if r["clear"]]
    if len(clear) < 2:
        return float("nan")
    h = np.log([r["fill"] for r in clear])
    w = np.log([r["width"] for r in clear])
    return float(np.polyfit(h, w, 1)[0])


def report(quick: bool = True, log=print) -> dict:
    """Every family at every fill: 32 x 16 cells (quick) or 64 x 32."""
    cells = (32, 16) if quick else (64, 32)
    rows = []
    for family in FAMILIES:
        for fill in FENISTEIN_FILLS:
            log(f"[split bottom] {family}, h = {1e3 * fill:g} mm, {cells[0]} x {cells[1]}")
            rows.append(_row(family, fill, cells))
    return {"cells": list(cells), "omega": OMEGA, "rows": rows,
            "width_exponent": {f: width_exponent([r for r in rows if r["family"] == f])
                               for f in FAMILIES}}


def markdown(rep: dict) -> str:
    """The report as a Markdown table."""
    nr, nz = rep["cells"]
    lines = ["# The split-bottom cell", "",
             f"Fenistein's cell, Omega = {rep['omega']} rad/s, {nr} x {nz} cells; surface "
             "profile fitted by 1/2 + 1/2 erf((r - R_c)/W); rate change: largest change of "
             "omega/Omega over the cell under Omega x 10 and Omega / 10 (warm starts); local "
             "limit: the minimum-dissipation centre; 5/2 law: a recollected, unchecked "
             "formula, for an informal reading only.", "",
             "| family | h [mm] | R_c [mm] | W [mm] | W/d | rms | rate x10 | rate /10 | "
             "min-diss R_c [mm] | 5/2 law R_c [mm] | imbalance | time [s] |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rep["rows"]:
        lines.append(
            f"| {r['family']} | {1e3 * r['fill']:g} | {1e3 * r['centre']:.2f} ± "
            f"{1e3 * r['centre_error']:.2f} | {1e3 * r['width']:.2f} ± {1e3 * r['width_error']:.2f}"
            f" | {r['width_in_diameters']:.1f} | {r['rms']:.1e} | {r['rate_change_x10']:.3f} | "
            f"{r['rate_change_div10']:.3f} | {1e3 * r['min_dissipation_centre']:.2f} | "
            f"{1e3 * r['recollected_centre']:.2f} | {r['torque_imbalance']:.0e} | "
            f"{r['seconds']:.2f} |")
    lines += ["", "Width exponent alpha of W ~ h^alpha (fills whose band is clear of the "
              "inner cylinder): " + ", ".join(f"{f} {a:.2f}" for f, a in
                                              rep["width_exponent"].items()), ""]
    return "\n".join(lines)
