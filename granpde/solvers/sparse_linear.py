"""Linear algebra of the sparse steady path: ``(I / dtau - J) x = b`` with an optional
dense last row (a bordered constraint).

Direct: SuperLU (:func:`scipy.sparse.linalg.splu`) of the matrix, given to it as the CSC
arrays of its transpose (the CSR arrays as they are: no conversion) and solved
transposed; on 2-D grids in a nested-dissection order of the cells. Iterative, from
:data:`KRYLOV_UNKNOWNS` unknowns: GMRES preconditioned by an incomplete LU
(:func:`scipy.sparse.linalg.spilu`) of the same matrix. A constraint row replaces the
last equation; it is eliminated by a Schur complement on the leading block, as on the
banded path (:mod:`.banded`).
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import csc_matrix, csr_matrix
from scipy.sparse.linalg import LinearOperator, gmres, spilu, splu

#: from this many unknowns the automatic choice is ILU-preconditioned GMRES: above the
#: largest grid measured (ILU-GMRES took 3x SuperLU's time on ktgf cells of 12k and 49k
#: unknowns, README "Cells with depth")
KRYLOV_UNKNOWNS = 400_000
#: relative residual of a GMRES solve
KRYLOV_RTOL = 1e-10
#: fill and drop tolerance of the incomplete LU
ILU_FILL, ILU_DROP = 20.0, 1e-6


class Singular(ArithmeticError):
    """The matrix (or its leading block) is singular or not finite."""


class _Direct:
    """SuperLU of a CSR matrix (factored as the CSC of its transpose), in the unknowns'
    ``order`` (a fill-reducing permutation, kept by SuperLU) or, without one, COLAMD's."""

    def __init__(self, indptr, indices, n, order=None):
        self.n, self.order = n, order
        if order is None:
            self.indptr, self.indices, self.take = indptr, indices, None
            return
        source = csr_matrix((np.arange(indices.size, dtype=float), indices, indptr),
                            shape=(n, n))[order][:, order]
        source.sort_indices()
        self.indptr, self.indices = source.indptr, source.indices
        self.take = source.data.astype(np.int64)

    def factor(self, values):
        if not np.all(np.isfinite(values)):
            raise Singular
        if self.take is not None:
            values = values[self.take]
        a_t = csc_matrix((values, self.indices, self.indptr), shape=(self.n, self.n))
        try:
            self.lu = splu(a_t, permc_spec="COLAMD" if self.order is None else "NATURAL")
        except RuntimeError as err:  # "Factor is exactly singular"
            raise Singular from err

    def solve(self, b):
        if self.order is None:
            return self.lu.solve(b, trans="T")
        x = np.empty_like(b)
        x[self.order] = self.lu.solve(b[self.order], trans="T")
        return x


class _Krylov(_Direct):
    """GMRES with an incomplete-LU preconditioner."""

    def factor(self, values):
        if not np.all(np.isfinite(values)):
            raise Singular
        self.matrix = csr_matrix((values, self.indices, self.indptr), shape=(self.n, self.n))
        try:
            ilu = spilu(self.matrix.T.tocsc(), fill_factor=ILU_FILL, drop_tol=ILU_DROP)
        except RuntimeError as err:
            raise Singular from err
        self.preconditioner = LinearOperator((self.n, self.n),
                                             matvec=lambda v: ilu.solve(v, trans="T"))

    def solve(self, b):
        x, info = gmres(self.matrix, b, M=self.preconditioner, rtol=KRYLOV_RTOL, atol=0.0,
                        restart=60, maxiter=20)
        if info != 0:
            raise Singular
        return x


class SparseSystem:
    """``M = I / dtau - J`` for a CSR Jacobian structure, factored for repeated solves.

    With ``bordered``, the last row of M is replaced by the dense ``last_row`` (without
    the 1/dtau shift) and eliminated by a Schur complement.
    """

    def __init__(self, indptr, indices, *, bordered: bool = False, krylov: bool = False,
                 order: np.ndarray | None = None):
        """``order``: a fill-reducing order of the unknowns for the direct solve (not
        bordered; default COLAMD's)."""
        n = indptr.size - 1
        self.n, self.bordered = n, bordered
        rows = np.repeat(np.arange(n), np.diff(indptr))
        self.diagonal = np.nonzero(rows == indices)[0]
        solver = _Krylov if krylov else _Direct
        if bordered:
            m = n - 1
            keep = (rows < m) & (indices < m)
            self.keep = np.nonzero(keep)[0]
            self.last_column = np.nonzero((rows < m) & (indices == m))[0]
            self.last_rows = rows[self.last_column]
            lead = np.concatenate([[0], np.cumsum(np.bincount(rows[keep], minlength=m))])
            self.inner = solver(lead.astype(indptr.dtype), indices[keep], m)
        elif krylov:
            self.inner = solver(indptr, indices, n)
        else:
            self.inner = solver(indptr, indices, n, order)

    def factor(self, jacobian: np.ndarray, shift: float, last_row: np.ndarray | None = None):
        """Factor ``shift I - J`` (J's CSR values ``jacobian``). Raises :class:`Singular`."""
        values = -jacobian
        values[self.diagonal] += shift
        if not self.bordered:
            self.inner.factor(values)
            return
        m = self.n - 1
        self.inner.factor(values[self.keep])
        column = np.zeros(m)
        column[self.last_rows] = values[self.last_column]
        self.z = self.inner.solve(column)
        self.last_row = last_row
        self.denom = last_row[m] - last_row[:m] @ self.z
        if self.denom == 0.0 or not np.isfinite(self.denom):
            raise Singular

    def solve(self, b: np.ndarray) -> np.ndarray:
        """The solution of the factored system (a new array)."""
        if not self.bordered:
            return self.inner.solve(b)
        m = self.n - 1
        x = self.inner.solve(b[:m])
        last = (b[m] - self.last_row[:m] @ x) / self.denom
        return np.concatenate([x - self.z * last, [last]])
