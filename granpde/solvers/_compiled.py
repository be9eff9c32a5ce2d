"""Compiled inner loops of the Newton solvers: residual in transformed unknowns
and the coloured finite-difference banded Jacobian.

``rates(data, out, *args)`` is the PDE's compiled kernel; transforms are coded
as 0 (identity, scaled), 1 (log) and 2 (logit with an upper bound).
"""

from __future__ import annotations

import math
import warnings

import numpy as np
from numba import njit
from numba.core.errors import NumbaExperimentalFeatureWarning

# kernels are passed to these loops as first-class functions, on purpose
warnings.filterwarnings("ignore", "First-class function type", NumbaExperimentalFeatureWarning)

IDENTITY, LOG, LOGIT = 0, 1, 2
_EPS = math.sqrt(np.finfo(np.float64).eps)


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


# functions taking a kernel as argument are compiled per kernel type and not cached on
# disk: the cache index would pickle kernel types that are gone in the next process
@njit
def residual(rates, args, y, kinds, scale, upper, tscale, cfield, weights, target,
             res, scaled, x, dxdy, rate):
    """R(y) = rate(x(y)) * tscale / (dx/dy); ``scaled`` is the rate per magnitude of x."""
    to_x(y, kinds, scale, upper, x, dxdy)
    rates(x, rate, *args)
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


@njit
def banded_jacobian(rates, args, y, r0, kinds, scale, upper, tscale, cfield, weights, target,
                    stencil, order, complements, ab):
    """Band storage ``ab[bw + I - J, J] = dR_I/dy_J`` in cell-interleaved, ``order``-permuted
    unknowns; ``n_fields * (2 stencil + 1)`` residual evaluations; ``complements`` extra
    rows of x for the kernel (see :func:`to_x`)."""
    nf, nc = y.shape
    bw = nf * (stencil + 1) - 1
    period = 2 * stencil + 1
    pos = np.empty(nf, dtype=np.int64)
    for p in range(nf):
        pos[order[p]] = p
    ab[:] = 0.0
    yp = y.copy()
    res = np.empty_like(y)
    scaled = np.empty_like(y)
    x = np.empty((nf + complements, nc))
    dxdy = np.empty_like(y)
    rate = np.empty_like(y)
    steps = np.zeros(nc)
    for colour in range(period):
        for f in range(nf):
            for j in range(colour, nc, period):
                steps[j] = _EPS * max(abs(y[f, j]), 1.0)
                yp[f, j] = y[f, j] + steps[j]
            residual(rates, args, yp, kinds, scale, upper, tscale, cfield, weights, target,
                     res, scaled, x, dxdy, rate)
            for j in range(colour, nc, period):
                yp[f, j] = y[f, j]
            for i in range(nc):
                j = i + (colour - i + stencil) % period - stencil
                if j < 0 or j >= nc:
                    continue
                col = j * nf + pos[f]
                for g in range(nf):
                    row = i * nf + pos[g]
                    ab[bw + row - col, col] = (res[g, i] - r0[g, i]) / steps[j]


@njit
def rhs_adaptor(data, out, rhs):
    """Wrap a py-pde numba right-hand side ``rhs(data, t)`` as ``rates(data, out, rhs)``."""
    out[:] = rhs(data, 0.0)


@njit
def scalar_rhs_adaptor(data, out, rhs):
    """The same for a PDE whose state is one ScalarField (data of shape (cells,))."""
    out[0, :] = rhs(data[0], 0.0)
