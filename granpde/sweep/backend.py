"""``xarray.open_dataset(STORE)`` for sweep stores (an xarray backend entry point)."""

from __future__ import annotations

import os
from pathlib import Path

from xarray.backends import BackendEntrypoint

from .store import MANIFEST


class SweepBackend(BackendEntrypoint):
    """Opens a granpde sweep store (a folder with ``granpde-sweep.json``)."""

    description = "granpde sweep stores (append-only record logs with a manifest)"
    open_dataset_parameters = ("filename_or_obj", "drop_variables")

    def open_dataset(self, filename_or_obj, *, drop_variables=None):
        from .dataset import open_store

        ds = open_store(filename_or_obj)
        return ds.drop_vars(drop_variables or [], errors="ignore")

    def guess_can_open(self, filename_or_obj) -> bool:
        if not isinstance(filename_or_obj, str | os.PathLike):
            return False
        return (Path(filename_or_obj) / MANIFEST).is_file()
