"""The rungs of a planned solve: solutions of one order on grids that double in cells.

A first rung (:func:`rung`) of the second order is
:func:`~granpde.analysis.couette.solve_couette`, grid-sequenced from ``coarsest`` cells:
its coarser levels are the estimate's coarser grids, free. A first rung of order 4 or 6
solves the second order on half the cells (sequenced the same way), then the order on
the planned grid by Newton from it interpolated, and the order on the half grid by
Newton from the second order there (:func:`partner`, the estimate's coarser grid). A
refinement (:func:`refined`) solves an order on twice the cells by Newton from the last
solution interpolated. Newton from an interpolated start gets :data:`NEWTON_TRIES`
pseudo-time steps (it converges in 2-4 where the start is close); where it needs more,
the start was poor and the solve goes the long way instead: ``solve_couette`` on the
grid itself (second order there first, then pseudo-time steps).
"""

from __future__ import annotations

from ..analysis.couette import CouetteSolution, high_order_tol, solve_couette
from ..pdes.couette import CouettePDE
from ..scenes.couette import Couette
from ..solvers.continuation import NEWTON_DTAU, WARM_DTAU, interpolate
from ..solvers.steady import TOL, SteadyStateError, solve_steady

#: the default coarsest grid of a planned grid sequence (a 32-cell estimate needs 16)
COARSEST = 16
#: pseudo-time steps a Newton solve from an interpolated start may take
NEWTON_TRIES = 12


def rung(scene: Couette, order: int, *, coarsest: int = COARSEST, estimate: bool = True,
         **options) -> list[CouetteSolution]:
    """Solutions of ``order`` on ``scene.cells`` and, with ``estimate``, the coarser grids
    available for its error estimate (up to two; coarsest first)."""
    if order == 2:
        sol = _second(scene, coarsest, options)
        return [*sol.coarser()[-2:], sol] if estimate else [sol]
    base = _second(scene.with_(cells=scene.cells // 2), coarsest, options)
    return on_base(base, order, estimate=estimate, **options)


def on_base(base: CouetteSolution, order: int, *, estimate: bool = True,
            **options) -> list[CouetteSolution]:
    """Order ``order`` on twice the cells of a second-order solution ``base``, and (with
    ``estimate``) the order on the base's grid: the grids of its estimate."""
    sol = refined(base, order, **options)
    if sol is None:  # a base too coarse for Newton: the scene's own grid first
        sol = solve_couette(base.scene.with_(cells=2 * base.scene.cells), order=order,
                            **options)
    if not estimate:
        return [sol]
    coarse = partner(base, order, **options)
    return [sol] if coarse is None else [coarse, sol]


def _second(scene: Couette, coarsest: int, options: dict) -> CouetteSolution:
    try:
        return solve_couette(scene, coarsest=min(coarsest, scene.cells), **options)
    except SteadyStateError:  # a sequence whose every start failed: the default one
        return solve_couette(scene, **options)


def partner(base: CouetteSolution, order: int, **options) -> CouetteSolution | None:
    """Order ``order`` on the grid of a second-order solution, by Newton from it (None
    where Newton does not converge in :data:`NEWTON_TRIES` steps)."""
    try:
        result = solve_steady(base.pde, unknowns=base.result.unknowns, order=order,
                              **_newton(options, base.scene.cells))
    except SteadyStateError:
        return None
    return CouetteSolution(base.scene, base.pde, result, order)


def refined(sol: CouetteSolution, order: int | None = None,
            **options) -> CouetteSolution | None:
    """Order ``order`` (default the solution's) on twice the solution's cells, from the
    solution interpolated; None where that does not converge (a high order within
    :data:`NEWTON_TRIES` steps)."""
    order = sol.order if order is None else order
    scene = sol.scene.with_(cells=2 * sol.scene.cells)
    pde = CouettePDE(scene)
    guess = interpolate(sol.result.unknowns, sol.pde.grid.axes_coords[0],
                        pde.grid.axes_coords[0])
    steps = {"dtau": WARM_DTAU, **options} if order == 2 else _newton(options, scene.cells)
    try:
        result = solve_steady(pde, unknowns=guess, order=order, **steps)
    except SteadyStateError:
        return None
    return CouetteSolution(scene, pde, result, order)


def refined_or_solved(sol: CouetteSolution, **options) -> CouetteSolution:
    """:func:`refined`, or where that fails a first rung on twice the cells."""
    finer = refined(sol, **options)
    if finer is not None:
        return finer
    return rung(sol.scene.with_(cells=2 * sol.scene.cells), sol.order, estimate=False,
                **options)[0]


def _newton(options: dict, cells: int) -> dict:
    """Solver options of a high-order Newton solve from a close start (the residual
    threshold of :func:`~granpde.analysis.couette.high_order_tol`)."""
    return {**options, "dtau": NEWTON_DTAU, "max_iter": NEWTON_TRIES,
            "tol": high_order_tol(options.get("tol", TOL), cells)}
