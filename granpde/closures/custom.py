"""Wrap a user's own function as a :class:`Closure` of a given family."""

from __future__ import annotations

from collections.abc import Callable

from numba import njit
from numba.core.registry import CPUDispatcher

from ._registry import Closure

_FD_STEP = 1e-7


def _compiled(func: Callable) -> Callable:
    return func if isinstance(func, CPUDispatcher) else njit(func)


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

    elif family == "frictional_viscosity":

        def deriv(p_f, rate, par):
            h = _FD_STEP * max(1.0, abs(rate))
            return (func(p_f, rate + h, par) - func(p_f, rate - h, par)) / (2.0 * h)

    else:
        msg = f"unknown closure family {family!r}"
        raise ValueError(msg)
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
    if len(params) != len(defaults):
        msg = f"params {params} and defaults {defaults} must have the same length"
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
