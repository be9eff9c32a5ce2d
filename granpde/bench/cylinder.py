"""Speed against error in the (r, z) cells: granpde's sparse steady solver on a sequence of
grids, Richardson references, py-pde's best stock solver on the same PDE class.

For each family (Newtonian and local mu(I) in Henann's annular cell, Newtonian with a
rough floor; the kinetic families in a 20 mm deep kinetic cell) the report gives:

* the warm steady time (a cold start from the first guess in a process where
  everything is compiled; median of ``repeats``, CPU seconds as py-pde's profiler
  counts them) on N x N grids and the cost exponent
  k of t ~ n^k over them (n unknowns);
* the error of the torque on the outer cylinder against the Richardson extrapolation of
  the three finest grids (its uncertainty stated);
* py-pde's ``ScipySolver`` (solve_ivp BDF with the sparsity pattern of the rates, the
  best py-pde stock solver in the radial benchmarks) run on the coarsest grid from the
  same first guess to the steady state (the rates, scaled as granpde's residual,
  below ``tol``) or to its time cap, its solver time (py-pde's profiler: compilation
  excluded) and its error; the speed-up is its time over granpde's time on the
  cheapest grid at least as accurate.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from .. import models
from ..analysis.cylinder import first_guess, solve_cylinder
from ..analysis.richardson import richardson
from ..pdes.cylinder import CylinderPDE
from ..scenes.cylinder import CellWall, couette_depth
from ..solvers.sparse_jacobian import pattern

#: the kinetic cell of the report: V = 0.1 m/s, Fr = 0.03, 20 mm deep
KINETIC = dict(r_inner=0.05, r_outer=0.07, omega=2.0, diameter=2e-3, density=2500.0,
               p_top=20.0, height=0.02)


def scene(case: str, n: int):
    """The report's scenes on an n x n grid."""
    if case == "newtonian":
        return couette_depth(models.newtonian(), bottom=CellWall(), cells_r=n, cells_z=n)
    if case == "mu_i":
        return couette_depth(models.mu_i(), omega=0.5, fraction=0.62, p_top=1.49,
                             cells_r=n, cells_z=n)
    return couette_depth(models.build(case), cells_r=n, cells_z=n, **KINETIC)


@dataclass(frozen=True)
class Config:
    cases: tuple[str, ...]
    sizes: tuple[int, ...]
    repeats: int
    pypde_cap: float  # solver seconds


def config(quick: bool) -> Config:
    if quick:
        return Config(("newtonian", "mu_i", "divergence"), (16, 32, 64), 3, 20.0)
    return Config(("newtonian", "mu_i", "ktgf", "divergence"), (32, 64, 128, 256), 3, 120.0)


def _median_time(s, repeats):
    """Median CPU seconds of ``repeats`` solves (py-pde's profiler counts CPU time too)."""
    times, sol = [], None
    for _ in range(repeats):
        start = time.process_time()
        sol = solve_cylinder(s)
        times.append(time.process_time() - start)
    return float(np.median(times)), sol


def _pypde_run(s, tol: float, cap: float) -> dict:
    """py-pde's BDF (sparsity pattern) from the first guess to steady state or cap."""
    from pde import SteadyStateTracker
    from pde.trackers.interrupts import GeometricInterrupts
    from scipy.sparse import csr_matrix, kron

    from .steppers import T_MAX, HardCap, _cap_tracker, backstop

    pde = CylinderPDE(s)
    nf = len(pde.fields)
    ptr, idx = pattern(s.shape, 1, 1, False).neighbours
    cells = csr_matrix((np.ones(idx.size), idx, ptr))
    sparsity = kron(np.ones((nf, nf)), cells, format="csr")
    spec = pde.steady_spec()
    ts = spec.time_scale
    mags = [f.scale if f.transform == "identity" else None for f in spec.fields]

    def scaled(data, t=0.0):
        rate = pde.rates(np.ascontiguousarray(np.asarray(data).reshape(nf, -1))) * ts
        x = np.asarray(data).reshape(nf, -1)
        for k, m in enumerate(mags):
            rate[k] /= m if m is not None else (np.abs(x[k]) if k == 1 else
                                                s.model.nu_max)
        return rate.reshape(np.shape(data))

    state = pde.state_from_arrays(*first_guess(s))
    interrupts = GeometricInterrupts(0.1 * ts, 1.25)
    trackers = [SteadyStateTracker(interrupts, atol=tol, rtol=0.0, evolution_rate=scaled),
                _cap_tracker(cap, GeometricInterrupts(0.1 * ts, 1.25))]
    start = time.perf_counter()
    try:
        with backstop():
            final, info = pde.solve(state, t_range=T_MAX * ts, dt=1e-6 * ts, solver="scipy",
                                    method="BDF", jac_sparsity=sparsity, tracker=trackers,
                                    ret_info=True)
    except HardCap:
        return {"steady": False, "reason": f"overran the cap of {cap:g} s between two checks"}
    except Exception as err:  # a failed run is a result
        return {"steady": False, "reason": f"{type(err).__name__}: {err}"}
    wall = time.perf_counter() - start
    ctrl = info.get("controller", {})
    reason = str(ctrl.get("stop_reason", ""))
    torque = pde.torques(final.data)["outer"]
    return {"steady": reason == "Reached stationary state", "reason": reason,
            "seconds": float(ctrl.get("profiler", {}).get("solver", wall)),
            "wall_seconds": wall, "torque": torque,
            "residual": float(np.max(np.abs(scaled(final.data))))}


def case_report(case: str, cfg: Config, log=print) -> dict:
    solve_cylinder(scene(case, cfg.sizes[0]))  # compile outside the timings
    rows = []
    for n in cfg.sizes:
        seconds, sol = _median_time(scene(case, n), cfg.repeats)
        rows.append({"cells": n, "unknowns": sol.result.data.size, "seconds": seconds,
                     "iterations": sol.result.iterations, "jacobians": sol.result.jacobians,
                     "torque": sol.torque["outer"], "imbalance": sol.torque_imbalance})
        log(f"[2-D] {case} {n}x{n}: {seconds:.3f} s, {sol.result.iterations} iterations")
    ref = richardson([r["torque"] for r in rows[-3:]], [r["cells"] for r in rows[-3:]])
    for r in rows:
        r["error"] = abs(r["torque"] - ref["value"]) / abs(ref["value"])
    n_log = np.log([r["unknowns"] for r in rows])
    t_log = np.log([r["seconds"] for r in rows])
    k = float(np.polyfit(n_log, t_log, 1)[0])
    py = _pypde_run(scene(case, cfg.sizes[0]), 1e-6, cfg.pypde_cap)
    if "torque" in py:
        py["error"] = abs(py["torque"] - ref["value"]) / abs(ref["value"])
        matching = [r for r in rows if r["error"] <= 1.01 * py["error"]]  # same grid: equal
        if matching and py["steady"]:
            best = min(matching, key=lambda r: r["seconds"])
            py["speedup"] = py["seconds"] / best["seconds"]
            py["granpde_cells"] = best["cells"]
    log(f"[2-D] {case}: k = {k:.2f}; py-pde {py.get('seconds', float('nan')):.2f} s "
        f"({py.get('reason', '')}), speed-up {py.get('speedup', float('nan')):.0f}")
    return {"case": case, "rows": rows, "reference": ref, "cost_exponent": k, "pypde": py}


def report(quick: bool = True, log=print) -> list[dict]:
    cfg = config(quick)
    return [case_report(case, cfg, log) for case in cfg.cases]


def markdown(reports: list[dict]) -> str:
    lines = ["# (r, z) cells: speed against error", "",
             "Warm steady solves (cold start from the first guess, compiled process; "
             "median), error of the outer-cylinder torque against the Richardson "
             "extrapolation of the three finest grids, cost exponent k of t ~ n^k, and "
             "py-pde's ScipySolver (BDF, sparsity pattern) on the coarsest grid.", "",
             "| case | grid | unknowns | seconds | iterations | Jacobians | error | "
             "torque imbalance |", "|---|---|---|---|---|---|---|---|"]
    for rep in reports:
        for r in rep["rows"]:
            lines.append(f"| {rep['case']} | {r['cells']}x{r['cells']} | {r['unknowns']} | "
                         f"{r['seconds']:.4f} | {r['iterations']} | {r['jacobians']} | "
                         f"{r['error']:.1e} | {r['imbalance']:.0e} |")
    lines += ["", "| case | k | reference uncertainty | py-pde seconds | py-pde error | "
              "py-pde stop | speed-up at equal error |", "|---|---|---|---|---|---|---|"]
    for rep in reports:
        py = rep["pypde"]
        ref = rep["reference"]
        lines.append(
            f"| {rep['case']} | {rep['cost_exponent']:.2f} | "
            f"{ref['uncertainty'] / abs(ref['value']):.0e} | "
            f"{py.get('seconds', float('nan')):.2f} | {py.get('error', float('nan')):.1e} | "
            f"{py.get('reason', '')[:60]} | "
            + (f"{py['speedup']:.0f} (granpde {py['granpde_cells']}^2)" if "speedup" in py
               else "not reached") + " |")
    return "\n".join(lines) + "\n"
