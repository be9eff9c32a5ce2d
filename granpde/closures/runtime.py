"""How closures reach compiled kernels at run time.

A model's closures are passed to kernels as data: their stable codes and
parameters (packed by :mod:`granpde.core`) and, for a user's own closures
(code :data:`~granpde.closures._registry.CUSTOM`), compiled functions of one
fixed signature :data:`SIGNATURE` ``f(a, b, c, par) -> float`` in
:data:`SLOTS` slots, two per role of :data:`ROLES` (the function and its
derivative). The slots travel as an array of machine addresses (cheap to pass
from Python: numba would otherwise inspect every function object on every call)
and become a tuple of type :data:`FUNCTIONS` inside compiled code
(:func:`functions`), so kernels compile once per installation whatever closures
they are given; a user's closure costs one small compilation per process (its
adapter to the signature) and an indirect call per evaluation.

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

import numpy as np
from llvmlite import ir
from numba import cfunc, types
from numba.core import cgutils
from numba.core.errors import NumbaExperimentalFeatureWarning
from numba.extending import intrinsic, overload

from ._registry import CUSTOM, Closure

#: closure roles in slot order (slot 2 k: the function of role k, 2 k + 1: its derivative)
ROLES = ("radial", "pressure", "viscosity", "conductivity", "dissipation",
         "frictional_pressure", "frictional_viscosity", "mu_i", "nonlocal_fluidity")
SLOTS = 2 * len(ROLES)
SIGNATURE = types.float64(types.float64, types.float64, types.float64, types.float64[::1])
#: the tuple of closure functions inside compiled code
FUNCTIONS = types.UniTuple(types.FunctionType(SIGNATURE), SLOTS)
#: how the slots reach compiled code: their addresses
ADDRESSES = types.int64[::1]
_COEFFICIENTS = ("pressure", "viscosity", "conductivity", "dissipation")
# first-class functions are what lets kernels compile once; numba flags them on every use
warnings.filterwarnings("ignore", "First-class function type feature is experimental",
                        NumbaExperimentalFeatureWarning)


class CompiledOnUse:
    """A module-level function compiled as a cfunc of ``signature`` (or loaded from
    numba's disk cache) when first asked for: a process loads only the kernels it uses."""

    def __init__(self, signature, py_func):
        self.signature, self.py_func = signature, py_func
        self._cfunc = None

    def get(self):
        if self._cfunc is None:
            self._cfunc = cfunc(self.signature, cache=True)(self.py_func)
        return self._cfunc


def compiled_on_use(signature):
    """Decorator: :class:`CompiledOnUse` of ``signature``."""
    return lambda py_func: CompiledOnUse(signature, py_func)


@compiled_on_use(SIGNATURE)
def unused(a, b, c, par):
    """The function of an empty slot (a built-in closure: kernels dispatch on its code)."""
    return math.nan


def no_functions() -> np.ndarray:
    """The slot addresses of a model whose closures are all registered ones."""
    return np.full(SLOTS, unused.get().address, dtype=np.int64)


def slot_addresses(closures: dict[str, Closure]) -> np.ndarray:
    """The slot addresses for ``closures`` (role -> closure): adapters for the user's own
    ones (the compiled adapters are kept alive by a bounded cache)."""
    slots = no_functions()
    for role, closure in closures.items():
        if closure.code != CUSTOM:
            continue
        if role == "nonlocal_fluidity":
            msg = ("a user's nonlocal fluidity closure cannot reach the compiled kernels (its "
                   "pair (G, m) has no slot); register it in granpde.closures")
            raise ValueError(msg)
        k = ROLES.index(role)
        slots[2 * k] = _adapter(role, closure.func, derivative=False).address
        if role not in _COEFFICIENTS:
            slots[2 * k + 1] = _adapter(role, closure.deriv, derivative=True).address
    return slots


def functions(slots):
    """The closure-function tuple (:data:`FUNCTIONS`) of ``slots``: an address array
    (as passed from Python) or already a tuple (compiled code only)."""
    raise NotImplementedError("compiled code only")


@overload(functions, jit_options={"cache": True})
def _functions(slots):
    if isinstance(slots, types.UniTuple):
        return lambda slots: slots
    if isinstance(slots, types.Array):
        return lambda slots: _from_addresses(slots)
    return None


def _first_class(builder, context, kind, address):
    """A first-class function value of type ``kind`` calling the C function at
    ``address`` (a cfunc's ``.address``, as numba's own unboxing of a cfunc does)."""
    func = cgutils.create_struct_proxy(kind)(context, builder)
    func.c_addr = builder.inttoptr(address, context.get_value_type(types.voidptr))
    return func._getvalue()


@intrinsic
def _from_addresses(typingctx, addresses):
    def codegen(context, builder, signature, args):
        ary = context.make_array(signature.args[0])(context, builder, args[0])
        out = cgutils.get_null_value(context.get_value_type(FUNCTIONS))
        for k in range(SLOTS):
            address = builder.load(builder.gep(ary.data, [ir.Constant(ir.IntType(64), k)]))
            out = builder.insert_value(
                out, _first_class(builder, context, FUNCTIONS.dtype, address), k)
        return out

    return FUNCTIONS(addresses), codegen


def function_at(kind: types.FunctionType):
    """An intrinsic ``f(address) -> kind``: the function of type ``kind`` at a machine
    address (so compiled loops take kernels as integers, cheap to pass from Python)."""

    @intrinsic
    def at(typingctx, address):
        def codegen(context, builder, signature, args):
            return _first_class(builder, context, kind, args[0])

        return kind(address), codegen

    return at


@lru_cache(maxsize=256)
def _adapter(role: str, func, *, derivative: bool):
    """``func`` of the family of ``role`` as a :data:`SIGNATURE` function (compiled once)."""
    if role == "radial":

        def adapted(a, b, c, par):
            return func(a, c, par)

    elif role in _COEFFICIENTS:

        def adapted(a, b, c, par):
            return func(a, b, c, par)

    elif role in ("frictional_pressure", "mu_i"):

        def adapted(a, b, c, par):
            return func(a, par)

    elif role == "frictional_viscosity":

        def adapted(a, b, c, par):
            return func(a, b, par)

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
