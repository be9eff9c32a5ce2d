"""Compiled inner loops of the Newton solvers: residual in transformed unknowns
and the coloured finite-difference banded Jacobian.

A PDE's compiled right-hand side reaches these loops as a first-class
function of one fixed signature, :data:`RATES` ``rates(data, out, a, b, c, w)``
(four 1-D arrays: parameters, and work space the kernel may keep between
calls), so the loops are compiled once and cached on
disk, whatever the PDE. :func:`rates_cfunc` wraps a numba kernel into that
form. Transforms are coded as 0 (identity, scaled), 1 (log) and 2 (logit with
an upper bound).
"""

from __future__ import annotations

import math

import numpy as np
from numba import cfunc, njit, types

IDENTITY, LOG, LOGIT = 0, 1, 2
_EPS = math.sqrt(np.finfo(np.float64).eps)
_CBRT_EPS = np.finfo(np.float64).eps ** (1.0 / 3.0)

_A1, _A2 = types.float64[::1], types.float64[:, ::1]
#: ``rates(data, out, a, b, c, w)``: rates of the fields ``data`` (C-contiguous rows) into ``out``
RATES = types.void(_A2, _A2, _A1, _A1, _A1, _A1)
#: ``block(data, lower, diag, upper, a, b, c, w)``: an exact tridiagonal derivative (SteadySpec)
BLOCK = types.void(_A2, _A1, _A1, _A1, _A1, _A1, _A1, _A1)

_CFUNCS: dict[tuple, object] = {}


def rates_cfunc(func):
    """``func(data, out, a, b, c, w)`` (numba) as a :data:`RATES` function; an exception
    inside it (a division by zero on a pole) gives NaN rates instead."""
    key = ("rates", func)
    if key not in _CFUNCS:

        @cfunc(RATES)
        def rates(data, out, a, b, c, w):
            try:
                func(data, out, a, b, c, w)
            except Exception:  # any failure is reported as NaN
                out[:] = np.nan

        _CFUNCS[key] = rates
    return _CFUNCS[key]


def block_cfunc(func):
    """``func(data, lower, diag, upper, a, b, c, w)`` (numba) as a :data:`BLOCK` function."""
    key = ("block", func)
    if key not in _CFUNCS:

        @cfunc(BLOCK)
        def block(data, lower, diag, upper, a, b, c, w):
            try:
                func(data, lower, diag, upper, a, b, c, w)
            except Exception:
                diag[:] = np.nan

        _CFUNCS[key] = block
    return _CFUNCS[key]


def rhs_cfunc(rhs, scalar: bool):
    """A py-pde numba right-hand side ``rhs(data, t)`` as a :data:`RATES` function
    (``scalar``: the state is one ScalarField, data of shape (cells,))."""
    key = ("rhs", rhs, scalar)
    if key not in _CFUNCS:

        @cfunc(RATES)
        def rates(data, out, a, b, c, w):
            try:
                if scalar:
                    out[0, :] = rhs(data[0], 0.0)
                else:
                    out[:] = rhs(data[: out.shape[0]], 0.0)
            except Exception:
                out[:] = np.nan

        _CFUNCS[key] = rates
    return _CFUNCS[key]


@cfunc(BLOCK, cache=True)
def no_block(data, lower, diag, upper, a, b, c, w):
    """Placeholder when a PDE has no exact block."""


@njit(cache=True)
def to_x(y, kinds, scale, upper, x, dxdy):
    """x(y) and dx/dy; rows of ``x`` beyond those of ``y`` receive ``upper - x`` of the
    logit fields in order, to full precision (kernels that take complements use them)."""
    nf, nc = y.shape
    extra = nf
    for f in range(nf):
        for i in range(nc):
            if kinds[f] == IDENTITY:
                x[f, i] = scale[f] * y[f, i]
                dxdy[f, i] = scale[f]
            elif kinds[f] == LOG:
                x[f, i] = math.exp(y[f, i])
                dxdy[f, i] = x[f, i]
            else:
                q = math.exp(-abs(y[f, i]))
                low, high = upper[f] * q / (1.0 + q), upper[f] / (1.0 + q)
                x[f, i], rest = (high, low) if y[f, i] > 0 else (low, high)
                dxdy[f, i] = x[f, i] * rest / upper[f]
                if extra < x.shape[0]:
                    x[extra, i] = rest
        if kinds[f] == LOGIT and extra < x.shape[0]:
            extra += 1


@njit(cache=True)
def residual(rates, a, b, c, w, y, kinds, scale, upper, tscale, cfield, weights, target,
             res, scaled, x, dxdy, rate):
    """R(y) = rate(x(y)) * tscale / (dx/dy); ``scaled`` is the rate per magnitude of x."""
    to_x(y, kinds, scale, upper, x, dxdy)
    rates(x, rate, a, b, c, w)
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
def banded_jacobian(rates, block, a, b, c, w, y, r0, kinds, scale, upper, tscale, cfield,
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
                residual(rates, a, b, c, w, yp, kinds, scale, upper, tscale, cfield, weights,
                         target, back, scaled, x, dxdy, rate)
            for j in range(colour, nc, period):
                yp[f, j] = y[f, j] + steps[j]
            residual(rates, a, b, c, w, yp, kinds, scale, upper, tscale, cfield, weights, target,
                     res, scaled, x, dxdy, rate)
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
        block(x, lower, diag, up, a, b, c, w)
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
def constraint_row(y, kinds, scale, upper, cfield, weights, target, n_order, row):
    """Dense last Jacobian row (interleaved order) of the constraint on ``cfield``."""
    nf, nc = y.shape
    x = np.empty((nf, nc))
    dxdy = np.empty((nf, nc))
    to_x(y, kinds, scale, upper, x, dxdy)
    row[:] = 0.0
    for i in range(nc):
        row[i * n_order + n_order - 1] = weights[i] * dxdy[cfield, i] / target
