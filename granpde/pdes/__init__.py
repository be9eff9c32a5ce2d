"""Layer 4: py-pde PDE classes assembled from a model and a scene."""

from .couette import CouettePDE
from .spec import FieldSpec, SteadySpec

__all__ = ["CouettePDE", "FieldSpec", "SteadySpec"]
