"""Continuation: sweeps with warm starts, homotopies that reach hard problems, and grid
sequencing (coarse-to-fine solves) that makes fine grids cheap.

A failed sweep step is retried with the parameter step halved, so a sweep
follows its solution branch as far as it exists.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from ._ptc import NEWTON_DTAU
from .steady import SteadyResult, SteadyStateError, solve_steady

#: pseudo time step of a warm start: close to the solution, go straight to Newton
WARM_DTAU = 1e3
__all__ = ["NEWTON_DTAU", "WARM_DTAU", "combined", "homotopy", "interpolate", "refine", "sweep"]


def sweep(
    make_pde: Callable[[float], object],
    values: Sequence[float],
    *,
    initial=None,
    start: float | None = None,
    max_halvings: int = 6,
    geometric: bool = True,
    **options,
) -> list[tuple[float, SteadyResult]]:
    """Steady states of ``make_pde(value)`` for each value, each warm-started from the last
    (its solver unknowns, which keep packing gaps that field values round away).

    ``initial``: a state or :class:`SteadyResult` to start from, the solution at the
    value ``start`` (which lets the first step be halved too). When a step fails,
    intermediate values are inserted (geometric or arithmetic midpoints) up to
    ``max_halvings`` times before giving up.

    Raises:
        SteadyStateError: if a value cannot be reached.
    """
    results: list[tuple[float, SteadyResult]] = []
    state, last = initial, start
    for target in values:
        pending, halvings = [target], 0
        while pending:
            value = pending[-1]
            pde = make_pde(value)
            try:
                res = solve_steady(pde, **_warm(pde, state, options))
            except SteadyStateError:
                if last is None or halvings >= max_halvings:
                    raise
                halvings += 1
                mid = np.sqrt(last * value) if geometric and last * value > 0 else 0.5 * (
                    last + value)
                pending.append(float(mid))
                continue
            pending.pop()
            state, last = res, value
        results.append((target, res))
    return results


def _warm(pde, previous, options: dict) -> dict:
    """solve_steady's arguments for a warm start from ``previous`` (None: a cold start; a
    SteadyResult: its unknowns where the grid is the same; else a state)."""
    if previous is None:
        return dict(options)
    warm = {"dtau": WARM_DTAU, **options}
    unknowns = getattr(previous, "unknowns", None)
    if unknowns is not None and unknowns.shape == previous.problem.shape and \
            unknowns.shape[1] == pde.grid.shape[0]:
        return {**warm, "unknowns": unknowns, "improve": options.get("improve", False)}
    state = previous.state if isinstance(previous, SteadyResult) else previous
    return {**warm, "state": _transfer(pde, state)}


def homotopy(make_pde: Callable[[float], object], start: float, target: float, *,
             factor: float = 10.0, initial=None, **options) -> SteadyResult:
    """Reach ``make_pde(target)`` through ``start, start/factor, ...`` (geometric path).

    Each stage's start is improved by the PDE (``improve_guess``, see
    :func:`~.steady.solve_steady`): a stage changes the parameter by a factor, not a
    little. The result's iterations, seconds and Jacobian count add up all stages.
    """
    if start <= target:
        path = [target]
    else:
        n = int(np.ceil(np.log(start / target) / np.log(factor)))
        path = list(np.geomspace(start, target, n + 1))
    stages = sweep(make_pde, path, initial=initial, **{"improve": True, **options})
    return combined([res for _, res in stages])


def refine(make_pde: Callable[[int], object], cells: int, *, coarsest: int = 32,
           first: Callable[[int], SteadyResult] | None = None, finer_first: bool = True,
           **options) -> SteadyResult:
    """Steady state on ``cells`` cells by grid sequencing.

    Solves on the coarsest grid of ``cells, cells/2, ...`` with at least
    ``coarsest`` cells (by ``first(n)``, default a cold :func:`solve_steady`
    of ``make_pde(n)``), then on each finer grid from the coarser solution,
    interpolated linearly in the solver's unknowns (log T, logit nu, so the
    guess stays admissible). Pseudo-time steps on coarse grids are cheap, and
    on each finer grid only a few Newton steps remain. A finer grid whose
    warm start fails is solved by ``first`` instead, and so is the next grid
    when the coarsest fails (``finer_first=False``: a failure on the coarsest grid is
    final). The result's iterations,
    seconds and Jacobian count add up all grids; its ``levels`` are the
    coarser solutions (for Richardson extrapolation).
    """
    def cold(n):
        return first(n) if first is not None else solve_steady(make_pde(n), **options)

    levels = [cells]
    while levels[-1] % 2 == 0 and levels[-1] // 2 >= coarsest:
        levels.append(levels[-1] // 2)
    levels.reverse()
    while True:  # a coarse grid that cannot resolve the problem: start finer
        try:
            stages = [cold(levels[0])]
            break
        except SteadyStateError:
            if len(levels) == 1 or not finer_first:
                raise
            levels = levels[1:]
    for n in levels[1:]:
        pde = make_pde(n)
        coarse = stages[-1].problem.pde.grid.axes_coords[0]
        guess = interpolate(stages[-1].unknowns, coarse, pde.grid.axes_coords[0])
        try:
            stages.append(solve_steady(pde, unknowns=guess, **{"dtau": WARM_DTAU, **options}))
        except SteadyStateError:
            stages.append(cold(n))
    result = combined(stages)
    result.levels = stages[:-1]
    return result


def interpolate(y: np.ndarray, coarse: np.ndarray, fine: np.ndarray) -> np.ndarray:
    """Rows of ``y`` on the points ``coarse``, linear on ``fine`` (extrapolated at the ends)."""
    out = np.empty((y.shape[0], fine.size))
    for k, row in enumerate(y):
        out[k] = np.interp(fine, coarse, row)
        for side, (a, b) in ((fine < coarse[0], (0, 1)), (fine > coarse[-1], (-2, -1))):
            slope = (row[b] - row[a]) / (coarse[b] - coarse[a])
            out[k, side] = row[a] + slope * (fine[side] - coarse[a])
    return out


def combined(stages: list[SteadyResult]) -> SteadyResult:
    """The last stage's solution with the work of all stages."""
    final = stages[-1]
    return SteadyResult(
        final._state, final.residual,
        iterations=sum(r.iterations for r in stages),
        seconds=sum(r.seconds for r in stages),
        history=[v for r in stages for v in r.history],
        jacobians=sum(r.jacobians for r in stages),
        stalled=final.stalled,
        unknowns=final.unknowns,
        problem=final.problem,
        floor=final.floor,
    )


def _transfer(pde, state):
    """Initial state for ``pde`` from a solution on the same grid."""
    if hasattr(pde, "state_from_arrays"):
        return pde.state_from_arrays(*np.asarray(state.data))
    return state.copy()
