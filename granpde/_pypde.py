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
    """A py-pde PDE whose compiled path is a ``rates(data, out)`` kernel.

    Subclasses implement :meth:`compiled_rates` and the readable numpy
    ``evolution_rate(state, t)``.
    """

    explicit_time_dependence = False
    complex_valued = False

    def compiled_rates(self) -> Callable:
        raise NotImplementedError

    def make_evolution_rate(self, state, backend):
        rates = self.compiled_rates()

        def evolution_rate(state_data, t):
            out = np.empty_like(state_data)
            rates(state_data, out)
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
