"""Run the hard cases of :mod:`granpde.bench.cases`: convergence order, conservation, range.

:func:`run_case` solves a steady case on three grids (``cells``, ``2 cells``,
``4 cells``), reports the observed order of the inner-wall stress,
``p = log2(|tau_1 - tau_2| / |tau_2 - tau_3|)``, the conservation balances of
:mod:`granpde.bench.conservation` on every grid, and whether every state is
physical (finite, T > 0, 0 < nu < nu_max). A
:class:`~granpde.solvers.steady.SteadyStateError` ends the case with status
``"stopped"`` and its message. The transient case (spin-up from rest) runs
``solver="granpde-implicit"`` until the steady-state tracker fires and is
compared with the steady solution.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field

import numpy as np

from ..analysis.couette import solve_couette
from ..solvers.steady import SteadyStateError
from . import conservation
from .cases import Case

#: steady-solver options of the suite (a tight tolerance: balances close to ~1e-12)
SOLVER_OPTIONS = {"tol": 1e-10}
#: the coarsest first grid of the sixth-order runs
SIXTH_MIN = 16


@dataclass
class CaseResult:
    """Outcome of one hard case."""

    name: str
    status: str  # "converged", "stopped" (SteadyStateError) or "failed" (anything else)
    message: str = ""
    cells: list[int] = field(default_factory=list)
    tau_inner: list[float] = field(default_factory=list)
    order: float = float("nan")
    residuals: list[float] = field(default_factory=list)
    stalled: list[bool] = field(default_factory=list)
    balances: list[dict] = field(default_factory=list)
    physical: list[dict] = field(default_factory=list)
    seconds: list[float] = field(default_factory=list)
    extra: dict = field(default_factory=dict)

    @property
    def all_physical(self) -> bool:
        return all(all(p.values()) for p in self.physical)

    def worst_balance(self, name: str) -> float:
        """Largest relative error of one balance over the grids (nan if never computed)."""
        vals = [b[name] for b in self.balances if name in b]
        return float(np.max(vals)) if vals else float("nan")

    def as_dict(self) -> dict:
        return asdict(self)


def observed_order(values) -> float:
    """log2 of the ratio of successive differences of three values on grids h, h/2, h/4."""
    a, b, c = (float(v) for v in values[-3:])
    d1, d2 = abs(a - b), abs(b - c)
    if d2 == 0.0 or d1 == 0.0:
        return float("nan")
    return float(np.log2(d1 / d2))


def _record(out: CaseResult, sol, seconds: float) -> None:
    out.cells.append(sol.scene.cells)
    out.tau_inner.append(sol.shear_stress_inner)
    out.residuals.append(float(sol.result.residual))
    out.stalled.append(bool(getattr(sol.result, "stalled", False)))
    out.balances.append(conservation.summary(sol))
    out.physical.append(conservation.physical(sol))
    out.seconds.append(seconds)


def run_case(case: Case, *, cells: int | None = None, refinements: int = 3,
             **options) -> CaseResult:
    """Solve ``case`` on ``refinements`` grids from ``cells`` (default ``case.cells``)."""
    if case.transient:
        return run_transient(case, cells=cells or case.cells, **options)
    options = {**SOLVER_OPTIONS, **options}
    out = CaseResult(case.name, "converged")
    n0 = cells or case.cells
    for k in range(refinements):
        n = n0 * 2**k
        start = time.perf_counter()
        try:
            sol = solve_couette(case.scene(n), **options)
        except SteadyStateError as err:
            out.status, out.message = "stopped", f"{n} cells: {err}"
            out.cells.append(n)
            out.seconds.append(time.perf_counter() - start)
            return out
        except (ValueError, ArithmeticError, RuntimeError) as err:
            out.status, out.message = "failed", f"{n} cells: {type(err).__name__}: {err}"
            out.cells.append(n)
            return out
        _record(out, sol, time.perf_counter() - start)
    if len(out.tau_inner) >= 3:
        out.order = observed_order(out.tau_inner)
    if case.tau_exact is not None and out.tau_inner:
        tau = case.tau_exact()
        out.extra["exact_error"] = [abs(t / tau - 1.0) for t in out.tau_inner]
    return out


def run_high_order(case: Case, order: int = 4, *, cells: int | None = None,
                   refinements: int = 3, **options) -> dict:
    """The discretisation of ``order`` 4 or 6 (``solve_couette(..., order=order)``) on
    three grids from ``cells``: status, tau_i, observed order, torque spread and range
    check (kinetic models without friction; ``{"status": "n/a"}`` otherwise). The grids
    are those of :func:`run_case` at order 4; at order 6 they start at a quarter of the
    case's grid (at least :data:`SIXTH_MIN` cells), where its differences still lie above
    round-off."""
    scene = case.scene(cells or case.cells)
    if case.transient or scene.model.family == "mu_i" or scene.model.has_friction:
        return {"status": "n/a"}
    if cells is None:
        cells = case.cells if order == 4 else max(SIXTH_MIN, case.cells // 4)
    options = {**SOLVER_OPTIONS, **options}
    out = {"status": "converged", "cells": [], "tau_inner": [], "torque": 0.0,
           "physical": True, "message": ""}
    for k in range(refinements):
        n = cells * 2**k
        out["cells"].append(n)
        try:
            sol = solve_couette(case.scene(n), order=order, **options)
        except SteadyStateError as err:
            out.update(status="stopped", message=f"{n} cells: {err}")
            return out
        torque = sol.faces["torque"]
        out["tau_inner"].append(sol.shear_stress_inner)
        out["torque"] = max(out["torque"], float(np.ptp(torque) / abs(torque[0])))
        out["physical"] = out["physical"] and all(conservation.physical(sol).values())
    out["order"] = observed_order(out["tau_inner"])
    if case.tau_exact is not None:
        tau = case.tau_exact()
        out["exact_error"] = [abs(t / tau - 1.0) for t in out["tau_inner"]]
    return out


def spin_up_state(pde):
    """Material at rest (u = 0), cold (T = 1e-6 V^2) and uniform at the fill."""
    s = pde.scene
    n = s.cells
    nu = s.fill if s.fill is not None else 0.5 * s.model.nu_max
    return pde.state_from_arrays(np.zeros(n), np.full(n, 1e-6 * s.speed_scale**2),
                                 np.full(n, nu))


def run_transient(case: Case, *, cells: int = 32, tol: float = 1e-8,
                  t_max: float = 1e3) -> CaseResult:
    """Spin-up from rest with ``solver="granpde-implicit"`` until steady (``tol``)."""
    from pde import SteadyStateTracker
    from pde.trackers.interrupts import GeometricInterrupts

    from ..analysis.couette import CouetteSolution
    from ..pdes.couette import CouettePDE
    from ..solvers import stiff  # noqa: F401  (registers "granpde-implicit")
    from ..solvers.steady import SteadyResult
    from .steppers import scaled_rates

    scene = case.scene(cells)
    pde = CouettePDE(scene)
    ts = scene.gap / scene.speed_scale
    state = spin_up_state(pde)
    rate = scaled_rates(pde)
    out = CaseResult(case.name, "converged")
    start = time.perf_counter()
    tracker = SteadyStateTracker(GeometricInterrupts(0.1 * ts, 1.25), atol=tol, rtol=0.0,
                                 evolution_rate=rate)
    try:
        final, info = pde.solve(state, t_range=t_max * ts, dt=1e-6 * ts,
                                solver="granpde-implicit", tracker=[tracker], ret_info=True)
    except Exception as err:  # a stepper failure is the result
        out.status, out.message = "failed", f"{type(err).__name__}: {err}"
        return out
    seconds = time.perf_counter() - start
    reason = str(info["controller"].get("stop_reason", ""))
    residual = float(np.max(np.abs(rate(final.data))))
    sol = CouetteSolution(scene, pde, SteadyResult(final, residual, 0, seconds))
    _record(out, sol, seconds)
    steady = solve_couette(scene, **SOLVER_OPTIONS)
    out.extra = {
        "stop_reason": reason,
        "t_final": float(info["controller"]["t_final"]) / ts,
        "steps": int(info["solver"].get("steps", 0)),
        "tau_vs_steady": abs(sol.shear_stress_inner / steady.shear_stress_inner - 1.0),
        "temperature_vs_steady": float(np.max(np.abs(sol.temperature / steady.temperature
                                                     - 1.0))),
    }
    if reason != "Reached stationary state":
        out.status, out.message = "failed", f"did not reach a steady state: {reason}"
    return out
