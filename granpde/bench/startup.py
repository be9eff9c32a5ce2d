"""What compiling once buys: start-up, first solve, and new numbers in a running process.

* :func:`fresh_processes`: ``granpde solve`` of a 256-cell scene in fresh processes
  (numba's cache warm) against ``python -c "import pde"``, alternated in one run;
* :func:`first_and_warm`: in a fresh process, the first solve's reported seconds against
  the warm solves' median;
* in the same process, first solves with other model numbers, closures, walls and
  confinement against their own warm repeats, with numba's compilation count;
* :func:`compare_runs`: ``granpde compare`` twice in a row (the second is what a user
  waits for after the first).

:func:`report` runs them and :func:`markdown` makes the table.
"""

from __future__ import annotations

import json
import statistics
import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path

SCENE = """\
[scene]
kind = "couette"
[geometry]
r_inner = 0.05
r_outer = 0.07
[drive]
wall_speed = 1.0
[material]
diameter = 1e-3
density = 2500.0
[confinement]
fill = 0.6
[model]
family = "divergence"
[numerics]
cells = 256
"""


def _wall(argv: list[str], cwd: str) -> float:
    start = time.perf_counter()
    subprocess.run(argv, cwd=cwd, check=True, capture_output=True, timeout=600)
    return time.perf_counter() - start


def fresh_processes(repeats: int = 5) -> dict:
    """Wall time of ``granpde solve`` (256 cells) and of ``import pde``, medians of
    ``repeats`` alternated runs after one warm-up of each."""
    with tempfile.TemporaryDirectory() as tmp:
        scene = Path(tmp) / "scene.toml"
        scene.write_text(SCENE)
        solve = [sys.executable, "-m", "granpde.cli", "solve", str(scene)]
        pde = [sys.executable, "-c", "import pde"]
        _wall(solve, tmp), _wall(pde, tmp)
        times = {"solve": [], "import_pde": []}
        for _ in range(repeats):
            times["solve"].append(_wall(solve, tmp))
            times["import_pde"].append(_wall(pde, tmp))
    out = {k: statistics.median(v) for k, v in times.items()}
    out["ratio"] = out["solve"] / out["import_pde"]
    out["runs"] = times
    return out


_CHILD = """
import json, time, statistics
from granpde import models
from granpde.analysis.couette import solve_couette
from granpde.compile import counting_compilations
from granpde.scenes.couette import Couette, Wall

scene = Couette(models.divergence(), r_inner=0.05, r_outer=0.07, wall_speed=1.0,
                diameter=1e-3, density=2500.0, fill=0.6, cells=256)
def timed(s):  # a solve and its results read, as granpde solve does
    start = time.perf_counter()
    solve_couette(s).to_dict()
    return time.perf_counter() - start

first_solution = solve_couette(scene)
first = first_solution.result.seconds
first_solution.to_dict()  # the result kernels load with the process's first solve
warm = statistics.median(solve_couette(scene).result.seconds for _ in range(7))
wall = statistics.median(timed(scene) for _ in range(7))
variants = {
    "beta 2.0": scene.with_(model=models.divergence(beta=2.0)),
    "restitution 0.8": scene.with_(model=models.divergence(restitution=0.8)),
    "nu_max 0.64, Lun-Savage g0": scene.with_(model=models.divergence(
        nu_max=0.64, radial="lun_savage")),
    "Johnson-Jackson inner wall": scene.with_(inner=Wall("johnson_jackson",
                                                         "johnson_jackson")),
    "pressure confinement": scene.with_(fill=None, pressure=5000.0),
}
again, ratios = {}, {}
with counting_compilations() as counter:
    for name, other in variants.items():
        again[name] = timed(other)
        ratios[name] = again[name] / statistics.median(timed(other) for _ in range(5))
print("RESULT " + json.dumps({"first": first, "warm": warm, "warm_wall": wall,
                              "new": again, "new_over_own_warm": ratios,
                              "compiled": counter.count}))
"""


def first_and_warm() -> dict:
    """The first solve of a fresh process against warm ones, and re-solves with new
    numbers and structures (wall time of the call and of reading its results with
    ``to_dict``, and numba's compilation count)."""
    out = subprocess.run([sys.executable, "-c", textwrap.dedent(_CHILD)], check=True,
                         capture_output=True, text=True, timeout=600)
    line = next(row for row in out.stdout.splitlines() if row.startswith("RESULT "))
    data = json.loads(line[len("RESULT "):])
    data["first_over_warm"] = data["first"] / data["warm"]
    data["worst_new_over_warm"] = max(data["new_over_own_warm"].values())
    return data


def compare_runs() -> dict:
    """Wall time of two ``granpde compare`` runs in a row (fresh processes)."""
    with tempfile.TemporaryDirectory() as tmp:
        argv = [sys.executable, "-m", "granpde.cli", "compare", "--no-progress", "--out",
                str(Path(tmp) / "out")]
        return {"first": _wall(argv, tmp), "second": _wall(argv, tmp)}


def report(quick: bool = True, log=print) -> dict:
    log("[startup] fresh processes")
    out = {"fresh": fresh_processes(3 if quick else 7)}
    log("[startup] first solve, new numbers")
    out["process"] = first_and_warm()
    if not quick:
        log("[startup] granpde compare, twice")
        out["compare"] = compare_runs()
    return out


def markdown(rep: dict) -> str:
    f, p = rep["fresh"], rep["process"]
    lines = [
        "# Compile once: start-up and new numbers", "",
        "| measure | value |", "|---|---|",
        f"| `granpde solve` 256 cells, fresh process (median wall) | {f['solve']:.2f} s |",
        f"| `python -c \"import pde\"` (median wall, alternated) | {f['import_pde']:.2f} s |",
        f"| ratio | {f['ratio']:.2f} |",
        f"| first solve in a process (reported seconds) | {p['first'] * 1e3:.1f} ms |",
        f"| warm solve (median reported seconds) | {p['warm'] * 1e3:.1f} ms |",
        f"| first / warm | {p['first_over_warm']:.2f} |",
        f"| warm solve (median wall of the call) | {p['warm_wall'] * 1e3:.1f} ms |",
        *(f"| first solve with {name} (wall; / its own warm solves) | {t * 1e3:.1f} ms "
          f"({p['new_over_own_warm'][name]:.2f}) |" for name, t in p["new"].items()),
        f"| worst first solve of a new variant / its warm solves | "
        f"{p['worst_new_over_warm']:.2f} |",
        f"| numba compilations during the re-solves | {p['compiled']} |",
    ]
    if "compare" in rep:
        c = rep["compare"]
        lines += [f"| `granpde compare`, first run | {c['first']:.0f} s |",
                  f"| `granpde compare`, second run | {c['second']:.0f} s |"]
    return "\n".join(lines) + "\n"
