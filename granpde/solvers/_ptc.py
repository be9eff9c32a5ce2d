"""The compiled pseudo-transient continuation loop of :func:`~.steady.solve_steady`.

Everything between the first guess and the verdict runs here, in machine
code: implicit-Euler pseudo-time steps solved by Newton (chord steps while
the iteration contracts fast), banded LU with a bordered constraint row, the
pseudo-time-step control and the stall test. The Python side only prepares
the problem and turns the status into a result or an error.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..pdes.spec import block_at, rates_at
from . import banded
from ._compiled import banded_jacobian, constraint_row, residual

CONVERGED, STALLED, MAX_ITER, COLLAPSED, HELD = 0, 1, 2, 3, 4
STALL = 8  # steps without halving the best residual that count as a stall
STEP_TOL = 1e-9  # a plain Newton step below this (in the transformed unknowns) is converged
MAX_INNER = 10  # Newton iterations per pseudo-time step
CHORD_INNER = 3  # a step that took at most this many passes its Jacobian to the next
CHORD_RATE = 0.25  # ... unless a stale Jacobian's step reduced the residual less than this
CENTRAL_CELLS = 1024  # finer grids get central-difference Jacobians by default
#: from this pseudo time step on (in time scales) 1/dtau is negligible beside the slowest
#: rate of the Couette cells (~1e-2): steps are Newton steps, a chord step keeps its factors
NEWTON_DTAU = 1e8
MAX_DTAU = 1e14
#: a loop whose pseudo time step stays below HELD_DTAU (time scales) for HELD_STEPS
#: accepted steps without halving its residual stops (HELD): its steps change nothing
#: (Newton does not converge the implicit step at any larger one), and the 300
#: iterations that follow would report a residual history flat for hundreds of steps
HELD_DTAU, HELD_STEPS = 1e-4, 30
#: a residual within this factor of its round-off floor (:func:`round_off_floor`) is at
#: that floor (the diagnosis of a failure); such a state is NOT accepted above
#: ``floor_tol``: on the wide dense-limit hard case, states whose Newton correction was
#: below STEP_TOL at their floor held stresses 5-60 % off the exact one (64-512 cells)
FLOOR_FACTOR = 10.0
_EPS = np.finfo(np.float64).eps


@njit(cache=True)
def held(count, since, dtau, norm):
    """The hold counter after a step (and the residual it counts from): steps at a pseudo
    time step below HELD_DTAU that have not halved the residual since the hold began."""
    if dtau < HELD_DTAU and norm > 0.5 * since:
        return count + 1, since
    return 0, norm


@njit(cache=True)
def round_off_floor(jac, bw, y, order, kinds, upper, dxdy):
    """The residual's round-off floor at ``y``: the largest change of a scaled rate that
    a change of every unknown by one rounding error (eps max(|y|, 1)) makes, from the
    banded Jacobian (interleaved rows); scaled as the convergence norm (a logit row by
    dx/dy / upper)."""
    nf, nc = y.shape
    n = nf * nc
    worst = 0.0
    for i in range(n):
        total = 0.0
        for j in range(max(0, i - bw), min(n, i + bw + 1)):
            total += abs(jac[bw + i - j, j]) * max(abs(y[order[j % nf], j // nf]), 1.0)
        f, cell = order[i % nf], i // nf
        ratio = dxdy[f, cell] / upper[f] if kinds[f] == 2 else 1.0
        worst = max(worst, _EPS * total * ratio)
    return worst


@njit(cache=True)
def _interleave(v, order, out):
    nf, nc = v.shape
    for i in range(nc):
        for p in range(nf):
            out[i * nf + p] = v[order[p], i]


@njit(cache=True)
def _deinterleave(v, order, out):
    nf, nc = out.shape
    for i in range(nc):
        for p in range(nf):
            out[order[p], i] = v[i * nf + p]


@njit(cache=True)
def ptc(rates_address, block_address, a, b, c, w, fns, y, kinds, scale, upper, tscale,
        cfield, weights, target, stencil, reach, order, complements, exact_field, central,
        local, tol, floor_tol, max_iter, dtau, max_step, history):
    """Steady state of R(y) = 0 from ``y`` (updated in place), for the rate and exact-block
    functions at these addresses (``central``: central-difference Jacobians).

    ``local``: local pseudo time steps, ``(y - y_old) D / dtau = R(y)`` with ``D`` the
    magnitude of the Jacobian's diagonal where it exceeds 1 (taken at the first
    factorisation of each step): an unknown whose own rate is faster than the time scale
    steps by ``dtau`` of its own relaxation time, so one stiff cell (a jammed or a cold
    one) does not hold the pseudo time step of all the others down.

    Returns ``(status, iterations, jacobians, residual norm, round-off floor, last pseudo
    time step)`` (HELD: the pseudo time step stayed below HELD_DTAU for HELD_STEPS steps
    without progress; the floor at the last stall test or where it stopped unconverged,
    NaN otherwise);
    ``history`` receives the norm at the start and after each step. A state whose
    residual stopped falling is accepted (STALLED) where its residual is below
    ``floor_tol`` and the plain Newton correction below STEP_TOL.
    """
    rates, block = rates_at(rates_address), block_at(block_address)
    nf, nc = y.shape
    n = nf * nc
    bw = nf * (reach + 1) - 1
    bordered = cfield >= 0
    jac = np.empty((2 * bw + 1, n))
    mat = np.empty((2 * bw + 1, n))
    lu = np.empty((3 * bw + 1, n))
    piv = np.empty(n, dtype=np.int64)
    z = np.empty(n)
    row = np.zeros(n)
    rhs = np.empty(n)
    step = np.empty((nf, nc))
    res = np.empty((nf, nc))
    scaled = np.empty((nf, nc))
    x = np.empty((nf + complements, nc))
    dxdy = np.empty((nf, nc))
    rate = np.empty((nf, nc))
    y0 = y.copy()
    r0 = np.empty((nf, nc))
    dscale = np.ones(n)  # D of the local pseudo time step (interleaved), ones if not local
    dfield = np.ones((nf, nc))  # ... by field and cell

    def evaluate(v):
        residual(rates, a, b, c, w, fns, v, kinds, scale, upper, tscale, cfield, weights, target,
                 res, scaled, x, dxdy, rate)
        return np.max(np.abs(scaled))

    def jacobian(v):
        banded_jacobian(rates, block, a, b, c, w, fns, v, res, kinds, scale, upper, tscale, cfield,
                        weights, target, stencil, reach, order, complements, exact_field, central,
                        jac)
        if bordered:
            constraint_row(v, kinds, scale, upper, cfield, weights, target, nf, row)

    def newton_size():
        """Largest entry of the plain Newton correction at y (inf if singular), and the
        round-off floor there."""
        jacobian(y)
        floor = round_off_floor(jac, bw, y, order, kinds, upper, dxdy)
        for i in range(2 * bw + 1):
            for j in range(n):
                mat[i, j] = -jac[i, j]
        denom = banded.factor(mat, bw, row, bordered, lu, piv, z)
        if denom == 0.0:
            return np.inf, floor
        _interleave(res, order, rhs)
        if bordered:
            rhs[n - 1] = -res[cfield, nc - 1]
        banded.solve(lu, bw, piv, row, bordered, z, denom, rhs)
        return np.max(np.abs(rhs)), floor

    norm = evaluate(y)
    history[0] = norm
    if norm < tol:
        return CONVERGED, 0, 0, norm, np.nan, dtau  # a warm start that is steady already
    jacobians = 1
    jacobian(y)  # at y: valid for the first step and its retries
    jac_at_start = True  # the Jacobian was taken at the start of this step
    chord = False  # the last step went fast: start the next with its Jacobian
    best, stall = norm, 0
    hold, hold_from = 0, norm
    floor = np.nan
    lu_jacobians, lu_dtau, lu_denom = 0, 0.0, 1.0  # what the factors in lu are of
    for iteration in range(1, max_iter + 1):
        stalled = False
        if stall >= STALL and norm < floor_tol:
            jacobians += 1
            jac_at_start = True
            size, floor = newton_size()
            stalled = size < STEP_TOL
            lu_jacobians = 0
        if not stalled and stall >= STALL:
            stall = 0
        if norm < tol or stalled:
            return (STALLED if stalled and norm >= tol else CONVERGED), iteration - 1, \
                jacobians, norm, floor, dtau
        y0[:] = y
        r0[:] = res
        while True:
            # one implicit-Euler step (y - y0)/dtau = R(y), by Newton from y0
            ok, inner, have_lu, last, stale = False, 0, False, np.inf, False
            denom, exact, factored = 1.0, False, False
            y[:] = y0
            res[:] = r0
            for inner in range(1, MAX_INNER + 1):
                factored = not have_lu
                if factored:
                    if inner == 1 and (jac_at_start or chord):
                        exact = jac_at_start
                        stale = not exact
                        if lu_jacobians == jacobians and NEWTON_DTAU <= lu_dtau <= dtau:
                            have_lu, denom = True, lu_denom  # Newton steps: same factors
                    else:
                        jacobian(y)
                        jacobians += 1
                        exact, jac_at_start = True, inner == 1
                if factored and not have_lu:
                    if local and inner == 1:
                        for j in range(n):
                            dscale[j] = max(1.0, abs(jac[bw, j]))
                        _deinterleave(dscale, order, dfield)
                    for i in range(2 * bw + 1):
                        for j in range(n):
                            mat[i, j] = -jac[i, j]
                    for j in range(n):
                        mat[bw, j] += dscale[j] / dtau
                    denom = banded.factor(mat, bw, row, bordered, lu, piv, z)
                    lu_jacobians, lu_dtau, lu_denom = jacobians, dtau, denom
                    if denom == 0.0 and exact:
                        break
                    have_lu = denom != 0.0
                    if not have_lu:
                        continue  # a stale Jacobian was singular: take a new one
                for f in range(nf):
                    for i in range(nc):
                        step[f, i] = res[f, i] - dfield[f, i] * (y[f, i] - y0[f, i]) / dtau
                _interleave(step, order, rhs)
                if bordered:
                    rhs[n - 1] = -res[cfield, nc - 1]
                banded.solve(lu, bw, piv, row, bordered, z, denom, rhs)
                _deinterleave(rhs, order, step)
                size = np.max(np.abs(step))
                if not np.isfinite(size) or size > last:
                    if factored and exact:  # no contraction even with a new Jacobian
                        break
                    have_lu = False  # retry from here with a new Jacobian
                    continue
                if size > max_step:
                    step *= max_step / size
                y += step
                evaluate(y)
                if not np.all(np.isfinite(res)):
                    break
                if size <= 1e-10 + 1e-3 * np.max(np.abs(y - y0)):
                    ok = True
                    break
                if size > 0.3 * last:
                    have_lu = False  # slow contraction: refresh the Jacobian
                last = size
            if ok:
                break
            chord = False
            dtau *= 0.25
            if dtau < 1e-12:
                y[:] = y0
                norm = evaluate(y)
                jacobians += 1
                size, floor = newton_size()  # the floor: for the diagnosis of a failure
                stalled = norm < floor_tol and size < STEP_TOL
                return (STALLED if stalled else COLLAPSED), iteration - 1, jacobians, norm, \
                    floor, dtau
        jac_at_start = False
        last_norm = norm
        norm = np.max(np.abs(scaled))
        # a step that went fast passes its Jacobian on, unless it was a stale Jacobian's
        # step that left most of the residual (the linear rate of a chord on a steep term)
        chord = inner <= CHORD_INNER and not (stale and norm > CHORD_RATE * last_norm)
        if norm > 0.5 * best:
            stall += 1
        else:
            stall = 0
        best = min(best, norm)
        history[iteration] = norm
        work = inner - 2 if stale else inner  # a chord start costs about two passes
        dtau = min(dtau * (10.0 if work <= 2 else 3.0 if work <= 4 else 1.0), MAX_DTAU)
        hold, hold_from = held(hold, hold_from, dtau, norm)
        if hold >= HELD_STEPS:
            return HELD, iteration, jacobians + 1, norm, newton_size()[1], dtau
    floor = newton_size()[1]  # for the diagnosis of the failure
    return MAX_ITER, max_iter, jacobians + 1, norm, floor, dtau
