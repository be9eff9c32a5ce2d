"""Layer 3: scenes (geometry, walls, drive, confinement, particles)."""

from .simple_shear import SimpleShear, SimpleShearResult, solve_simple_shear

__all__ = ["SimpleShear", "SimpleShearResult", "solve_simple_shear"]
