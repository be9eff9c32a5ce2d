"""How a PDE describes itself to the steady solver (generic for users' PDEs).

A PDE's compiled right-hand side reaches the solvers as a first-class function
of one fixed signature, :data:`RATES`
``rates(data, out, a, b, c, w, fns)``: the fields ``data`` (rows, C-contiguous;
a 2-D grid's cells flattened in C order) into ``out``, four 1-D arrays the
kernel defines (parameters, and work space it may keep between calls) and the
addresses of the closure-function slots ``fns`` (:mod:`granpde.closures.runtime`).
The solver loops receive the function's address (``cfunc.address``) and compile
once, whatever the PDE. A PDE may also hand the sparse path its own Jacobian
(:data:`JACOBIAN`, ``SteadySpec.exact_jacobian``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import types

from ..closures.runtime import ADDRESSES, function_at

_A1, _A2, _I1 = types.float64[::1], types.float64[:, ::1], types.int64[::1]
#: ``rates(data, out, a, b, c, w, fns)``
RATES = types.void(_A2, _A2, _A1, _A1, _A1, _A1, ADDRESSES)
#: ``block(data, lower, diag, upper, a, b, c, w, fns)``: an exact tridiagonal derivative
BLOCK = types.void(_A2, _A1, _A1, _A1, _A1, _A1, _A1, _A1, ADDRESSES)
#: ``jacobian(data, values, cptr, cidx, a, b, c, w, fns)``: the derivatives of the rates
#: per pair of cells of the sparse path's pattern (see ``SteadySpec.exact_jacobian``)
JACOBIAN = types.void(_A2, _A1, _I1, _I1, _A1, _A1, _A1, _A1, ADDRESSES)
#: compiled code's view of a RATES, BLOCK or JACOBIAN function at a machine address
rates_at = function_at(types.FunctionType(RATES))
block_at = function_at(types.FunctionType(BLOCK))
jacobian_at = function_at(types.FunctionType(JACOBIAN))

TRANSFORMS = ("identity", "log", "logit")


@dataclass(frozen=True)
class FieldSpec:
    """One field's unknown for the steady solver.

    Attributes:
        name: field label.
        transform: ``"identity"``, ``"log"`` (keeps the field > 0) or
            ``"logit"`` (keeps it in (0, upper)).
        scale: typical magnitude of an ``identity`` field (residual scaling).
        upper: upper bound of a ``logit`` field.
    """

    name: str
    transform: str = "identity"
    scale: float = 1.0
    upper: float = 1.0

    def __post_init__(self):
        if self.transform not in TRANSFORMS:
            msg = f"unknown transform {self.transform!r}; known: {', '.join(TRANSFORMS)}"
            raise ValueError(msg)
        if not self.scale > 0 or not self.upper > 0:
            msg = f"scale and upper of field {self.name!r} must be > 0"
            raise ValueError(msg)


@dataclass(frozen=True)
class SteadySpec:
    """What the steady solver needs to know about a PDE.

    Attributes:
        fields: one :class:`FieldSpec` per field, in state order.
        time_scale: a characteristic time [s]; residuals are reported as
            rate * time_scale (dimensionless).
        stencil: cells on each side that a cell's rate depends on.
        reach: the farthest cell a rate next to a wall depends on (default
            ``stencil``; at most ``2 stencil``, the cells it depends on lying
            within ``2 stencil + 1`` neighbours): one-sided wall stencils.
        constraint: ``(field index, weights, target)``: the weighted mean of
            that field is held at target (replaces the field's last equation;
            use it for conserved quantities whose level the equations leave free).
        exact_block: ``(field index, f)`` where the :data:`BLOCK` function
            ``f(data, lower, diag, upper, a, b, c, w, fns)`` (with the arguments
            of the PDE's rate kernel) fills the exact tridiagonal
            derivative of that field's rate with respect to itself; it replaces
            the finite-difference entries (for terms too steep for finite
            differences, such as regularised friction).
        complements: the rate kernel accepts, after the fields, one extra data
            row per ``logit`` field holding ``upper - x`` to full precision (and the
            PDE's ``initial_data(gaps=True)`` returns them too).
        central: central-difference Jacobians (twice the evaluations, exact for
            quadratic terms: steep terms such as regularised friction make forward
            differences too coarse); default on grids finer than 1024 cells.
        cross: on a 2-D grid, a cell's rate depends only on the cells of its row and
            its column within ``stencil`` (a cross, as a 5-point Laplacian), not on the
            whole box: the sparse Jacobian then needs fewer colours.
        difference_step: relative step of the sparse path's finite differences (default
            sqrt(machine epsilon)); rates that change on a scale far below the unknowns'
            own (a regularised yield stress) want a smaller one: the truncation error
            falls with the step, the round-off error grows only as epsilon / step.
        pivot_threshold: the sparse direct solve's diagonal pivot threshold (SuperLU's
            ``diag_pivot_thresh``; default 1, partial pivoting): a smaller one keeps the
            diagonal pivots of the nested-dissection order where an equation depends far
            more strongly on a neighbour's unknown than on its own (the fill, and so the
            factor's cost, then stays that of the order).
        exact_jacobian: a :data:`JACOBIAN` function
            ``f(data, values, cptr, cidx, a, b, c, w, fns)`` (the rate kernel's
            arguments) that replaces the sparse path's finite differences: for each cell
            i, each cell j = ``cidx[cptr[i] + k]`` of its pattern row (the cells its rate
            depends on, :class:`~granpde.solvers.sparse_jacobian.Pattern`) and each pair
            of fields g, f it sets ``values[(cptr[i] + k) nf^2 + g nf + f]`` to
            d rate_g(i) / d data_f(j). Called at every Jacobian evaluation, it may keep
            state in the work array ``w`` and return a Newton matrix other than the
            plain derivative (a primal-dual linearisation, :mod:`.cylinder_viscous`): the
            solver's answer depends only on the rates, the matrix only on the path there.
            Used on the sparse path (2-D grids, or ``method="sparse"``).
    """

    fields: tuple[FieldSpec, ...]
    time_scale: float = 1.0
    stencil: int = 1
    reach: int | None = None
    constraint: tuple[int, np.ndarray, float] | None = None
    exact_block: tuple[int, object] | None = None
    complements: bool = False
    central: bool | None = None
    cross: bool = False
    difference_step: float | None = None
    pivot_threshold: float | None = None
    exact_jacobian: object | None = None

    @classmethod
    def default(cls, state) -> SteadySpec:
        """Identity transforms scaled by each field's magnitude: for any py-pde PDE."""
        fields = []
        for i, f in enumerate(getattr(state, "fields", [state])):
            scale = float(np.max(np.abs(f.data))) or 1.0
            fields.append(FieldSpec(f.label or f"field{i}", scale=scale))
        return cls(tuple(fields))
