r"""Work-precision report: wall time against error for the Couette cell of each family.

For the base cell of :mod:`granpde.bench.cases` (10-grain gap, fill 0.55,
1 m/s, no-slip adiabatic walls) of each family (ktgf, ktgf_friction,
divergence), every method solves the same scene from the same first guess
(:meth:`CouettePDE.initial_state`); the error is the relative error of the
inner-wall shear stress :math:`|\tau_i - \tau_{ref}|/\tau_{ref}`.

Methods:

* ``granpde steady (warm)``: :func:`~granpde.analysis.couette.solve_couette`
  (pseudo-transient Newton) at several grid sizes, after compilation; median
  of repeated end-to-end calls.
* ``granpde steady (cold process)``: the same in a fresh Python process
  (``subprocess``): import + first call, compilation included (numba's
  on-disk cache as it is; in the full report also with an empty cache).
* ``granpde steady + Richardson``: two grids N, 2N, extrapolated at order 2;
  time = both solves.
* ``granpde steady, 4th order`` / ``6th order``: ``solve_couette(scene, order=4 or
  6)`` (kinetic models without friction), the fourth order also with Richardson.
* ``granpde-implicit``: granpde's Newton time stepper, run by py-pde's
  ``solve`` until :class:`~pde.SteadyStateTracker` sees the steady solver's
  residual below its tolerance (:mod:`granpde.bench.steppers`).
* ``py-pde euler`` (adaptive explicit), ``py-pde scipy BDF`` (dense
  finite-difference Jacobian, py-pde's default) and ``py-pde scipy BDF
  (jac_sparsity)``: the same stopping rule, within a wall-clock cap; what they
  reach at the cap is reported.
* ``solve_bvp``: :func:`scipy.integrate.solve_bvp` on the ODE form
  (:mod:`granpde.bench.bvp`) at several tolerances, from the first guess, and
  from granpde's 32-cell solution (time included); failures are reported as
  failures.

References: Richardson extrapolation of the three finest grids of the highest order
(observed order), checked against the lower orders' and against solve_bvp at its
tightest tolerance;
the exact solutions of :mod:`granpde.bench.exact` (Newtonian, homogeneous
shear, planar dense limit) for the same methods where they apply.

Also: the cost growth with grid size (fitted exponent of time ~ N^k over the
warm grids), the time of a warm-started sweep step (a 5 % change of the wall
speed, from the previous solution), the first-call compile time (cold process:
first call minus second call) and speedups at equal error. Outputs
(:func:`write`): ``workprecision.png``, ``workprecision.json``,
``workprecision.md``.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from .. import _output, models
from ..analysis.couette import COARSEST, solve_couette
from ..analysis.richardson import richardson
from ..solvers.steady import SteadyStateError
from . import cases, exact, machine
from .bvp import solve_couette_bvp
from .steppers import run_to_steady

FAMILIES = ("ktgf", "ktgf_friction", "divergence")
#: solve_bvp is repeated (up to the config's repeats) while its runs take less than this [s]
BVP_BUDGET = 2.0
#: a sweep step: the wall speed changes by this factor
SWEEP_FACTOR = 1.05
ONE_GRID = "granpde steady, one grid (no sequencing)"
FOURTH = "granpde steady, 4th order"
FOURTH_R = "granpde steady, 4th order + Richardson"
SIXTH = "granpde steady, 6th order"
#: the method of each high order
HIGH = {4: FOURTH, 6: SIXTH}


@dataclass(frozen=True)
class Config:
    """What a report measures (see :func:`config`)."""

    quick: bool
    families: tuple[str, ...]
    sizes: tuple[int, ...]  # warm steady grids (also the cost-growth grids)
    ref_sizes: tuple[int, int, int]  # Richardson reference grids
    repeats: int
    big_repeats: int  # repeats on grids > 1024 cells
    cold: dict  # family -> grid sizes of cold-process runs
    cold_repeats: int
    cold_empty_cache: dict  # family -> grid sizes of cold runs with an empty numba cache
    steppers: dict  # solver -> grid sizes
    stepper_families: tuple[str, ...]
    pypde_families: tuple[str, ...]
    cap: float  # wall-clock cap of a time-stepper run [s]
    bvp_tols: tuple[float, ...]
    bvp_max_nodes: int
    bvp_families: tuple[str, ...]
    exact: tuple[str, ...]
    exact_sizes: tuple[int, ...]
    fourth_sizes: tuple[int, ...] = ()  # warm grids of the fourth-order discretisation
    fourth_ref_sizes: tuple[int, int, int] = (512, 1024, 2048)  # its Richardson reference
    sixth_sizes: tuple[int, ...] = ()  # warm grids of the sixth-order discretisation
    sixth_ref_sizes: tuple[int, int, int] = (256, 512, 1024)  # its Richardson reference
    sweep_cells: int = 256


def config(quick: bool) -> Config:
    """The quick configuration (``granpde bench --quick``) or the full one."""
    if quick:
        return Config(
            quick=True, families=FAMILIES, sizes=(64, 128, 256, 512),
            ref_sizes=(512, 1024, 2048), repeats=3, big_repeats=1,
            cold={"ktgf": (256,)}, cold_repeats=1, cold_empty_cache={},
            steppers={"granpde-implicit": (64,), "euler": (32,), "scipy-bdf-sparse": (64,)},
            stepper_families=FAMILIES, pypde_families=("ktgf",), cap=5.0,
            bvp_tols=(1e-3, 1e-6), bvp_max_nodes=5000, bvp_families=FAMILIES,
            exact=("dense_limit",), exact_sizes=(64, 256), fourth_sizes=(32, 64, 128, 256),
            fourth_ref_sizes=(256, 512, 1024), sixth_sizes=(32, 64, 128, 256))
    return Config(
        quick=False, families=FAMILIES, sizes=(64, 128, 256, 512, 1024, 2048, 4096),
        ref_sizes=(1024, 2048, 4096), repeats=5, big_repeats=3,
        cold={f: (64, 256, 1024) for f in FAMILIES}, cold_repeats=3,
        cold_empty_cache={f: (256,) for f in FAMILIES},
        steppers={"granpde-implicit": (64, 256), "euler": (32, 64),
                  "scipy-bdf": (64,), "scipy-bdf-sparse": (64, 256)},
        stepper_families=FAMILIES, pypde_families=FAMILIES, cap=30.0,
        bvp_tols=(1e-3, 1e-4, 1e-6, 1e-8), bvp_max_nodes=20000, bvp_families=FAMILIES,
        exact=tuple(exact.EXACT), exact_sizes=(64, 128, 256, 512, 1024, 2048),
        fourth_sizes=(32, 64, 128, 256, 512, 1024),
        sixth_sizes=(32, 48, 64, 96, 128, 192, 256, 512))


@dataclass
class Point:
    """One method at one setting: median wall time and the error it reached."""

    method: str
    setting: str
    seconds: float
    repeats: int = 1
    times: list[float] = field(default_factory=list)
    tau_inner: float = float("nan")
    error: float = float("nan")
    ok: bool = True
    status: str = "converged"
    residual: float = float("nan")
    extra: dict = field(default_factory=dict)


def family_scene(family: str, cells: int):
    """The base cell of a family (fill 0.55, 10 d gap, 1 m/s, no-slip adiabatic)."""
    return cases.base(models.build(family), cells=cells)


def _status(res) -> str:
    return "stalled" if getattr(res, "stalled", False) else "converged"


def _steady_point(scene_of, n: int, repeats: int, solve_options=None,
                  method: str = "granpde steady (warm)") -> Point:
    solve_options = solve_options or {}
    scene = scene_of(n)  # outside the timing, as solve_bvp's problem set-up
    try:
        med, times, sol = machine.timed(lambda: solve_couette(scene, **solve_options), repeats)
    except SteadyStateError as err:
        return Point(method, f"N={n}", float("nan"), ok=False,
                     status=f"SteadyStateError: {err}")
    return Point(method, f"N={n}", med, len(times), times,
                 sol.shear_stress_inner, status=_status(sol.result),
                 residual=float(sol.result.residual),
                 extra={"cells": n, "iterations": sol.result.iterations,
                        "jacobians": sol.result.jacobians,
                        "solver_seconds": sol.result.seconds})


def _richardson_point(scene_of, n: int, repeats: int, order: int = 2) -> Point:
    """One grid-sequenced solve on ``n`` cells, extrapolated from its last grids (at
    ``order`` 4: the fourth-order solves there, included in the time)."""
    method = FOURTH_R if order == 4 else "granpde steady + Richardson"
    scene = scene_of(n)
    try:
        med, times, ext = machine.timed(
            lambda: solve_couette(scene, order=order).extrapolated(), repeats)
    except (SteadyStateError, ValueError) as err:
        return Point(method, f"N={n}", float("nan"), ok=False, status=f"{err}")
    grids = "+".join(str(c) for c in ext["cells"])
    return Point(method, f"N={grids}", med, len(times), times, ext["value"],
                 extra={"cells": n, "order": ext["order"], "uncertainty": ext["uncertainty"]})


def _cold_child(family: str, cells: int, t0: float) -> dict:
    """Runs in the fresh process (see :func:`cold_run`)."""
    t_import = time.perf_counter()
    from granpde.analysis.couette import solve_couette as solve

    scene = family_scene(family, cells)
    t1 = time.perf_counter()
    sol = solve(scene)
    t2 = time.perf_counter()
    solve(scene)
    t3 = time.perf_counter()
    return {"import_s": t1 - t0, "import_granpde_s": t1 - t_import, "first_s": t2 - t1,
            "second_s": t3 - t2, "tau_inner": sol.shear_stress_inner}


def cold_run(family: str, cells: int, *, empty_cache: bool = False,
             timeout: float = 300.0) -> dict:
    """Import + first solve in a fresh interpreter (``sys.executable``)."""
    code = ("import time; t0 = time.perf_counter(); import json; "
            "from granpde.bench.workprecision import _cold_child; "
            f"print('RESULT ' + json.dumps(_cold_child({family!r}, {cells}, t0)))")
    env = dict(os.environ)
    tmp = None
    if empty_cache:
        tmp = tempfile.TemporaryDirectory(prefix="granpde-numba-cache-")
        env["NUMBA_CACHE_DIR"] = tmp.name
    start = time.perf_counter()
    try:
        proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                              env=env, timeout=timeout, check=False)
    finally:
        if tmp is not None:
            tmp.cleanup()
    wall = time.perf_counter() - start
    for line in proc.stdout.splitlines():
        if line.startswith("RESULT "):
            out = json.loads(line[7:])
            out["process_wall_s"] = wall
            return out
    return {"error": (proc.stderr or proc.stdout)[-2000:], "process_wall_s": wall}


def _cold_points(family: str, cfg: Config) -> tuple[list[Point], list[dict]]:
    points, raw = [], []
    plan = [(n, False) for n in cfg.cold.get(family, ())]
    plan += [(n, True) for n in cfg.cold_empty_cache.get(family, ())]
    for n, empty in plan:
        runs = [cold_run(family, n, empty_cache=empty)
                for _ in range(1 if empty else cfg.cold_repeats)]
        raw.extend({"cells": n, "empty_cache": empty, **r} for r in runs)
        good = [r for r in runs if "error" not in r]
        label = "granpde steady (cold process, empty numba cache)" if empty else \
            "granpde steady (cold process)"
        if not good:
            points.append(Point(label, f"N={n}", float("nan"), ok=False,
                                status=runs[0].get("error", "failed")[-300:]))
            continue
        total = [r["import_s"] + r["first_s"] for r in good]
        points.append(Point(
            label, f"N={n}", float(np.median(total)), len(good), total,
            float(good[0]["tau_inner"]),
            extra={"cells": n, "process_wall_s": float(np.median(
                [r["process_wall_s"] for r in good])),
                "import_s": float(np.median([r["import_s"] for r in good])),
                "first_call_s": float(np.median([r["first_s"] for r in good])),
                "second_call_s": float(np.median([r["second_s"] for r in good])),
                "compile_s": float(np.median([r["first_s"] - r["second_s"]
                                              for r in good]))}))
    return points, raw


def _stepper_points(family: str, cfg: Config) -> list[Point]:
    labels = {"granpde-implicit": "granpde-implicit to steady",
              "euler": "py-pde euler (adaptive)",
              "scipy-bdf": "py-pde scipy BDF (dense FD Jacobian)",
              "scipy-bdf-sparse": "py-pde scipy BDF (jac_sparsity)"}
    points = []
    for solver, sizes in cfg.steppers.items():
        fams = cfg.stepper_families if solver == "granpde-implicit" else cfg.pypde_families
        if family not in fams:
            continue
        for n in sizes:
            r = run_to_steady(family_scene(family, n), solver, cap=cfg.cap)
            ok = r.steady
            status = "steady" if r.steady else r.stop_reason
            points.append(Point(
                labels[solver], f"N={n}", r.seconds, 1, [r.seconds], r.tau_inner, ok=ok,
                status=status, residual=r.residual,
                extra={"cells": n, "t_final_over_ts": r.t_final, "steps": r.steps,
                       "solver_seconds": r.solver_seconds,
                       "compile_seconds": r.compile_seconds, "cap_s": cfg.cap}))
    return points


def _bvp_points(scene_of, cfg: Config, *, warm: bool = True) -> list[Point]:
    points = []
    scene = scene_of(64)
    guess, guess_s = None, 0.0
    if warm:
        try:
            guess_s, _, guess = machine.timed(lambda: solve_couette(scene_of(32)), 1)
        except SteadyStateError:
            guess = None
    for tol in cfg.bvp_tols:
        variants = [("solve_bvp (first guess)", None)]
        if guess is not None:
            variants.append(("solve_bvp (guess: granpde N=32)", guess))
        for label, init in variants:
            runs = [solve_couette_bvp(scene, tol=tol, max_nodes=cfg.bvp_max_nodes,
                                      initial=init)]
            while len(runs) < cfg.repeats and sum(x.seconds for x in runs) < BVP_BUDGET:
                runs.append(solve_couette_bvp(scene, tol=tol, max_nodes=cfg.bvp_max_nodes,
                                              initial=init))
            times = [x.seconds + (guess_s if init is not None else 0.0) for x in runs]
            r, seconds = runs[0], float(np.median(times))
            points.append(Point(label, f"tol={tol:g}", seconds, len(times), times,
                                r.tau_inner if r.success else float("nan"), ok=r.success,
                                status="converged" if r.success else
                                f"status {r.status}: {r.message}",
                                extra={"nodes": r.nodes, "bvp_seconds": r.seconds,
                                       "guess_seconds": guess_s if init is not None else 0.0,
                                       "max_nodes": cfg.bvp_max_nodes,
                                       "tau_at_failure": r.tau_inner}))
    return points


def _has_fourth(scene_of) -> bool:
    """The fourth-order discretisation covers kinetic models without friction."""
    return not scene_of(64).model.has_friction


def _high_points(scene_of, cfg: Config, order: int, sizes=None) -> list[Point]:
    """Warm solves of the discretisation of ``order`` (4 or 6) on its grids and its
    reference grids (fourth order: also with Richardson)."""
    shown, ref = (cfg.fourth_sizes, cfg.fourth_ref_sizes) if order == 4 else (
        cfg.sixth_sizes, cfg.sixth_ref_sizes)
    sizes = sizes or sorted(set(shown) | set(ref))
    solve_couette(scene_of(64), order=order)  # compile
    out = []
    for n in sizes:
        reps = cfg.repeats if n <= 1024 else cfg.big_repeats
        if n not in shown:
            reps = 1
        out.append(_steady_point(scene_of, n, reps, {"order": order}, HIGH[order]))
    if order == 4:
        out += [_richardson_point(scene_of, n, cfg.repeats, order=4) for n in shown
                if 4 * COARSEST <= n <= 512]
    return out


def _reference(by_n: dict, sizes, formal: int) -> dict:
    vals = [by_n[n].tau_inner for n in sizes if n in by_n]
    if len(vals) < 3:
        return {"value": float("nan"), "order": float("nan"), "cells": list(sizes),
                "note": "a reference grid failed", "discretisation_order": formal}
    return {**richardson(vals, sizes, formal=formal), "discretisation_order": formal}


def _errors(points: list[Point], ref: float) -> None:
    for p in points:
        if np.isfinite(p.tau_inner):
            p.error = abs(p.tau_inner - ref) / abs(ref)


def growth(points: list[Point], method: str = "granpde steady (warm)") -> dict:
    """Fitted exponent k of wall time ~ N^k over the warm steady grids of ``method``."""
    pts = sorted((p.extra["cells"], p.seconds) for p in points
                 if p.method == method and p.ok and np.isfinite(p.seconds))
    out = {"cells": [n for n, _ in pts], "seconds": [t for _, t in pts]}
    if len(pts) >= 2:
        n, t = np.log([x for x, _ in pts]), np.log([y for _, y in pts])
        out["exponent"] = float(np.polyfit(n, t, 1)[0])
        low = [(a, b) for a, b in pts if a <= 2048]
        if len(low) >= 2 and len(low) < len(pts):
            out["exponent_to_2048"] = float(np.polyfit(np.log([a for a, _ in low]),
                                                       np.log([b for _, b in low]), 1)[0])
    return out


def sweep_step(family: str, cells: int, repeats: int) -> dict:
    """Time of a warm-started solve after a 5 % change of the wall speed."""
    scene = family_scene(family, cells)
    base_sol = solve_couette(scene)
    nxt = scene.with_(wall_speed=scene.wall_speed * SWEEP_FACTOR)
    try:
        med, times, sol = machine.timed(lambda: solve_couette(nxt, initial=base_sol),
                                        repeats)
    except SteadyStateError as err:
        return {"cells": cells, "ok": False, "status": str(err)}
    return {"cells": cells, "ok": True, "seconds": med, "times": times,
            "iterations": sol.result.iterations, "factor": SWEEP_FACTOR}


GRANPDE = ("granpde steady (warm)", FOURTH, SIXTH)
GRANPDE_R = (*GRANPDE, "granpde steady + Richardson", FOURTH_R)
#: summary keys and method prefixes of the competitors
COMPETITORS = (("pypde", "py-pde"), ("bvp", "solve_bvp (first guess)"),
               ("bvp_seeded", "solve_bvp (guess"), ("implicit", "granpde-implicit"))


def speedups(points: list[Point], primary: tuple[str, ...] = GRANPDE) -> list[dict]:
    """For every point of another method with an error: its time over the cheapest
    ``primary`` point at least as accurate (None where no primary point is)."""
    prim = [p for p in points if p.method in primary and p.ok and np.isfinite(p.error)]
    out = []
    for p in points:
        if p.method.startswith("granpde steady") or not np.isfinite(p.error):
            continue
        match = [q for q in prim if q.error <= p.error]
        best = min(match, key=lambda q: q.seconds) if match else None
        out.append({"method": p.method, "setting": p.setting, "error": p.error,
                    "seconds": p.seconds, "ok": p.ok, "status": p.status,
                    "granpde": f"{best.method} {best.setting}" if best else None,
                    "granpde_seconds": best.seconds if best else None,
                    "speedup": p.seconds / best.seconds if best else None})
    return out


def _best(rows: list[dict], prefix: str, *, steady_only: bool = True) -> dict | None:
    """The competitor of ``prefix`` nearest to granpde (smallest speedup)."""
    cand = [r for r in rows if r["method"].startswith(prefix) and r["speedup"] is not None
            and (r["ok"] or not steady_only)]
    return min(cand, key=lambda r: r["speedup"]) if cand else None


def at_error(points: list[Point], prefix: str, error: float, seconds: float) -> dict | None:
    """The cheapest successful point of the methods ``prefix`` at least as accurate as
    ``error`` (1e-3 relative slack for the same discrete solution), with its time over
    ``seconds``."""
    cand = [p for p in points if p.method.startswith(prefix) and p.ok
            and np.isfinite(p.error) and p.error <= error * (1.0 + 1e-3)]
    if not cand:
        return None
    p = min(cand, key=lambda q: q.seconds)
    return {"method": p.method, "setting": p.setting, "error": p.error, "seconds": p.seconds,
            "ok": True, "speedup": p.seconds / seconds}


def family_report(family: str, cfg: Config, log=print) -> dict:
    """All measurements for one family's base cell."""
    def scene_of(n):
        return family_scene(family, n)

    t0 = time.perf_counter()
    solve_couette(scene_of(64))  # compile
    log(f"[{family}] warm steady solves")
    warm = []
    for n in sorted(set(cfg.sizes) | set(cfg.ref_sizes)):
        reps = cfg.repeats if n <= 1024 else cfg.big_repeats
        if n in cfg.ref_sizes and n not in cfg.sizes:
            reps = 1
        warm.append(_steady_point(scene_of, n, reps))
    by_n = {p.extra.get("cells"): p for p in warm if p.ok}
    second = _reference(by_n, cfg.ref_sizes, 2)
    high, refs = [], {2: second}
    if _has_fourth(scene_of):
        for order, (shown, ref_sizes) in ((4, (cfg.fourth_sizes, cfg.fourth_ref_sizes)),
                                          (6, (cfg.sixth_sizes, cfg.sixth_ref_sizes))):
            if not shown:
                continue
            log(f"[{family}] order {order}")
            pts = _high_points(scene_of, cfg, order)
            by = {p.extra.get("cells"): p for p in pts if p.ok and p.method == HIGH[order]}
            refs[order] = _reference(by, ref_sizes, order)
            high += [p for p in pts if not p.ok or p.method == FOURTH_R
                     or p.extra["cells"] in shown]
    top = max(o for o, r in refs.items() if np.isfinite(r["value"])) if any(
        np.isfinite(r["value"]) for r in refs.values()) else 2
    reference = dict(refs[top])
    reference["checks"] = {f"order_{o}": r for o, r in refs.items() if o != top}
    fourth = [p for p in high if p.method in (FOURTH, FOURTH_R)]
    sixth = [p for p in high if p.method == SIXTH]
    points = [p for p in warm if p.ok and p.extra["cells"] in cfg.sizes] + \
        [p for p in warm if not p.ok] + high
    log(f"[{family}] Richardson from the grid sequence; one grid without sequencing")
    points += [_richardson_point(scene_of, n, cfg.repeats) for n in cfg.sizes
               if 2 * COARSEST <= n <= 1024]
    points += [_steady_point(scene_of, n, cfg.repeats, {"coarsest": None}, ONE_GRID)
               for n in cfg.sizes if n <= 1024]
    log(f"[{family}] cold process")
    cold, cold_raw = _cold_points(family, cfg)
    points += cold
    log(f"[{family}] time steppers (cap {cfg.cap:g} s)")
    points += _stepper_points(family, cfg)
    if family in cfg.bvp_families:
        log(f"[{family}] solve_bvp")
        points += _bvp_points(scene_of, cfg)
    _errors(points, reference["value"])
    bvp_tight = [p for p in points if p.method.startswith("solve_bvp") and p.ok]
    if bvp_tight:
        tight = min(bvp_tight, key=lambda p: float(p.setting.split("=")[1]))
        reference["bvp_check"] = {"setting": f"{tight.method}, {tight.setting}",
                                  "tau_inner": tight.tau_inner,
                                  "relative_difference": tight.error}
    rows = speedups(points)
    rows_r = speedups(points, GRANPDE_R)
    p256 = by_n.get(256)
    p64 = next((p for p in fourth if p.ok and p.method == FOURTH and p.extra["cells"] == 64),
               None)
    p128 = next((p for p in sixth if p.ok and p.extra["cells"] == 128), None)
    summary = {
        "steady_256_seconds": p256.seconds if p256 else None,
        "steady_256_error": p256.error if p256 else None,
        "fourth_64_seconds": p64.seconds if p64 else None,
        "fourth_64_error": p64.error if p64 else None,
        "sixth_128_seconds": p128.seconds if p128 else None,
        "sixth_128_error": p128.error if p128 else None,
    }
    for key, prefix in COMPETITORS:
        steady_only = key != "pypde" or _best(rows, prefix, steady_only=True) is not None
        summary[f"best_{key}"] = _best(rows, prefix, steady_only=steady_only)
        summary[f"best_{key}_vs_richardson"] = _best(rows_r, prefix, steady_only=steady_only)
        for tag, pt in (("256", p256), ("fourth_64", p64), ("sixth_128", p128)):
            if pt is not None and np.isfinite(pt.error):
                summary[f"{key}_at_{tag}"] = at_error(points, prefix, pt.error, pt.seconds)
    cold_256 = [p for p in cold if p.extra.get("cells") == 256 and "empty" not in p.method]
    if cold_256:
        summary["cold_256_seconds"] = cold_256[0].seconds
        summary["compile_seconds"] = cold_256[0].extra["compile_s"]
    return {
        "family": family, "reference": reference, "points": [asdict(p) for p in points],
        "growth": growth(warm), "growth_fourth": growth(fourth, FOURTH),
        "growth_sixth": growth(sixth, SIXTH),
        "sweep_step": sweep_step(family, cfg.sweep_cells, cfg.repeats),
        "cold_runs": cold_raw, "speedups": rows, "speedups_with_richardson": rows_r,
        "summary": summary,
        "seconds": time.perf_counter() - t0,
    }


def exact_report(name: str, cfg: Config, log=print) -> dict:
    """granpde steady (+ Richardson) and solve_bvp against an exact solution."""
    t0 = time.perf_counter()
    ex = exact.EXACT[name]()
    log(f"[exact {name}] {ex.description}")
    solve_couette(ex.scene(64))  # compile
    warm = [_steady_point(ex.scene, n, cfg.repeats if n <= 1024 else cfg.big_repeats)
            for n in cfg.exact_sizes]
    points = list(warm) + [_richardson_point(ex.scene, n, cfg.repeats)
                           for n in cfg.exact_sizes if 2 * COARSEST <= n <= 1024]
    if _has_fourth(ex.scene):
        points += _high_points(ex.scene, cfg, 4, cfg.fourth_sizes)
        if cfg.sixth_sizes:
            points += _high_points(ex.scene, cfg, 6, cfg.sixth_sizes)
    points += _bvp_points(ex.scene, cfg)
    _errors(points, ex.tau_inner)
    profile = []
    for n in cfg.exact_sizes[:3]:
        try:
            sol = solve_couette(ex.scene(n))
        except SteadyStateError:
            continue
        pr = ex.profiles(sol.r)
        v = ex.scene(8).speed_scale
        t_err = np.abs(np.sqrt(sol.temperature / pr["temperature"]) - 1.0)
        profile.append({"cells": n,
                        "u_error": float(np.max(np.abs(sol.u_theta - pr["u_theta"])) / v),
                        "sqrtT_error": float(np.max(t_err)) if np.all(np.isfinite(t_err))
                        else None})
    return {"name": name, "description": ex.description, "tau_exact": ex.tau_inner,
            "floor": ex.floor, "points": [asdict(p) for p in points],
            "profile_errors": profile, "speedups": speedups(points),
            "seconds": time.perf_counter() - t0}


def run_report(quick: bool = True, log=print, cfg: Config | None = None) -> dict:
    """Measure everything of ``cfg`` (default :func:`config` ``(quick)``); returns the
    JSON-able report."""
    cfg = cfg or config(quick)
    start = time.perf_counter()
    out = {"config": asdict(cfg), "machine": machine.info(), "families": {}, "exact": {}}
    for fam in cfg.families:
        out["families"][fam] = family_report(fam, cfg, log)
    for name in cfg.exact:
        out["exact"][name] = exact_report(name, cfg, log)
    out["seconds"] = time.perf_counter() - start
    return out


# output ----------------------------------------------------------------------------------
_MARKERS = {
    "granpde steady (warm)": ("o", "C0"),
    "granpde steady + Richardson": ("P", "C9"),
    FOURTH: ("p", "k"),
    FOURTH_R: ("8", "k"),
    SIXTH: ("H", "C3"),
    ONE_GRID: ("h", "C8"),
    "granpde steady (cold process)": ("s", "C1"),
    "granpde steady (cold process, empty numba cache)": ("X", "C1"),
    "granpde-implicit to steady": ("D", "C2"),
    "py-pde euler (adaptive)": ("v", "C3"),
    "py-pde scipy BDF (dense FD Jacobian)": ("^", "C4"),
    "py-pde scipy BDF (jac_sparsity)": ("<", "C5"),
    "solve_bvp (first guess)": (">", "C6"),
    "solve_bvp (guess: granpde N=32)": ("*", "C7"),
}


def _num(x) -> float:
    return float("nan") if x is None else float(x)


def plot(report: dict, path) -> None:
    """Log-log wall time against error, one panel per family and exact case (``report``
    as returned by :func:`run_report` or loaded from workprecision.json).

    Filled markers: converged; hollow: stopped by the time cap (error at the cap);
    failed runs (no error) are counted in each panel's corner. One legend for all.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    panels = [(f"{k} (vs Richardson reference)", v) for k, v in report["families"].items()]
    panels += [(f"exact: {k}", v) for k, v in report["exact"].items()]
    ncol = 3
    nrow = max(1, math.ceil(len(panels) / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(5.2 * ncol, 4.0 * nrow + 1.3),
                             squeeze=False, layout="constrained")
    used: dict[str, None] = {}
    for ax, (title, data) in zip(axes.flat, panels, strict=False):
        by_method: dict[str, list] = {}
        failed: dict[str, int] = {}
        for p in data["points"]:
            used[p["method"]] = None
            p = {**p, "error": _num(p["error"]), "seconds": _num(p["seconds"])}
            if np.isfinite(p["error"]) and p["error"] > 0 and np.isfinite(p["seconds"]):
                by_method.setdefault(p["method"], []).append(p)
            else:
                failed[p["method"]] = failed.get(p["method"], 0) + 1
        for method, pts in by_method.items():
            marker, color = _MARKERS.get(method, ("o", "k"))
            pts = sorted(pts, key=lambda q: q["error"])
            ok = [q for q in pts if q["ok"]]
            bad = [q for q in pts if not q["ok"]]
            if ok:
                ax.loglog([q["error"] for q in ok], [q["seconds"] for q in ok], marker=marker,
                          color=color, ls="-" if method in GRANPDE else "none")
            if bad:
                ax.loglog([q["error"] for q in bad], [q["seconds"] for q in bad],
                          marker=marker, color=color, ls="none", mfc="none")
        if failed:
            ax.text(0.02, 0.02, "failed (no result): " + "; ".join(
                f"{m} x{c}" for m, c in failed.items()), transform=ax.transAxes, fontsize=6,
                va="bottom", wrap=True)
        ax.set_xlabel(r"relative error of inner-wall stress $|\tau_i-\tau_{ref}|/\tau_{ref}$"
                      " [-]")
        ax.set_ylabel("wall time [s]")
        ax.set_title(title)
        ax.grid(True, which="major", alpha=0.3)
    for ax in list(axes.flat)[len(panels):]:
        ax.set_visible(False)
    handles = [Line2D([], [], marker=_MARKERS.get(m, ("o", "k"))[0],
                      color=_MARKERS.get(m, ("o", "k"))[1], ls="none", label=m)
               for m in _MARKERS if m in used]
    handles.append(Line2D([], [], marker="o", color="k", mfc="none", ls="none",
                          label="hollow: not steady at the time cap"))
    fig.legend(handles=handles, loc="outside lower center", ncol=4, fontsize=8)
    fig.suptitle("granpde work-precision: median wall time against error")
    _output.save_figure(fig, path, dpi=110)
    plt.close(fig)


def _fmt(x, spec=".3g") -> str:
    if x is None or (isinstance(x, float) and not np.isfinite(x)):
        return "-"
    return format(x, spec)


def markdown(report: dict) -> str:
    """The Markdown tables of a report."""
    m = report["machine"]
    cfg = report["config"]
    lines = [
        "# granpde work-precision report", "",
        f"Machine: {machine.describe(m)}.", "",
        f"Mode: {'quick' if cfg['quick'] else 'full'}; total time "
        f"{report.get('seconds', float('nan')):.0f} s. Times are medians of "
        f"{cfg['repeats']} end-to-end calls (grids > 1024 cells: {cfg['big_repeats']}); "
        "cold-process and time-stepper runs: the stated count. Ratios below are measured "
        "in the same run. Error: relative error of the inner-wall shear stress.", "",
    ]
    lines += ["## Summary", "",
              "| family | steady N=256 warm [s] | error N=256 | 4th order N=64 [s] | "
              "error 4th N=64 | 6th order N=128 [s] | error 6th N=128 | "
              "cold process N=256 [s] | first-call compile [s] | "
              "warm sweep step N=256 [s] | cost exponent k (t ~ N^k, 64..max) | "
              "k, 4th order | k, 6th order |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for fam, data in report["families"].items():
        s = data["summary"]
        g = data["growth"]
        sw = data["sweep_step"]
        k = _fmt(g.get("exponent"), ".2f")
        if "exponent_to_2048" in g:
            k += f" (64..2048: {g['exponent_to_2048']:.2f})"
        k4 = _fmt(data.get("growth_fourth", {}).get("exponent"), ".2f")
        k6 = _fmt(data.get("growth_sixth", {}).get("exponent"), ".2f")
        lines.append(
            f"| {fam} | {_fmt(s.get('steady_256_seconds'), '.4f')} | "
            f"{_fmt(s.get('steady_256_error'), '.1e')} | "
            f"{_fmt(s.get('fourth_64_seconds'), '.4f')} | "
            f"{_fmt(s.get('fourth_64_error'), '.1e')} | "
            f"{_fmt(s.get('sixth_128_seconds'), '.4f')} | "
            f"{_fmt(s.get('sixth_128_error'), '.1e')} | {_fmt(s.get('cold_256_seconds'))} | "
            f"{_fmt(s.get('compile_seconds'))} | "
            f"{_fmt(sw.get('seconds'), '.4f') if sw.get('ok') else 'failed'} | {k} | {k4} | "
            f"{k6} |")

    def sp(row):
        if not row:
            return "not reached"
        return (f"**{row['speedup']:.3g}** ({row['method']} {row['setting']}: "
                f"{row['seconds']:.3g} s, err {row['error']:.1e}"
                f"{'' if row['ok'] else ', at cap'})")

    lines += ["", "Speed at equal error, as competitor time / granpde time (> 1: granpde "
              "faster). *At N=256* (*4th order N=64*, *6th order N=128*): the cheapest "
              "competitor point at least as accurate as granpde's 256-cell second-order "
              "(64-cell fourth-order, 128-cell sixth-order) solve, over that solve's time. "
              "*Nearest*: over all competitor points, the smallest ratio to the cheapest "
              "granpde steady point (second, fourth or sixth order) at least "
              "as accurate (py-pde: steady runs, else the best capped run); *with "
              "Richardson*: the extrapolation of one grid-sequenced second-order solve (from "
              "its last two or three grids, `CouetteSolution.extrapolated`) counts as a "
              "granpde point too. solve_bvp from the first guess is the baseline a user "
              "would reach for; seeded by granpde's 32-cell solve (its time included) it is "
              "a hybrid that contains a granpde solve.", "",
              "| family | competitor | at N=256 | 4th order N=64 | 6th order N=128 | nearest | "
              "nearest, with Richardson |",
              "|---|---|---|---|---|---|---|"]
    labels = {"pypde": "best py-pde stock solver", "bvp": "solve_bvp (first guess)",
              "bvp_seeded": "solve_bvp seeded by granpde N=32",
              "implicit": "granpde-implicit (time stepper)"}
    for fam, data in report["families"].items():
        s = data["summary"]
        for key, _ in COMPETITORS:
            fourth = sp(s.get(f"{key}_at_fourth_64")) if s.get("fourth_64_seconds") else "-"
            sixth = sp(s.get(f"{key}_at_sixth_128")) if s.get("sixth_128_seconds") else "-"
            lines.append(f"| {fam} | {labels[key]} | {sp(s.get(f'{key}_at_256'))} | "
                         f"{fourth} | {sixth} | {sp(s.get(f'best_{key}'))} | "
                         f"{sp(s.get(f'best_{key}_vs_richardson'))} |")
    lines.append("")
    for fam, data in report["families"].items():
        ref = data["reference"]
        lines += [f"## {fam}", "", _reference_line(ref)]
        for name, check in ref.get("checks", {}).items():
            lines.append(f"Check, order {name.split('_')[1]}: " + _reference_line(check) + (
                f" Its relative difference to the reference: "
                f"{_fmt(abs(check['value'] / ref['value'] - 1), '.1e')}."))
        if "bvp_check" in ref:
            b = ref["bvp_check"]
            lines.append(f"Cross-check: {b['setting']} gives {b['tau_inner']:.10g} Pa "
                         f"(relative difference {b['relative_difference']:.1e}).")
        lines += ["", *_points_table(data["points"]), ""]
        for label, g in (("", data["growth"]), (", 4th order", data.get("growth_fourth")),
                         (", 6th order", data.get("growth_sixth"))):
            if g and g["cells"]:
                lines.append(f"Cost growth (warm steady{label}): " + ", ".join(
                    f"N={n}: {t:.4g} s" for n, t in zip(g["cells"], g["seconds"], strict=True))
                    + f"; fitted exponent {_fmt(g.get('exponent'), '.2f')}.")
        sw = data["sweep_step"]
        if sw.get("ok"):
            lines.append(f"Warm sweep step (N={sw['cells']}, wall speed x{sw['factor']}): "
                         f"{sw['seconds']:.4g} s median, {sw['iterations']} iterations.")
        lines.append("")
    for name, data in report["exact"].items():
        lines += [f"## Exact: {name}", "", f"{data['description']}; exact tau_i = "
                  f"{data['tau_exact']:.10g} Pa; the exact solution's own floor "
                  f"~{data['floor']:.1e}.", "", *_points_table(data["points"]), ""]
        if data["profile_errors"]:
            lines.append("Profile errors (granpde steady): " + "; ".join(
                f"N={p['cells']}: max|u-u_ex|/V {p['u_error']:.1e}" + (
                    f", max|sqrt(T/T_ex)-1| {p['sqrtT_error']:.1e}"
                    if p["sqrtT_error"] is not None else "")
                for p in data["profile_errors"]))
            lines.append("")
    return "\n".join(lines) + "\n"


def _reference_line(ref: dict) -> str:
    return (f"Reference tau_i = {_fmt(ref.get('value'), '.10g')} Pa (Richardson of "
            f"order-{ref.get('discretisation_order', 2)} solves on N = {ref.get('cells')}, "
            f"observed order {_fmt(ref.get('order'), '.3f')}, uncertainty "
            f"{_fmt(ref.get('uncertainty'), '.2g')} Pa).")


def _points_table(points: list[dict]) -> list[str]:
    rows = ["| method | setting | wall time [s] | n | rel. error | status | residual | notes |",
            "|---|---|---|---|---|---|---|---|"]
    for p in points:
        ex = p.get("extra", {})
        notes = []
        for key, fmt in (("iterations", "d"), ("steps", "d"), ("t_final_over_ts", ".3g"),
                         ("nodes", "d"), ("compile_s", ".3g"), ("compile_seconds", ".3g"),
                         ("process_wall_s", ".3g"), ("guess_seconds", ".3g")):
            if key in ex and ex[key] is not None and not (
                    isinstance(ex[key], float) and not np.isfinite(ex[key])):
                notes.append(f"{key}={format(ex[key], fmt)}")
        status = str(p["status"]).replace("|", "/").replace("\n", " ")
        if len(status) > 160:
            status = status[:157] + "..."
        rows.append(f"| {p['method']} | {p['setting']} | {_fmt(p['seconds'], '.4g')} | "
                    f"{p['repeats']} | {_fmt(p['error'], '.2e')} | {status} | "
                    f"{_fmt(p['residual'], '.1e')} | {', '.join(notes)} |")
    return rows


def _jsonable(obj):
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def write(report: dict, out_dir) -> dict[str, Path]:
    """Write workprecision.png, .json and .md into ``out_dir``."""
    out = _output.prepare_folder(out_dir)
    paths = {"png": out / "workprecision.png", "json": out / "workprecision.json",
             "md": out / "workprecision.md"}
    plot(report, paths["png"])
    _output.write_json(paths["json"], _jsonable(report), indent=1)
    _output.write_text(paths["md"], markdown(report))
    return paths
