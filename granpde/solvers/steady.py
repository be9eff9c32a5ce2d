"""Steady states by pseudo-transient continuation with Newton (PTC).

Works on any py-pde PDE on a 1-D grid: granpde's own classes describe their
unknowns with :meth:`steady_spec` (bounded transforms, scales, a conserved
quantity's constraint); any other :class:`~pde.PDEBase` gets identity
transforms and its numba right-hand side.

Each pseudo-time step is an implicit Euler step ``(y - y_old)/dtau = R(y)``
solved by Newton with a banded finite-difference Jacobian (a bordered solve
when a constraint holds a conserved quantity); ``dtau`` grows when Newton
converges fast and shrinks when it does not, until the steps are plain
Newton on ``R(y) = 0``.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ..pdes.spec import SteadySpec
from . import _compiled
from .banded import BandedLU
from .transforms import Transforms


class SteadyStateError(RuntimeError):
    """The steady solver did not converge; the message carries diagnostics."""

    def __init__(self, message: str, history: list[float], worst: tuple[str, int] | None):
        super().__init__(message)
        self.history = history
        self.worst = worst


@dataclass
class SteadyResult:
    """A converged steady state with its solver record."""

    state: object
    residual: float
    iterations: int
    seconds: float
    history: list[float] = field(default_factory=list)
    jacobians: int = 0
    stalled: bool = False  # accepted at a round-off floor above tol (see floor_tol)


def _rate_kernel(pde, state) -> tuple[Callable, tuple]:
    """The compiled ``rates(data, out, *args)`` of a granpde PDE or any py-pde PDE."""
    if hasattr(pde, "rate_kernel"):
        return pde.rate_kernel()
    rhs = pde.make_pde_rhs(state, backend="numba")
    if state.data.ndim == 1:
        return _compiled.scalar_rhs_adaptor, (rhs,)
    return _compiled.rhs_adaptor, (rhs,)


_KINDS = {"identity": _compiled.IDENTITY, "log": _compiled.LOG, "logit": _compiled.LOGIT}


class SteadyProblem:
    """The residual R(y) (rates of the unknowns times the time scale) of a PDE."""

    def __init__(self, pde, state, spec: SteadySpec | None = None):
        if state.grid.num_axes != 1 or state.data.ndim not in (1, 2) or (
                state.data.ndim == 2 and state.data.shape[1:] != state.grid.shape):
            msg = "the steady solver handles scalar fields or collections of them on 1-D grids"
            raise ValueError(msg)
        self.spec = spec or (pde.steady_spec() if hasattr(pde, "steady_spec")
                             else SteadySpec.default(state))
        self.labels = [f.name for f in self.spec.fields]
        self.transforms = Transforms(self.spec)
        self.rates, self.args = _rate_kernel(pde, state)
        self.template = state
        self.shape = (1, state.data.size) if state.data.ndim == 1 else state.data.shape
        nf = self.shape[0]
        self.kinds = np.array([_KINDS[f.transform] for f in self.spec.fields])
        self.order = list(range(nf))
        self.cfield, self.weights, self.target = -1, np.zeros(self.shape[1]), 1.0
        if self.spec.constraint is not None:  # the constrained field goes last
            self.cfield, self.weights, self.target = self.spec.constraint
            self.order = [i for i in range(nf) if i != self.cfield] + [self.cfield]
        self.order_array = np.array(self.order)
        self.bw = nf * (self.spec.stencil + 1) - 1
        self.scaled = np.empty(self.shape)
        self.complements = int(np.sum(self.kinds == _compiled.LOGIT)) if self.spec.complements \
            else 0
        x = np.empty((nf + self.complements, self.shape[1]))
        self._work = [x, np.empty(self.shape), np.empty(self.shape)]

    def _common(self):
        t = self.transforms
        return (self.kinds, t.scale, t.upper, self.spec.time_scale, self.cfield, self.weights,
                self.target)

    def residual(self, y: np.ndarray) -> np.ndarray:
        """R in state order; with a constraint, its row replaces the field's last cell."""
        res = np.empty(self.shape)
        try:
            _compiled.residual(self.rates, self.args, np.ascontiguousarray(y), *self._common(),
                               res, self.scaled, *self._work)
        except ZeroDivisionError:  # a value rounded onto a pole (nu == nu_max): reject
            res[...] = np.nan
            self.scaled[...] = np.nan
        return res

    def constraint_row(self, y: np.ndarray) -> np.ndarray | None:
        """Dense last row (interleaved order) of the Jacobian, or None."""
        if self.spec.constraint is None:
            return None
        _, dxdy = self.transforms.to_x(y)
        row = np.zeros(y.size)
        row[len(self.order) - 1 :: len(self.order)] = self.weights * dxdy[self.cfield] / self.target
        return row

    def interleave(self, a: np.ndarray) -> np.ndarray:
        return a[self.order].T.ravel()

    def deinterleave(self, v: np.ndarray) -> np.ndarray:
        out = np.empty(self.shape)
        out[self.order] = v.reshape(self.shape[1], self.shape[0]).T
        return out

    def jacobian(self, y: np.ndarray, r0: np.ndarray) -> np.ndarray:
        """dR/dy in band storage (interleaved, permuted unknowns)."""
        ab = np.empty((2 * self.bw + 1, y.size))
        _compiled.banded_jacobian(self.rates, self.args, np.ascontiguousarray(y), r0,
                                  *self._common(), self.spec.stencil, self.order_array,
                                  self.complements, ab)
        if self.spec.exact_block is not None:
            self._insert_exact_block(ab, y)
        return ab

    def _insert_exact_block(self, ab: np.ndarray, y: np.ndarray) -> None:
        field, fill = self.spec.exact_block
        x, dxdy = self.transforms.to_x(y)
        n = self.shape[1]
        lower, diag, upper = np.zeros(n), np.zeros(n), np.zeros(n)
        fill(x, lower, diag, upper)
        nf = len(self.order)
        pos = self.order.index(field)
        bw = self.bw
        rows = np.arange(n) * nf + pos
        rescale = self.spec.time_scale / dxdy[field]
        cols_scale = dxdy[field]
        ab[bw, rows] = diag * rescale * cols_scale
        ab[bw + nf, rows[:-1]] = lower[1:] * rescale[1:] * cols_scale[:-1]
        ab[bw - nf, rows[1:]] = upper[:-1] * rescale[:-1] * cols_scale[1:]

    def worst(self) -> tuple[str, int]:
        """Field and cell of the largest scaled residual of the last evaluation."""
        f, i = np.unravel_index(np.argmax(np.abs(self.scaled)), self.shape)
        return self.labels[f], int(i)

    def state_from_y(self, y: np.ndarray):
        out = self.template.copy()
        out.data[...] = self.transforms.to_x(y)[0].reshape(out.data.shape)
        return out


_STALL = 8  # steps without halving the best residual that count as a stall
_STEP_TOL = 1e-9  # a plain Newton step below this (in the transformed unknowns) is converged


def _newton_step(prob, y, res, counter) -> float:
    """Size of the plain Newton correction at ``y`` (largest change of an unknown)."""
    ab = -prob.jacobian(y, res)
    counter[0] += 1
    rhs = prob.interleave(res)
    if prob.cfield >= 0:
        rhs[-1] = -res[prob.cfield, -1]
    try:
        return float(np.max(np.abs(BandedLU(ab, prob.constraint_row(y)).solve(rhs))))
    except np.linalg.LinAlgError:
        return np.inf


def _implicit_step(prob, y0, r0, dtau, max_step, counter, jac0=None, max_inner=10):
    """One implicit-Euler pseudo-time step ``(y - y0)/dtau = R(y)``.

    Newton with the Jacobian kept while the iteration contracts fast (chord
    steps) and refreshed otherwise; ``jac0`` is dR/dy at ``y0`` if known.
    Returns ``(y, R(y), iterations)``, or
    ``(None, None, n)`` if it does not converge (the caller shrinks ``dtau``).
    """
    y, res = y0, r0
    lu, last = None, np.inf
    for inner in range(1, max_inner + 1):
        fresh = lu is None
        if fresh:
            if jac0 is not None and inner == 1:
                ab = -jac0
            else:
                ab = -prob.jacobian(y, res)
                counter[0] += 1
            ab[prob.bw] += 1.0 / dtau
            try:
                lu = BandedLU(ab, prob.constraint_row(y))
            except np.linalg.LinAlgError:
                return None, None, inner
        rhs = prob.interleave(res - (y - y0) / dtau)
        if prob.cfield >= 0:
            rhs[-1] = -res[prob.cfield, -1]
        step = prob.deinterleave(lu.solve(rhs))
        size = float(np.max(np.abs(step)))
        if not np.isfinite(size) or size > last:
            if fresh:  # no contraction even with a new Jacobian
                return None, None, inner
            lu = None  # retry from here with a new Jacobian
            continue
        if size > max_step:
            step *= max_step / size
        y = y + step
        res = prob.residual(y)
        if not np.all(np.isfinite(res)):
            return None, None, inner
        if size <= 1e-10 + 1e-3 * float(np.max(np.abs(y - y0))):
            return y, res, inner
        if size > 0.3 * last:
            lu = None  # slow contraction: refresh the Jacobian
        last = size
    return None, None, max_inner


def solve_steady(
    pde,
    state=None,
    *,
    tol: float = 1e-8,
    max_iter: int = 300,
    dtau: float = 1e-1,
    max_step: float = 2.0,
    spec: SteadySpec | None = None,
    monitor: Callable[[int, float, float], None] | None = None,
    floor_tol: float = 1e-6,
) -> SteadyResult:
    """Steady state of ``pde`` from ``state`` (default: ``pde.initial_state()``).

    Args:
        pde: a py-pde PDE on a 1-D grid (granpde's classes or a user's own).
        state: initial guess or warm start (a previous solution).
        tol: convergence threshold of max |R|, the rates scaled by the time scale.
        max_iter: maximum number of pseudo-time steps.
        dtau: first pseudo time step, in units of the time scale.
        max_step: largest change of a transformed unknown per step.
        spec: override of ``pde.steady_spec()``.
        monitor: called as ``monitor(iteration, residual, dtau)`` after each step.
        floor_tol: a state whose residual stopped falling but is below this is
            accepted if the plain Newton correction there is below 1e-9 (the
            residual is then round-off in rates far larger than the state's own
            time scale, as in nearly jammed regions); ``SteadyResult.stalled``
            says so and the residual is reported as it is.

    Raises:
        SteadyStateError: if it does not converge (with the residual history
            and the field and cell of the largest residual).
    """
    if state is None:
        state = pde.initial_state()
    prob = SteadyProblem(pde, state, spec)
    prob.transforms.check_domain(state.data.reshape(prob.shape), prob.labels)
    y = prob.transforms.to_y(np.asarray(state.data, dtype=float).reshape(prob.shape))
    # first use compiles the kernels: that is not part of the solve time
    res = prob.residual(y)
    jac0 = prob.jacobian(y, res)
    start = time.perf_counter()
    norm = float(np.max(np.abs(prob.scaled)))
    history = [norm]
    counter = [1]
    best, stall = norm, 0
    for iteration in range(1, max_iter + 1):
        # converged, or stalled at the round-off floor of a nearly converged state
        stalled = stall >= _STALL and norm < floor_tol and _newton_step(prob, y, res,
                                                                         counter) < _STEP_TOL
        if not stalled and stall >= _STALL:
            stall = 0
        if norm < tol or stalled:
            return SteadyResult(prob.state_from_y(y), norm, iteration - 1,
                                time.perf_counter() - start, history, counter[0], stalled)
        while True:
            y_new, res_new, inner = _implicit_step(prob, y, res, dtau, max_step, counter, jac0)
            if y_new is not None:
                break
            dtau *= 0.25
            if dtau < 1e-12:
                prob.residual(y)  # restore the diagnostics of the current state
                if norm < floor_tol and _newton_step(prob, y, res, counter) < _STEP_TOL:
                    return SteadyResult(prob.state_from_y(y), norm, iteration - 1,
                                        time.perf_counter() - start, history, counter[0], True)
                worst = prob.worst()
                msg = (f"pseudo time step collapsed after {iteration} iterations; "
                       f"max residual {norm:.3g} in {worst[0]} at cell {worst[1]}; "
                       f"history {', '.join(f'{v:.2e}' for v in history[-8:])}")
                raise SteadyStateError(msg, history, worst)
        y, res, jac0 = y_new, res_new, None
        norm = float(np.max(np.abs(prob.scaled)))
        if norm > 0.5 * best:
            stall += 1
        else:
            stall = 0
        best = min(best, norm)
        history.append(norm)
        dtau = min(dtau * (10.0 if inner <= 2 else 3.0 if inner <= 4 else 1.0), 1e14)
        if monitor is not None:
            monitor(iteration, norm, dtau)
    worst = prob.worst() if np.all(np.isfinite(prob.scaled)) else None
    where = f" in {worst[0]} at cell {worst[1]}" if worst else ""
    msg = (f"no steady state after {max_iter} iterations: max residual {norm:.3g}{where}; "
           f"history {', '.join(f'{v:.2e}' for v in history[-8:])}")
    raise SteadyStateError(msg, history, worst)
