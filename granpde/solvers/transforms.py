"""Bounded-variable transforms: the steady solver works on y with x = x(y)."""

from __future__ import annotations

import numpy as np

from ..pdes.spec import SteadySpec


class Transforms:
    """Map between field data ``x`` (n_fields, cells) and unknowns ``y``."""

    def __init__(self, spec: SteadySpec):
        self.kind = [f.transform for f in spec.fields]
        self.scale = np.array([f.scale for f in spec.fields])
        self.upper = np.array([f.upper for f in spec.fields])

    def to_y(self, x: np.ndarray) -> np.ndarray:
        y = np.empty_like(x)
        for i, kind in enumerate(self.kind):
            if kind == "identity":
                y[i] = x[i] / self.scale[i]
            elif kind == "log":
                y[i] = np.log(x[i])
            else:
                y[i] = np.log(x[i] / (self.upper[i] - x[i]))
        return y

    def to_x(self, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Return ``x(y)`` and ``dx/dy``."""
        x = np.empty_like(y)
        dxdy = np.empty_like(y)
        for i, kind in enumerate(self.kind):
            if kind == "identity":
                x[i] = self.scale[i] * y[i]
                dxdy[i] = self.scale[i]
            elif kind == "log":
                x[i] = np.exp(y[i])
                dxdy[i] = x[i]
            else:
                x[i] = self.upper[i] / (1.0 + np.exp(-y[i]))
                dxdy[i] = x[i] * (self.upper[i] - x[i]) / self.upper[i]
        return x, dxdy

    def magnitude(self, x: np.ndarray) -> np.ndarray:
        """Scale of each value for the convergence test: scale, |x| or the upper bound."""
        mag = np.empty_like(x)
        for i, kind in enumerate(self.kind):
            mag[i] = (self.scale[i] if kind == "identity" else
                      np.abs(x[i]) if kind == "log" else self.upper[i])
        return mag

    def check_domain(self, x: np.ndarray, labels) -> None:
        for i, kind in enumerate(self.kind):
            if kind == "log" and np.any(x[i] <= 0):
                msg = f"initial {labels[i]} must be > 0 everywhere"
                raise ValueError(msg)
            if kind == "logit" and np.any((x[i] <= 0) | (x[i] >= self.upper[i])):
                msg = f"initial {labels[i]} must lie in (0, {self.upper[i]:g}) everywhere"
                raise ValueError(msg)
