"""Wrap a user's own function as a :class:`Closure` of a given family."""

from __future__ import annotations

import inspect
from collections.abc import Callable
from functools import lru_cache

from numba import njit
from numba.core.registry import CPUDispatcher

from ._registry import Closure

_FD_STEP = 1e-7
#: families whose signature :func:`custom_closure` knows, with their argument names
SIGNATURES = {
    "radial": ("nu", "nu_max", "par"),
    "pressure": ("nu", "e", "g0", "par"),
    "viscosity": ("nu", "e", "g0", "par"),
    "conductivity": ("nu", "e", "g0", "par"),
    "dissipation": ("nu", "e", "g0", "par"),
    "frictional_pressure": ("nu", "par"),
    "frictional_viscosity": ("p_f", "shear_rate", "par"),
    "mu_i": ("inertial", "par"),
}
FAMILIES = tuple(SIGNATURES)


def _check_arity(family: str, func: Callable, *, derivative: bool = False) -> None:
    """A function (or its derivative) must take the family's positional arguments."""
    py_func = func.py_func if isinstance(func, CPUDispatcher) else func
    try:
        signature = inspect.signature(py_func)
    except (TypeError, ValueError):  # builtins and the like: leave it to numba
        return
    expected = SIGNATURES[family]
    if derivative and expected[1:3] == ("e", "g0"):  # coefficient derivatives take dg0 too
        expected = (*expected[:3], "dg0", "par")
    try:
        signature.bind(*expected)
    except TypeError:
        what = "derivative" if derivative else "closure"
        msg = (
            f"a {family} {what} must take {len(expected)} arguments "
            f"({', '.join(expected)}), got {getattr(py_func, '__name__', 'function')}{signature}"
        )
        raise ValueError(msg) from None


@lru_cache(maxsize=256)
def _compiled(func: Callable) -> Callable:
    """``func`` compiled by numba, once per process (a model rebuilt with other numbers
    reuses it)."""
    return func if isinstance(func, CPUDispatcher) else njit(func)


@lru_cache(maxsize=256)
def _fd_derivative(family: str, func: Callable) -> Callable:
    """Central finite-difference derivative in the family's main variable."""
    if family == "radial":

        def deriv(nu, nu_max, par):
            h = _FD_STEP * max(1.0, abs(nu))
            return (func(nu + h, nu_max, par) - func(nu - h, nu_max, par)) / (2.0 * h)

    elif family in ("pressure", "viscosity", "conductivity", "dissipation"):

        def deriv(nu, e, g0, dg0, par):
            h = _FD_STEP * max(1.0, abs(nu))
            return (func(nu + h, e, g0 + dg0 * h, par) - func(nu - h, e, g0 - dg0 * h, par)) / (
                2.0 * h
            )

    elif family in ("frictional_pressure", "mu_i"):

        def deriv(x, par):
            h = _FD_STEP * max(1.0, abs(x))
            return (func(x + h, par) - func(x - h, par)) / (2.0 * h)

    else:  # frictional_viscosity: derivative in the shear rate

        def deriv(p_f, rate, par):
            h = _FD_STEP * max(1.0, abs(rate))
            return (func(p_f, rate + h, par) - func(p_f, rate - h, par)) / (2.0 * h)

    return njit(deriv)


def custom_closure(
    family: str,
    func: Callable,
    *,
    deriv: Callable | None = None,
    name: str | None = None,
    params: tuple[str, ...] = (),
    defaults: tuple[float, ...] = (),
    reference: str = "user-defined",
    nu_range: tuple[float, float | None] = (0.0, None),
    notes: str = "",
) -> Closure:
    """Make a :class:`Closure` from a plain Python (numba-compilable) function.

    The function must have the family's signature (see the family module).
    Without ``deriv`` a central finite-difference derivative is compiled.
    """
    if family not in FAMILIES:
        msg = f"unknown closure family {family!r}; known: {', '.join(FAMILIES)}"
        raise ValueError(msg)
    if not callable(func):
        msg = f"func must be a function with the {family} signature, got {func!r}"
        raise ValueError(msg)
    _check_arity(family, func)
    if deriv is not None:
        _check_arity(family, deriv, derivative=True)
    if len(params) != len(defaults):
        msg = f"params {params} and defaults {defaults} must have the same length"
        raise ValueError(msg)
    low, high = nu_range
    if not (0.0 <= low < (1.0 if high is None else high) <= 1.0):
        msg = f"nu_range must satisfy 0 <= low < high <= 1 (high None: nu_max), got {nu_range}"
        raise ValueError(msg)
    compiled = _compiled(func)
    derivative = _compiled(deriv) if deriv is not None else _fd_derivative(family, compiled)
    return Closure(
        name or getattr(func, "__name__", "custom"),
        family,
        compiled,
        derivative,
        params=tuple(params),
        defaults=tuple(float(v) for v in defaults),
        reference=reference,
        provenance="user",
        nu_range=nu_range,
        notes=notes,
    )
