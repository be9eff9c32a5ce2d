"""The pseudo-transient continuation loop of the sparse steady path.

The algorithm of the compiled banded loop (:func:`._ptc.ptc`, its constants imported
from there) step for step -- implicit-Euler pseudo-time steps solved by Newton, chord
steps while the iteration contracts fast, the same pseudo-time-step control and stall
test -- with a coloured sparse finite-difference Jacobian (:mod:`.sparse_jacobian`) and
a sparse direct or Krylov solve (:mod:`.sparse_linear`): so on a 1-D problem both paths
take the same iterates. Two departures, neither on a 1-D problem with finite-difference
Jacobians: on 2-D grids the stall test comes after one step without progress instead of
:data:`~._ptc.STALL`; a PDE's own Jacobian (``SteadySpec.exact_jacobian``) is taken fresh
at every Newton iteration, its systems solved with earlier factors as a preconditioner
(:class:`~.sparse_linear.SparseSystem` ``reuse``). The residual and the Jacobian fill are
compiled; this loop only orchestrates them and the linear solves.
"""

from __future__ import annotations

import numpy as np

from ..closures.runtime import CompiledOnUse
from ._compiled import constraint_row
from ._ptc import (
    CHORD_INNER,
    CHORD_RATE,
    COLLAPSED,
    CONVERGED,
    HELD,
    HELD_STEPS,
    MAX_DTAU,
    MAX_INNER,
    MAX_ITER,
    NEWTON_DTAU,
    STALL,
    STALLED,
    STEP_TOL,
    held,
)
from .sparse_jacobian import coloured_jacobian, exact_jacobian, pattern
from .sparse_linear import KRYLOV_UNKNOWNS, REUSE_RTOL, Singular, SparseSystem

METHODS = ("auto", "direct", "krylov")
#: loosest relative residual of a linear solve with older factors (inexact Newton)
REUSE_LOOSE = 1e-2
#: from this many unknowns on 2-D grids, a new matrix's systems are first solved with the
#: last factors as a preconditioner (:class:`SparseSystem` ``reuse``): measured 1.5x faster
#: kinetic 128^2 cells (a factorisation 0.35 s, a triangular solve 12 ms); below, factors
#: are cheap
REUSE_UNKNOWNS = 10_000


def spec_step(spec) -> float:
    """The spec's relative finite-difference step (0: the default)."""
    return spec.difference_step or 0.0


class SparseNewton:
    """Residual, coloured Jacobian and factored ``I / dtau - J`` of a steady problem."""

    def __init__(self, problem, method: str = "auto"):
        if method not in METHODS:
            msg = f"linear method must be one of {', '.join(METHODS)}, got {method!r}"
            raise ValueError(msg)
        self.p = problem
        nf, nc = problem.shape
        spec = problem.spec
        self.pattern = pattern(problem.grid_shape, spec.stencil, problem.reach, spec.cross)
        self.indptr, self.indices = self.pattern.matrix_structure(nf)
        self.values = np.zeros(self.indices.size)
        self.bordered = problem.cfield >= 0
        krylov = method == "krylov" or (method == "auto" and nf * nc >= KRYLOV_UNKNOWNS)
        cells = self.pattern.dissection
        order = (cells[:, None] * nf + np.arange(nf)).ravel() if len(problem.grid_shape) == 2 \
            else None
        exact = spec.exact_jacobian
        self.exact = exact.get() if isinstance(exact, CompiledOnUse) else exact
        if self.exact is not None:
            self.blocks = np.zeros(self.indices.size)
        #: a PDE's own Jacobian is cheap and may carry state (a dual variable): every
        #: Newton iteration takes a fresh one (no chord steps)
        self.fresh = self.exact is not None
        reuse = len(problem.grid_shape) == 2 and nf * nc >= REUSE_UNKNOWNS
        self.system = SparseSystem(self.indptr, self.indices, bordered=self.bordered,
                                   krylov=krylov, order=order, reuse=reuse,
                                   pivot=spec.pivot_threshold)
        self.method = "krylov" if krylov else "direct"
        self.row = np.zeros(nf * nc)
        self.central = problem.central
        self.tol = 0.0  # the loop's residual threshold (set by ptc)
        #: steps without halving the best residual before the round-off test (a plain
        #: Newton step below STEP_TOL): the banded path's count on 1-D grids, one on 2-D
        #: grids, where the residual's round-off floor lies above tol from ~100^2 cells on
        #: (the kinetic cells: 3e-9 at 128^2) and every step costs a factorisation
        self.stall_steps = STALL if len(problem.grid_shape) == 1 else 1

    def residual(self, y) -> float:
        """R(y) into ``p.res``; returns max |scaled residual|."""
        self.res = self.p.residual(y)
        self.norm = float(np.max(np.abs(self.p.scaled)))
        return self.norm

    def jacobian(self, y) -> None:
        p = self.p
        cptr, cidx = self.pattern.neighbours
        if self.exact is not None:
            exact_jacobian(self.exact.address, *p.args, p.fns, y, p.kinds, p.transforms.scale,
                           p.transforms.upper, p.spec.time_scale, p.complements, p.order_array,
                           cptr, cidx, self.blocks, self.values)
        else:
            self._coloured(y, cptr, cidx)
        if self.bordered:
            constraint_row(y, p.kinds, p.transforms.scale, p.transforms.upper, p.cfield,
                           p.weights, p.target, p.shape[0], self.row)

    def _coloured(self, y, cptr, cidx):
        p = self.p
        ptr, cells = self.pattern.colour_groups
        tptr, trow, tpos = self.pattern.transpose
        coloured_jacobian(p.rates.address, p.block.address, *p.args, p.fns, y, self.res,
                          *p._common(), p.complements, p.exact_field, self.central,
                          spec_step(p.spec), p.order_array, ptr,
                          cells, cptr, cidx, tptr, trow, tpos, self.values)

    def factor(self, shift: float) -> bool:
        try:
            self.system.factor(self.values, shift, self.row if self.bordered else None)
        except Singular:
            return False
        return True

    def solve(self, step: np.ndarray) -> np.ndarray:
        """The correction for the right side ``step`` (fields, cells), deinterleaved."""
        rhs = self.p.interleave(step)
        if self.bordered:
            rhs[-1] = -self.res[self.p.cfield, -1]
        # with older factors, an inexact Newton step: a linear residual below a tenth of
        # the nonlinear one keeps the quadratic convergence, and one below a tenth of tol
        # is all the last step needs
        size = float(np.sqrt(rhs @ rhs))
        rtol = min(REUSE_LOOSE, max(0.1 * self.norm, 0.1 * self.tol / size if size > 0 else 1.0,
                                    REUSE_RTOL))
        try:
            return self.p.deinterleave(self.system.solve(rhs, rtol))
        except Singular:
            return np.full(self.p.shape, np.nan)

    def newton_size(self, y) -> float:
        """Largest entry of the plain Newton correction at y (inf if singular)."""
        self.jacobian(y)
        if not self.factor(0.0):
            return np.inf
        return float(np.max(np.abs(self.solve(self.res))))


def ptc(newton: SparseNewton, y, *, tol, floor_tol, max_iter, dtau, max_step, history):
    """Steady state of R(y) = 0 from ``y`` (updated in place): the loop of
    :func:`._ptc.ptc`. Returns ``(status, iterations, jacobians, residual norm, last pseudo
    time step)``."""
    newton.tol = tol
    norm = newton.residual(y)
    history[0] = norm
    if norm < tol:
        return CONVERGED, 0, 0, norm, dtau  # a warm start that is steady already
    jacobians = 1
    newton.jacobian(y)
    jac_at_start, chord = True, False
    best, stall = norm, 0
    hold, hold_from = 0, norm
    lu_jacobians, lu_dtau = 0, 0.0
    for iteration in range(1, max_iter + 1):
        stalled = False
        if stall >= newton.stall_steps and norm < floor_tol:
            jacobians += 1
            jac_at_start = True
            stalled = newton.newton_size(y) < STEP_TOL
            lu_jacobians = 0
        if not stalled and stall >= newton.stall_steps:
            stall = 0
        if norm < tol or stalled:
            return (STALLED if stalled and norm >= tol else CONVERGED), iteration - 1, \
                jacobians, norm, dtau
        y0, r0 = y.copy(), newton.res.copy()
        while True:
            ok, inner, have_lu, last, stale = False, 0, False, np.inf, False
            exact = factored = False
            y[:] = y0
            newton.res = r0.copy()
            for inner in range(1, MAX_INNER + 1):
                factored = not have_lu
                if factored:
                    if inner == 1 and (jac_at_start or chord):
                        exact = jac_at_start
                        stale = not exact
                        if lu_jacobians == jacobians and NEWTON_DTAU <= lu_dtau <= dtau:
                            have_lu = True  # Newton steps: the same factors
                    else:
                        newton.jacobian(y)
                        jacobians += 1
                        exact, jac_at_start = True, inner == 1
                if factored and not have_lu:
                    good = newton.factor(1.0 / dtau)
                    lu_jacobians, lu_dtau = jacobians, dtau
                    if not good and exact:
                        break
                    have_lu = good
                    if not have_lu:
                        lu_jacobians = 0
                        continue  # a stale Jacobian was singular: take a new one
                step = newton.solve(newton.res - (y - y0) / dtau)
                size = float(np.max(np.abs(step)))
                if not np.isfinite(size) or size > last:
                    if factored and exact:
                        break
                    have_lu = False
                    continue
                if size > max_step:
                    step *= max_step / size
                y += step
                newton.residual(y)
                if not np.all(np.isfinite(newton.res)):
                    break
                if size <= 1e-10 + 1e-3 * np.max(np.abs(y - y0)):
                    ok = True
                    break
                if size > 0.3 * last or newton.fresh:
                    have_lu = False
                last = size
            if ok:
                break
            chord = False
            dtau *= 0.25
            if dtau < 1e-12:
                y[:] = y0
                norm = newton.residual(y)
                if norm < floor_tol:
                    jacobians += 1
                    lu_jacobians = 0
                    if newton.newton_size(y) < STEP_TOL:
                        return STALLED, iteration - 1, jacobians, norm, dtau
                return COLLAPSED, iteration - 1, jacobians, norm, dtau
        jac_at_start = False
        last_norm = norm
        norm = float(np.max(np.abs(newton.p.scaled)))
        # a fast step passes its Jacobian on, unless a stale Jacobian's step left most of
        # the residual
        chord = inner <= CHORD_INNER and not (stale and norm > CHORD_RATE * last_norm) \
            and not newton.fresh
        stall = stall + 1 if norm > 0.5 * best else 0
        best = min(best, norm)
        history[iteration] = norm
        work = inner - 2 if stale else inner
        dtau = min(dtau * (10.0 if work <= 2 else 3.0 if work <= 4 else 1.0), MAX_DTAU)
        hold, hold_from = held(hold, hold_from, dtau, norm)
        if hold >= HELD_STEPS:
            return HELD, iteration, jacobians, norm, dtau
    return MAX_ITER, max_iter, jacobians, norm, dtau
