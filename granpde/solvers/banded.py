"""Banded LU with an optional dense last row (a bordered system), reusable across solves.

Unknowns are interleaved per cell (``Y[cell * n_fields + field]``), so a
stencil of ``s`` cells gives a band of ``n_fields * (s + 1) - 1`` on each side
(the Jacobian itself is assembled in :mod:`._compiled`). A dense last row holds
a constraint (such as a conserved inventory); it is eliminated by a Schur
complement on the leading banded block.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import lapack


class BandedLU:
    """LU factors of a band matrix ``ab`` (storage ``ab[bw + i - j, j]``), last row
    optionally replaced by the dense ``last_row``."""

    def __init__(self, ab: np.ndarray, last_row: np.ndarray | None = None):
        self.bw = (ab.shape[0] - 1) // 2
        self.n = ab.shape[1]
        self.last_row = last_row
        m = self.n - 1 if last_row is not None else self.n
        work = np.zeros((3 * self.bw + 1, m))
        work[self.bw :] = ab[:, :m]
        self.lu, self.piv, info = lapack.dgbtrf(work, self.bw, self.bw)
        if info != 0:
            msg = f"singular banded matrix (LAPACK info {info})"
            raise np.linalg.LinAlgError(msg)
        if last_row is not None:
            col = np.zeros(m)
            rows = np.arange(max(0, m - self.bw), m)
            col[rows] = ab[self.bw + rows - m, m]
            self.z = self._solve_lead(col)
            self.denom = last_row[-1] - last_row[:-1] @ self.z
            if self.denom == 0 or not np.isfinite(self.denom):
                msg = "singular bordered system"
                raise np.linalg.LinAlgError(msg)

    def _solve_lead(self, rhs: np.ndarray) -> np.ndarray:
        x, info = lapack.dgbtrs(self.lu, self.bw, self.bw, rhs, self.piv)
        if info != 0:
            msg = f"banded solve failed (LAPACK info {info})"
            raise np.linalg.LinAlgError(msg)
        return x

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        if self.last_row is None:
            return self._solve_lead(rhs)
        x1 = self._solve_lead(rhs[:-1])
        x_last = (rhs[-1] - self.last_row[:-1] @ x1) / self.denom
        return np.append(x1 - self.z * x_last, x_last)
