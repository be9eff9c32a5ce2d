"""How closures reach compiled kernels at run time.

A model's closures are passed to kernels as data: their stable codes and
parameters (packed by :mod:`granpde.core`) and, for a user's own closures
(code :data:`~granpde.closures._registry.CUSTOM`), compiled functions of one
fixed signature :data:`SIGNATURE` ``f(a, b, c, par) -> float`` in a tuple of
:data:`SLOTS` slots, two per role of :data:`ROLES` (the function and its
derivative). Kernels take that tuple as an argument of type :data:`FUNCTIONS`,
so they compile once per installation whatever closures they are given; a
user's closure costs one small compilation per process (its adapter to the
signature) and an indirect call per evaluation.

The adapters map each family's signature onto ``(a, b, c, par)``:

* radial ``g0(nu, nu_max, par)`` -> ``(nu, gap, nu_max, par)``;
* coefficients ``F(nu, e, g0, par)`` -> unchanged (their derivatives take one
  more argument and are not passed);
* frictional pressure ``p_f(nu, par)`` -> ``(nu, gap, 0, par)``;
* frictional viscosity ``mu_f(p_f, rate, par)`` -> ``(p_f, rate, 0, par)``;
* mu(I) ``mu(I, par)`` -> ``(I, 0, 0, par)``.
"""

from __future__ import annotations

import math
import warnings
from functools import lru_cache

from numba import cfunc, types
from numba.core.errors import NumbaExperimentalFeatureWarning

from ._registry import CUSTOM, Closure

#: closure roles in slot order (slot 2 k: the function of role k, 2 k + 1: its derivative)
ROLES = ("radial", "pressure", "viscosity", "conductivity", "dissipation",
         "frictional_pressure", "frictional_viscosity", "mu_i")
SLOTS = 2 * len(ROLES)
SIGNATURE = types.float64(types.float64, types.float64, types.float64, types.float64[::1])
#: the type of the tuple of closure functions every kernel takes
FUNCTIONS = types.UniTuple(types.FunctionType(SIGNATURE), SLOTS)
_COEFFICIENTS = ("pressure", "viscosity", "conductivity", "dissipation")
# first-class functions are what lets kernels compile once; numba flags them on every use
warnings.filterwarnings("ignore", "First-class function type feature is experimental",
                        NumbaExperimentalFeatureWarning)


@cfunc(SIGNATURE, cache=True)
def unused(a, b, c, par):
    """The function of an empty slot (a built-in closure: kernels dispatch on its code)."""
    return math.nan


#: the slots of a model whose closures are all registered ones
NO_FUNCTIONS = (unused,) * SLOTS


def slot_functions(closures: dict[str, Closure]) -> tuple:
    """The slot tuple for ``closures`` (role -> closure): adapters for the user's own ones."""
    slots = list(NO_FUNCTIONS)
    for role, closure in closures.items():
        if closure.code != CUSTOM:
            continue
        k = ROLES.index(role)
        slots[2 * k] = _adapter(role, closure.func, derivative=False)
        if role not in _COEFFICIENTS:
            slots[2 * k + 1] = _adapter(role, closure.deriv, derivative=True)
    return tuple(slots)


@lru_cache(maxsize=256)
def _adapter(role: str, func, *, derivative: bool):
    """``func`` of the family of ``role`` as a :data:`SIGNATURE` function (compiled once)."""
    if role == "radial":

        def adapted(a, b, c, par):
            return func(a, c, par)

    elif role in _COEFFICIENTS:

        def adapted(a, b, c, par):
            return func(a, b, c, par)

    elif role == "frictional_pressure":

        def adapted(a, b, c, par):
            return func(a, par)

    elif role == "frictional_viscosity":

        def adapted(a, b, c, par):
            return func(a, b, par)

    elif role == "mu_i":

        def adapted(a, b, c, par):
            return func(a, par)

    else:
        msg = f"no kernel slot for closures of role {role!r}; roles: {', '.join(ROLES)}"
        raise ValueError(msg)
    try:
        return cfunc(SIGNATURE)(adapted)
    except Exception as err:  # numba's typing errors are long: name the closure instead
        what = "derivative" if derivative else "closure"
        name = getattr(func, "__name__", repr(func))
        msg = (f"the {role} {what} {name!r} does not compile for numba with the family's "
               f"signature ({type(err).__name__}: {str(err).splitlines()[0]})")
        raise ValueError(msg) from None
