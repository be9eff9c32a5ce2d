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
from .banded import banded_jacobian, solve_bordered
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


def _rates_of(pde, state) -> Callable:
    compiled = getattr(pde, "compiled_rates", None)
    if compiled is not None:
        return compiled()
    rhs = pde.make_pde_rhs(state, backend="numba")

    def rates(data, out):
        out[...] = rhs(np.ascontiguousarray(data), 0.0)

    return rates


class SteadyProblem:
    """The residual R(y) (rates of the unknowns times the time scale) of a PDE."""

    def __init__(self, pde, state, spec: SteadySpec | None = None):
        if state.data.ndim != 2:
            msg = "the steady solver handles 1-D grids (data of shape (fields, cells))"
            raise ValueError(msg)
        self.spec = spec or (pde.steady_spec() if hasattr(pde, "steady_spec")
                             else SteadySpec.default(state))
        self.labels = [f.name for f in self.spec.fields]
        self.transforms = Transforms(self.spec)
        self.rates = _rates_of(pde, state)
        self.template = state
        self.shape = state.data.shape
        nf = self.shape[0]
        self.order = list(range(nf))
        if self.spec.constraint is not None:  # the constrained field goes last
            c = self.spec.constraint[0]
            self.order = [i for i in range(nf) if i != c] + [c]
        self._out = np.empty(self.shape)

    def residual(self, y: np.ndarray) -> np.ndarray:
        """R in state order; with a constraint, its row replaces the field's last cell."""
        x, dxdy = self.transforms.to_x(y)
        self.rates(x, self._out)
        res = self._out * (self.spec.time_scale / dxdy)
        self.scaled = self._out * (self.spec.time_scale / self.transforms.magnitude(x))
        if self.spec.constraint is not None:
            f, w, target = self.spec.constraint
            res[f, -1] = (w @ x[f] - target) / target
            self.scaled[f, -1] = res[f, -1]
        return res

    def constraint_row(self, y: np.ndarray) -> np.ndarray | None:
        """Dense last row (interleaved order) of the Jacobian, or None."""
        if self.spec.constraint is None:
            return None
        f, w, target = self.spec.constraint
        _, dxdy = self.transforms.to_x(y)
        row = np.zeros(y.size)
        row[len(self.order) - 1 :: len(self.order)] = w * dxdy[f] / target
        return row

    def interleave(self, a: np.ndarray) -> np.ndarray:
        return a[self.order].T.ravel()

    def deinterleave(self, v: np.ndarray) -> np.ndarray:
        out = np.empty(self.shape)
        out[self.order] = v.reshape(self.shape[1], self.shape[0]).T
        return out

    def jacobian(self, y: np.ndarray, r0: np.ndarray) -> np.ndarray:
        def permuted(yp):
            return self.residual(yp)[self.order]

        return banded_jacobian(permuted, y[self.order], r0[self.order], self.spec.stencil)

    def worst(self) -> tuple[str, int]:
        """Field and cell of the largest scaled residual of the last evaluation."""
        f, i = np.unravel_index(np.argmax(np.abs(self.scaled)), self.shape)
        return self.labels[f], int(i)

    def state_from_y(self, y: np.ndarray):
        out = self.template.copy()
        out.data[...] = self.transforms.to_x(y)[0]
        return out


def _implicit_step(prob, y0, r0, dtau, max_step, counter, max_inner=8):
    """One implicit-Euler pseudo-time step ``(y - y0)/dtau = R(y)`` solved by Newton.

    Returns ``(y, R(y), Newton iterations)``, or ``(None, None, n)`` if Newton
    did not contract (the caller shrinks ``dtau``).
    """
    nf = prob.shape[0]
    bw = nf * (prob.spec.stencil + 1) - 1
    y, res = y0, r0
    last = np.inf
    for inner in range(1, max_inner + 1):
        ab = -prob.jacobian(y, res)
        counter[0] += 1
        ab[bw] += 1.0 / dtau
        rhs = prob.interleave(res - (y - y0) / dtau)
        row = prob.constraint_row(y)
        if row is not None:
            rhs[-1] = -prob.interleave(res)[-1]
        try:
            step = prob.deinterleave(solve_bordered(ab, row, rhs))
        except (np.linalg.LinAlgError, ValueError):
            return None, None, inner
        size = float(np.max(np.abs(step)))
        if not np.isfinite(size) or size > last:
            return None, None, inner
        if size > max_step:
            step *= max_step / size
        y = y + step
        res = prob.residual(y)
        if not np.all(np.isfinite(res)):
            return None, None, inner
        if size <= 1e-10 + 1e-3 * float(np.max(np.abs(y - y0))):
            return y, res, inner
        last = size
    return None, None, max_inner


def solve_steady(
    pde,
    state=None,
    *,
    tol: float = 1e-9,
    max_iter: int = 300,
    dtau: float = 1e-1,
    max_step: float = 2.0,
    spec: SteadySpec | None = None,
    monitor: Callable[[int, float, float], None] | None = None,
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

    Raises:
        SteadyStateError: if it does not converge (with the residual history
            and the field and cell of the largest residual).
    """
    start = time.perf_counter()
    if state is None:
        state = pde.initial_state()
    prob = SteadyProblem(pde, state, spec)
    prob.transforms.check_domain(state.data, prob.labels)
    y = prob.transforms.to_y(np.asarray(state.data, dtype=float))
    res = prob.residual(y)
    norm = float(np.max(np.abs(prob.scaled)))
    history = [norm]
    counter = [0]
    for iteration in range(1, max_iter + 1):
        if norm < tol:
            return SteadyResult(prob.state_from_y(y), norm, iteration - 1,
                                time.perf_counter() - start, history, counter[0])
        while True:
            y_new, res_new, inner = _implicit_step(prob, y, res, dtau, max_step, counter)
            if y_new is not None:
                break
            dtau *= 0.25
            if dtau < 1e-12:
                worst = prob.worst()
                msg = (f"pseudo time step collapsed after {iteration} iterations; "
                       f"max residual {norm:.3g} in {worst[0]} at cell {worst[1]}; "
                       f"history {', '.join(f'{v:.2e}' for v in history[-8:])}")
                raise SteadyStateError(msg, history, worst)
        y, res = y_new, res_new
        norm = float(np.max(np.abs(prob.scaled)))
        history.append(norm)
        dtau = min(dtau * (10.0 if inner <= 2 else 3.0 if inner <= 4 else 1.0), 1e14)
        if monitor is not None:
            monitor(iteration, norm, dtau)
    worst = prob.worst() if np.all(np.isfinite(prob.scaled)) else None
    where = f" in {worst[0]} at cell {worst[1]}" if worst else ""
    msg = (f"no steady state after {max_iter} iterations: max residual {norm:.3g}{where}; "
           f"history {', '.join(f'{v:.2e}' for v in history[-8:])}")
    raise SteadyStateError(msg, history, worst)
