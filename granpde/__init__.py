"""granpde: continuum models of dense granular flow on py-pde.

Layers: :mod:`granpde.closures` -> :mod:`granpde.models` -> :mod:`granpde.scenes`
-> :mod:`granpde.pdes` -> :mod:`granpde.solvers` -> :mod:`granpde.analysis`.
"""

from pathlib import Path

from . import _numba_cache

_numba_cache.install(Path(__file__).parent, __name__)  # before cached functions exist

from . import closures, models  # noqa: E402
from .scenes import SimpleShear, solve_simple_shear  # noqa: E402
from .testing import check_closure  # noqa: E402

__version__ = "0.1.0"



def __getattr__(name):  # granpde.sweep(...) without importing the sweep machinery up front
    if name == "sweep":
        import importlib

        return importlib.import_module(".sweep", __name__)
    msg = f"module 'granpde' has no attribute {name!r}"
    raise AttributeError(msg)


__all__ = [
    "SimpleShear",
    "__version__",
    "check_closure",
    "closures",
    "models",
    "solve_simple_shear",
]
