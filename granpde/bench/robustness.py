"""Robustness over the valid input space: a fixed-seed sample of valid Couette scene files
(:mod:`.valid_scenes`) through the CLI's own code path, every outcome classified.

Each scene file is written as TOML, read back by :func:`granpde.io.load_scene`, solved by
:func:`granpde.analysis.solve_couette` with the file's solver options and checked by
:func:`granpde.analysis.verify.verify_couette`, as ``granpde solve`` does. Outcomes:

* ``solved``: exit 0, the result passed its checks and an independent one (below);
* ``refused``: exit 3, with the failure's class (``SteadyStateError.reason``, or
  ``failed_check`` for a result that failed its own checks);
* ``wrong``: exit 0 but the independent check fails (a wrong answer);
* ``bad_input``: exit 2 on a valid file (a defect: the file passed the schema);
* ``traceback``: any other exception (a defect).

The independent check of a kinetic solution is the global energy balance of
:mod:`.conservation` (power of the walls against every loss, from the face fluxes and the
closures, not from the solver's residual), closed within :data:`ENERGY_RTOL` of the wall
power at order 2 (where the discrete balance is exact up to the residual) and within
:data:`ENERGY_RTOL_HIGH` at orders 4 and 6 (which conserve the continuum balance only to
their truncation error); the mu(I) state is exact and its own checks are the check.
"""

from __future__ import annotations

import tempfile
import time
import traceback
from collections import Counter
from pathlib import Path

import numpy as np

from .. import io
from . import valid_scenes

#: relative closure of the energy balance of an order-2 solution, on top of what the
#: residual explains
ENERGY_RTOL = 1e-6
#: ... and of an order-4 or -6 solution (truncation error of the balance)
ENERGY_RTOL_HIGH = 1e-2
#: sample size and seed of the benchmark
SAMPLE, SEED = 400, 2024
#: rows of the table: the regions of the issue first, then the rest
REGIONS = ("pressure-confined divergence", "restitution 0.3-0.5", "gap 60-200 d",
           "gap 25-60 d", "wall speed < 1 cm/s", "order 4 and 6", "fill >= 0.58")


def independent_check(sol) -> tuple[bool, str]:
    """Whether a solution passes the check that does not use the solver's residual: the
    global energy balance (:func:`energy_closure`)."""
    if sol.temperature is None:
        return True, "mu(I): exact state"
    from . import conservation

    phys = conservation.physical(sol)
    if not all(phys.values()):
        return False, "unphysical: " + ", ".join(k for k, v in phys.items() if not v)
    error, bound = energy_closure(sol)
    limit = (ENERGY_RTOL if sol.order == 2 else ENERGY_RTOL_HIGH) + 10.0 * bound
    return error <= limit, f"energy balance {error:.2e} (limit {limit:.2e})"


def energy_closure(sol) -> tuple[float, float]:
    """The global energy balance of :mod:`.conservation` (relative mismatch, and what the
    residual explains); without conduction no heat crosses the walls, so their thermal
    terms drop out and the slip work is lost."""
    from . import conservation

    energy = conservation.energy_balances(sol)["energy"]
    bound = energy.residual_bound if np.isfinite(energy.residual_bound) else 0.0
    if sol.scene.conduction:
        return energy.relative_error, bound
    t = energy.terms
    lost = 0.0 if sol.scene.model.options.get("frictional_heating") else t["friction_work"]
    losses = t["dissipation"] + lost + t["slip_work"]
    return abs(t["wall_power"] - losses) / energy.scale, bound


def run_file(data: dict, folder: Path) -> dict:
    """One scene file through the CLI's code path (:func:`granpde._commands.solve_checked`):
    the outcome, its class and detail."""
    from .._commands import SolverFailure, solve_checked

    path = folder / "scene.toml"
    path.write_text(io.dump_toml(data))
    start = time.perf_counter()
    out = {"regions": valid_scenes.regions(data)}
    try:
        _, scene, options = io.load_scene(path)
        sol = solve_checked(scene, options)
        ok, detail = independent_check(sol)
        out.update(outcome="solved" if ok else "wrong", reason="" if ok else "wrong",
                   detail=detail, residual=float(sol.to_dict()["residual"]),
                   stalled=bool(getattr(sol.result, "stalled", False)) if hasattr(
                       sol, "result") else False)
    except SolverFailure as err:
        out.update(outcome="refused", reason=err.reason, detail=" ".join(str(err).split())[:400])
    except ValueError as err:
        out.update(outcome="bad_input", reason="bad_input", detail=str(err)[:300])
    except Exception as err:
        out.update(outcome="traceback", reason=type(err).__name__,
                   detail=traceback.format_exc()[-600:])
    out["seconds"] = time.perf_counter() - start
    return out


def run(n: int = SAMPLE, seed: int = SEED, *, log=print, only=None) -> dict:
    """The sample through :func:`run_file`; ``only``: the indices to run (a subset)."""
    from . import machine

    files = valid_scenes.sample(n, seed)
    host = machine.info()
    rows = []
    start = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="granpde-robustness-") as tmp:
        for i, data in enumerate(files):
            if only is not None and i not in only:
                continue
            row = {"index": i, **run_file(data, Path(tmp))}
            rows.append(row)
            if row["outcome"] != "solved":
                log(f"[robustness] {i}: {row['outcome']} {row['reason']} "
                    f"({row['seconds']:.1f} s) {row['detail'][:160]}")
    return {"n": n, "seed": seed, "machine": host, "rows": rows,
            "seconds": time.perf_counter() - start,
            "files": {r["index"]: files[r["index"]] for r in rows if r["outcome"] != "solved"}}


def _machine(report: dict) -> str:
    from .machine import describe

    return describe(report["machine"]) if "machine" in report else "an unrecorded machine"


def table(rows: list[dict]) -> list[dict]:
    """Per region: scenes, solved, failure rate and the classes of the failures."""
    names = list(REGIONS) + sorted({g for r in rows for g in r["regions"]} - set(REGIONS))
    out = [_region("all", rows)]
    for name in names:
        out.append(_region(name, [r for r in rows if name in r["regions"]]))
    return out


def _region(name: str, rows: list[dict]) -> dict:
    solved = sum(r["outcome"] == "solved" for r in rows)
    classes = Counter(f"{r['outcome']}:{r['reason']}" for r in rows if r["outcome"] != "solved")
    return {"region": name, "scenes": len(rows), "solved": solved,
            "failure_rate": 1.0 - solved / len(rows) if rows else float("nan"),
            "classes": dict(classes.most_common())}


def markdown(report: dict) -> str:
    """The per-region table and the list of unsolved scenes."""
    rows = report["rows"]
    lines = ["# Robustness over the valid input space", "",
             f"{len(rows)} valid scene files (seed {report['seed']}, "
             f"granpde.bench.valid_scenes) through the CLI's code path in "
             f"{report['seconds']:.0f} s on {_machine(report)}.", "",
             "| region | scenes | solved | failure rate | failures by class |",
             "|---|---|---|---|---|"]
    for r in table(rows):
        classes = ", ".join(f"{k} {v}" for k, v in r["classes"].items()) or "-"
        lines.append(f"| {r['region']} | {r['scenes']} | {r['solved']} | "
                     f"{100 * r['failure_rate']:.0f} % | {classes} |")
    lines += ["", "## Scenes not solved", ""]
    for r in rows:
        if r["outcome"] != "solved":
            lines.append(f"- {r['index']}: {r['outcome']} {r['reason']}: "
                         f"{r['detail'][:200].replace('|', '/')}")
    return "\n".join(lines) + "\n"


def before_after(before: dict, after: dict, labels: tuple[str, str] = ("before", "after")) -> str:
    """Failure rates per region of two runs of the same scenes side by side (Markdown)."""
    shared = {r["index"] for r in before["rows"]} & {r["index"] for r in after["rows"]}
    tables = [{t["region"]: t for t in table([r for r in rep["rows"] if r["index"] in shared])}
              for rep in (before, after)]
    lines = [f"| region | scenes | solved {labels[0]} | solved {labels[1]} | "
             f"failure rate {labels[0]} | failure rate {labels[1]} |", "|---|---|---|---|---|---|"]
    for name, b in tables[0].items():
        a = tables[1].get(name)
        if a is None or not b["scenes"]:
            continue
        lines.append(f"| {name} | {b['scenes']} | {b['solved']} | {a['solved']} | "
                     f"{100 * b['failure_rate']:.0f} % | {100 * a['failure_rate']:.0f} % |")
    return "\n".join(lines) + "\n"

