"""Stiff, adaptive implicit time stepping that plugs into py-pde's ``solve``.

py-pde's ``implicit`` and ``crank-nicolson`` solvers use fixed-point
iteration and fail on stiff granular problems. :class:`NewtonImplicitSolver`
takes backward-Euler steps solved by Newton with the banded Jacobian of the
steady solver, on the raw (linear) unknowns, so linear invariants such as the
solids inventory are conserved to round-off. The step size is controlled by
the difference between the backward-Euler and trapezoidal updates; steps that
would leave the physical domain (T <= 0, nu outside (0, nu_max)) are rejected.

Use it as ``pde.solve(state, t_range, dt=..., solver=NewtonImplicitSolver(pde))``
or by name, ``solver="granpde-implicit"``.
"""

from __future__ import annotations

import numpy as np

from .._pypde import NewtonSolverBase
from ..pdes.spec import FieldSpec, SteadySpec
from .banded import BandedLU
from .steady import SteadyProblem


class TimeStepError(RuntimeError):
    """The implicit stepper could not advance (step size collapsed)."""


def _linear_spec(pde, state) -> SteadySpec:
    base = pde.steady_spec() if hasattr(pde, "steady_spec") else SteadySpec.default(state)
    fields = []
    for f, data in zip(base.fields, state.data, strict=True):
        scale = f.scale if f.transform == "identity" else float(np.max(np.abs(data))) or 1.0
        fields.append(FieldSpec(f.name, scale=scale))
    return SteadySpec(tuple(fields), time_scale=1.0, stencil=base.stencil, reach=base.reach)


def _bounds(pde, state):
    base = pde.steady_spec() if hasattr(pde, "steady_spec") else SteadySpec.default(state)
    lower = [f.transform in ("log", "logit") for f in base.fields]
    upper = [f.upper if f.transform == "logit" else np.inf for f in base.fields]
    return np.array(lower), np.array(upper)


class NewtonImplicitSolver(NewtonSolverBase):
    """Adaptive backward Euler with Newton iterations and banded Jacobians."""

    name = "granpde-implicit"

    def __init__(self, pde, *, backend="auto", rtol: float = 1e-3, atol: float = 1e-6,
                 dt_max: float = np.inf, newton_tol: float = 1e-10, max_newton: int = 10):
        super().__init__(pde, backend=backend)
        self.rtol, self.atol, self.dt_max = rtol, atol, dt_max
        self.newton_tol, self.max_newton = newton_tol, max_newton

    def make_granular_stepper(self, state, dt):
        prob = SteadyProblem(self.pde, state, _linear_spec(self.pde, state))
        scale = prob.transforms.scale[:, None]
        positive, upper = _bounds(self.pde, state)
        bw = prob.bw
        dt = float(dt if dt is not None else 1e-6)
        self.info.update(dt=dt, steps=0, rejected=0, newton_iterations=0, dt_adaptive=True,
                         stochastic=False)

        def admissible(z):
            x = z * scale
            return bool(np.all(x[positive] > 0) and np.all(x < upper[:, None]))

        def backward_euler(z0, r0, h):
            z, res = z0.copy(), r0
            for it in range(1, self.max_newton + 1):
                ab = -h * prob.jacobian(z, res)
                ab[bw] += 1.0
                rhs = prob.interleave(-(z - z0 - h * res))
                try:
                    delta = prob.deinterleave(BandedLU(ab).solve(rhs))
                except np.linalg.LinAlgError:
                    return None, None
                z = z + delta
                self.info["newton_iterations"] += 1
                if not (np.all(np.isfinite(z)) and admissible(z)):
                    return None, None
                res = prob.residual(z)
                if np.max(np.abs(delta)) <= self.newton_tol * (1.0 + np.max(np.abs(z))):
                    return z, res
                if it == self.max_newton:
                    return None, None
            return None, None

        def step(data, t_start, t_end):
            z = data / scale
            res = prob.residual(z)
            t, h = t_start, self.info["dt"]
            while t < t_end * (1 - 1e-14):
                h_try = min(h, t_end - t, self.dt_max)
                z_new, res_new = backward_euler(z, res, h_try)
                if z_new is None:
                    self.info["rejected"] += 1
                    h = 0.25 * h_try
                    if h < 1e-14 * max(abs(t), 1.0):
                        msg = f"implicit time step collapsed at t = {t:.6g}"
                        raise TimeStepError(msg)
                    continue
                err_scale = self.atol / scale + self.rtol * np.abs(z_new)
                err = float(np.max(np.abs(0.5 * h_try * (res_new - res)) / err_scale))
                if err > 1.0:
                    self.info["rejected"] += 1
                    h = h_try * max(0.2, 0.9 / np.sqrt(err))
                    continue
                z, res, t = z_new, res_new, t + h_try
                self.info["steps"] += 1
                h = min(h_try * min(4.0, 0.9 / np.sqrt(max(err, 1e-12))), self.dt_max)
            data[...] = z * scale
            self.info["dt"] = h
            return t

        return step
