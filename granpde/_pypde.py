"""The one module that touches py-pde's hook names (py-pde 0.59 and 0.60).

:class:`GranularPDEBase` implements ``make_evolution_rate`` from a compiled
``rates(data, out)`` kernel; :class:`NewtonSolverBase` implements
``make_stepper`` for solvers that plug into ``PDEBase.solve``.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from pde import FieldCollection, PDEBase
from pde.solvers.base import SolverBase


class GranularPDEBase(PDEBase):
    """A py-pde PDE whose compiled path is a kernel ``func(data, out, *args)``.

    Subclasses implement :meth:`rate_kernel` (returning ``(func, args, fns)``: a
    compiled ``func(data, out, *args, fns)``, its four array arguments, the last a work
    array the kernel may keep between calls, and the closure-function slots) and the
    readable numpy ``evolution_rate(state, t)``.
    """

    explicit_time_dependence = False
    complex_valued = False

    def rate_kernel(self) -> tuple[Callable, tuple, tuple]:
        raise NotImplementedError

    def make_evolution_rate(self, state, backend):
        func, args, fns = self.rate_kernel()
        a, b, c = args[:-1]  # py-pde's numba backend freezes captured arrays (read-only):
        # the kernel gets writable copies and a fresh work array per call

        def evolution_rate(state_data, t):  # a 2-D grid's cells flattened for the kernel
            data = np.ascontiguousarray(state_data).reshape((state_data.shape[0], -1))
            out = np.empty_like(data)
            func(data, out, a.copy(), b.copy(), c.copy(), np.zeros(0), fns.copy())
            return out.reshape(state_data.shape)

        return evolution_rate


class NewtonSolverBase(SolverBase):
    """Base for granpde's time steppers registered with py-pde by ``name``."""

    def make_stepper(self, state, dt=None):
        step = self.make_granular_stepper(state, dt)

        def stepper(state: FieldCollection, t_start: float, t_end: float) -> float:
            return step(state.data, t_start, t_end)

        return stepper

    def make_granular_stepper(self, state, dt):
        raise NotImplementedError
