"""granpde: continuum models of dense granular flow on py-pde.

Layers: :mod:`granpde.closures` -> :mod:`granpde.models` -> :mod:`granpde.scenes`
-> :mod:`granpde.pdes` -> :mod:`granpde.solvers` -> :mod:`granpde.analysis`.
"""

import importlib
from pathlib import Path

from . import _numba_cache

_numba_cache.install(Path(__file__).parent, __name__)  # before cached functions exist

__version__ = "0.1.0"

# loaded on first use, so that ``granpde`` (granpde.cli) handles an interrupt during most
# of its imports
_LAZY = {
    "closures": ("granpde.closures", None),
    "models": ("granpde.models", None),
    "SimpleShear": ("granpde.scenes", "SimpleShear"),
    "solve_simple_shear": ("granpde.scenes", "solve_simple_shear"),
    "check_closure": ("granpde.testing", "check_closure"),
    "sweep": ("granpde.sweep", None),  # callable: granpde.sweep(SWEEP.toml, STORE)
    "plan": ("granpde.planner", "plan"),
}


def __getattr__(name: str):
    if name not in _LAZY:
        msg = f"module 'granpde' has no attribute {name!r}"
        raise AttributeError(msg)
    module, attribute = _LAZY[name]
    value = importlib.import_module(module)
    return value if attribute is None else getattr(value, attribute)


def __dir__():
    return sorted([*globals(), *_LAZY])


__all__ = ["__version__", *sorted(_LAZY)]
