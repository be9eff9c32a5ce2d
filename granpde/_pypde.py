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

    Subclasses implement :meth:`rate_kernel` (returning ``(func, args)`` with a
    numba-compiled ``func``; the last of ``args`` is a work array the kernel may keep
    between calls) and the readable numpy ``evolution_rate(state, t)``.
    """

    explicit_time_dependence = False
    complex_valued = False

    def rate_kernel(self) -> tuple[Callable, tuple]:
        raise NotImplementedError

    def make_evolution_rate(self, state, backend):
        func, args = self.rate_kernel()
        params = args[:-1]  # py-pde freezes captured arrays: a fresh work array per call

        def evolution_rate(state_data, t):
            out = np.empty_like(state_data)
            func(state_data, out, *params, np.zeros(0))
            return out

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
