"""The cost model: what each step of a planned solve costs on this machine, as data.

A planned solve is made of steps whose wall times (after compilation) are measured by
:func:`measure` on the base cell of :mod:`granpde.bench.cases` (ktgf, and ktgf_friction
for the frictional second order) and stored in ``cost_model.json`` beside this module:

* ``sequence``: a second-order solve grid-sequenced from 16 cells up to N
  (``sequence_friction``: the same with frictional stress, whose coarsest grid runs a
  continuation in the regularisation);
* ``high_4``, ``high_6``: ``solve_couette(order=p)`` on N cells, its second-order base on
  N/2 included;
* ``partner_4``, ``partner_6``: order p on N cells by Newton from the second-order
  solution there (the coarser grid of an error estimate);
* ``refine_2``, ``refine_4``, ``refine_6``: order p on N cells by Newton from the order-p
  solution on N/2 (a refinement);
* ``proof``: the full model's residual and one Newton step at a solution on N cells
  (order 6, the most expensive Jacobian);
* ``cylinder``: an (r, z) solve on N x N/2 cells (the base (r, z) cell with gravity,
  10 mm deep in a 20 mm gap: square cells), grid-sequenced, and its error estimate
  (:func:`granpde.planner.twod.estimate`), keyed by the number of cells N^2/2.

Only the *ratios* between candidates decide a plan (a harder scene makes every step
slower alike), so one cell stands for all. Between measured grids the times are
interpolated in log-log, and made non-decreasing in the cells. ``GRANPDE_COST_MODEL``
names another file (one written by ``granpde bench --planner``, which measures this
machine afresh).
"""

from __future__ import annotations

import json
import math
import os
import time
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import numpy as np

#: the packaged model
PATH = Path(__file__).with_name("cost_model.json")
#: the environment variable naming another model file
ENV = "GRANPDE_COST_MODEL"
#: grids of the measurement
GRIDS = (16, 32, 64, 128, 256, 512, 1024, 2048, 4096, 8192)
#: the high orders' measurement stops here (their limit)
HIGH_GRIDS = tuple(n for n in GRIDS if n <= 1024)
STEPS = ("sequence", "sequence_friction", "high_4", "high_6", "partner_4", "partner_6",
         "refine_2", "refine_4", "refine_6", "proof", "cylinder")
#: radial cells of the (r, z) measurement (its limit)
CYLINDER_GRIDS = tuple(n for n in GRIDS if n <= 128)


@dataclass(frozen=True)
class CostModel:
    """Wall times [s] of the steps of a planned solve by grid (see the module docstring)."""

    seconds: dict[str, dict[int, float]]
    machine: str = ""

    def __post_init__(self):
        object.__setattr__(self, "_memo", {})

    def step(self, name: str, cells: int) -> float:
        """The time of one step on ``cells`` cells (log-log interpolation, the slope of the
        last two grids beyond the measured ones)."""
        key = (name, cells)
        if key not in self._memo:
            self._memo[key] = self._interpolated(name, cells)
        return self._memo[key]

    def _interpolated(self, name: str, cells: int) -> float:
        table = self.seconds[name]
        grids = np.array(sorted(table), dtype=float)
        # a step on more cells never costs less: a measurement below a coarser grid's is
        # noise, raised to it
        times = np.maximum.accumulate([table[int(n)] for n in grids])
        x = math.log(cells)
        lx, ly = np.log(grids), np.log(times)
        if x <= lx[0] or x >= lx[-1]:
            i = (0, 1) if x <= lx[0] else (-2, -1)
            slope = (ly[i[1]] - ly[i[0]]) / (lx[i[1]] - lx[i[0]])
            j = i[0] if x <= lx[0] else i[1]
            return float(math.exp(ly[j] + slope * (x - lx[j])))
        return float(math.exp(np.interp(x, lx, ly)))

    def first(self, order: int, cells: int, friction: bool) -> float:
        """A first rung: order ``order`` on ``cells`` cells and its estimate's coarser
        grid."""
        if order == 2:
            return self.step("sequence_friction" if friction else "sequence", cells)
        return self.step(f"high_{order}", cells) + self.step(f"partner_{order}", cells // 2)

    def refinement(self, order: int, cells: int) -> float:
        return self.step(f"refine_{order}", cells)

    def proof(self, cells: int) -> float:
        return self.step("proof", cells)

    def cylinder(self, cells_r: int, cells_z: int) -> float:
        """An (r, z) solve on ``cells_r`` x ``cells_z`` cells and its estimate."""
        return self.step("cylinder", cells_r * cells_z)

    def as_dict(self) -> dict:
        return {"machine": self.machine,
                "seconds": {k: {str(n): t for n, t in v.items()}
                            for k, v in self.seconds.items()}}

    @classmethod
    def from_dict(cls, data: dict) -> CostModel:
        try:
            seconds = {k: {int(n): float(t) for n, t in data["seconds"][k].items()}
                       for k in STEPS}
        except (KeyError, TypeError, ValueError) as err:
            msg = f"a cost model needs the steps {', '.join(STEPS)} by grid: {err}"
            raise ValueError(msg) from None
        if any(not (t > 0 and math.isfinite(t)) for v in seconds.values()
               for t in v.values()) or any(len(v) < 2 for v in seconds.values()):
            msg = "a cost model's times must be finite, > 0, on at least two grids a step"
            raise ValueError(msg)
        return cls(seconds, str(data.get("machine", "")))


@cache
def _read(path: str) -> CostModel:
    try:
        return CostModel.from_dict(json.loads(Path(path).read_text(encoding="utf-8")))
    except (OSError, json.JSONDecodeError) as err:
        msg = f"cannot read the cost model {path!r}: {err}"
        raise ValueError(msg) from None


def load() -> CostModel:
    """The cost model of ``GRANPDE_COST_MODEL``, else the packaged one."""
    return _read(os.environ.get(ENV) or str(PATH))


def measure(repeats: int = 5, grids=GRIDS, log=None) -> CostModel:
    """Measure every step on this machine: the fastest of ``repeats`` runs after a warm-up
    (a step slower than a second is run once). The fastest, not the median: the model
    ranks steps by what they cost, and on a shared machine the other runs carry the
    interference of other work."""
    from .. import models
    from ..bench import cases, machine
    from .ladder import partner, refined, rung
    from .proof import prove

    kinetic = cases.base()
    friction = cases.base(models.ktgf_friction())
    seconds: dict[str, dict[int, float]] = {k: {} for k in STEPS}

    def timed(name, cells, func):
        func()  # warm-up: compilation, caches
        times = []
        for _ in range(repeats):
            start = time.perf_counter()
            func()
            times.append(time.perf_counter() - start)
            if times[-1] > 1.0:
                break
        seconds[name][cells] = float(np.min(times))
        if log:
            log(f"[cost model] {name} on {cells} cells: {seconds[name][cells] * 1e3:.2f} ms")

    for n in grids:
        timed("sequence", n, lambda n=n: rung(kinetic.with_(cells=n), 2))
        timed("sequence_friction", n, lambda n=n: rung(friction.with_(cells=n), 2))
        if n in HIGH_GRIDS and n >= 32:
            half = rung(kinetic.with_(cells=n // 2), 2, estimate=False)[0]
            for p in (4, 6):
                sol = rung(kinetic.with_(cells=n), p, estimate=False)[0]
                timed(f"high_{p}", n, lambda n=n, p=p: rung(kinetic.with_(cells=n), p,
                                                            estimate=False))
                timed(f"partner_{p}", n // 2, lambda b=half, p=p: partner(b, p))
                if n <= 512:
                    timed(f"refine_{p}", 2 * n, lambda s=sol: refined(s))
            sol = rung(kinetic.with_(cells=n), 6, estimate=False)[0]
            timed("proof", n, lambda s=sol: prove(kinetic.with_(centrifugal=True), s))
        if n <= 4096:
            base = rung(kinetic.with_(cells=n), 2, estimate=False)[0]
            timed("refine_2", 2 * n, lambda b=base: refined(b))
    measure_cylinder(timed, [n for n in grids if n in CYLINDER_GRIDS])
    return CostModel(seconds, machine.describe(machine.info()))


def measure_cylinder(timed, grids) -> None:
    """The ``cylinder`` step on N x N/2 cells for N in ``grids`` (``timed(name, cells,
    func)`` records it)."""
    from ..analysis.cylinder import solve_cylinder
    from ..bench.planner_depth import depth_cell
    from .twod import estimate

    scene = depth_cell()
    for n in grids:
        shaped = scene.with_(cells_r=n, cells_z=n // 2)
        timed("cylinder", n * n // 2, lambda s=shaped: estimate(solve_cylinder(s)))


def write(model: CostModel, path: str | os.PathLike) -> Path:
    """Write a cost model as JSON (atomically)."""
    from .. import _output

    return _output.write_json(path, model.as_dict(), indent=1)
