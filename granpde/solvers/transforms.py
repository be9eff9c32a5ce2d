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
        """The unknowns of field data ``x``; rows beyond the fields are the complements
        ``upper - x`` of the logit fields in order (to full precision, as the kernels take
        them, and as :meth:`to_x` appends them), otherwise computed from ``x``."""
        x = np.asarray(x, dtype=float)
        nf = len(self.kind)
        fields = x[:nf] if x.ndim == 2 and x.shape[0] > nf else x
        flat = np.array(fields.reshape(nf, -1))
        logits = np.flatnonzero(self.kinds == core.LOGIT)[:len(x) - nf] if fields is not x \
            else []
        for i in logits:  # from the complements below (x may have rounded onto upper)
            flat[i] = 0.5 * self.upper[i]
        y = np.empty(flat.shape)
        core.to_y(flat, self.kinds, self.scale, self.upper, y)
        for extra, i in enumerate(logits, start=nf):
            y[i] = np.log(x[i] / x[extra])
        return y.reshape(fields.shape)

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
