"""Grid sequencing on 1-D and 2-D grids: coarse-to-fine solves that make fine grids cheap.

Each axis is halved while its number of cells is even and the half at least
``coarsest`` (so a 2-D grid coarsens in both directions at once, or in the one that
still can). The coarsest grid is solved cold (by ``first``); every finer grid starts
from the coarser solution's unknowns interpolated (multi-)linearly in the solver's
variables (log T, logit nu: the guess stays admissible), with pseudo time steps that
start near Newton's; a PDE with an ``inherit(coarse_pde, data)`` method also receives the
coarser steady state to carry solver state over (a dual variable).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from scipy.interpolate import RegularGridInterpolator

from .continuation import WARM_DTAU, combined
from .steady import SteadyResult, SteadyStateError, solve_steady


def levels(shape: tuple[int, ...], coarsest: int) -> list[tuple[int, ...]]:
    """The grids of a sequence to ``shape``, coarsest first."""
    out = [tuple(shape)]
    while True:
        nxt = tuple(n // 2 if n % 2 == 0 and n // 2 >= coarsest else n for n in out[-1])
        if nxt == out[-1]:
            return out[::-1]
        out.append(nxt)


def interpolate_grid(y: np.ndarray, coarse: tuple[np.ndarray, ...],
                     fine: tuple[np.ndarray, ...]) -> np.ndarray:
    """Rows of ``y`` (fields, cells of the coarse grid flattened in C order) on the
    fine grid's cells, multilinear (extrapolated linearly at the edges)."""
    shape = tuple(c.size for c in coarse)
    points = np.stack([a.ravel() for a in np.meshgrid(*fine, indexing="ij")], axis=-1)
    out = np.empty((y.shape[0], points.shape[0]))
    for k, row in enumerate(y):
        f = RegularGridInterpolator(coarse, row.reshape(shape), bounds_error=False,
                                    fill_value=None)
        out[k] = f(points)
    return out


def refine_grid(make_pde: Callable[[tuple[int, ...]], object], shape: tuple[int, ...], *,
                coarsest: int = 8, first: Callable[[tuple[int, ...]], SteadyResult] | None = None,
                warm_dtau: float = WARM_DTAU, **options) -> SteadyResult:
    """Steady state on the grid ``shape`` by grid sequencing.

    ``make_pde(shape)`` builds the PDE on a grid (granpde's), or a PDE and a state of it
    (any py-pde PDE); ``first(shape)`` solves the coarsest cold (default
    :func:`solve_steady` from that state or the PDE's first guess); a finer grid whose
    warm start fails is solved by ``first`` too; the warm starts begin with the pseudo
    time step ``warm_dtau`` (in time scales). The result adds up the work of all grids;
    its ``levels`` are the coarser solutions.
    """
    def made(s):
        pde = make_pde(s)
        return pde if isinstance(pde, tuple) else (pde, None)

    def cold(s):
        return first(s) if first is not None else solve_steady(*made(s), **options)

    grids = levels(tuple(shape), coarsest)
    stages = [cold(grids[0])]
    for s in grids[1:]:
        pde, state = made(s)
        coarse = stages[-1].problem.pde.grid.axes_coords
        guess = interpolate_grid(stages[-1].unknowns, coarse, pde.grid.axes_coords)
        if hasattr(pde, "inherit"):
            pde.inherit(stages[-1].problem.pde, stages[-1].data)
        try:
            stages.append(solve_steady(pde, state, unknowns=guess,
                                       **{"dtau": warm_dtau, **options}))
        except SteadyStateError:
            stages.append(cold(s))
    result = combined(stages)
    result.levels = stages[:-1]
    return result
