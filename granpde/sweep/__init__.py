"""Sweeps: a base scene and axes, solved in continuation chains into a resumable store.

* :mod:`.spec`: sweep files (``[base]``, ``[[axis]]``, zips, ranges);
* :mod:`.chains`: continuation along the chain axis (warm starts, bisected steps, folds);
* :mod:`.arclength`: pseudo-arclength continuation; :mod:`.couette_fold` for the cell;
* :mod:`.store`: the append-only store; :mod:`.dataset`: the store as an xarray Dataset;
* :mod:`.executors`: serial, local processes, Dask; :mod:`.run`: :func:`sweep`;
* :mod:`.maps`: regime maps over two axes (:func:`regime_map`).

``granpde sweep SWEEP.toml --out STORE [--resume] [--scheduler ADDRESS]`` and
``granpde map STORE`` on the command line; ``xarray.open_dataset(STORE)`` reads a store.
"""

import sys
import types

from .dataset import open_store
from .maps import regime_map
from .run import sweep
from .spec import SweepSpec, load, parse
from .store import StoreError

__all__ = ["StoreError", "SweepSpec", "load", "open_store", "parse", "regime_map", "sweep"]


class _CallableModule(types.ModuleType):
    """``granpde.sweep(...)`` runs a sweep (:func:`granpde.sweep.run.sweep`); the package's
    modules stay reachable as attributes."""

    def __call__(self, *args, **kwargs):
        return sweep(*args, **kwargs)


sys.modules[__name__].__class__ = _CallableModule
