"""Banded LU with partial pivoting and an optional dense last row (a bordered system).

Compiled (numba, cached on disk) so the steady solver's loop runs without
leaving machine code; :class:`BandedLU` is the Python handle.

Unknowns are interleaved per cell (``Y[cell * n_fields + field]``), so a
stencil of ``s`` cells gives a band of ``bw = n_fields * (s + 1) - 1`` on each
side; matrices come in the storage ``ab[bw + i - j, j] = A[i, j]``. The
factors live in ``(3 bw + 1, n)`` storage (LAPACK ``dgbtrf`` layout, with
``bw`` rows for the fill-in of row interchanges). A dense last row holds a
constraint (such as a conserved inventory); it is eliminated by a Schur
complement on the leading banded block.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def band_factor(ab, bw, m, lu, piv):
    """LU factors of the leading ``m x m`` block of ``ab`` into ``lu``/``piv``.

    Returns 0, or ``j + 1`` if the pivot of column ``j`` is zero (singular).
    """
    kv = 2 * bw
    lu[:, :m] = 0.0
    for j in range(m):
        for i in range(max(0, j - bw), min(m, j + bw + 1)):
            lu[kv + i - j, j] = ab[bw + i - j, j]
    ju = 0
    for j in range(m):
        km = min(bw, m - 1 - j)
        jp, big = 0, abs(lu[kv, j])
        for r in range(1, km + 1):
            if abs(lu[kv + r, j]) > big:
                jp, big = r, abs(lu[kv + r, j])
        piv[j] = j + jp
        if big == 0.0 or not np.isfinite(big):
            return j + 1
        ju = max(ju, min(j + bw + jp, m - 1))
        if jp != 0:
            for c in range(j, ju + 1):
                a, b = kv + j - c, kv + j + jp - c
                lu[a, c], lu[b, c] = lu[b, c], lu[a, c]
        inv = 1.0 / lu[kv, j]
        for r in range(1, km + 1):
            lu[kv + r, j] *= inv
        for c in range(j + 1, ju + 1):
            top = lu[kv + j - c, c]
            if top != 0.0:
                for r in range(1, km + 1):
                    lu[kv + j + r - c, c] -= lu[kv + r, j] * top
    return 0


@njit(cache=True)
def band_solve(lu, bw, m, piv, b):
    """Solve in place with the factors of :func:`band_factor` (first ``m`` entries of b)."""
    kv = 2 * bw
    for j in range(m - 1):
        p = piv[j]
        if p != j:
            b[p], b[j] = b[j], b[p]
        for r in range(1, min(bw, m - 1 - j) + 1):
            b[j + r] -= lu[kv + r, j] * b[j]
    for j in range(m - 1, -1, -1):
        b[j] /= lu[kv, j]
        for i in range(max(0, j - kv), j):
            b[i] -= lu[kv + i - j, j] * b[j]


@njit(cache=True)
def factor(ab, bw, last_row, bordered, lu, piv, z):
    """Factor ``ab`` (last row replaced by ``last_row`` when ``bordered``).

    Returns the Schur complement of the last row (1.0 when not bordered), or
    0.0 if the system is singular. ``z`` receives the solve of the last column.
    """
    n = ab.shape[1]
    m = n - 1 if bordered else n
    if band_factor(ab, bw, m, lu, piv) != 0:
        return 0.0
    if not bordered:
        return 1.0
    z[:] = 0.0
    for i in range(max(0, m - bw), m):
        z[i] = ab[bw + i - m, m]
    band_solve(lu, bw, m, piv, z)
    denom = last_row[m]
    for i in range(m):
        denom -= last_row[i] * z[i]
    if denom == 0.0 or not np.isfinite(denom):
        return 0.0
    return denom


@njit(cache=True)
def solve(lu, bw, piv, last_row, bordered, z, denom, b):
    """Solve in place with the factors of :func:`factor`."""
    n = b.size
    if not bordered:
        band_solve(lu, bw, n, piv, b)
        return
    m = n - 1
    band_solve(lu, bw, m, piv, b)
    x_last = b[m]
    for i in range(m):
        x_last -= last_row[i] * b[i]
    x_last /= denom
    for i in range(m):
        b[i] -= z[i] * x_last
    b[m] = x_last


class BandedLU:
    """LU factors of a band matrix ``ab`` (storage ``ab[bw + i - j, j]``), last row
    optionally replaced by the dense ``last_row``."""

    def __init__(self, ab: np.ndarray, last_row: np.ndarray | None = None):
        self.bw = (ab.shape[0] - 1) // 2
        n = ab.shape[1]
        self.bordered = last_row is not None
        self.last_row = np.ascontiguousarray(last_row if self.bordered else np.zeros(1))
        self.lu = np.empty((3 * self.bw + 1, n))
        self.piv = np.empty(n, dtype=np.int64)
        self.z = np.empty(n)
        self.denom = factor(np.ascontiguousarray(ab), self.bw, self.last_row, self.bordered,
                            self.lu, self.piv, self.z)
        if self.denom == 0.0:
            msg = "singular banded system"
            raise np.linalg.LinAlgError(msg)

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        b = np.array(rhs, dtype=float)
        solve(self.lu, self.bw, self.piv, self.last_row, self.bordered, self.z, self.denom, b)
        return b
