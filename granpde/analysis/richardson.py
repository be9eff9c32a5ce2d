"""Richardson extrapolation of a quantity computed on successively halved grids."""

from __future__ import annotations

from itertools import pairwise

import numpy as np

#: formal order of granpde's finite-volume discretisation
ORDER = 2.0


def richardson(values, cells, formal: float = ORDER) -> dict:
    """Extrapolate ``values`` computed on ``cells`` cells (each grid twice the previous).

    With three grids the observed order ``p = log2(d1 / d2)`` of the two
    differences is reported and used when it lies within 1 of the ``formal``
    order (2, or 4 and 6 for the high-order discretisations; else the formal order
    is used); with two grids the formal order is assumed.

    Returns:
        ``value`` (extrapolated), ``order`` (observed, NaN with two grids),
        ``uncertainty`` (difference to the formal-order extrapolation plus the
        remaining correction, a conservative error estimate; at least the last
        difference when three grids show no order within 1 of the formal one, as
        when the values differ by round-off only), ``formal_value``
        (the formal-order extrapolation), ``values`` and ``cells``.
    """
    vals = [float(v) for v in values]
    cells = [int(n) for n in cells]
    if len(vals) != len(cells) or len(vals) not in (2, 3):
        msg = "richardson needs values on two or three grids"
        raise ValueError(msg)
    if any(b != 2 * a for a, b in pairwise(cells)):
        msg = f"cells must double from grid to grid, got {cells}"
        raise ValueError(msg)
    d2 = vals[-1] - vals[-2]
    order = float("nan")
    if len(vals) == 3:
        d1 = vals[1] - vals[0]
        order = float(np.log2(abs(d1 / d2))) if d1 and d2 else float("nan")
    asymptotic = np.isfinite(order) and abs(order - formal) < 1.0
    p = order if asymptotic else formal
    value = vals[-1] + d2 / (2.0**p - 1.0)
    nominal = vals[-1] + d2 / (2.0**formal - 1.0)
    uncertainty = abs(value - nominal) + abs(d2) * 2.0 ** (-p) / (2.0**p - 1.0)
    if len(vals) == 3 and not asymptotic:
        uncertainty = max(uncertainty, abs(d2))
    return {"value": value, "order": order, "cells": cells, "values": vals,
            "uncertainty": uncertainty, "formal_value": nominal}
