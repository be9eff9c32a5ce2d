"""Layer 6: solutions, regimes, fits and reports."""

from .couette import CouetteSolution, solve_couette

__all__ = ["CouetteSolution", "solve_couette"]
