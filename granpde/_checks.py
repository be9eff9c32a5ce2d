"""Input validation at the public boundary (never inside compiled kernels)."""

from __future__ import annotations

import math

import numpy as np


def _as_array(name: str, value) -> np.ndarray:
    if isinstance(value, float | int) and not isinstance(value, bool):  # the common case, fast
        if not math.isfinite(value):
            msg = f"{name} must be finite (no NaN or inf), got {value!r}"
            raise ValueError(msg)
        return np.asarray(float(value))
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        msg = f"{name} must be a number or an array of numbers, got {value!r}"
        raise ValueError(msg) from None
    if not np.all(np.isfinite(arr)):
        msg = f"{name} must be finite (no NaN or inf), got {value!r}"
        raise ValueError(msg)
    return arr


def check_positive(name: str, value):
    """Return ``value`` as float array after checking it is finite and > 0."""
    arr = _as_array(name, value)
    if (arr <= 0 if arr.ndim == 0 else np.any(arr <= 0)):
        msg = f"{name} must be > 0, got {value!r}"
        raise ValueError(msg)
    return arr


def check_nonnegative(name: str, value):
    arr = _as_array(name, value)
    if (arr < 0 if arr.ndim == 0 else np.any(arr < 0)):
        msg = f"{name} must be >= 0, got {value!r}"
        raise ValueError(msg)
    return arr


def check_range(
    name: str,
    value,
    low: float,
    high: float,
    *,
    low_open: bool = False,
    high_open: bool = False,
):
    """Check ``low <= value <= high`` (with optional open ends) and return an array."""
    arr = _as_array(name, value)
    bad_low = arr <= low if low_open else arr < low
    bad_high = arr >= high if high_open else arr > high
    if (bad_low | bad_high if arr.ndim == 0 else np.any(bad_low | bad_high)):
        left = "(" if low_open else "["
        right = ")" if high_open else "]"
        msg = f"{name} must lie in {left}{low:g}, {high:g}{right}, got {value!r}"
        raise ValueError(msg)
    return arr


def check_scalar(name: str, value) -> float:
    """Return a finite python float."""
    if isinstance(value, bool) or not isinstance(value, int | float | np.floating | np.integer):
        msg = f"{name} must be a number, got {value!r}"
        raise ValueError(msg)
    value = float(value)
    if not math.isfinite(value):
        msg = f"{name} must be finite, got {value!r}"
        raise ValueError(msg)
    return value
