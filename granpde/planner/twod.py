r"""(r, z) cells that depend on z: the cells_r x cells_z a tolerance needs, and the proof.

An (r, z) cell with gravity, a floor or lid that grips or exchanges heat, or patches that
differ along z (:func:`~granpde.planner.dimension.obstacles`) is solved in (r, z), at
the (r, z) solver's second order. Its discretisation error is two sums, one per
direction, :math:`e \approx C_r h_r^2 + C_z h_z^2`, so the estimate (:func:`estimate`)
takes them apart: the solution on :math:`N_r \times N_z` cells against the same scene on
:math:`N_r/2 \times N_z` and on :math:`N_r \times N_z/2` cells (warm starts from it, a
few Newton steps each), each pair by Richardson with the safety factor of Roache's
grid-convergence index as in 1-D (:mod:`granpde.planner.errors`); a third grid per
direction (a quarter of the cells) confirms the order or says the estimate is
unreliable. Errors are those of 1-D: the torques on the patches against the largest
(the *stress error*) and the fields u, T, nu at the coarser grid's cell centres
against their scales (the *profile error*; the finer solution resampled by Lagrange
interpolation in the solver's unknowns, along r and then z).

**Choice** (:func:`plan_cells`, :func:`execute`): a pilot on :data:`PILOT_CELLS` radial
cells, as many along z as keep the cells about square (both doubled while its estimate
is unreliable, :data:`MAX_PILOTS` times at most; then the result is flagged), measures
:math:`C_r, C_z`; the plan is the cheapest grid (each axis doubled from the pilot's)
whose predicted error :math:`C_r h_r^2 + C_z h_z^2` is below ``rtol``, by the measured
cost of an (r, z) solve and its estimate (:meth:`~granpde.planner.cost.CostModel.cylinder`).
After the planned
solve the estimate is made again; where it is above ``rtol`` the grid is refined in the
direction(s) that carry the excess, at most :data:`MAX_REFINEMENTS` times and up to
:data:`MAX_CELLS` cells, and the result says so where it still is.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace
from itertools import pairwise

import numpy as np

from ..analysis.cylinder import CylinderSolution, solve_cylinder
from ..scenes.cylinder import Cylinder
from ..solvers.steady import SteadyStateError
from .cost import CostModel, load
from .errors import NOISE, UNRESOLVED, Error, fields, resample, richardson, unknowns
from .groups import Decision

#: the (r, z) solver's order
ORDER = 2
#: radial cells of the pilot
PILOT_CELLS = 16
#: the fewest cells along an axis of a grid of an estimate
MIN_CELLS = 4
#: the most cells (N_r N_z) of a plan: 256 x 128, ~9 s a solve here
MAX_CELLS = 2**15
#: most refinements after the planned solve
MAX_REFINEMENTS = 3
#: most doublings of a pilot whose estimate is unreliable (up to a quarter of MAX_CELLS);
#: still unreliable then, the result says so and goes no further (a moving wall meeting a
#: resting no-slip floor makes a singular corner: its estimate converged at order 0.35 to
#: 0.6 on every grid from 16 x 8 to 128 x 64)
MAX_PILOTS = 2
AXES = ("r", "z")


@dataclass(frozen=True)
class Fields:
    """An (r, z) solution's patch torques and cell-centre fields (rows u, T, nu)."""

    torques: np.ndarray
    r: np.ndarray
    z: np.ndarray
    data: np.ndarray
    nu_max: float
    speed_scale: float

    @classmethod
    def of(cls, sol: CylinderSolution) -> Fields:
        rows = np.array([sol.u_theta, sol.temperature, sol.nu], dtype=float)
        return cls(np.array(list(sol.torque.values()), dtype=float),
                   np.asarray(sol.r, dtype=float), np.asarray(sol.z, dtype=float), rows,
                   sol.scene.model.nu_max, sol.scene.speed_scale)

    def at(self, r: np.ndarray, z: np.ndarray) -> np.ndarray:
        """The fields at the cell centres ``r`` x ``z`` (resampled in the solver's
        unknowns along r, then along z)."""
        y = unknowns(self.data, self.nu_max)
        if r.size != self.r.size:
            nz = self.z.size
            flat = resample(self.r, y.transpose(0, 2, 1).reshape(-1, self.r.size), r)
            y = flat.reshape(3, nz, r.size).transpose(0, 2, 1)
        if z.size != self.z.size:
            y = resample(self.z, y.reshape(-1, self.z.size), z).reshape(3, r.size, z.size)
        return fields(y, self.nu_max)

    def scales(self) -> np.ndarray:
        return np.array([self.speed_scale, *np.max(np.abs(self.data[1:]), axis=(1, 2))])


def difference(coarse: Fields, fine: Fields) -> Error:
    """The :class:`~granpde.planner.errors.Error` of ``coarse`` against ``fine`` (torques
    against the largest of ``fine``'s; fields at ``coarse``'s cell centres)."""
    stress = float(np.max(np.abs(coarse.torques - fine.torques))
                   / np.max(np.abs(fine.torques)))
    delta = coarse.data - fine.at(coarse.r, coarse.z)
    per_field = np.max(np.abs(delta), axis=(1, 2)) / fine.scales()
    worst = int(np.argmax(per_field))
    return Error(stress, float(per_field[worst]), ("u_theta", "temperature", "nu")[worst])


@dataclass(frozen=True)
class Estimate2D:
    """The estimate of an (r, z) solution: the error of each direction and their sum."""

    error: Error
    parts: dict[str, Error]
    reliable: bool
    why: str
    observed: dict[str, float]
    shape: tuple[int, int]

    @property
    def method(self) -> str:
        nr, nz = self.shape
        return (f"order {ORDER} on {nr} x {nz} cells against {nr // 2} x {nz} and "
                f"{nr} x {nz // 2} (and a quarter of each where it can): r and z added")

    def as_dict(self) -> dict:
        def num(v):
            return None if math.isnan(v) else v

        return {**self.error.as_dict(), "method": self.method, "reliable": self.reliable,
                "why": self.why, "parts": {k: v.as_dict() for k, v in self.parts.items()},
                "observed_order": {k: num(v) for k, v in self.observed.items()},
                "shape": list(self.shape)}


def _direction(grids: list[Fields], axis: str) -> tuple[Error, bool, str, float]:
    """Richardson along one axis from two or three grids halving in it (coarsest first),
    as :func:`~granpde.planner.errors.pair_estimate`."""
    diffs = [difference(c, f) for c, f in pairwise(grids)]
    last = diffs[-1]
    factor, observed, _, reliable = richardson(diffs, ORDER)
    why = "" if reliable else (f"along {axis} the grids converge at order {observed:.2g}, "
                               f"not {ORDER}: not yet in the asymptotic range")
    return (Error(factor * last.stress, factor * last.profiles, last.worst_field), reliable,
            why, observed)


def _halved(scene: Cylinder, axis: str, times: int) -> Cylinder | None:
    nr, nz = scene.shape
    n = (nr if axis == "r" else nz) // 2**times
    if n < MIN_CELLS:
        return None
    return scene.with_(cells_r=n) if axis == "r" else scene.with_(cells_z=n)


def estimate(sol: CylinderSolution, **options) -> Estimate2D:
    """The error estimate of ``sol`` (see the module docstring); its coarser grids are warm
    starts from it."""
    fine = Fields.of(sol)
    parts, observed, why, reliable = {}, {}, [], True
    for axis in AXES:
        grids = [fine]
        for times in (1, 2):
            coarse = _halved(sol.scene, axis, times)
            if coarse is None:
                break
            try:
                grids.insert(0, Fields.of(solve_cylinder(coarse, initial=sol, **options)))
            except SteadyStateError:
                break
        if len(grids) < 2:
            inf = Error(math.inf, math.inf)
            parts[axis], observed[axis] = inf, math.nan
            reliable = False
            why.append(f"no coarser grid along {axis} solved")
            continue
        parts[axis], ok, reason, observed[axis] = _direction(grids, axis)
        if not ok:
            reliable = False
            why.append(reason)
    total = parts["r"] + parts["z"]
    total = Error(max(total.stress, NOISE), max(total.profiles, NOISE), total.worst_field)
    if reliable and total.value > UNRESOLVED:
        reliable = False
        why.append(f"estimated error {total.value:.2g} on {sol.scene.cells_r} x "
                   f"{sol.scene.cells_z} cells: the grids under-resolve the solution")
    return Estimate2D(total, parts, reliable, "; ".join(why), observed, sol.scene.shape)


def pilot_shape(scene: Cylinder) -> tuple[int, int]:
    """:data:`PILOT_CELLS` radial cells and the power of two along z nearest square
    cells (at least :data:`MIN_CELLS` * 2)."""
    ratio = scene.height / scene.gap * PILOT_CELLS
    nz = 2 ** max(round(math.log2(max(ratio, 1.0))), int(math.log2(2 * MIN_CELLS)))
    return PILOT_CELLS, nz


def predicted(est: Estimate2D, shape: tuple[int, int]) -> float:
    """The estimate's error carried to ``shape`` at the formal order, each direction by
    its own spacing."""
    (n0r, n0z), (nr, nz) = est.shape, shape
    r, z = est.parts["r"].value, est.parts["z"].value
    return r * (n0r / nr) ** ORDER + z * (n0z / nz) ** ORDER


def choose(est: Estimate2D, rtol: float, cost: CostModel) -> tuple[tuple[int, int], float,
                                                                  float, int, bool]:
    """The cheapest grid (each axis the estimate's doubled 0 to 8 times, at most
    :data:`MAX_CELLS` cells) predicted below ``rtol``: (shape, predicted error, predicted
    seconds, candidates, whether one meets it); else the most accurate."""
    n0r, n0z = est.shape
    options = []
    for i in range(9):
        for j in range(9):
            shape = (n0r * 2**i, n0z * 2**j)
            if shape[0] * shape[1] <= MAX_CELLS:
                options.append((shape, predicted(est, shape), cost.cylinder(*shape)))
    good = [o for o in options if o[1] <= rtol]
    if good:
        best = min(good, key=lambda o: o[2])
        return (*best, len(options), True)
    best = min(options, key=lambda o: (o[1], o[2]))
    return (*best, len(options), False)


def _refined(shape: tuple[int, int], est: Estimate2D, rtol: float) -> tuple[int, int]:
    """Double each direction whose part alone takes more than half of ``rtol`` (both where
    neither does), as often as the formal order says it needs."""
    out = list(shape)
    for k, axis in enumerate(AXES):
        part = est.parts[axis].value
        if part > 0.5 * rtol:
            factor = (part / (0.5 * rtol)) ** (1.0 / ORDER)
            out[k] *= 2 ** max(1, math.ceil(math.log2(factor) - 1e-9))
    if tuple(out) == tuple(shape):
        out = [2 * n for n in shape]
    while out[0] * out[1] > MAX_CELLS and max(out) > max(shape):
        k = int(np.argmax([o / s for o, s in zip(out, shape, strict=True)]))
        out[k] //= 2
    return tuple(out) if out[0] * out[1] <= MAX_CELLS else tuple(shape)


@dataclass(frozen=True)
class CylinderPlan:
    """What to solve for an (r, z) cell that depends on z at ``rtol``: the dimension
    decision and the grid, chosen by :meth:`solve` from its pilot (a plan made from
    the scene's data alone has only the pilot grid)."""

    scene: Cylinder
    rtol: float
    decisions: tuple[Decision, ...]
    pilot: tuple[int, int]
    cost: CostModel | None = field(default=None, repr=False, compare=False)
    reductions_mode: str = "cost"
    given: Cylinder | None = None
    order: int = ORDER

    @property
    def reductions(self) -> tuple[Decision, ...]:
        return ()

    def solve(self, **options) -> PlannedCylinder:
        return execute(self, **options)

    def explain(self) -> str:
        from .report import plan_table

        return plan_table(self)

    def as_dict(self) -> dict:
        return {"rtol": self.rtol, "order": self.order, "pilot": list(self.pilot),
                "decisions": [d.as_dict() for d in self.decisions]}


@dataclass(frozen=True)
class PlannedCylinder:
    """A planned (r, z) solve: the solution, the plan with its grid decision, the
    estimate, whether it meets ``rtol`` (``met``), what was re-done, the grids solved and
    the time of it all."""

    solution: CylinderSolution
    plan: CylinderPlan
    estimate: Estimate2D
    history: tuple[str, ...]
    seconds: float
    grids: tuple[tuple[int, int], ...]
    why: str = ""

    @property
    def error(self) -> Error:
        return self.estimate.error

    @property
    def reliable(self) -> bool:
        return self.estimate.reliable

    @property
    def met(self) -> bool:
        return self.reliable and self.error.value <= self.plan.rtol

    @property
    def proofs(self) -> dict:
        return {}

    def explain(self) -> str:
        from .report import cylinder_table

        return cylinder_table(self)

    def to_dict(self) -> dict:
        from .dimension import describe

        return {"scene": describe(self.plan.scene), "rtol": self.plan.rtol, "met": self.met,
                "reliable": self.reliable, "why": self.why, "error": self.error.as_dict(),
                "estimate": self.estimate.as_dict(), "history": list(self.history),
                "grids": [list(g) for g in self.grids], "seconds": self.seconds,
                "plan": self.plan.as_dict()}


def plan_cells(scene: Cylinder, rtol: float, found: list[str],
               cost: CostModel | None = None) -> CylinderPlan:
    """The plan of an (r, z) cell that depends on z (``found``: what makes it so)."""
    pilot = pilot_shape(scene)
    dim = Decision("dimension", "2-D (r, z)", reason="the cell depends on z: "
                   + "; ".join(found))
    grid = Decision("discretisation", f"order {ORDER}: a pilot on {pilot[0]} x {pilot[1]} "
                    "cells measures the error of each direction",
                    reason="the (r, z) solver is second order; the grid is chosen from the "
                    "pilot's estimate and the measured cost (granpde.planner.twod)")
    return CylinderPlan(scene, rtol, (dim, grid), pilot, load() if cost is None else cost)


def _solve(scene: Cylinder, start: CylinderSolution | None, options) -> CylinderSolution:
    """A warm start from ``start`` where its grid is at most twice as coarse along each
    axis and it converges, else a cold solve (grid-sequenced: from a far coarser start,
    Newton on the fine grid crawls)."""
    near = start is not None and all(
        n <= 2 * m for n, m in zip(scene.shape, start.scene.shape, strict=True))
    if near:
        try:
            return solve_cylinder(scene, initial=start, **options)
        except SteadyStateError:
            pass
    return solve_cylinder(scene, **options)


def execute(plan: CylinderPlan, **options) -> PlannedCylinder:
    """The pilot, the grid it predicts, the estimate there and the refinements (see the
    module docstring)."""
    begin = time.perf_counter()
    rtol, history = plan.rtol, []
    scene = plan.scene.with_(cells_r=plan.pilot[0], cells_z=plan.pilot[1])
    sol = _solve(scene, None, options)
    est = estimate(sol, **options)
    grids = [scene.shape]
    for _ in range(MAX_PILOTS):  # an estimate that cannot be extrapolated: finer pilots
        finer = tuple(2 * n for n in sol.scene.shape)
        if est.reliable or finer[0] * finer[1] > MAX_CELLS // 4:
            break
        history.append(f"pilot on {sol.scene.cells_r} x {sol.scene.cells_z} cells: estimate "
                       f"unreliable ({est.why}): doubled to {finer[0]} x {finer[1]}")
        sol = _solve(plan.scene.with_(cells_r=finer[0], cells_z=finer[1]), sol, options)
        est = estimate(sol, **options)
        grids.append(finer)
    if not est.reliable:  # no estimate to plan from: the last pilot, flagged
        why = (f"the estimate is unreliable on every pilot grid up to {sol.scene.cells_r} x "
               f"{sol.scene.cells_z} ({est.why}): a singular corner or an unresolved layer; "
               "not refined further")
        ran = Decision("discretisation", f"order {ORDER} on {sol.scene.cells_r} x "
                       f"{sol.scene.cells_z} cells (the last pilot)", reason=why)
        plan = replace(plan, decisions=(*plan.decisions[:-1], ran))
        return PlannedCylinder(sol, plan, est, tuple(history), time.perf_counter() - begin,
                               tuple(grids), why)
    shape, error, seconds, count, meets = choose(est, rtol, plan.cost)
    reason = (f"the pilot's estimate (r {est.parts['r'].value:.2g}, z "
              f"{est.parts['z'].value:.2g} on {est.shape[0]} x {est.shape[1]}) predicts "
              f"{error:.2g} <= {rtol:g} in {seconds:.3g} s, the cheapest of {count} grids"
              if meets else f"no grid up to {MAX_CELLS} cells is predicted below {rtol:g}: "
              "the most accurate one")
    grid = Decision("discretisation", f"order {ORDER} on {shape[0]} x {shape[1]} cells",
                    "predicted error", error, rtol, reason)
    plan = replace(plan, decisions=(*plan.decisions[:-1], grid))
    for step in range(MAX_REFINEMENTS + 1):
        if shape != sol.scene.shape:
            sol = _solve(plan.scene.with_(cells_r=shape[0], cells_z=shape[1]), sol, options)
            est = estimate(sol, **options)
            grids.append(shape)
        if (est.reliable and est.error.value <= rtol) or step == MAX_REFINEMENTS:
            break
        finer = _refined(shape, est, rtol)
        if finer == shape:
            break
        why = (f"estimated error {est.error.value:.2g} > {rtol:g}" if est.reliable else
               f"estimate unreliable ({est.why})")
        history.append(f"{shape[0]} x {shape[1]} cells: {why}: refined to {finer[0]} x "
                       f"{finer[1]}")
        shape = finer
    why = est.why
    if est.reliable and est.error.value > rtol:
        why = (f"the estimated error {est.error.value:.2g} is above rtol {rtol:g} on "
               f"{shape[0]} x {shape[1]} cells, as fine as the plan goes")
    return PlannedCylinder(sol, plan, est, tuple(history), time.perf_counter() - begin,
                           tuple(grids), why)
