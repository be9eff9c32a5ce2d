"""Compiled inner loops of the Newton solvers: residual in transformed unknowns
and the coloured finite-difference banded Jacobian.

A PDE's compiled right-hand side reaches these loops as a first-class
function of one fixed signature, :data:`~granpde.pdes.spec.RATES`, so the loops
are compiled once and cached on disk, whatever the PDE; :func:`rhs_cfunc` wraps
a py-pde numba right-hand side into that form. Transforms are coded as in
:mod:`granpde.core` (identity, log, logit).
"""

from __future__ import annotations

import math

import numpy as np
from numba import cfunc, njit

from ..closures.runtime import compiled_on_use
from ..core import IDENTITY, LOG, LOGIT, to_x
from ..pdes.spec import BLOCK, RATES, block_at, rates_at

__all__ = ["IDENTITY", "LOG", "LOGIT", "banded_jacobian", "constraint_row", "grid_rhs_cfunc",
           "no_block", "residual", "rhs_cfunc"]

_EPS = math.sqrt(np.finfo(np.float64).eps)
_CBRT_EPS = np.finfo(np.float64).eps ** (1.0 / 3.0)

_CFUNCS: dict[tuple, object] = {}


def rhs_cfunc(rhs, scalar: bool):
    """A py-pde numba right-hand side ``rhs(data, t)`` as a :data:`RATES` function
    (``scalar``: the state is one ScalarField, data of shape (cells,)); an exception
    inside it gives NaN rates. Compiled once per right-hand side (a py-pde rhs is a new
    function of each PDE)."""
    key = (rhs, scalar)
    if key not in _CFUNCS:
        if len(_CFUNCS) >= 64:  # bounded: drop the oldest
            _CFUNCS.pop(next(iter(_CFUNCS)))

        @cfunc(RATES)
        def rates(data, out, a, b, c, w, fns):
            try:
                if scalar:
                    out[0, :] = rhs(data[0], 0.0)
                else:
                    out[:] = rhs(data[: out.shape[0]], 0.0)
            except Exception:
                out[:] = np.nan

        _CFUNCS[key] = rates
    return _CFUNCS[key]


def grid_rhs_cfunc(rhs, scalar: bool, shape: tuple[int, ...]):
    """:func:`rhs_cfunc` for a grid of ``shape`` (a 2-D grid: the cells flattened in C
    order, as :data:`RATES` passes them)."""
    key = (rhs, scalar, shape)
    if key not in _CFUNCS:
        if len(_CFUNCS) >= 64:
            _CFUNCS.pop(next(iter(_CFUNCS)))
        cells = int(np.prod(shape))

        @cfunc(RATES)
        def rates(data, out, a, b, c, w, fns):
            try:
                rows = out.shape[0]
                if scalar:
                    out[0, :] = rhs(np.ascontiguousarray(data[0]).reshape(shape),
                                    0.0).reshape(cells)
                else:
                    full = np.ascontiguousarray(data[:rows]).reshape((rows, *shape))
                    out[:] = np.ascontiguousarray(rhs(full, 0.0)).reshape((rows, cells))
            except Exception:
                out[:] = np.nan

        _CFUNCS[key] = rates
    return _CFUNCS[key]


@compiled_on_use(BLOCK)
def no_block(data, lower, diag, upper, a, b, c, w, fns):
    """Placeholder when a PDE has no exact block."""


@njit(cache=True)
def residual(rates, a, b, c, w, fns, y, kinds, scale, upper, tscale, cfield, weights, target,
             res, scaled, x, dxdy, rate):
    """R(y) = rate(x(y)) * tscale / (dx/dy); ``scaled`` is the rate per magnitude of x."""
    to_x(y, kinds, scale, upper, x, dxdy)
    rates(x, rate, a, b, c, w, fns)
    nf, nc = y.shape
    for f in range(nf):
        for i in range(nc):
            res[f, i] = rate[f, i] * tscale / dxdy[f, i]
            if kinds[f] == IDENTITY:
                mag = scale[f]
            elif kinds[f] == LOG:
                mag = abs(x[f, i])
            else:
                mag = upper[f]
            scaled[f, i] = rate[f, i] * tscale / mag
    if cfield >= 0:
        total = 0.0
        for i in range(nc):
            total += weights[i] * x[cfield, i]
        res[cfield, nc - 1] = (total - target) / target
        scaled[cfield, nc - 1] = res[cfield, nc - 1]


@njit(cache=True)
def banded_jacobian(rates, block, a, b, c, w, fns, y, r0, kinds, scale, upper, tscale, cfield,
                    weights, target, stencil, reach, order, complements, exact_field, central,
                    ab):
    """Band storage ``ab[bw + I - J, J] = dR_I/dy_J`` in cell-interleaved, ``order``-permuted
    unknowns, ``bw = n_fields (reach + 1) - 1``: a cell's rate depends on ``stencil`` cells
    on each side, and on cells up to ``reach`` (<= 2 stencil) away next to a wall, within
    ``2 stencil + 1`` neighbouring cells; ``n_fields * (2 stencil + 1)`` residual
    evaluations (twice as many for
    ``central`` differences, ~1e-10 instead of ~1e-8 relative accuracy: Newton's
    contraction is this error times the condition number, which grows like cells^2);
    ``complements`` extra rows of x for the kernel (see :func:`to_x`). The tridiagonal
    self-derivative of ``exact_field`` (if >= 0) comes from ``block`` instead."""
    nf, nc = y.shape
    bw = nf * (reach + 1) - 1
    period = 2 * stencil + 1
    pos = np.empty(nf, dtype=np.int64)
    for p in range(nf):
        pos[order[p]] = p
    ab[:] = 0.0
    yp = y.copy()
    res = np.empty_like(y)
    back = r0.copy()
    scaled = np.empty_like(y)
    x = np.empty((nf + complements, nc))
    dxdy = np.empty_like(y)
    rate = np.empty_like(y)
    steps = np.zeros(nc)
    rel = _CBRT_EPS if central else _EPS
    for f in range(nf):  # field by field: a kernel keeping work that depends on some fields
        for colour in range(period):  # (Couette: nu, the last) reuses it for the others
            for j in range(colour, nc, period):
                steps[j] = rel * max(abs(y[f, j]), 1.0)
            if central:
                for j in range(colour, nc, period):
                    yp[f, j] = y[f, j] - steps[j]
                residual(rates, a, b, c, w, fns, yp, kinds, scale, upper, tscale, cfield,
                         weights, target, back, scaled, x, dxdy, rate)
            for j in range(colour, nc, period):
                yp[f, j] = y[f, j] + steps[j]
            residual(rates, a, b, c, w, fns, yp, kinds, scale, upper, tscale, cfield, weights,
                     target, res, scaled, x, dxdy, rate)
            for j in range(colour, nc, period):
                yp[f, j] = y[f, j]
            span = 2.0 if central else 1.0
            for i in range(nc):
                lo = min(max(i - stencil, 0), nc - period)  # the cells row i depends on
                j = lo + (colour - lo) % period
                if j < 0 or j >= nc or abs(j - i) > reach:
                    continue
                col = j * nf + pos[f]
                for g in range(nf):
                    row = i * nf + pos[g]
                    ab[bw + row - col, col] = (res[g, i] - back[g, i]) / (span * steps[j])
    if exact_field >= 0:
        to_x(y, kinds, scale, upper, x, dxdy)
        lower, diag, up = np.zeros(nc), np.zeros(nc), np.zeros(nc)
        block(x, lower, diag, up, a, b, c, w, fns)
        p = pos[exact_field]
        d = dxdy[exact_field]
        for i in range(nc):
            row = i * nf + p
            rescale = tscale / d[i]
            ab[bw, row] = diag[i] * rescale * d[i]
            if i > 0:
                ab[bw - nf, row] = up[i - 1] * tscale / d[i - 1] * d[i]
            if i < nc - 1:
                ab[bw + nf, row] = lower[i + 1] * tscale / d[i + 1] * d[i]


@njit(cache=True)
def residual_at(rates_address, a, b, c, w, fns, y, kinds, scale, upper, tscale, cfield,
                weights, target, res, scaled, x, dxdy, rate):
    """:func:`residual` of the rate function at ``rates_address`` (called from Python)."""
    residual(rates_at(rates_address), a, b, c, w, fns, y, kinds, scale, upper, tscale, cfield,
             weights, target, res, scaled, x, dxdy, rate)


@njit(cache=True)
def banded_jacobian_at(rates_address, block_address, a, b, c, w, fns, y, r0, kinds, scale,
                       upper, tscale, cfield, weights, target, stencil, reach, order,
                       complements, exact_field, central, ab):
    """:func:`banded_jacobian` of the functions at these addresses (called from Python)."""
    banded_jacobian(rates_at(rates_address), block_at(block_address), a, b, c, w, fns, y, r0,
                    kinds, scale, upper, tscale, cfield, weights, target, stencil, reach, order,
                    complements, exact_field, central, ab)


@njit(cache=True)
def constraint_row(y, kinds, scale, upper, cfield, weights, target, n_order, row):
    """Dense last Jacobian row (interleaved order) of the constraint on ``cfield``."""
    nf, nc = y.shape
    x = np.empty((nf, nc))
    dxdy = np.empty((nf, nc))
    to_x(y, kinds, scale, upper, x, dxdy)
    row[:] = 0.0
    for i in range(nc):
        row[i * n_order + n_order - 1] = weights[i] * dxdy[cfield, i] / target
