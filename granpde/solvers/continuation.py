"""Parameter continuation: sweeps with warm starts, and homotopies that reach hard problems.

A failed step is retried with the parameter step halved, so a sweep follows
its solution branch as far as it exists.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from .steady import SteadyResult, SteadyStateError, solve_steady

#: pseudo time step of a warm start: close to the solution, go straight to Newton
WARM_DTAU = 1e2


def sweep(
    make_pde: Callable[[float], object],
    values: Sequence[float],
    *,
    initial=None,
    max_halvings: int = 6,
    geometric: bool = True,
    **options,
) -> list[tuple[float, SteadyResult]]:
    """Steady states of ``make_pde(value)`` for each value, each warm-started from the last.

    When a step fails, intermediate values are inserted (geometric or
    arithmetic midpoints) up to ``max_halvings`` times before giving up.

    Raises:
        SteadyStateError: if a value cannot be reached.
    """
    results: list[tuple[float, SteadyResult]] = []
    state, last = initial, None
    for target in values:
        pending, halvings = [target], 0
        while pending:
            value = pending[-1]
            pde = make_pde(value)
            start = None if state is None else _transfer(pde, state)
            try:
                res = solve_steady(pde, start, **({"dtau": WARM_DTAU} if start is not None
                                                  else {}) | options)
            except SteadyStateError:
                if last is None or halvings >= max_halvings:
                    raise
                halvings += 1
                mid = np.sqrt(last * value) if geometric and last * value > 0 else 0.5 * (
                    last + value)
                pending.append(float(mid))
                continue
            pending.pop()
            state, last = res.state, value
        results.append((target, res))
    return results


def homotopy(make_pde: Callable[[float], object], start: float, target: float, *,
             factor: float = 10.0, initial=None, **options) -> SteadyResult:
    """Reach ``make_pde(target)`` through ``start, start/factor, ...`` (geometric path).

    The result's iterations, seconds and Jacobian count add up all stages.
    """
    if start <= target:
        path = [target]
    else:
        n = int(np.ceil(np.log(start / target) / np.log(factor)))
        path = list(np.geomspace(start, target, n + 1))
    stages = [res for _, res in sweep(make_pde, path, initial=initial, **options)]
    final = stages[-1]
    return SteadyResult(
        final.state, final.residual,
        iterations=sum(r.iterations for r in stages),
        seconds=sum(r.seconds for r in stages),
        history=[v for r in stages for v in r.history],
        jacobians=sum(r.jacobians for r in stages),
        stalled=final.stalled,
    )


def _transfer(pde, state):
    """Initial state for ``pde`` from a solution on the same grid."""
    if hasattr(pde, "state_from_arrays"):
        return pde.state_from_arrays(*np.asarray(state.data))
    return state.copy()
