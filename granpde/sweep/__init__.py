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

import importlib
import sys
import types

#: public names and their modules, imported on first use (``granpde sweep --help`` and
#: the other commands do not pay for xarray, scipy and the solvers)
_PUBLIC = {"open_store": "dataset", "regime_map": "maps", "sweep": "run", "SweepSpec": "spec",
           "load": "spec", "parse": "spec", "StoreError": "store"}

__all__ = sorted(_PUBLIC)


def __getattr__(name):
    if name in _PUBLIC:
        return getattr(importlib.import_module(f".{_PUBLIC[name]}", __name__), name)
    msg = f"module {__name__!r} has no attribute {name!r}"
    raise AttributeError(msg)


class _CallableModule(types.ModuleType):
    """``granpde.sweep(...)`` runs a sweep (:func:`granpde.sweep.run.sweep`); the package's
    modules stay reachable as attributes."""

    def __call__(self, *args, **kwargs):
        from .run import sweep

        return sweep(*args, **kwargs)


sys.modules[__name__].__class__ = _CallableModule
