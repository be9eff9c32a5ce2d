"""Linear algebra of the sparse steady path: ``(I / dtau - J) x = b`` with an optional
dense last row (a bordered constraint).

Direct: SuperLU (:func:`scipy.sparse.linalg.splu`) of the matrix, given to it as the CSC
arrays of its transpose (the CSR arrays as they are: no conversion) and solved
transposed; on 2-D grids in a nested-dissection order of the cells. Iterative, from
:data:`KRYLOV_UNKNOWNS` unknowns: GMRES preconditioned by an incomplete LU
(:func:`scipy.sparse.linalg.spilu`) of the same matrix. A constraint row replaces the
last equation; it is eliminated by a Schur complement on the leading block, as on the
banded path (:mod:`.banded`).

With ``reuse``, a new matrix is not factored at once: its systems are solved by GMRES
preconditioned with the factors of an earlier matrix (right-preconditioned, the true
residual to the caller's relative tolerance), and factored only when that would take more
than :data:`REUSE_ITERATIONS` iterations (judged from the contraction of the first
ones). Newton's matrices change little from one iteration to the next near a solution,
so most iterations cost a few triangular solves instead of a factorisation.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from scipy.linalg import solve_triangular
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
#: default relative residual of a solve preconditioned by older factors; iteration cap
REUSE_RTOL, REUSE_ITERATIONS = 1e-9, 12
#: GMRES iterations after which the contraction so far predicts whether the cap suffices
REUSE_JUDGE = 3


class Singular(ArithmeticError):
    """The matrix (or its leading block) is singular or not finite."""


class _Direct:
    """SuperLU of a CSR matrix (factored as the CSC of its transpose), in the unknowns'
    ``order`` (a fill-reducing permutation, kept by SuperLU) or, without one, COLAMD's."""

    def __init__(self, indptr, indices, n, order=None, pivot=None):
        self.n, self.order = n, order
        self.pivot = 1.0 if pivot is None else pivot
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
            self.lu = splu(a_t, permc_spec="COLAMD" if self.order is None else "NATURAL",
                           diag_pivot_thresh=self.pivot)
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


@njit(cache=True)
def _orthogonalise(v, basis, h, k):
    """Arnoldi: v against basis[0..k] (modified Gram-Schmidt) into h[:, k], normalised
    into basis[k + 1] (compiled: BLAS calls on these short vectors cost more in thread
    start-up on a loaded machine than the arithmetic)."""
    n = v.size
    for i in range(k + 1):
        dot = 0.0
        for m in range(n):
            dot += v[m] * basis[i, m]
        h[i, k] = dot
        for m in range(n):
            v[m] -= dot * basis[i, m]
    size = 0.0
    for m in range(n):
        size += v[m] * v[m]
    h[k + 1, k] = np.sqrt(size)
    if h[k + 1, k] > 0.0:
        for m in range(n):
            basis[k + 1, m] = v[m] / h[k + 1, k]


@njit(cache=True)
def _combine(y, directions):
    """sum_k y[k] directions[k]."""
    out = np.zeros(directions.shape[1])
    for k in range(y.size):
        for m in range(out.size):
            out[m] += y[k] * directions[k, m]
    return out


def preconditioned_gmres(matvec, precondition, b, rtol: float, iterations: int):
    """x with |b - A x| <= rtol |b| by GMRES from x = 0, right-preconditioned (A M^-1 z = b,
    x = M^-1 z: the residual it tracks is the true one), in at most ``iterations`` steps
    without restart; None if it does not get there, or if after :data:`REUSE_JUDGE` steps
    their mean contraction would not get there in time."""
    beta = float(np.sqrt(np.sum(b * b)))
    if beta == 0.0:
        return np.zeros_like(b)
    basis = np.empty((iterations + 1, b.size))
    directions = np.empty((iterations, b.size))
    h = np.zeros((iterations + 1, iterations))
    cos, sin = np.zeros(iterations), np.zeros(iterations)
    g = np.zeros(iterations + 1)
    basis[0], g[0] = b / beta, beta
    for k in range(iterations):
        directions[k] = precondition(basis[k])
        _orthogonalise(matvec(directions[k]), basis, h, k)
        for i in range(k):  # the earlier Givens rotations, then this column's own
            h[i, k], h[i + 1, k] = (cos[i] * h[i, k] + sin[i] * h[i + 1, k],
                                    -sin[i] * h[i, k] + cos[i] * h[i + 1, k])
        radius = np.hypot(h[k, k], h[k + 1, k])
        if radius == 0.0 or not np.isfinite(radius):
            return None
        cos[k], sin[k] = h[k, k] / radius, h[k + 1, k] / radius
        h[k, k], h[k + 1, k] = radius, 0.0
        g[k], g[k + 1] = cos[k] * g[k], -sin[k] * g[k]
        reduction = abs(g[k + 1]) / beta
        if reduction <= rtol:
            y = solve_triangular(h[:k + 1, :k + 1], g[:k + 1])
            return _combine(y, directions)
        if k + 1 == REUSE_JUDGE and (reduction >= 1.0 or np.log(rtol) / np.log(reduction)
                                     * REUSE_JUDGE > iterations):
            return None
    return None


class SparseSystem:
    """``M = I / dtau - J`` for a CSR Jacobian structure, factored for repeated solves.

    With ``bordered``, the last row of M is replaced by the dense ``last_row`` (without
    the 1/dtau shift) and eliminated by a Schur complement.
    """

    def __init__(self, indptr, indices, *, bordered: bool = False, krylov: bool = False,
                 order: np.ndarray | None = None, reuse: bool = False,
                 pivot: float | None = None):
        """``order``: a fill-reducing order of the unknowns for the direct solve (not
        bordered; default COLAMD's); ``reuse``: keep factors as a preconditioner of later
        matrices (direct, not bordered); ``pivot``: the direct solve's diagonal pivot
        threshold (default 1)."""
        n = indptr.size - 1
        self.n, self.bordered = n, bordered
        self.indptr, self.indices = indptr, indices
        self.reuse = reuse and not bordered and not krylov
        self.pending = None  # a matrix not factored yet (reuse)
        self.factored = False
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
            self.inner = solver(indptr, indices, n, order, pivot)

    def factor(self, jacobian: np.ndarray, shift: float, last_row: np.ndarray | None = None):
        """Factor ``shift I - J`` (J's CSR values ``jacobian``). Raises :class:`Singular`."""
        values = -jacobian
        values[self.diagonal] += shift
        if not self.bordered:
            if self.reuse and self.factored:
                if not np.all(np.isfinite(values)):
                    raise Singular
                self.pending = csr_matrix((values, self.indices, self.indptr),
                                          shape=(self.n, self.n))
                return
            self.pending = None
            self.inner.factor(values)
            self.factored = True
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

    def solve(self, b: np.ndarray, rtol: float = REUSE_RTOL) -> np.ndarray:
        """The solution of the factored system (a new array); ``rtol``: the relative
        residual of a solve with older factors (reuse)."""
        if not self.bordered:
            if self.pending is not None:
                x = preconditioned_gmres(self.pending.dot, self.inner.solve, b, rtol,
                                         REUSE_ITERATIONS)
                if x is not None:
                    return x
                self.inner.factor(self.pending.data)
                self.pending = None
            return self.inner.solve(b)
        m = self.n - 1
        x = self.inner.solve(b[:m])
        last = (b[m] - self.last_row[:m] @ x) / self.denom
        return np.concatenate([x - self.z * last, [last]])
