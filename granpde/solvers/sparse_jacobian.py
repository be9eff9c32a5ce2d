"""Sparse finite-difference Jacobians by colouring, for the steady solver on 1-D and 2-D
grids.

A cell's rate depends on the cells of its stencil (:class:`~granpde.pdes.spec.SteadySpec`:
``stencil`` cells on each side, next to a wall up to ``reach`` in a window of
``2 stencil + 1`` cells as on the banded path; on a 2-D grid the whole box or only the
``cross``). Cells whose stencils share no row get one colour, so one residual evaluation
per field and colour perturbs them all: the colouring is structured (cell index modulo
the period in each direction; ``(i + 2 j) mod 5`` for the 5-point cross), and on a 1-D
grid it is the banded path's, so both paths see the same finite differences.

The unknowns are interleaved per cell (``cell * fields + position``, the positions
permuted so that a constrained field comes last); the matrix is CSR with sorted columns,
its values filled by the compiled :func:`coloured_jacobian` (cached on disk, any PDE), or
by :func:`exact_jacobian` from a PDE's own derivatives (``SteadySpec.exact_jacobian``).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property, lru_cache

import numpy as np
from numba import njit

from ..core import to_x
from ..pdes.spec import block_at, jacobian_at, rates_at
from ._compiled import _CBRT_EPS, _EPS, residual


def axis_dependencies(n: int, stencil: int, reach: int) -> list[np.ndarray]:
    """Per index of an axis of ``n`` cells, the indices its rate depends on: the window of
    ``2 stencil + 1`` cells around it (shifted inward at the ends), within ``reach``."""
    period = 2 * stencil + 1
    if n < period:
        msg = f"a stencil of {stencil} needs at least {period} cells along each axis, got {n}"
        raise ValueError(msg)
    out = []
    for i in range(n):
        lo = min(max(i - stencil, 0), n - period)
        window = np.arange(lo, lo + period)
        out.append(window[np.abs(window - i) <= reach])
    return out


@dataclass(frozen=True)
class Pattern:
    """The cell-level sparsity of a PDE's rates on a grid of ``shape`` and its colouring."""

    shape: tuple[int, ...]
    stencil: int = 1
    reach: int = 1
    cross: bool = False

    def __post_init__(self):
        if len(self.shape) not in (1, 2):
            msg = f"the sparse Jacobian handles 1-D and 2-D grids, got shape {self.shape}"
            raise ValueError(msg)
        if len(self.shape) == 2 and self.reach != self.stencil:
            msg = "on 2-D grids reach must equal stencil"
            raise ValueError(msg)

    @property
    def cells(self) -> int:
        return int(np.prod(self.shape))

    @cached_property
    def neighbours(self) -> tuple[np.ndarray, np.ndarray]:
        """CSR (pointer, indices) of the cells each cell's rate depends on (sorted)."""
        if len(self.shape) == 1:
            rows = axis_dependencies(self.shape[0], self.stencil, self.reach)
            ptr = np.concatenate([[0], np.cumsum([r.size for r in rows])])
            return ptr.astype(np.int64), np.concatenate(rows).astype(np.int64)
        for n in self.shape:
            axis_dependencies(n, self.stencil, self.reach)  # checks the size
        nr, nz = self.shape
        s = self.stencil
        i, j = (a.ravel() for a in np.meshgrid(np.arange(nr), np.arange(nz), indexing="ij"))
        offsets = [(di, dj) for di in range(-s, s + 1) for dj in range(-s, s + 1)
                   if not self.cross or di == 0 or dj == 0]  # lexicographic: sorted columns
        cols = np.stack([(i + di) * nz + j + dj for di, dj in offsets], axis=1)
        valid = np.stack([(i + di >= 0) & (i + di < nr) & (j + dj >= 0) & (j + dj < nz)
                          for di, dj in offsets], axis=1)
        ptr = np.concatenate([[0], np.cumsum(valid.sum(axis=1))])
        return ptr.astype(np.int64), cols[valid].astype(np.int64)

    @cached_property
    def transpose(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Per cell j: the rows i that depend on it and j's position in row i's list."""
        ptr, idx = self.neighbours
        rows = np.repeat(np.arange(self.cells), np.diff(ptr))
        position = np.arange(idx.size) - ptr[rows]
        order = np.argsort(idx, kind="stable")
        tptr = np.concatenate([[0], np.cumsum(np.bincount(idx, minlength=self.cells))])
        return tptr.astype(np.int64), rows[order].astype(np.int64), \
            position[order].astype(np.int64)

    @cached_property
    def colours(self) -> np.ndarray:
        """Colour of each cell: no row depends on two cells of one colour."""
        period = 2 * self.stencil + 1
        if len(self.shape) == 1:
            return np.arange(self.shape[0]) % period
        nr, nz = self.shape
        i, j = np.meshgrid(np.arange(nr), np.arange(nz), indexing="ij")
        if self.cross and self.stencil == 1:
            return ((i + 2 * j) % 5).ravel()
        return ((i % period) * period + j % period).ravel()

    @cached_property
    def colour_groups(self) -> tuple[np.ndarray, np.ndarray]:
        """CSR (pointer, cells) of the cells of each colour."""
        colours = self.colours
        order = np.argsort(colours, kind="stable")
        counts = np.bincount(colours)
        return np.concatenate([[0], np.cumsum(counts)]).astype(np.int64), \
            order.astype(np.int64)

    def matrix_structure(self, fields: int) -> tuple[np.ndarray, np.ndarray]:
        """CSR (indptr, indices) of the Jacobian of ``fields`` interleaved fields: row
        ``i * fields + q`` holds the columns ``j * fields + p`` of the cells j of cell i's
        list, for every position p."""
        ptr, idx = self.neighbours
        cols = (idx[:, None] * fields + np.arange(fields)).ravel()  # one cell row's columns
        starts = np.repeat(fields * ptr[:-1], fields)
        lengths = np.repeat(fields * np.diff(ptr), fields)
        indptr = np.concatenate([[0], np.cumsum(lengths)]).astype(np.int64)
        take = np.repeat(starts - indptr[:-1], lengths) + np.arange(indptr[-1])
        return indptr, cols[take].astype(np.int64)

    @cached_property
    def dissection(self) -> np.ndarray:
        """A fill-reducing order of the cells: nested dissection of a 2-D grid (each block
        cut by a grid line across its longer side, the line numbered after both halves;
        measured 2.5x faster SuperLU factors than COLAMD on 128 x 128 kinetic cells), the
        natural order of a 1-D grid (already banded)."""
        if len(self.shape) == 1:
            return np.arange(self.shape[0])
        out: list[np.ndarray] = []
        blocks = [np.arange(self.cells).reshape(self.shape)]
        stack = [(blocks[0], False)]
        while stack:  # iterative post-order: halves first, then their separator
            block, done = stack.pop()
            if done or block.size <= 16:
                out.append(block.ravel())
                continue
            a, b = block.shape
            if a >= b:
                m = a // 2
                parts = (block[:m], block[m + 1:], block[m:m + 1])
            else:
                m = b // 2
                parts = (block[:, :m], block[:, m + 1:], block[:, m:m + 1])
            stack.append((parts[2], True))
            stack.extend((part, False) for part in parts[1::-1] if part.size)
        return np.concatenate(out)

    def is_valid_colouring(self) -> bool:
        """Whether no row depends on two cells of the same colour."""
        ptr, idx = self.neighbours
        colours = self.colours
        return all(np.unique(colours[idx[ptr[i]:ptr[i + 1]]]).size == ptr[i + 1] - ptr[i]
                   for i in range(self.cells))


@njit(cache=True)
def coloured_jacobian(rates_address, block_address, a, b, c, w, fns, y, r0, kinds, scale, upper,
                      tscale, cfield, weights, target, complements, exact_field, central, step,
                      order, group_ptr, group_cells, cptr, cidx, tptr, trow, tpos, values):
    """CSR values of dR/dy (structure of :meth:`Pattern.matrix_structure`) by finite
    differences, field by field and colour by colour as the banded path (forward, or
    ``central``; relative step ``step``, or if 0 the banded path's); the tridiagonal
    self-derivative of ``exact_field`` (if >= 0, 1-D grids) from ``block``; the rate and
    block functions come as machine addresses."""
    rates, block = rates_at(rates_address), block_at(block_address)
    nf, nc = y.shape
    pos = np.empty(nf, dtype=np.int64)
    for p in range(nf):
        pos[order[p]] = p
    yp = y.copy()
    res = np.empty_like(y)
    back = r0.copy()
    scaled = np.empty_like(y)
    x = np.empty((nf + complements, nc))
    dxdy = np.empty_like(y)
    rate = np.empty_like(y)
    steps = np.zeros(nc)
    rel = step if step > 0.0 else _CBRT_EPS if central else _EPS
    span = 2.0 if central else 1.0
    for f in range(nf):
        for colour in range(group_ptr.size - 1):
            cells = group_cells[group_ptr[colour]:group_ptr[colour + 1]]
            for j in cells:
                steps[j] = rel * max(abs(y[f, j]), 1.0)
            if central:
                for j in cells:
                    yp[f, j] = y[f, j] - steps[j]
                residual(rates, a, b, c, w, fns, yp, kinds, scale, upper, tscale, cfield,
                         weights, target, back, scaled, x, dxdy, rate)
            for j in cells:
                yp[f, j] = y[f, j] + steps[j]
            residual(rates, a, b, c, w, fns, yp, kinds, scale, upper, tscale, cfield, weights,
                     target, res, scaled, x, dxdy, rate)
            for j in cells:
                yp[f, j] = y[f, j]
            for j in cells:
                for t in range(tptr[j], tptr[j + 1]):
                    i, k = trow[t], tpos[t]
                    deg = cptr[i + 1] - cptr[i]
                    for g in range(nf):
                        start = nf * nf * cptr[i] + pos[g] * deg * nf
                        values[start + k * nf + pos[f]] = (res[g, i] - back[g, i]) / (
                            span * steps[j])
    if exact_field >= 0:
        to_x(y, kinds, scale, upper, x, dxdy)
        lower, diag, up = np.zeros(nc), np.zeros(nc), np.zeros(nc)
        block(x, lower, diag, up, a, b, c, w, fns)
        p = pos[exact_field]
        d = dxdy[exact_field]
        for i in range(nc):
            deg = cptr[i + 1] - cptr[i]
            start = nf * nf * cptr[i] + p * deg * nf
            for k in range(deg):
                j = cidx[cptr[i] + k]
                if j == i:
                    values[start + k * nf + p] = diag[i] * (tscale / d[i]) * d[i]
                elif j == i + 1:
                    values[start + k * nf + p] = up[i] * tscale / d[i] * d[j]
                elif j == i - 1:
                    values[start + k * nf + p] = lower[i] * tscale / d[i] * d[j]


@njit(cache=True)
def exact_jacobian(jacobian_address, a, b, c, w, fns, y, kinds, scale, upper, tscale,
                   complements, order, cptr, cidx, blocks, values):
    """CSR values of dR/dy (structure of :meth:`Pattern.matrix_structure`) from the PDE's
    :data:`~granpde.pdes.spec.JACOBIAN` function at this address (its per-cell-pair
    derivatives in ``blocks``), in the residual's scaling: dR_i/dy_j = tscale /
    (dx/dy)_i * d rate_i / dx_j * (dx/dy)_j."""
    jacobian = jacobian_at(jacobian_address)
    nf, nc = y.shape
    pos = np.empty(nf, dtype=np.int64)
    for p in range(nf):
        pos[order[p]] = p
    x = np.empty((nf + complements, nc))
    dxdy = np.empty_like(y)
    to_x(y, kinds, scale, upper, x, dxdy)
    jacobian(x, blocks, cptr, cidx, a, b, c, w, fns)
    for i in range(nc):
        deg = cptr[i + 1] - cptr[i]
        for k in range(deg):
            j = cidx[cptr[i] + k]
            for g in range(nf):
                start = nf * nf * cptr[i] + pos[g] * deg * nf + k * nf
                for f in range(nf):
                    values[start + pos[f]] = blocks[(cptr[i] + k) * nf * nf + g * nf + f] \
                        * tscale / dxdy[g, i] * dxdy[f, j]


@lru_cache(maxsize=32)
def pattern(shape: tuple[int, ...], stencil: int = 1, reach: int = 1,
            cross: bool = False) -> Pattern:
    """The :class:`Pattern` of a grid (shared by all solves on it)."""
    return Pattern(tuple(shape), stencil, reach, cross)
