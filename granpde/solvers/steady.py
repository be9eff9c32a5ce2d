"""Steady states by pseudo-transient continuation with Newton (PTC).

Works on any py-pde PDE on a 1-D or 2-D grid: granpde's own classes describe their
unknowns with :meth:`steady_spec` (bounded transforms, scales, a conserved
quantity's constraint); any other :class:`~pde.PDEBase` gets identity
transforms and its numba right-hand side.

Each pseudo-time step is an implicit Euler step ``(y - y_old)/dtau = R(y)``
solved by Newton with a banded finite-difference Jacobian on 1-D grids, a coloured
sparse one on 2-D grids (:mod:`.sparse_ptc`; a bordered solve when a constraint holds
a conserved quantity); ``dtau`` grows when Newton
converges fast and shrinks when it does not, until the steps are plain
Newton on ``R(y) = 0``. A Jacobian is kept while Newton contracts fast, also
into the next step (chord iterations). The whole loop is compiled
(:mod:`._ptc`); this module prepares the problem and reports the outcome.
"""

from __future__ import annotations

import inspect
import time
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from .. import core
from ..closures.runtime import CompiledOnUse, no_functions
from ..pdes.spec import SteadySpec
from . import _compiled, _ptc, sparse_ptc
from .transforms import Transforms

#: the classes of :attr:`SteadyStateError.reason`
REASONS = {
    "no_steady_state": "no steady state exists for these parameters (the evidence is in "
                       "the message)",
    "round_off_floor": "the discrete equations cannot be solved below their round-off "
                       "floor (its level is in the message)",
    "outside_validity": "the state leaves the model's range of validity (which quantity, "
                        "where)",
    "not_converged": "the solver stopped without finding a steady state or evidence "
                     "against one",
}


class SteadyStateError(RuntimeError):
    """The steady solver did not converge; the message carries diagnostics.

    Attributes:
        history: the residual norm at the start and after each step.
        worst: field and cell of the largest residual where it stopped (None if not
            finite).
        reason: the class of the failure, a key of :data:`REASONS`.
        unknowns: the solver's transformed unknowns where it stopped (None if unknown).
        floor: the residual's round-off floor where it was measured (NaN otherwise).
    """

    def __init__(self, message: str, history: list[float], worst: tuple[str, int] | None,
                 *, reason: str = "not_converged", unknowns: np.ndarray | None = None,
                 floor: float = float("nan")):
        if reason not in REASONS:
            msg = f"reason must be one of {', '.join(REASONS)}, got {reason!r}"
            raise ValueError(msg)
        super().__init__(message)
        self.history = history
        self.worst = worst
        self.reason = reason
        self.unknowns = unknowns
        self.floor = floor


@dataclass
class SteadyResult:
    """A converged steady state with its solver record.

    ``state`` is built from ``unknowns`` on first use when not given (grid
    sequencing builds the states of its coarse grids, in ``levels``, only if
    asked).
    """

    _state: object = field(repr=False)
    residual: float
    iterations: int
    seconds: float
    history: list[float] = field(default_factory=list)
    jacobians: int = 0
    stalled: bool = False  # accepted at a round-off floor above tol (see floor_tol)
    unknowns: np.ndarray | None = None  # the solver's transformed unknowns at the solution
    problem: SteadyProblem | None = field(default=None, repr=False, compare=False)
    #: the solutions on the coarser grids of a grid sequence, coarsest first
    levels: list[SteadyResult] = field(default_factory=list, repr=False, compare=False)
    #: the residual's round-off floor where the solver tested for one (NaN otherwise)
    floor: float = float("nan")

    @property
    def state(self):
        """The steady state (a py-pde field or field collection)."""
        if self._state is None:
            self._state = self.problem.state_from_y(self.unknowns)
        return self._state

    @cached_property
    def data(self) -> np.ndarray:
        """The steady state's data (the state's ``data``), without building the state."""
        if self._state is not None or self.unknowns is None:
            return np.asarray(self.state.data)
        x = self.problem.transforms.to_x(self.unknowns)[0]
        return x if self.problem.template is None else x.reshape(self.problem.template.data.shape)

    @property
    def kernel_data(self) -> np.ndarray:
        """The data as the compiled kernels read it, (fields [+ complements], cells): with
        ``upper - x`` of the logit fields appended where the problem solves with
        complements (full precision near a bound), else :attr:`data`."""
        if self.unknowns is None or not self.problem.complements:
            return np.asarray(self.data)
        return self.problem.transforms.to_x(self.unknowns, self.problem.complements)[0]


#: default convergence threshold of max |R|
TOL = 1e-8
#: orders of the steady residual: the PDE's rates, or its high-order steady residuals
ORDERS = (2, 4, 6)
#: a start meets its constraint to this relative error (:meth:`SteadyProblem.meet_constraint`)
CONSTRAINT_TOL = 1e-13
CONSTRAINT_ITERATIONS = 60
#: linear algebra of the Newton steps: banded LU (1-D), sparse LU, ILU-GMRES, or by grid
METHODS = ("auto", "banded", "sparse", "krylov")


_LOADED: set[tuple] = set()


def load(dispatcher, args) -> None:
    """Compile, or load from numba's disk cache, ``dispatcher``'s machine code for these
    arguments now (a no-op once loaded; the check costs microseconds, numba's typing of
    the arguments a millisecond)."""
    key = (dispatcher, *((type(a), a.dtype, a.ndim, a.flags.c_contiguous, a.flags.writeable)
                         if isinstance(a, np.ndarray) else type(a) for a in args))
    if key not in _LOADED:
        sig = tuple(dispatcher.typeof_pyval(a) for a in args)
        if sig not in dispatcher.overloads:
            dispatcher.compile(sig)
        if len(_LOADED) < 64:
            _LOADED.add(key)


def _kernels(pde, state, order: int) -> tuple:
    """``(rates, args, fns)``: the compiled rate function (:data:`~granpde.pdes.spec.RATES`),
    its four array arguments and the closure-function slots, for a granpde PDE or any
    py-pde PDE."""
    if order > 2:
        return pde.high_order_kernel(order)
    if hasattr(pde, "rate_kernel"):
        return pde.rate_kernel()
    rhs = pde.make_pde_rhs(state, backend="numba")
    empty = np.zeros(1)
    shape = state.grid.shape
    scalar = state.data.shape == shape
    if len(shape) == 1:
        return _compiled.rhs_cfunc(rhs, scalar), (empty,) * 4, no_functions()
    return _compiled.grid_rhs_cfunc(rhs, scalar, shape), (empty,) * 4, no_functions()


class SteadyProblem:
    """The residual R(y) (rates of the unknowns times the time scale) of a PDE."""

    def __init__(self, pde, state=None, spec: SteadySpec | None = None, order: int = 2):
        """``state`` (a template of the unknowns' layout) may be omitted for granpde's
        own PDEs, which build states with ``state_from_arrays``. ``order`` 4 or 6 solves
        the PDE's steady residual of that order (``high_order_kernel(order)``) instead of
        its rates."""
        if order not in ORDERS:
            msg = f"order must be one of {ORDERS}, got {order!r}"
            raise ValueError(msg)
        if order > 2 and not hasattr(pde, "high_order_kernel"):
            msg = (f"order={order} needs a PDE with a high_order_kernel(); "
                   f"{type(pde).__name__} has none")
            raise ValueError(msg)
        if state is None and not hasattr(pde, "state_from_arrays"):
            msg = "the steady solver needs a state of this PDE"
            raise ValueError(msg)
        grid = state.grid if state is not None else pde.grid
        if grid.num_axes not in (1, 2) or (state is not None and state.data.shape not in (
                grid.shape, (state.data.shape[0], *grid.shape))):
            msg = ("the steady solver handles scalar fields or collections of them on 1-D and "
                   "2-D grids")
            raise ValueError(msg)
        if order > 2 and grid.num_axes != 1:
            msg = f"order={order} is available on 1-D grids only"
            raise ValueError(msg)
        #: the grid's shape (cells are flattened in C order)
        self.grid_shape = tuple(grid.shape)
        cells = int(np.prod(grid.shape))
        self.pde = pde
        self.spec = spec or (pde.steady_spec(order=order) if order > 2 else pde.steady_spec()
                             if hasattr(pde, "steady_spec") else SteadySpec.default(state))
        stencil = self.spec.stencil
        self.reach = stencil if self.spec.reach is None else self.spec.reach
        if not stencil <= self.reach <= 2 * stencil:
            msg = f"reach must lie in [stencil, 2 stencil] = [{stencil}, {2 * stencil}], got " \
                  f"{self.reach}"
            raise ValueError(msg)
        self.labels = [f.name for f in self.spec.fields]
        self.transforms = Transforms(self.spec)
        self.rates, self.args, self.fns = _kernels(pde, state, order)
        self.exact_field, self.block = -1, _compiled.no_block.get()
        if self.spec.exact_block is not None:
            self.exact_field, block = self.spec.exact_block
            self.block = block.get() if isinstance(block, CompiledOnUse) else block
        self.template = state
        if state is None:
            self.shape = (len(self.spec.fields), cells)
        else:
            scalar = state.data.shape == grid.shape
            self.shape = (1, cells) if scalar else (state.data.shape[0], cells)
        nf = self.shape[0]
        self.kinds = self.transforms.kinds
        self.order = list(range(nf))
        self.cfield, self.weights, self.target = -1, np.zeros(self.shape[1]), 1.0
        if self.spec.constraint is not None:  # the constrained field goes last
            self.cfield, self.weights, self.target = self.spec.constraint
            self.order = [i for i in range(nf) if i != self.cfield] + [self.cfield]
        self.weights = np.ascontiguousarray(self.weights, dtype=float)
        self.order_array = np.array(self.order)
        self.bw = nf * (self.reach + 1) - 1
        self.central = (self.shape[1] > _ptc.CENTRAL_CELLS if self.spec.central is None
                        else self.spec.central)
        self.scaled = np.empty(self.shape)
        self.complements = int(np.sum(self.kinds == _compiled.LOGIT)) if self.spec.complements \
            else 0
        x = np.empty((nf + self.complements, self.shape[1]))
        self._work = [x, np.empty(self.shape), np.empty(self.shape)]

    def meet_constraint(self, y: np.ndarray, tol: float = 0.0) -> None:
        """Shift the constrained field's unknowns uniformly (in place) so that the start
        holds the constraint: a warm start from another fill then begins with the mass
        it must have (a Newton step could only put the difference into the field's
        last cell, whose equation the constraint row replaces, and with steep
        closures, such as frictional pressure near packing, no pseudo time step
        contracts from there). A start within ``tol`` (the solve's) is left alone."""
        if self.cfield < 0:
            return
        c, t = self.cfield, self.transforms
        kinds, scale, upper = t.kinds[c:c + 1], t.scale[c:c + 1], t.upper[c:c + 1]
        row = np.ascontiguousarray(y[c:c + 1])
        trial, x, dxdy = np.empty_like(row), np.empty_like(row), np.empty_like(row)

        def excess(shift):
            np.add(row, shift, out=trial)
            core.to_x(trial, kinds, scale, upper, x, dxdy)
            return self.weights @ x[0] - self.target, self.weights @ dxdy[0]

        low, high, shift = -np.inf, np.inf, 0.0
        for k in range(CONSTRAINT_ITERATIONS):
            value, slope = excess(shift)
            if abs(value) <= (tol if k == 0 else CONSTRAINT_TOL) * abs(self.target):
                break
            low, high = (shift, high) if value < 0 else (low, shift)
            shift -= value / slope if slope > 0 else np.sign(value)
            if not low < shift < high:  # Newton left the bracket: bisect (or widen it)
                shift = 0.5 * (low + high) if np.isfinite(low + high) else (
                    high - 1.0 if np.isfinite(high) else low + 1.0)
        if shift:
            y[c] = row[0] + shift

    def _common(self):
        t = self.transforms
        return (self.kinds, t.scale, t.upper, self.spec.time_scale, self.cfield, self.weights,
                self.target)

    def residual(self, y: np.ndarray) -> np.ndarray:
        """R in state order; with a constraint, its row replaces the field's last cell
        (NaN where the kernel failed, e.g. a value rounded onto a pole)."""
        res = np.empty(self.shape)
        _compiled.residual_at(self.rates.address, *self.args, self.fns,
                              np.ascontiguousarray(y), *self._common(), res, self.scaled,
                              *self._work)
        return res

    def interleave(self, a: np.ndarray) -> np.ndarray:
        return a[self.order].T.ravel()

    def deinterleave(self, v: np.ndarray) -> np.ndarray:
        out = np.empty(self.shape)
        out[self.order] = v.reshape(self.shape[1], self.shape[0]).T
        return out

    def jacobian(self, y: np.ndarray, r0: np.ndarray, *, central: bool = False) -> np.ndarray:
        """dR/dy in band storage (interleaved, permuted unknowns), by forward or central
        differences."""
        ab = np.empty((2 * self.bw + 1, y.size))
        _compiled.banded_jacobian_at(self.rates.address, self.block.address, *self.args,
                                     self.fns, np.ascontiguousarray(y), r0, *self._common(),
                                     self.spec.stencil, self.reach, self.order_array,
                                     self.complements, self.exact_field, central, ab)
        return ab

    def solve(self, y: np.ndarray, *, tol, floor_tol, max_iter, dtau, max_step,
              local: bool = False, method: str = "auto"):
        """Run the loop from ``y`` (updated in place): ``(status, iterations, jacobians,
        residual, round-off floor, history, seconds, last pseudo time step)``; ``local``:
        local pseudo time steps (1-D grids); ``method`` (:data:`METHODS`) picks the linear
        algebra; the seconds are the loop's own (not the loading of its machine code, once
        per process, from numba's disk cache); the floor is NaN where it was not measured
        (2-D grids)."""
        history = np.full(max_iter + 1, np.nan)
        path = self.linear_path(method)
        if path != "banded":
            newton = sparse_ptc.SparseNewton(self, "direct" if path == "sparse" else
                                             "krylov" if path == "krylov" else "auto")
            start = time.perf_counter()
            status, iterations, jacobians, norm, last = sparse_ptc.ptc(
                newton, y, tol=tol, floor_tol=floor_tol, max_iter=max_iter, dtau=dtau,
                max_step=max_step, history=history)
            return (status, iterations, jacobians, norm, np.nan,
                    [float(v) for v in history[:iterations + 1]], time.perf_counter() - start,
                    last)
        args = (self.rates.address, self.block.address, *self.args, self.fns, y,
                *self._common(),
                self.spec.stencil, self.reach, self.order_array, self.complements,
                self.exact_field, self.central, bool(local), tol, floor_tol, max_iter, dtau,
                max_step, history)
        load(_ptc.ptc, args)
        start = time.perf_counter()
        status, iterations, jacobians, norm, floor, last = _ptc.ptc(*args)
        seconds = time.perf_counter() - start
        return (status, iterations, jacobians, norm, floor,
                [float(v) for v in history[:iterations + 1]], seconds, last)

    def linear_path(self, method: str) -> str:
        """``"banded"`` (1-D grids), ``"sparse"`` (direct), ``"krylov"`` or, for
        ``"auto"`` on a 2-D grid, ``"sparse-auto"`` (direct, Krylov from
        :data:`~.sparse_linear.KRYLOV_UNKNOWNS`)."""
        if method not in METHODS:
            msg = f"method must be one of {', '.join(METHODS)}, got {method!r}"
            raise ValueError(msg)
        if method == "banded" and len(self.grid_shape) != 1:
            msg = "method='banded' needs a 1-D grid; use 'sparse' or 'krylov'"
            raise ValueError(msg)
        if self.exact_field >= 0 and len(self.grid_shape) != 1:
            msg = "an exact_block is available on 1-D grids only"
            raise ValueError(msg)
        exact = self.spec.exact_jacobian is not None
        if exact and method == "banded":
            msg = "an exact_jacobian needs the sparse path; use method='sparse' or 'krylov'"
            raise ValueError(msg)
        if method == "auto":
            return "banded" if len(self.grid_shape) == 1 and not exact else "sparse-auto"
        return method

    def worst(self) -> tuple[str, int]:
        """Field and cell of the largest scaled residual of the last evaluation."""
        f, i = np.unravel_index(np.argmax(np.abs(self.scaled)), self.shape)
        return self.labels[f], int(i)

    def state_from_y(self, y: np.ndarray):
        if self.template is None:
            return self.pde.state_from_arrays(*self.transforms.to_x(y)[0])
        out = self.template.copy()
        out.data[...] = self.transforms.to_x(y)[0].reshape(out.data.shape)
        return out


def _first_guess(pde, prob: SteadyProblem) -> np.ndarray:
    """A granpde PDE's first guess as arrays, with the packing gaps (complement rows) where
    the problem takes them and ``initial_data`` gives them: a guess at a jammed state
    rounds nu onto its bound."""
    gaps = prob.complements and "gaps" in inspect.signature(pde.initial_data).parameters
    return np.asarray(pde.initial_data(**({"gaps": True} if gaps else {})), dtype=float)


def solve_steady(
    pde,
    state=None,
    *,
    tol: float = TOL,
    max_iter: int = 300,
    dtau: float = 1e-1,
    max_step: float = 2.0,
    spec: SteadySpec | None = None,
    floor_tol: float = 1e-6,
    unknowns: np.ndarray | None = None,
    order: int = 2,
    method: str = "auto",
    improve: bool | None = None,
    local_dtau: bool = False,
) -> SteadyResult:
    """Steady state of ``pde`` from ``state`` (default: ``pde.initial_state()``).

    Args:
        pde: a py-pde PDE on a 1-D or 2-D grid (granpde's classes or a user's own).
        state: initial guess or warm start (a previous solution); with
            ``unknowns``, only the layout of the state (optional for granpde's PDEs).
            For a PDE with ``state_from_arrays`` (granpde's own) it may be the state's
            data as an array (no field objects are built on the way).
        tol: convergence threshold of max |R|, the rates scaled by the time scale.
        max_iter: maximum number of pseudo-time steps.
        dtau: first pseudo time step, in units of the time scale.
        max_step: largest change of a transformed unknown per Newton iteration.
        spec: override of ``pde.steady_spec()``.
        floor_tol: a state whose residual stopped falling but is below this is
            accepted if the plain Newton correction there is below 1e-9 (the
            residual is then round-off in rates far larger than the state's own
            time scale, as in nearly jammed regions); ``SteadyResult.stalled``
            says so and the residual is reported as it is.
        unknowns: start from these transformed unknowns (``SteadyResult.unknowns``
            of an earlier solve, shape (fields, cells)) instead of ``state``;
            they keep packing gaps that the field values round away.
        order: 2, the PDE's own rates; 4 or 6, its steady residual of that order
            (``pde.high_order_kernel(order)``; best started from a second-order
            solution, as :func:`~granpde.analysis.couette.solve_couette` does).
        method: the linear algebra (:data:`METHODS`): ``"auto"`` is the banded LU on a
            1-D grid and the sparse path on a 2-D grid (coloured sparse Jacobian,
            SuperLU, ILU-preconditioned GMRES for large systems); ``"sparse"`` and
            ``"krylov"`` force one of those (on 1-D grids too: same iterates as banded).
        improve: let a PDE with an ``improve_guess(data)`` method improve the start
            (it returns better data, e.g. some fields made exact for the others, or
            None); default: for its own first guess and for ``unknowns`` (a transfer
            between grids), not for a ``state`` (a warm start is close already).
        local_dtau: local pseudo time steps, each unknown's scaled by its own relaxation
            rate where that is faster than the time scale (see :func:`._ptc.ptc`): for
            states with jammed or cold zones, whose rates are many decades faster than
            the rest's; off by default (on ordinary cells it costs a few more steps).

    Raises:
        SteadyStateError: if it does not converge (with the residual history
            and the field and cell of the largest residual).
    """
    warm = state is not None
    first = None  # a granpde PDE's start as arrays: no state object on the way
    guess = False  # ... its own first guess (taken once the problem is set up)
    if isinstance(state, np.ndarray):
        if not hasattr(pde, "state_from_arrays"):
            msg = (f"state as an array needs a PDE with state_from_arrays(); give "
                   f"{type(pde).__name__} a py-pde field")
            raise ValueError(msg)
        first, state = np.asarray(state, dtype=float), None
    elif unknowns is None and state is None and hasattr(pde, "initial_data"):
        guess = True
    elif state is None and (unknowns is None or not hasattr(pde, "state_from_arrays")):
        state = pde.initial_state()
    prob = SteadyProblem(pde, state, spec, order)
    if guess:
        first = _first_guess(pde, prob)
    if improve is None:  # a first guess or a transfer between grids; not a warm start
        improve = not warm
    improve = improve and order == 2 and hasattr(pde, "improve_guess")
    if unknowns is None:
        x = first if first is not None else np.asarray(state.data, dtype=float)
        rows = prob.shape[0]  # + the packing gaps (complements) where the data holds them
        if prob.complements and x.shape == (rows + prob.complements, prob.shape[1]):
            rows = x.shape[0]
        if x.size != rows * prob.shape[1]:
            msg = f"state must hold {prob.shape[0]} fields of {prob.shape[1]} cells, got " \
                  f"an array of shape {x.shape}"
            raise ValueError(msg)
        x = x.reshape(rows, prob.shape[1])
        prob.transforms.check_domain(x, prob.labels)
        better = pde.improve_guess(np.ascontiguousarray(x)) if improve else None
        y = prob.transforms.to_y(x if better is None else better)
    else:
        y = np.array(unknowns, dtype=float).reshape(prob.shape)
        if not np.all(np.isfinite(y)):
            msg = "unknowns must be finite"
            raise ValueError(msg)
        if improve:  # the data with the packing gaps the unknowns hold (complement rows)
            x = prob.transforms.to_x(y, prob.complements)[0]
            better = pde.improve_guess(np.ascontiguousarray(x))
            if better is not None:
                y = prob.transforms.to_y(better)
    y = np.ascontiguousarray(y)
    prob.meet_constraint(y, tol)
    status, iterations, jacobians, norm, floor, history, seconds, last = prob.solve(
        y, tol=tol, floor_tol=floor_tol, max_iter=max_iter, dtau=dtau, max_step=max_step,
        local=local_dtau, method=method)
    if status in (_ptc.CONVERGED, _ptc.STALLED):
        return SteadyResult(None, norm, iterations, seconds, history, jacobians,
                            status == _ptc.STALLED, y, prob, floor=float(floor))
    prob.residual(y)  # the diagnostics of the state where it stopped
    worst = prob.worst() if np.all(np.isfinite(prob.scaled)) else None
    where = f" in {worst[0]} at cell {worst[1]}" if worst else ""
    trail = ", ".join(f"{v:.2e}" for v in history[-8:])
    if status == _ptc.COLLAPSED:
        msg = (f"pseudo time step collapsed after {iterations} iterations; "
               f"max residual {norm:.3g}{where}; history {trail}")
    elif status == _ptc.HELD:
        msg = (f"pseudo time step held below {_ptc.HELD_DTAU:g} time scales for the last "
               f"{_ptc.HELD_STEPS} of {iterations} steps without halving the residual (Newton "
               f"does not converge a longer implicit step; these change nothing): max "
               f"residual {norm:.3g}{where}; history {trail}")
    else:
        msg = (f"no steady state after {max_iter} iterations (the last pseudo time step "
               f"{last:.3g} time scales): max residual {norm:.3g}{where}; history {trail}")
    raise SteadyStateError(msg, history, worst, unknowns=y, floor=float(floor))
