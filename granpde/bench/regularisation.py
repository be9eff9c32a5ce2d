"""Sensitivity of the results to every regularisation granpde uses.

Each regularisation is a named parameter:

* ``shear_rate_reg`` [1/s] of the Schaeffer frictional viscosity,
  :math:`\\mu_f = p_f\\sin\\varphi/\\sqrt{\\dot\\gamma^2 + \\dot\\gamma_{reg}^2}`
  (``models.ktgf_friction(shear_rate_reg=...)``, default 1e-3);
* ``delta`` [-] of the Johnson-Jackson frictional pressure,
  :math:`p_f = Fr(\\nu-\\nu_{min})^n/\\max(\\nu_{max}-\\nu, \\delta)^p`
  (``models.ktgf_friction(delta=...)``, default 0: the pure law);
* ``floor_tol`` [-] of the steady solver (a stalled state with a residual
  below it is accepted when Newton no longer changes it;
  ``solve_steady(..., floor_tol=...)``), next to the convergence ``tol``.

:func:`report` varies each over decades on a scene where it matters and
reports the inner-wall stress and the largest change of the profiles (u/V,
relative T, nu) against the least regularised value that solved.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass

import numpy as np

from .. import models
from ..analysis.couette import solve_couette
from ..solvers.steady import SteadyStateError
from . import cases


@dataclass
class Row:
    """One value of one parameter."""

    parameter: str
    scene: str
    value: float
    ok: bool
    status: str
    tau_inner: float = float("nan")
    tau_change: float = float("nan")  # relative, against the reference value
    u_change: float = float("nan")  # max |du| / V
    temperature_change: float = float("nan")  # max |dT / T|
    nu_change: float = float("nan")  # max |d nu|
    exact_error: float = float("nan")  # |tau_i / tau_exact - 1| where an exact solution exists
    residual: float = float("nan")
    iterations: int = 0
    seconds: float = float("nan")


def _study(parameter: str, scene_name: str, values, solve, exact_tau=None) -> list[Row]:
    """``solve(value) -> CouetteSolution``; the reference is the first value that solves."""
    rows, sols = [], []
    for v in values:
        start = time.perf_counter()
        try:
            sol = solve(v)
        except SteadyStateError as err:
            rows.append(Row(parameter, scene_name, v, False, f"SteadyStateError: {err}"))
            sols.append(None)
            continue
        status = "stalled" if getattr(sol.result, "stalled", False) else "converged"
        rows.append(Row(parameter, scene_name, v, True, status, sol.shear_stress_inner,
                        residual=float(sol.result.residual),
                        iterations=int(sol.result.iterations),
                        seconds=time.perf_counter() - start))
        sols.append(sol)
    ref = next((s for s in sols if s is not None), None)
    if ref is None:
        return rows
    v_scale = ref.scene.speed_scale
    for row, sol in zip(rows, sols, strict=True):
        if sol is None:
            continue
        row.tau_change = abs(sol.shear_stress_inner / ref.shear_stress_inner - 1.0)
        row.u_change = float(np.max(np.abs(sol.u_theta - ref.u_theta)) / v_scale)
        row.temperature_change = float(np.max(np.abs(sol.temperature / ref.temperature
                                                     - 1.0)))
        row.nu_change = float(np.max(np.abs(sol.nu - ref.nu)))
        if exact_tau is not None:
            row.exact_error = abs(sol.shear_stress_inner / exact_tau - 1.0)
    return rows


def report(quick: bool = True, log=print) -> dict:
    """Vary each regularisation over decades; returns rows per study (JSON-able)."""
    cells = 64 if quick else 128
    start = time.perf_counter()
    out: dict = {"cells": cells, "studies": {}}

    regs = (1e-4, 1e-3, 1e-2) if quick else (1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 1e-1)
    for speed in (1.0,) if quick else (1.0, 1e-2):
        name = f"ktgf_friction, fill 0.55, V = {speed:g} m/s"
        log(f"[regularisation] shear_rate_reg: {name}")

        def solve_reg(reg, speed=speed):
            scene = cases.base(models.ktgf_friction(shear_rate_reg=reg), cells=cells,
                               wall_speed=speed)
            return solve_couette(scene)

        out["studies"][f"shear_rate_reg @ V={speed:g}"] = [
            asdict(r) for r in _study("shear_rate_reg [1/s]", name, regs, solve_reg)]

    deltas = (0.0, 1e-3, 1e-2) if quick else (0.0, 1e-4, 1e-3, 3e-3, 1e-2)
    name = "ktgf_friction, fill 0.62 (nu_max - nu ~ 1e-2), V = 1 m/s"
    log(f"[regularisation] delta: {name}")

    def solve_delta(delta):
        scene = cases.base(models.ktgf_friction(delta=delta), cells=cells, fill=0.62)
        return solve_couette(scene)

    out["studies"]["delta"] = [asdict(r) for r in _study("delta [-]", name, deltas,
                                                         solve_delta)]

    floors = (1e-9, 1e-6, 1e-3) if quick else (1e-10, 1e-8, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2)
    for case_name, n, tol in (("near_jamming_divergence", 4 * cells, 1e-12),
                              ("divergence_wide_jam", 2 * cells, 1e-12),
                              ("dense_limit_wide", 64, 1e-8)):
        case = cases.get(case_name)
        log(f"[regularisation] floor_tol: {case_name}, {n} cells")

        def solve_floor(floor, case=case, n=n, tol=tol):
            return solve_couette(case.scene(n), tol=tol, floor_tol=floor)

        out["studies"][f"floor_tol @ {case_name}"] = [
            asdict(r) for r in _study(f"floor_tol [-] (tol = {tol:g})",
                                      f"{case.description}, {n} cells", floors,
                                      solve_floor,
                                      case.tau_exact() if case.tau_exact else None)]

    tols = (1e-6, 1e-8, 1e-10) if quick else (1e-4, 1e-6, 1e-8, 1e-10, 1e-12)
    case = cases.get("near_jamming")
    log("[regularisation] tol: near_jamming")

    def solve_tol(tol):
        return solve_couette(case.scene(2 * cells), tol=tol)

    out["studies"]["tol @ near_jamming"] = [
        asdict(r) for r in _study("tol [-]", f"{case.description}, {2 * cells} cells",
                                  tols[::-1], solve_tol)]
    out["seconds"] = time.perf_counter() - start
    return out


def markdown(rep: dict) -> str:
    """Markdown tables of :func:`report`."""
    lines = ["# Regularisation sensitivity", "",
             f"{rep['cells']}-cell base grid. Changes are against the first (least "
             "regularised, or tightest) value that solved: relative change of the "
             "inner-wall stress tau_i, max |du|/V, max relative |dT|/T and max |d nu|.", ""]
    for key, rows in rep["studies"].items():
        if not rows:
            continue
        lines += [f"## {key}", "", f"Scene: {rows[0]['scene']}.", "",
                  f"| {rows[0]['parameter']} | status | tau_i [Pa] | d tau_i / tau_i | "
                  "max du/V | max dT/T | max d nu | error vs exact tau_i | residual | "
                  "iterations | time [s] |",
                  "|---|---|---|---|---|---|---|---|---|---|---|"]
        for r in rows:
            status = r["status"] if len(r["status"]) < 120 else r["status"][:117] + "..."
            lines.append(
                f"| {r['value']:g} | {status} | {_g(r['tau_inner'], '.8g')} | "
                f"{_g(r['tau_change'])} | {_g(r['u_change'])} | "
                f"{_g(r['temperature_change'])} | {_g(r['nu_change'])} | "
                f"{_g(r['exact_error'])} | {_g(r['residual'])} | {r['iterations']} | "
                f"{_g(r['seconds'], '.3g')} |")
        lines.append("")
    return "\n".join(lines) + "\n"


def _g(x, spec=".2e") -> str:
    if x is None or (isinstance(x, float) and not np.isfinite(x)):
        return "-"
    return format(x, spec)
