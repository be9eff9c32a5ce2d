"""Input validation at the public boundary (never inside compiled kernels).

Every check names the argument, the allowed range and the value it got, in one line.
"""

from __future__ import annotations

import math

import numpy as np

#: tightest tolerance of the steady solver's residual (max |R| of the rates scaled by the
#: time scale): the residual's round-off floor is about 2e-14 cells^2, so a tighter one
#: could never be met
MIN_TOL = 1e-14
#: loosest tolerance: at 1e-5 the torque r^2 tau is constant across the gap to 1e-3 on every
#: case of the hard-case catalogue (granpde.bench.cases); at 1e-3 one case (Johnson-Jackson
#: walls of specularity 1e-3) was 48 % off, an answer that is not a steady state
MAX_TOL = 1e-5
#: most pseudo-time steps: the solver converges in 20-300 or stalls; 1e4 bounds the run
#: (about 10 s on the largest grid) and its residual history (80 kB)
MAX_ITER = 10_000


def _as_array(name: str, value) -> np.ndarray:
    if isinstance(value, float | int) and not isinstance(value, bool):  # the common case, fast
        if not math.isfinite(value):
            msg = f"{name} must be finite (no NaN or inf), got {value!r}"
            raise ValueError(msg)
        return np.asarray(float(value))
    if isinstance(value, str | bytes | bool | np.bool_):  # numpy would read "1.0" or True
        msg = f"{name} must be a number or an array of numbers, got {value!r}"
        raise ValueError(msg)
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        msg = f"{name} must be a number or an array of numbers, got {_short(value)}"
        raise ValueError(msg) from None
    if not np.all(np.isfinite(arr)):
        msg = f"{name} must be finite (no NaN or inf), got {_short(value)}"
        raise ValueError(msg)
    return arr


def _short(value, limit: int = 60) -> str:
    """``repr`` of ``value`` cut to one short line (messages never carry whole arrays)."""
    text = " ".join(repr(value).split())
    return text if len(text) <= limit else text[: limit - 3] + "..."


def check_positive(name: str, value):
    """Return ``value`` as float array after checking it is finite and > 0."""
    arr = _as_array(name, value)
    if (arr <= 0 if arr.ndim == 0 else np.any(arr <= 0)):
        msg = f"{name} must be > 0, got {_short(value)}"
        raise ValueError(msg)
    return arr


def check_nonnegative(name: str, value):
    arr = _as_array(name, value)
    if (arr < 0 if arr.ndim == 0 else np.any(arr < 0)):
        msg = f"{name} must be >= 0, got {_short(value)}"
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
        msg = f"{name} must lie in {left}{low:g}, {high:g}{right}, got {_short(value)}"
        raise ValueError(msg)
    return arr


def check_scalar(name: str, value) -> float:
    """Return a finite python float."""
    if isinstance(value, bool) or not isinstance(value, int | float | np.floating | np.integer):
        msg = f"{name} must be a number, got {_short(value)}"
        raise ValueError(msg)
    value = float(value)
    if not math.isfinite(value):
        msg = f"{name} must be finite, got {value!r}"
        raise ValueError(msg)
    return value


def check_integer(name: str, value, low: int, high: int) -> int:
    """Return ``value`` as int after checking it is an integer (not 4.0, not True) in
    ``[low, high]``."""
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        msg = f"{name} must be an integer in [{low}, {high}], got {_short(value)}"
        raise ValueError(msg)
    if not low <= value <= high:
        msg = f"{name} must be an integer in [{low}, {high}], got {value!r}"
        raise ValueError(msg)
    return int(value)


def check_tolerance(name: str, value) -> float:
    """A residual tolerance: a finite number in [MIN_TOL, MAX_TOL]."""
    if (isinstance(value, bool) or not isinstance(value, int | float | np.floating | np.integer)
            or not MIN_TOL <= value <= MAX_TOL):
        msg = f"{name} must be a number in [{MIN_TOL:g}, {MAX_TOL:g}], got {_short(value)}"
        raise ValueError(msg)
    return float(value)


def check_choice(name: str, value, choices) -> object:
    """``value`` if it is one of ``choices`` (compared by equality and type, so a list
    or a table is refused with this message, not a TypeError)."""
    for choice in choices:
        if type(value) is type(choice) and value == choice:
            return value
    known = ", ".join(repr(c) for c in choices)
    msg = f"{name} must be one of {known}, got {_short(value)}"
    raise ValueError(msg)
