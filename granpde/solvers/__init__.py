"""Layer 5: steady (pseudo-transient Newton) and stiff time-stepping solvers."""

from .steady import SteadyResult, SteadyStateError, solve_steady

__all__ = ["SteadyResult", "SteadyStateError", "solve_steady"]
