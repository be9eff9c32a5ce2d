"""Closure records and per-family registries.

A :class:`Closure` bundles a numba-compiled function, its derivative, its
parameters with defaults, its reference, provenance tag and validity range.
Each family module owns exactly one :class:`Registry`; it is the only place a
string becomes a function. Every registered closure has a stable integer ``code``
in its family's table: compiled kernels receive the code (with the parameters) as
run-time data and dispatch on it (:func:`evaluate` of each family module), so one
compilation serves every closure and parameter value. A user's own closure has
the code :data:`CUSTOM` and reaches the kernels as a compiled function
(:mod:`granpde.closures.runtime`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

#: the code of a user's closure: kernels call its compiled function instead of dispatching
CUSTOM = -1


@dataclass(frozen=True)
class Closure:
    """One published closure of a family.

    Attributes:
        name: registry key (snake_case from the authors).
        family: the family it belongs to (``"radial"``, ``"viscosity"``, ...).
        func: compiled function with the family's signature.
        deriv: compiled derivative with respect to the family's main variable
            (volume fraction ``nu`` or, for mu(I), the inertial number).
        params: parameter names, in the order of the ``par`` array.
        defaults: default parameter values, same order.
        reference: bibliographic reference.
        provenance: provenance tag (:ref:`physics-provenance`: ``"V-code"``,
            ``"V-calc"``, ``"R"``, ``"M"``).
        nu_range: validity interval of the volume fraction; ``None`` as upper
            end means "below the model's packing limit nu_max".
        notes: short remarks (singularities, quirks of peers' implementations).
        gap_func: optional form of ``func`` that also takes the packing gap
            ``nu_max - nu`` as an argument, right after ``nu``, for closures with
            a pole at packing: kernels that know the gap to full precision (a
            jammed region can sit within 1e-12 of nu_max) use it.
        code: stable integer code in the family's table (>= 0), or :data:`CUSTOM`.
    """

    name: str
    family: str
    func: Callable
    deriv: Callable
    params: tuple[str, ...] = ()
    defaults: tuple[float, ...] = ()
    reference: str = ""
    provenance: str = ""
    nu_range: tuple[float, float | None] = (0.0, None)
    notes: str = ""
    gap_func: Callable | None = None
    code: int = CUSTOM

    def par(self, **values: float) -> np.ndarray:
        """Parameter array for the compiled call, from defaults and overrides."""
        unknown = set(values) - set(self.params)
        if unknown:
            msg = (
                f"unknown parameter(s) {sorted(unknown)} for {self.family} closure "
                f"{self.name!r}; known: {list(self.params) or 'none'}"
            )
            raise ValueError(msg)
        merged = dict(zip(self.params, self.defaults, strict=True))
        merged.update(values)
        return np.array([float(merged[p]) for p in self.params], dtype=np.float64)

    def nu_upper(self, nu_max: float) -> float:
        return nu_max if self.nu_range[1] is None else min(self.nu_range[1], nu_max)


@dataclass
class Registry:
    """Name -> :class:`Closure` for one family."""

    family: str
    signature: str
    _items: dict[str, Closure] = field(default_factory=dict)

    def register(self, closure: Closure) -> Closure:
        if closure.family != self.family:
            msg = f"closure {closure.name!r} is of family {closure.family!r}, not {self.family!r}"
            raise ValueError(msg)
        if closure.name in self._items:
            msg = f"{self.family} closure {closure.name!r} is already registered"
            raise ValueError(msg)
        taken = {c.code: c.name for c in self._items.values()}
        if closure.code < 0 or closure.code in taken:
            msg = (f"{self.family} closure {closure.name!r} needs a free code >= 0, got "
                   f"{closure.code} (taken: {taken})")
            raise ValueError(msg)
        self._items[closure.name] = closure
        return closure

    def get(self, key: str | Closure) -> Closure:
        """Resolve a name (or pass a :class:`Closure` through after checking its family)."""
        if isinstance(key, Closure):
            if key.family != self.family:
                msg = f"expected a {self.family} closure, got one of family {key.family!r}"
                raise ValueError(msg)
            return key
        try:
            return self._items[key]
        except (KeyError, TypeError):
            msg = f"unknown {self.family} closure {key!r}; known: {', '.join(sorted(self._items))}"
            raise ValueError(msg) from None

    @property
    def items(self) -> Mapping[str, Closure]:
        return MappingProxyType(self._items)

    def names(self) -> list[str]:
        return sorted(self._items)
