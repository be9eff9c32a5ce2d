"""Layer 5: steady (pseudo-transient Newton) and stiff time-stepping solvers."""

from .steady import SteadyResult, SteadyStateError, solve_steady
from .stiff import NewtonImplicitSolver, TimeStepError

__all__ = [
    "NewtonImplicitSolver",
    "SteadyResult",
    "SteadyStateError",
    "TimeStepError",
    "solve_steady",
]
