"""Banded Jacobians by coloured finite differences, and a bordered banded solve.

Unknowns are interleaved per cell (``Y[cell * n_fields + field]``), so a
stencil of ``s`` cells gives a band of ``n_fields * (s + 1) - 1`` on each side.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from scipy.linalg import solve_banded

_EPS = np.sqrt(np.finfo(float).eps)


def bandwidth(n_fields: int, stencil: int) -> int:
    return n_fields * (stencil + 1) - 1


def banded_jacobian(residual: Callable, y: np.ndarray, r0: np.ndarray, stencil: int):
    """Jacobian of ``residual`` (arrays of shape (n_fields, cells)) in band storage.

    ``n_fields * (2 stencil + 1)`` residual evaluations, one per colour.
    """
    nf, nc = y.shape
    bw = bandwidth(nf, stencil)
    period = 2 * stencil + 1
    ab = np.zeros((2 * bw + 1, nf * nc))
    cells = np.arange(nc)
    for colour in range(period):
        cols = cells[colour::period]
        # the perturbed cell each row cell sees (unique within the stencil)
        j = cells + (colour - cells + stencil) % period - stencil
        valid = (j >= 0) & (j < nc)
        for f in range(nf):
            step = _EPS * np.maximum(np.abs(y[f, cols]), 1.0)
            yp = y.copy()
            yp[f, cols] += step
            dr = residual(yp) - r0
            delta = np.zeros(nc)
            delta[cols] = step
            col_index = j * nf + f
            for g in range(nf):
                rows = cells * nf + g
                ab[bw + rows[valid] - col_index[valid], col_index[valid]] = (
                    dr[g, valid] / delta[j[valid]]
                )
    return ab


def solve_bordered(ab: np.ndarray, last_row: np.ndarray | None, rhs: np.ndarray) -> np.ndarray:
    """Solve the banded system ``ab`` whose last row is replaced by a dense ``last_row``."""
    bw = (ab.shape[0] - 1) // 2
    if last_row is None:
        return solve_banded((bw, bw), ab, rhs, check_finite=False)
    n = rhs.size
    lead = ab[:, : n - 1]
    # last column restricted to the leading rows, from the band
    col = np.zeros(n - 1)
    rows = np.arange(max(0, n - 1 - bw), n - 1)
    col[rows] = ab[bw + rows - (n - 1), n - 1]
    z = solve_banded((bw, bw), lead, np.column_stack([rhs[:-1], col]), check_finite=False)
    denom = last_row[-1] - last_row[:-1] @ z[:, 1]
    x_last = (rhs[-1] - last_row[:-1] @ z[:, 0]) / denom
    return np.append(z[:, 0] - z[:, 1] * x_last, x_last)
