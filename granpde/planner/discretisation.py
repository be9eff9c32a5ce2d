r"""The discretisation of a plan: the cheapest (order, cells) predicted to meet a tolerance.

**A priori error model.** The second-order error of a Couette cell on 32 cells,
:math:`E`, scales like the square of the grid spacing over the conduction length,
:math:`E \approx C_E(\lambda/32)^2` with :math:`\lambda = W/\ell` (:data:`PRIOR`), less
in nearly planar cells (:func:`curvature`); the high orders' is larger next to a wall
held colder than the sheared bulk (:func:`cold_wall`). What a plan must meet is the estimate its
first rung will report (:mod:`granpde.planner.errors`), and that follows
:math:`\hat e_p(N) = K_p E^{\alpha_p}(32/N)^p` (:data:`ERROR_MODEL`), with E the
estimate of a second-order pilot on 16 and 32 cells. The constants are least-squares fits
in the logarithm on the planner's catalogue (:func:`granpde.bench.planner.calibrate`: the
estimates of first rungs of orders 2, 4 and 6 on 32 to 256 cells; the scatter about the
fits is a factor 1.8, 2.0 and 2.4), medians, since a first rung predicted too coarse costs
a refinement and one predicted too fine a finer grid, alike. The model only decides where
to start: the a posteriori estimate decides whether the solve is good enough, and refines
it where it is not.

**Cost.** Each candidate's time comes from the measured :mod:`~granpde.planner.cost`
model: its first rung (the solve and its estimate's coarser grid) and, where the plan
reduces the model, the proof.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..scenes.couette import MAX_CELLS, Couette
from ..schema.limits import MAX_CELLS_HIGH_ORDER
from .cost import CostModel
from .groups import conduction_length, reference_fraction, shear_temperature

#: order -> (K_p, alpha_p) of the estimate K_p E^alpha_p (32 / N)^p of a first rung
#: (:func:`granpde.bench.planner.calibrate` on the catalogue, medians)
ERROR_MODEL = {2: (0.79, 1.03), 4: (0.098, 1.32), 6: (0.076, 2.0)}
#: C_E of the second-order level E = C_E (lambda / 32)^2 on 32 cells: the median of the
#: pilots' E / (lambda / 32)^2 over the curved cells of the catalogue (0.09 to 1.2)
PRIOR = 0.35
#: W / r_i of the catalogue's base cell, below which the level falls (:func:`curvature`):
#: the measured level was 0.023 (lambda/32)^2 at W / r_i = 1e-3 and 0.007 at 4e-3 against
#: a median of 0.33 in the curved cells
CURVED = 0.4
#: exponent of the cold-wall factor (T_s / T_w)^COLD_WALL on the high orders' level
#: (:func:`cold_wall`): the levels the fourth- and sixth-order estimates on 64 and 128
#: cells imply with walls at T_w = 1e-3, 1e-2, 3e-2 and 0.1 m^2/s^2 (the base cell, one
#: or both walls held; T_s = 8.6e-3) were 28 to 55, 1.0 to 2.6, <= 0.6 and <= 0.2 times
#: the a priori one, at T_s / T_w = 8.6, 0.86, 0.29 and 0.086
COLD_WALL = 2.0
#: cells per conduction length of the coarsest grid of a planned sequence
CELLS_PER_LENGTH = 1.5
#: the smallest grid of a plan (its estimate needs half of it) and the largest of each order
FIRST_CELLS = 32
LARGEST = {2: MAX_CELLS, 4: MAX_CELLS_HIGH_ORDER, 6: MAX_CELLS_HIGH_ORDER}


@dataclass(frozen=True)
class Candidate:
    """One discretisation with its predicted error and time [s]."""

    order: int
    cells: int
    error: float
    seconds: float

    @property
    def label(self) -> str:
        return f"order {self.order} on {self.cells} cells"


def resolution(scene: Couette) -> float:
    """lambda = W / l: the gap in conduction lengths at the reference fraction."""
    return scene.gap / conduction_length(scene, reference_fraction(scene))


def curvature(scene: Couette) -> float:
    """The share of the error level a nearly planar cell keeps: with no-slip adiabatic walls
    its planar limit is uniform shear, which every order reproduces exactly, so the error
    comes from the curvature, sqrt(min(1, (W / r_i) / CURVED)); 1 with other walls."""
    plain = all(w.slip == "no_slip" and w.temperature == "adiabatic"
                for w in (scene.inner, scene.outer))
    return math.sqrt(min(1.0, scene.gap / scene.r_inner / CURVED)) if plain else 1.0


def cold_wall(scene: Couette) -> float:
    """T_s / T_w of the coldest wall held at a temperature T_w below that of homogeneous
    shear, T_s (:func:`~granpde.planner.groups.shear_temperature` at the reference
    fraction); 1 without one. Such a wall pins T far below the bulk's, and T, and nu with
    it, turn within a conduction length of it: the high orders' error grows like the ratio
    squared (:data:`COLD_WALL`; the second order's did not) and the coarsest grid must
    resolve the layer (:func:`coarsest`)."""
    held = [w.value for w in (scene.inner, scene.outer) if w.temperature == "fixed"]
    if not held:
        return 1.0
    return max(1.0, shear_temperature(scene, reference_fraction(scene)) / min(held))


def level(scene: Couette) -> float:
    """The predicted second-order error on 32 cells, C_E (lambda / 32)^2 times the
    :func:`curvature` share."""
    return PRIOR * (resolution(scene) / FIRST_CELLS) ** 2 * curvature(scene)


def coarsest(scene: Couette) -> int:
    """The coarsest grid of a planned sequence: the first of 16, 32, ... with at least
    :data:`CELLS_PER_LENGTH` cells per conduction length (a grid coarser than that may
    not solve at all: a 40 d gap's 16 cells of 2.5 d each did not), the conduction
    lengths counted times sqrt(:func:`cold_wall`) (16 cells of the cell whose walls are held
    at T_s / 8.6 left an error of 0.8)."""
    cells = FIRST_CELLS // 2
    layers = resolution(scene) * math.sqrt(cold_wall(scene))
    while cells / layers < CELLS_PER_LENGTH and cells < LARGEST[2] // 4:
        cells *= 2
    return cells


def predicted(order: int, cells: int, level_: float) -> float:
    """The estimate a first rung of ``order`` on ``cells`` cells is predicted to report,
    for the second-order level ``level_``."""
    k, alpha = ERROR_MODEL[order]
    return k * level_**alpha * (FIRST_CELLS / cells) ** order


def candidates(scene: Couette, cost: CostModel, *, proofs: int = 0,
               level_: float | None = None, first: int = FIRST_CELLS) -> list[Candidate]:
    """Every (order, cells) a plan may take for ``scene`` (the high orders only without
    frictional stress; from ``first`` cells), with the predicted error and time
    (``proofs`` reductions to prove after the solve)."""
    friction = scene.model.has_friction
    lv = level(scene) if level_ is None else level_
    wall = cold_wall(scene) ** COLD_WALL
    out = []
    for order in (2,) if friction else (2, 4, 6):
        cells = first
        high = lv if order == 2 else lv * wall
        while cells <= LARGEST[order]:
            seconds = cost.first(order, cells, friction) + proofs * cost.proof(cells)
            out.append(Candidate(order, cells, predicted(order, cells, high), seconds))
            cells *= 2
    return out


def choose(options: list[Candidate], target: float) -> tuple[Candidate, bool]:
    """The cheapest candidate predicted to meet ``target``, and whether one is; else the
    one predicted most accurate."""
    good = [c for c in options if c.error <= target]
    if good:
        return min(good, key=lambda c: c.seconds), True
    return min(options, key=lambda c: c.error), False


def next_cells(cells: int, order: int, error: float, target: float,
               observed: float = math.nan) -> int:
    """The grid that brings ``error`` (on ``cells``) below ``target`` at the observed order
    (the formal one where none is observed or it is higher), at least twice ``cells``,
    at most the order's largest grid."""
    rate = order if math.isnan(observed) else max(min(observed, order), 1.0)
    factor = (error / target) ** (1.0 / rate) if error > target else 2.0
    doublings = max(1, math.ceil(math.log2(max(factor, 2.0)) - 1e-9))
    return min(cells * 2**doublings, LARGEST[order])
