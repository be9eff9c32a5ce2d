"""Bounded-variable transforms: the steady solver works on y with x = x(y)."""

from __future__ import annotations

import numpy as np

from .. import core
from ..pdes.spec import SteadySpec

#: the transform codes of :mod:`granpde.core` by name
KINDS = {"identity": core.IDENTITY, "log": core.LOG, "logit": core.LOGIT}


class Transforms:
    """Map between field data ``x`` (n_fields, cells) and unknowns ``y``, by the compiled
    :func:`granpde.core.to_x` and :func:`~granpde.core.to_y` the kernels use (the data
    of a solution is, bit for bit, what its residual saw)."""

    def __init__(self, spec: SteadySpec):
        self.kind = [f.transform for f in spec.fields]
        self.kinds = np.array([KINDS[k] for k in self.kind])
        self.scale = np.array([f.scale for f in spec.fields])
        self.upper = np.array([f.upper for f in spec.fields])

    def to_y(self, x: np.ndarray) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        flat = np.ascontiguousarray(x.reshape(len(self.kind), -1))
        y = np.empty(flat.shape)
        core.to_y(flat, self.kinds, self.scale, self.upper, y)
        return y.reshape(x.shape)

    def to_x(self, y: np.ndarray, complements: int = 0) -> tuple[np.ndarray, np.ndarray]:
        """Return ``x(y)`` and ``dx/dy``; ``complements`` > 0 appends rows of
        ``upper - x`` of the first logit fields, to full precision (2-D ``y`` only)."""
        y = np.asarray(y, dtype=float)
        flat = np.ascontiguousarray(y.reshape(len(self.kind), -1))
        x = np.empty((flat.shape[0] + complements, flat.shape[1]))
        dxdy = np.empty(flat.shape)
        core.to_x(flat, self.kinds, self.scale, self.upper, x, dxdy)
        if complements:
            return x, dxdy
        return x.reshape(y.shape), dxdy.reshape(y.shape)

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
