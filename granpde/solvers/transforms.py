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
        """The unknowns of field data ``x``; rows beyond the fields are the complements
        ``upper - x`` of the logit fields in order (to full precision, as the kernels take
        them), otherwise computed from ``x``."""
        nf = len(self.kind)
        y = np.empty_like(x[:nf])
        extra = nf
        for i, kind in enumerate(self.kind):
            if kind == "identity":
                y[i] = x[i] / self.scale[i]
            elif kind == "log":
                y[i] = np.log(x[i])
            else:
                rest = x[extra] if extra < len(x) else self.upper[i] - x[i]
                extra += 1
                y[i] = np.log(x[i] / rest)
        return y

    def complements(self, y: np.ndarray) -> np.ndarray:
        """``upper - x`` of the logit fields of the unknowns ``y``, to full precision (one
        row each, in order)."""
        rows = [self.upper[i] / (1.0 + np.exp(y[i]))
                for i, kind in enumerate(self.kind) if kind == "logit"]
        return np.array(rows).reshape(len(rows), *y.shape[1:])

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
        """Every value inside its transform's domain (extra rows: the complements of the
        logit fields, as :meth:`to_y` reads them)."""
        extra = len(self.kind)
        for i, kind in enumerate(self.kind):
            if kind == "log" and np.any(x[i] <= 0):
                msg = f"initial {labels[i]} must be > 0 everywhere"
                raise ValueError(msg)
            if kind == "logit":
                rest = x[extra] if extra < len(x) else self.upper[i] - x[i]
                extra += 1
                if np.any((x[i] <= 0) | (rest <= 0)):
                    msg = f"initial {labels[i]} must lie in (0, {self.upper[i]:g}) everywhere"
                    raise ValueError(msg)
